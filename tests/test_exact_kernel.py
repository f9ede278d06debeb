"""The compiled sweep window (``vibrolib.solvers.exact_kernel``) against the numpy path.

A regular window of the exact solver's Taylor path (scene A under a sweep) is
computed by one C call: rows ``z = [w, x_sw, sigma's coefficients]``, the guards'
polynomials and the scan's screen, chunk by chunk, stopping at the first chunk with
a candidate.  Checked here:

* window by window, during a run near the resonance: the kernel's rows and
  polynomials against :meth:`ExactSolver._grid_sweeps` and
  :meth:`ExactSolver._sweep_coefs` on the same inputs, within 64 ulps of the sizes
  of the terms summed (the two paths sum in different orders), and its candidates
  against an independent numpy screen written here from the rules of
  ``_scan_fast``;
* whole runs: the same switches (components, guards, order) as the numpy path
  (``ExactSolver._use_kernel = False``), their instants within 1e-13 s, x3, x3', x4
  on the output grid within 1e-12 of their largest magnitude;
* windows stopped at the first chunk with a candidate against windows computed
  whole (``CHUNK`` larger than any window): the same switches;
* ``VIBROLIB_COMPILE=0``: the numpy path, bit for bit.
"""

import math

import numpy as np
import pytest

from vibrolib.scenes import penetration, run
from vibrolib.solvers import exact, exact_kernel
from vibrolib.solvers.exact import ExactSolver

EXACT = dict(solver="exact", rtol=1e-12, atol=1e-14, max_step=0.0)
NEAR_RESONANCE = dict(F0=1e4, W=6.5e4, D=1e5, zeta=0.1, f0=106.0, rate=40.0)
EPS = float(np.finfo(float).eps)

needs_compiler = pytest.mark.skipif(exact_kernel.kernel() is None,
                                    reason="no C compiler: the numpy path is the only one")


def guard_events(res):
    return [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]


def assert_same_run(a, b, grid, dt_max=1e-13, rel=1e-12, min_events=20):
    ea, eb = guard_events(a), guard_events(b)
    assert len(eb) >= min_events
    assert [e[1:] for e in ea] == [e[1:] for e in eb]
    dt = np.abs(np.array([e[0] for e in ea]) - np.array([e[0] for e in eb]))
    assert dt.max() <= dt_max, dt.max()
    for name in ("bit.s", "bit.v", "medium.plug.s"):
        ia = np.searchsorted(a.t, grid, side="right") - 1
        ib = np.searchsorted(b.t, grid, side="right") - 1
        va, vb = a[name][ia], b[name][ib]
        scale = np.abs(vb).max()
        assert np.abs(va - vb).max() <= rel * scale, (name, np.abs(va - vb).max() / scale)


def numpy_screen(coefs, dirs, offsets, samples, curv):
    """The candidates of ``_scan_fast``'s rules, written apart (numpy, no ramp):
    crossings into the firing side and maxima (rate + to -, both ends on the
    non-firing side) whose polynomial can reach it, in time order, none after the
    interval of the first crossing."""
    rows, K, m = coefs.shape
    raw, rate = dirs * coefs[:, 0, :], dirs * coefs[:, 1, :]
    s = raw.copy()
    release = [-1] * m
    for k in range(m):
        if offsets[k]:
            out = np.flatnonzero(raw[:, k] < -abs(offsets[k]))
            release[k] = int(out[0]) if out.size else -1
            upto = release[k] if release[k] >= 0 else rows
            s[:upto, k] = raw[:upto, k] - dirs[k] * offsets[k]
    found = []
    for i in range(rows - 1):
        for k in range(m):
            if not s[i, k] <= 0:
                continue
            if s[i + 1, k] > 0:
                found.append(2 * (i * m + k) + 1)
                continue
            if not (rate[i, k] > 0 and rate[i + 1, k] < 0):
                continue
            c = coefs[i, :, k]
            shift = dirs[k] * offsets[k] if release[k] < 0 or i < release[k] else 0.0
            top = (dirs[k] * (c @ samples[:K])).max()
            if top - shift + np.abs(c) @ curv[:K] / 2048.0 > 0:
                found.append(2 * (i * m + k))
        if any(f & 1 for f in found):
            break
    return release, found


