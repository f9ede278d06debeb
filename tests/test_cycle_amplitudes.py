"""metrics.cycle_amplitudes: the per-cycle first-harmonic fit of the sweep figures.

Against a per-cycle least-squares fit written here (numpy's lstsq on each
cycle's samples, the definition) on irregular samples with noise, a large mean
and cycles too short to fit, and against the amplitude of an exact sinusoid.
The fit used to take one mask over all samples per cycle (quadratic: a 640 s
sweep's 77 000 cycles and 1.2 million samples took minutes).
"""

import math

import numpy as np

from vibrolib.scenes.metrics import cycle_amplitudes


def per_cycle_lstsq(times, values, phase, min_points=8):
    cycle = np.floor(phase).astype(int)
    mids, amps = [], []
    for k in np.unique(cycle)[:-1]:
        sel = cycle == k
        if np.count_nonzero(sel) < min_points:
            continue
        w = 2 * np.pi * phase[sel]
        basis = np.column_stack([np.ones(w.size), np.cos(w), np.sin(w)])
        coef = np.linalg.lstsq(basis, values[sel], rcond=None)[0]
        mids.append(times[sel].mean())
        amps.append(math.hypot(coef[1], coef[2]))
    return np.array(mids), np.array(amps)


def test_against_the_per_cycle_least_squares_fit():
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 2.0, 3000))
    f0, rate = 20.0, 5.0
    phase = f0 * t + rate * t * t / 2
    # a gap: cycles with fewer than 8 samples are left out by both
    keep = ~((t > 1.0) & (t < 1.3)) | (rng.random(t.size) < 0.1)
    t, phase = t[keep], phase[keep]
    # a large mean (psi3 on a static thrust), a drifting amplitude, a harmonic, noise
    values = (0.013 + 1e-3 * (1 + 0.3 * t) * np.sin(2 * np.pi * phase + 0.4)
              + 2e-4 * np.sin(4 * np.pi * phase) + 1e-5 * rng.standard_normal(t.size))
    want_t, want_a = per_cycle_lstsq(t, values, phase)
    got_t, got_a = cycle_amplitudes(t, values, phase)
    assert want_t.size > 40 and got_t.size == want_t.size
    np.testing.assert_allclose(got_t, want_t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(got_a, want_a, rtol=1e-11, atol=0)


def test_exact_sinusoid_and_unsorted_input():
    t = np.linspace(0.0, 1.0, 1601)
    phase = 10.0 * t
    values = 5.0 + 2.5e-3 * np.cos(2 * np.pi * phase - 1.0)
    perm = np.random.default_rng(1).permutation(t.size)
    mids, amps = cycle_amplitudes(t[perm], values[perm], phase[perm])
    assert mids.size == 10                      # the last "cycle" is the sample at t = 1
    np.testing.assert_allclose(amps, 2.5e-3, rtol=1e-12)
    np.testing.assert_allclose(mids, np.arange(10) / 10 + 159 / 3200, rtol=0, atol=1e-12)


def test_nothing_to_fit():
    mids, amps = cycle_amplitudes([], [], [])
    assert mids.size == amps.size == 0
    mids, amps = cycle_amplitudes(np.arange(5.0), np.ones(5), np.arange(5.0))
    assert mids.size == amps.size == 0          # one sample per cycle
