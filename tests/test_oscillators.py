"""Single-degree-of-freedom oscillators against their closed-form solutions.

Every test integrates a mass on a spring (and a dashpot) and compares the whole
trajectory ``bit.s`` (and ``bit.v``) with the exact solution evaluated at the
output times ``res.t``.

Tolerances: IDA's ``rtol`` bounds the *local* error of each step; over a few
periods the global error grows to 100-300 times ``rtol`` (measured: 2-4e-10 of
the amplitude at ``rtol = 1e-12`` over 3 periods, 5-9e-10 at ``1e-11``).  The runs
use ``RTOL = 1e-12`` so that the whole trajectory can be required to agree with
the exact one to ``TOL = 1e-9`` of its amplitude (issue item 6), with a margin
of about 3.
"""

import numpy as np
import pytest

import vibrolib as vl

RTOL = 1e-12          # solver relative tolerance
TOL = 1e-9            # allowed error, relative to the amplitude of the motion

M = 2.0               # kg
K = 800.0             # N/m
W0 = np.sqrt(K / M)   # natural angular frequency, 20 rad/s
PERIOD = 2 * np.pi / W0
X0 = 0.01             # m, initial displacement
V0 = 0.1              # m/s, initial velocity


def atol_for(scale):
    """Solver absolute tolerance: 1e-12 of the motion's scale (a smaller atol makes IDA
    fail at t = 0 for runs that start from rest: it is below what double precision
    resolves for the O(1 N) forces of the network)."""
    return 1e-12 * scale


def assert_trajectory(actual, expected, scale):
    """Whole trajectory within ``TOL * scale`` of the exact one."""
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


# ----------------------------------------------------------------------------- builders
def build_oscillator(c=None, damper="parallel", force=None):
    """rock | spring (| dashpot) | bit, with an optional force source on the bit.

    ``damper="parallel"`` puts a separate Dashpot parallel to the Spring (one
    three-flange connect at each end); ``damper="spring_damper"`` uses the
    SpringDamper element instead.  ``bit.s`` is the spring's stretch.
    """
    bit = vl.Mass("bit", m=M)
    rock = vl.Fixed("rock")
    comps = [bit, rock]
    if c is None:
        spring = vl.Spring("spring", k=K)
        comps.append(spring)
        conns = [vl.connect(rock.flange, spring.flange_a),
                 vl.connect(spring.flange_b, bit.flange_a)]
    elif damper == "parallel":
        spring, dashpot = vl.Spring("spring", k=K), vl.Dashpot("dashpot", c=c)
        comps += [spring, dashpot]
        conns = [vl.connect(rock.flange, spring.flange_a, dashpot.flange_a),
                 vl.connect(spring.flange_b, dashpot.flange_b, bit.flange_a)]
    else:
        sd = vl.SpringDamper("spring", k=K, c=c)
        comps.append(sd)
        conns = [vl.connect(rock.flange, sd.flange_a), vl.connect(sd.flange_b, bit.flange_a)]
    if force is not None:
        comps.append(force)
        conns.append(vl.connect(bit.flange_b, force.flange))
    return vl.assemble(vl.System("oscillator", components=comps, connections=conns))


def run(model, t_end, scale, **kw):
    return vl.simulate(model, t_end, rtol=RTOL, atol=atol_for(scale), **kw)


def c_for(zeta):
    """Damping coefficient giving the damping ratio ``zeta``."""
    return 2.0 * zeta * np.sqrt(K * M)


# ----------------------------------------------------------------------------- exact
def exact_free(t):
    """Undamped: x = x0 cos(w t) + v0/w sin(w t)."""
    x = X0 * np.cos(W0 * t) + V0 / W0 * np.sin(W0 * t)
    v = -X0 * W0 * np.sin(W0 * t) + V0 * np.cos(W0 * t)
    return x, v


def exact_underdamped(t, zeta):
    """x = exp(-zeta w t) (x0 cos(wd t) + (v0 + zeta w x0)/wd sin(wd t))."""
    wd = W0 * np.sqrt(1 - zeta ** 2)
    a, b = X0, (V0 + zeta * W0 * X0) / wd
    e = np.exp(-zeta * W0 * t)
    x = e * (a * np.cos(wd * t) + b * np.sin(wd * t))
    v = -zeta * W0 * x + e * (-a * wd * np.sin(wd * t) + b * wd * np.cos(wd * t))
    return x, v


def exact_critical(t):
    """x = (x0 + (v0 + w x0) t) exp(-w t)."""
    b = V0 + W0 * X0
    e = np.exp(-W0 * t)
    x = (X0 + b * t) * e
    v = (b - W0 * (X0 + b * t)) * e
    return x, v


