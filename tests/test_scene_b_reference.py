"""Scene B against an independent reference (tests/references/scene_b.py).

The reference integrates SCENES.md's equations of scene B written out by hand
(scipy DOP853, rtol 1e-12, event location on the dense output); it shares no
code with vibrolib.  Here both run at tight tolerances (vibrolib: IDA at
rtol 1e-10, atol 1e-12) over ten impact periods at 10 Hz, and everything the
claims tests use is compared: every event instant (touch, release, separate,
breakaway, stop, yield, arrest), the impact frequency, the contact force and
the positions at every output point, the peak contact force, the plug advance
and the ROP.

Agreement measured (10 Hz, 1 s; rigid / coupled): every event instant to
2.6e-10 / 4.8e-10 s, the impact frequency to 1.5e-10 / 3.8e-10 (relative),
positions to 6e-11 / 1.3e-10 m, velocities to 1e-7 / 2.1e-7 m/s, the contact
force to 4e-7 / 1.0e-6 of its peak, the plug advance (0.133 mm) and the ROP to
1.7e-8.  The bounds below are about ten times those.  At the claims' rtol 1e-8
(3 s): instants to 7e-8 s, x4 and ROP to 7e-7, the frequency to 4e-8.
"""

import functools

import numpy as np
import pytest

from references import scene_b
from vibrolib.scenes import metrics, run, self_excited

T_END = 1.0                 # ten impact periods
F_TARGET = 10.0
GUARDS = [("contact", "touch"), ("contact", "release"), ("contact", "separate"),
          ("friction", "breakaway"), ("friction", "stop"), ("medium.plug", "yield"),
          ("medium.plug", "arrest")]
STATE = {"bit_x.s": 0, "bit_x.v": 1, "striker.s": 2, "striker.v": 3}
STATE_COUPLED = {"bit_z.s": 4, "bit_z.v": 5, "medium.plug.s": 6}

pytestmark = pytest.mark.slow


@functools.lru_cache(maxsize=None)
def compare(variant):
    model = self_excited(variant, f=F_TARGET)
    res = run(model, T_END, rtol=1e-10, atol=1e-12)
    ref = scene_b.solve(T_END, F_TARGET, coupled=variant == "coupled")
    return variant, res, ref


@pytest.fixture(params=["rigid", "coupled"])
def pair(request):
    return compare(request.param)


def away_from_events(res, distance=1e-7):
    """Output points farther than ``distance`` [s] from every event (the two sides of a
    switch differ by a jump there, and the two solvers' instants by ~1e-9 s)."""
    times = np.array(sorted({e.t for e in res.events}))
    k = np.searchsorted(times, res.t)
    before = np.abs(res.t - times[np.clip(k - 1, 0, times.size - 1)])
    after = np.abs(times[np.clip(k, 0, times.size - 1)] - res.t)
    return np.minimum(before, after) > distance


def test_the_parameters_are_the_scenes(pair):
    """The reference takes SCENES.md's numbers; the scene's must be the same."""
    variant, res, ref = pair
    model = self_excited(variant, f=F_TARGET)
    for name, value in ref.p.items():
        assert model.system.value(name) == pytest.approx(value, rel=1e-12), name


def test_every_event_instant_agrees(pair):
    variant, res, ref = pair
    for component, guard in GUARDS:
        mine = metrics.event_times(res, component, guard, (0.0, T_END))
        theirs = ref.event_times(component, guard)
        if variant == "rigid" and component == "medium.plug":
            assert mine.size == theirs.size == 0
            continue
        assert mine.size == theirs.size >= 9, (component, guard)
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=5e-9, err_msg=guard)


def test_impact_frequency_agrees(pair):
    variant, res, ref = pair
    touches = ref.event_times("contact", "touch")
    expected = 1.0 / np.mean(np.diff(touches))
    assert metrics.impact_frequency(res, (0.0, T_END)) == pytest.approx(expected, rel=1e-8)


def test_trajectories_agree_at_every_output_point(pair):
    """Positions to 1e-9 m (they are 1e-4..1e-1 m), velocities to 1e-6 m/s, the contact
    force to 1e-5 of its peak, away from the switching instants."""
    variant, res, ref = pair
    keep = away_from_events(res)
    t = res.t[keep]
    s = ref.states(t)
    names = {**STATE, **(STATE_COUPLED if variant == "coupled" else {})}
    for name, row in names.items():
        atol = 1e-9 if name.endswith(".s") else 1e-6
        np.testing.assert_allclose(res[name][keep], s[row], rtol=0, atol=atol, err_msg=name)
    F_ref = ref.contact_forces(t)
    np.testing.assert_allclose(res["contact.F"][keep], F_ref, rtol=0, atol=1e-5 * F_ref.max())


def test_peak_contact_force_agrees(pair):
    """Each impact's peak: vibrolib's largest output value equals the reference's force at
    the same instants (1e-6), and lies below the reference's true peak by no more
    than the sampling costs (measured 2e-5; bound 1e-3)."""
    variant, res, ref = pair
    _, true_peaks = ref.peak_contact_forces()
    touches = metrics.event_times(res, "contact", "touch", (0.0, T_END))
    leaves = metrics.event_times(res, "contact", "separate", (0.0, T_END))
    assert touches.size == true_peaks.size
    for a, b, peak in zip(touches, leaves, true_peaks):
        inside = (res.t > a + 1e-7) & (res.t < b - 1e-7)
        sampled = res["contact.F"][inside]
        k = int(np.argmax(sampled))
        at_same = ref.contact_forces(res.t[inside][k:k + 1])[0]
        assert sampled[k] == pytest.approx(at_same, rel=1e-6)
        assert peak * (1 - 1e-3) < sampled[k] < peak * (1 + 1e-6)
    assert 85.0 < true_peaks.min() and true_peaks.max() < 115.0     # what the claims quote


def test_plug_advance_and_rop_agree():
    variant, res, ref = compare("coupled")
    assert res.final("medium.plug.s") == pytest.approx(ref.plug(T_END), rel=1e-7)
    assert metrics.rop(res) == pytest.approx(ref.rop(), rel=1e-7)
    assert ref.plug(T_END) > 1e-4          # it drills: 0.133 mm in ten blows


def test_the_reference_keeps_the_tuning_of_scenes_md():
    """SCENES.md's tuned sets give one impact per stick-slip cycle at f on the rigid
    anvil: the reference, on its own, gives 10.0004 Hz at 10 Hz (second half of
    30 periods), one touch between consecutive breakaways."""
    ref = scene_b.solve(3.0, 10.0, coupled=False)
    touches = ref.event_times("contact", "touch", (1.5, 3.0))
    assert 1.0 / np.mean(np.diff(touches)) == pytest.approx(10.0, rel=1e-4)
    breaks = ref.event_times("friction", "breakaway", (1.5, 3.0))
    assert np.all(np.histogram(touches, bins=breaks)[0] == 1)