@needs_compiler
def test_kernel_window_matches_the_numpy_window(monkeypatch):
    checked = {"windows": 0, "candidates": 0, "stopped": 0}
    original = ExactSolver._kernel_window

    def both(self, kern, taus, w_a, h, sd, ladder, k, span):
        offsets = self.offsets.copy()
        xfront = self._xfront
        ta = float(taus[0])
        phase = [v for ex, ez, al, be, ph, *_ in self.sweeps
                 for v in (al * ta * ta + be * ta + ph, 2 * al * ta + be)]
        got = kern(k, h, phase, w_a, xfront if xfront is not None else np.zeros(self.nx),
                   offsets)
        n_done, Z, coefs, rel, cand = got
        if xfront is not None:
            # the numpy path on the same window: states, rows, polynomials
            powers, _ = self._propagators(h)
            W = np.empty((k + 1, self.N))
            W[0] = w_a
            flat = powers.reshape(-1, self.N)
            for i0 in range(0, max(k, 1), exact.WINDOW):
                L = min(exact.WINDOW, k - i0)
                W[i0:i0 + L + 1] = (flat[:(L + 1) * self.N] @ W[i0]).reshape(L + 1, self.N)
            Zn = self._grid_sweeps(taus, W, h, sd, regular=True)[:n_done + 1]
            Cn = self._sweep_coefs(Zn, sd)
            # rows: 64 ulps of the sizes of the terms of each entry's sums, taken
            # as the largest entry of its column times the row count
            scale = np.abs(Zn).max(axis=0) * Zn.shape[0] + 1e-300
            assert np.all(np.abs(Z - Zn) <= 64 * EPS * scale)
            checked["z_ulps"] = max(checked.get("z_ulps", 0.0),
                                    float((np.abs(Z - Zn) / scale).max()) / EPS)
            # values and rates on every row, whole polynomials on candidate rows:
            # 64 ulps of the sum of the sizes of their terms
            Cabs = np.abs(sd["C"]).reshape(sd["C"].shape[0], -1, self.m)
            size = np.einsum("iz,zjk->ijk", np.abs(Zn), Cabs) + 1e-300
            size[:, 0, :] += np.abs(self.gc)
            worst = np.abs(coefs[:, :2] - Cn[:, :2]) / size[:, :2]
            rows = sorted({(c >> 1) // self.m for c in cand})
            if rows:
                worst = max(worst.max(), (np.abs(coefs[rows] - Cn[rows]) / size[rows]).max())
            assert worst <= 64 * EPS, worst / EPS
            checked["ulps"] = max(checked.get("ulps", 0.0), float(worst) / EPS)
            # the screen, on the numpy path's polynomials
            rel_n, cand_n = numpy_screen(Cn, self.dirs, offsets, exact._SAMPLES,
                                         exact._CURV)
            assert rel == rel_n
            if n_done < k:      # stopped at a chunk with a candidate: the same ones
                assert cand == cand_n and cand
                checked["stopped"] += 1
            else:
                assert cand == cand_n
            checked["windows"] += 1
            checked["candidates"] += len(cand)
            if checked["windows"] == 1:
                longest = kern._z.shape[0] - 1
                with pytest.raises(ValueError, match=f"longer than the kernel's tables "
                                                     f"\\({longest}\\)"):
                    kern(longest + 1, h, phase, w_a, np.zeros(self.nx), offsets)
        return original(self, kern, taus, w_a, h, sd, ladder, k, span)

    monkeypatch.setattr(ExactSolver, "_kernel_window", both)
    model = penetration("sweep", **NEAR_RESONANCE)
    res = run(model, 0.3, t_eval=np.linspace(0.0, 0.3, 301), **EXACT)
    assert len(guard_events(res)) >= 20
    assert checked["windows"] >= 10 and checked["stopped"] >= 10
    assert checked["candidates"] >= checked["stopped"]



@needs_compiler
@pytest.mark.parametrize("params, t_end", [
    (NEAR_RESONANCE, 0.3),
    # touches and separations too
    (dict(F0=1e5, W=6.5e4, D=1e5, zeta=0.1, f0=40.0, rate=200.0), 0.15),
])
def test_kernel_run_matches_the_numpy_run(monkeypatch, params, t_end):
    model = penetration("sweep", **params)
    grid = np.linspace(0.0, t_end, 1501)
    compiled = run(model, t_end, t_eval=grid, **EXACT)
    monkeypatch.setattr(ExactSolver, "_use_kernel", False)
    plain = run(model, t_end, t_eval=grid, **EXACT)
    assert_same_run(compiled, plain, grid)


@needs_compiler
def test_windows_stopped_at_a_candidate_match_whole_windows(monkeypatch):
    model = penetration("sweep", **NEAR_RESONANCE)
    grid = np.linspace(0.0, 0.3, 1501)
    chunked = run(model, 0.3, t_eval=grid, **EXACT)
    monkeypatch.setattr(exact_kernel, "CHUNK", 10 ** 6)     # never stop early
    whole = run(model, 0.3, t_eval=grid, **EXACT)
    assert_same_run(chunked, whole, grid)


def test_without_compilation_the_numpy_path_runs(monkeypatch):
    model = penetration("sweep", **NEAR_RESONANCE)
    grid = np.linspace(0.0, 0.1, 301)
    monkeypatch.setattr(ExactSolver, "_use_kernel", False)
    plain = run(model, 0.1, t_eval=grid, **EXACT)
    monkeypatch.setattr(ExactSolver, "_use_kernel", True)
    monkeypatch.setenv("VIBROLIB_COMPILE", "0")
    assert exact_kernel.kernel() is None
    calls = []
    monkeypatch.setattr(ExactSolver, "_kernel_window",
                        lambda self, *a: calls.append(1) or pytest.fail("kernel used"))
    off = run(model, 0.1, t_eval=grid, **EXACT)
    assert not calls
    assert [e[1:] for e in guard_events(off)] == [e[1:] for e in guard_events(plain)]
    assert [e[0] for e in guard_events(off)] == [e[0] for e in guard_events(plain)]
    for name in ("bit.s", "bit.v", "medium.plug.s"):
        assert np.array_equal(off[name], plain[name])
    assert math.isfinite(off.final("bit.s"))


class _Guards:
    """What :meth:`ExactSolver._poly_root` reads of a solver (no ramps)."""

    _degree = 0

    def __init__(self, d, off, t0):
        self.dirs, self.offsets, self.t0 = np.array([d]), np.array([off]), t0

    def _newton(self, *args):
        return ExactSolver._newton(self, *args)


@needs_compiler
def test_compiled_poly_root_is_the_python_one_bit_for_bit():
    """Crossings and maxima of random polynomials (degree 18, a root or a maximum
    inside [0, 1], offsets released or not, floors above and below the maximum):
    the compiled refinement returns the Python one's instant exactly, or None with
    it."""
    rng = np.random.default_rng(7)
    K, h = 19, 2.0 ** -11
    kinds = {"root": 0, "none": 0, "crossing": 0}
    for trial in range(3000):
        t0 = float(rng.uniform(0.0, 200.0))
        tau_i = float(rng.integers(0, 500)) * h
        tau_j = tau_i + h
        d = float(rng.choice([-1.0, 1.0]))
        crossing = bool(rng.integers(0, 2))
        c = rng.standard_normal(K) * 0.5 ** np.arange(K) * 1e5
        r = float(rng.uniform(0.05, 0.95))
        if crossing:
            # d p(s) from <= 0 to > 0 across r: p(s) = d (s - r) * q(s) + tiny
            c[0], c[1] = -d * r * 1e5, d * 1e5
        else:
            # a maximum at r: d p(s) = -(s - r)^2 * a + top, top of either sign
            a = float(rng.uniform(1e3, 1e6))
            top = float(rng.choice([-1.0, 1.0])) * float(rng.uniform(1e-9, 1e3))
            c[:] = 0.0
            c[0], c[1], c[2] = d * (top - a * r * r), d * 2 * a * r, -d * a
            c[3:] += rng.standard_normal(K - 3) * 0.5 ** np.arange(3, K) * 1e-3
        off = float(rng.choice([0.0, d * 1e-6 * float(rng.uniform(0, 1))]))
        t_rel = float(rng.choice([math.inf, tau_i + h * float(rng.uniform(0, 1))]))
        release = {} if math.isinf(t_rel) else {0: t_rel}
        ends = []
        for s, tau in ((0.0, tau_i), (1.0, tau_j)):
            v = d * float(np.polyval(c[::-1], s))
            ends.append(v - d * off if tau < t_rel else v)
        if crossing and not (ends[0] <= 0 < ends[1]):
            continue
        floor = float(rng.choice([0.0, 1e-6, 10.0]))
        py = ExactSolver._poly_root(_Guards(d, off, t0), 0, c.tolist(), tau_i, tau_j, h,
                                    release, crossing, tuple(ends), floor)
        buf = np.ascontiguousarray(np.repeat(c[:, None], 2, axis=1))    # stride 2
        cc = exact_kernel.poly_root(buf.ctypes.data, K, 2, d, off, t_rel, tau_i, tau_j,
                                    h, crossing, tuple(ends), floor, t0)
        assert cc == py, (trial, cc, py)
        kinds["crossing" if crossing else ("root" if py is not None else "none")] += 1
    assert min(kinds.values()) >= 100, kinds
    with pytest.raises(ValueError, match="a polynomial of 129 coefficients is longer"):
        exact_kernel.poly_root(buf.ctypes.data, 129, 1, 1.0, 0.0, math.inf, 0.0, h, h,
                               True, (-1.0, 1.0), 0.0, 0.0)


def test_threads_sharing_a_model_get_the_serial_run():
    # the kernel's buffers belong to one thread: two runs of the same mode and
    # parameters at once (a sweep on a thread pool) give the serial run's switches,
    # bit for bit (with one shared kernel, 44-60 of 64 instants moved by up to 1e-4 s)
    import threading
    model = penetration("sweep", F0=1e4, W=6.5e4, D=1e5, zeta=0.1, f0=106.0, rate=40.0)
    opts = dict(solver="exact", rtol=1e-12, atol=1e-14, max_step=0.0)

    def events(res):
        return [(e.t, e.component, e.guard) for e in res.events if e.kind == "guard"]

    serial = events(run(model, 0.3, **opts))
    assert len(serial) > 30
    out = {}

    def go(i):
        out[i] = events(run(model, 0.3, **opts))

    for _ in range(2):
        threads = [threading.Thread(target=go, args=(i,)) for i in range(2)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        assert out[0] == serial and out[1] == serial
