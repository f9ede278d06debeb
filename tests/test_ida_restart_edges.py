"""Two edges of the IDA path's restart shortcuts (found in review).

* A restart 1-4 rounding units before a stop (a guard re-armed just before a
  time event): IDA refuses to start ("tout too close to t0"), so the stop is
  returned at once; it was stamped with the restart time, the loop saw the stop
  not reached, asked again and got the same answer: a run that never ended.
* The closed-form re-initialisation of a linear mode (the cached M^-1) raised
  the forcing's own exception (ZeroDivisionError of 1/(t - 0.1) at t = 0.1)
  where Newton's method reports an InitializationError that names the problem.
"""

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.errors import InitializationError
from vibrolib.solvers.ida import IDASolver
from vibrolib.solvers.integrator import TSTOP_RETURN


def oscillator(*extra, force=None):
    bit, spring, rock = vl.Mass("bit", m=1.0), vl.Spring("spring", k=100.0), vl.Fixed("rock")
    comps = [bit, spring, rock]
    conn = [vl.connect(rock.flange, spring.flange_a)]
    if force is not None:
        f = vl.PrescribedForce("push", force=force)
        comps.append(f)
        conn.append(vl.connect(spring.flange_b, bit.flange_a, f.flange))
    else:
        conn.append(vl.connect(spring.flange_b, bit.flange_a))
    return vl.assemble(vl.System("osc", components=comps, connections=conn))


@pytest.mark.parametrize("ulps", [1, 2, 4])
def test_a_stop_a_few_rounding_units_after_a_restart_is_reached(ulps):
    model = oscillator()
    mode = model.mode(model.default_key)
    p = model.parameter_vector()
    solver = IDASolver(mode, p, 1e-8, np.full(mode.n, 1e-10))
    assert solver.native is not None, "the shortcut belongs to the native SUNDIALS layer"
    y0, yp0 = IDASolver.reinitialize(mode, 0.2, np.full(mode.n, 0.01), np.zeros(mode.n), p,
                                     1e-8, 1e-10)
    tstop = 0.2
    for _ in range(ulps):
        tstop = np.nextafter(tstop, 1.0)
    solver.start(0.2, y0, yp0)
    r = solver.step(tstop)
    assert r.status == TSTOP_RETURN and r.t >= tstop
    np.testing.assert_array_equal(r.y, y0)


def test_closed_form_reinitialisation_falls_back_to_newton_for_its_message():
    model = oscillator(force=1.0 / (vl.t - 0.1))
    mode = model.mode(model.default_key)
    assert mode.linear
    p = model.parameter_vector()
    with pytest.raises(InitializationError, match="not finite"):
        IDASolver.reinitialize(mode, 0.1, np.zeros(mode.n), np.zeros(mode.n), p, 1e-8, 1e-10)
