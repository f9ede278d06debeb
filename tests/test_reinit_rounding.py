"""Re-initialisation where stiff contact forces cancel (Modelica's PreLoad).

After an event the states are held and Newton solves the accelerations.  In the
PreLoad network the momentum balance of a 10 g spring plate holds terms of 3e5 N
(contacts of 1e6 N/m at positions of 0.1 m, against constants k L of the same
size) that cancel to a net force of about 0.1 N: its residual cannot get below
~1e-11 N in double precision, and the Newton update of the plate's acceleration
then wanders by ~1e-9 m/s2, above the weights of atol 1e-10.  The rounding floor
counted only the terms of the unknowns (m der(v): 6e-13 N), so the run stopped at
t = 46.98886 s ("Newton's method made no progress (largest residual 1.57e-11,
50.4 times its rounding floor)"); it counts the held states' terms now.
"""

import math

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.solvers.initialization import reinitialize

from test_msl_examples import example, modelica_grid, on_grid

KEY = ("clamped", "closed", "closed", "clamped")     # outer A, outer B, inner A, inner B
# the state of the run at rtol = atol = 1e-10 when it entered KEY (the event that
# stopped it): spool.s, springPlateB.s, spool.v, springPlateB.v, springPlateA.v,
# springPlateA.s and their derivatives before the re-initialisation
T_EVENT = 46.988859984589546
STATE = {"spool.s": 0.014779414029714562, "springPlateB.s": -0.06747058597022502,
         "spool.v": -0.000480558263077059, "springPlateB.v": -9.241477728353189e-06,
         "springPlateA.v": -0.0004713167859847879, "springPlateA.s": -0.093}
RATES = {"spool.s": -0.000480558263077059, "springPlateB.s": -9.241477728353189e-06,
         "spool.v": -5.3390848145455794e-06, "springPlateB.v": -1.2187364833732978e-05,
         "springPlateA.v": 11.782913727986632, "springPlateA.s": -0.0004713167859847879}


@pytest.fixture(scope="module")
def preload_mode():
    model = example("preload").build()
    return model, model.mode(KEY)


def _accelerations(mode, t, y, p):
    """The linear system of the accelerations solved directly: F = A y' + b(y)."""
    n = mode.n
    res0, res1 = np.zeros(n), np.zeros(n)
    mode.residual(t, y, np.zeros(n), p, res0)
    jy, jyp = np.zeros(mode.nnz), np.zeros(mode.nnz)
    mode.jacobian_parts(t, y, np.zeros(n), p, jy, jyp)
    A = np.zeros((n, n))
    np.add.at(A, (mode.jac_rows, mode.jac_cols), jyp)
    return np.linalg.solve(A, -res0), A


def test_reinitialisation_converges_where_contact_forces_cancel(preload_mode):
    """At the state of the failed event and at 200 states near it (y to 1e-6, y' to
    1e-2 relative; before the fix 63 of 300 such states failed, and the event's
    own), the accelerations solve, and agree with a direct linear solve to the
    rounding of the 3e5 N terms (1e-8 N of force; measured 5.1e-11 N)."""
    model, mode = preload_mode
    assert sorted(mode.names) == sorted(STATE)
    y0 = np.array([STATE[n] for n in mode.names])
    yp0 = np.array([RATES[n] for n in mode.names])
    p = model.defaults
    rng = np.random.default_rng(0)
    for k in range(201):
        y = y0 if k == 0 else y0 * (1 + 1e-6 * rng.normal(size=y0.size))
        yp = yp0 if k == 0 else yp0 * (1 + 1e-2 * rng.normal(size=y0.size))
        y_new, yp_new = reinitialize(mode, T_EVENT, y, yp, p, rtol=1e-10, atol=1e-10)
        assert np.array_equal(y_new, y)                      # the states are held
        want, A = _accelerations(mode, T_EVENT, y, p)
        assert np.abs(A @ (yp_new - want)).max() < 1e-8, k


@pytest.mark.slow      # ~40 s: the whole 100 s PreLoad run
def test_preload_runs_at_atol_1e_10_and_follows_the_closed_form():
    """The example's run at atol 1e-10 (the example uses 1e-9) reaches 100 s and
    follows the periodic closed form of each phase (tests/references/
    msl_preload.py) on the 866 samples of tests/test_msl_examples.py::test_preload,
    to 1e-6 of the spool's travel (measured 4.0e-11 m of 21 mm; 2.3e-10 m at atol 1e-9)."""
    from references import msl_preload as ref
    mod = example("preload")
    t_eval = modelica_grid(100.0, 0.1)
    res = vl.simulate(mod.build(), 100.0, t_eval=t_eval, rtol=1e-10, atol=1e-10,
                      init={"spool.s": 0.01475, "spool.v": 0.0, "springPlateA.s": -0.093,
                            "springPlateA.v": 0.0, "springPlateB.s": -0.06925,
                            "springPlateB.v": 0.0})
    assert res.success, res.message
    assert res.t[-1] == 100.0
    names = ("springPlateA.s", "springPlateB.s", "spool.s")
    got = np.array([on_grid(res, n, t_eval) for n in names])
    scale = np.abs(got[2]).max()
    f_pre = mod.expected()["preload"]
    compared, worst = 0, 0.0
    for t0, t1, closed in ref.phases(f_pre):
        lo = 1.0 if t0 == 0 else t0 + (1.0 if closed == ref.ALL else 4.0)
        sel = (t_eval >= lo) & (t_eval <= t1 - 0.5)
        want = ref.periodic(closed, t_eval[sel])
        worst = max(worst, float(np.abs(got[:, sel] - want).max()))
        compared += int(sel.sum())
    assert compared == 866
    assert worst < 1e-6 * scale, worst
    spring = on_grid(res, "spring.f", t_eval)
    assert -float(np.interp(50.0, t_eval, spring)) == pytest.approx(f_pre, rel=1e-6)
    assert math.isclose(float(np.interp(25.0, res.t, res["spool.s"])),
                        mod.expected()["peak_pos"], abs_tol=1e-6)