def exact_overdamped(t, zeta):
    """x = A exp(r1 t) + B exp(r2 t), r1,2 = -w (zeta -+ sqrt(zeta^2 - 1))."""
    r1 = -W0 * (zeta - np.sqrt(zeta ** 2 - 1))
    r2 = -W0 * (zeta + np.sqrt(zeta ** 2 - 1))
    b = (V0 - r1 * X0) / (r2 - r1)
    a = X0 - b
    x = a * np.exp(r1 * t) + b * np.exp(r2 * t)
    v = a * r1 * np.exp(r1 * t) + b * r2 * np.exp(r2 * t)
    return x, v


def exact_forced(t, zeta, F0, omega):
    """From rest under F0 sin(omega t): steady response plus the matching transient."""
    c = c_for(zeta)
    amp = F0 / np.hypot(K - M * omega ** 2, c * omega)
    phi = np.arctan2(c * omega, K - M * omega ** 2)
    wd = W0 * np.sqrt(1 - zeta ** 2)
    a = amp * np.sin(phi)                                 # x(0) = 0
    b = (zeta * W0 * a - amp * omega * np.cos(phi)) / wd  # v(0) = 0
    e = np.exp(-zeta * W0 * t)
    x = amp * np.sin(omega * t - phi) + e * (a * np.cos(wd * t) + b * np.sin(wd * t))
    return x


def exact_resonance(t, F0):
    """Undamped, from rest, driven at w: x = F0/(2 m w^2) (sin(w t) - w t cos(w t))."""
    return F0 / (2 * M * W0 ** 2) * (np.sin(W0 * t) - W0 * t * np.cos(W0 * t))


# ----------------------------------------------------------------------------- tests
def test_free_undamped():
    """Undamped mass on a spring: a pure cosine/sine at w = sqrt(k/m) for 3 periods."""
    amp = np.hypot(X0, V0 / W0)
    res = run(build_oscillator(), 3 * PERIOD, amp, init={"bit.s": X0, "bit.v": V0})
    x, v = exact_free(res.t)
    assert res.t[-1] == pytest.approx(3 * PERIOD)
    assert_trajectory(res["bit.s"], x, amp)
    assert_trajectory(res["bit.v"], v, amp * W0)


@pytest.mark.parametrize("damper", ["parallel", "spring_damper"])
def test_underdamped(damper):
    """zeta = 0.1: decaying oscillation at wd = w sqrt(1 - zeta^2); Spring || Dashpot
    and SpringDamper give the same exact trajectory."""
    zeta = 0.1
    res = run(build_oscillator(c_for(zeta), damper), 3 * PERIOD, X0,
              init={"bit.s": X0, "bit.v": V0})
    x, v = exact_underdamped(res.t, zeta)
    assert_trajectory(res["bit.s"], x, X0)
    assert_trajectory(res["bit.v"], v, X0 * W0)


@pytest.mark.parametrize("damper", ["parallel", "spring_damper"])
def test_critically_damped(damper):
    """zeta = 1: x = (x0 + (v0 + w x0) t) exp(-w t), no oscillation."""
    res = run(build_oscillator(c_for(1.0), damper), 0.5, X0, init={"bit.s": X0, "bit.v": V0})
    x, v = exact_critical(res.t)
    assert_trajectory(res["bit.s"], x, X0)
    assert_trajectory(res["bit.v"], v, X0 * W0)


@pytest.mark.parametrize("damper", ["parallel", "spring_damper"])
def test_overdamped(damper):
    """zeta = 3: sum of two decaying exponentials."""
    zeta = 3.0
    res = run(build_oscillator(c_for(zeta), damper), 1.0, X0, init={"bit.s": X0, "bit.v": V0})
    x, v = exact_overdamped(res.t, zeta)
    assert_trajectory(res["bit.s"], x, X0)
    assert_trajectory(res["bit.v"], v, X0 * W0)


def test_forced_damped():
    """Damped oscillator from rest under a Sine force (omega = 1.5 w): transient plus
    steady response of amplitude F0 / sqrt((k - m omega^2)^2 + (c omega)^2)."""
    zeta, F0, freq = 0.05, 3.0, 1.5 * W0 / (2 * np.pi)
    omega = 2 * np.pi * freq
    scale = F0 / K
    force = vl.Sine("shaker", F0=F0, f=freq)
    res = run(build_oscillator(c_for(zeta), force=force), 4 * PERIOD, scale)
    assert_trajectory(res["bit.s"], exact_forced(res.t, zeta, F0, omega), scale)


def test_forced_resonance():
    """Undamped oscillator driven at its natural frequency: the amplitude grows
    linearly, x = F0/(2 k) (sin(w t) - w t cos(w t))."""
    F0 = 3.0
    force = vl.Sine("shaker", F0=F0, f=W0 / (2 * np.pi))
    t_end = 3 * PERIOD
    scale = F0 / (2 * K) * W0 * t_end      # envelope at the end of the run
    res = run(build_oscillator(force=force), t_end, scale)
    x = exact_resonance(res.t, F0)
    assert np.abs(x).max() > 0.5 * scale   # the run really reaches the growing envelope
    assert_trajectory(res["bit.s"], x, scale)
