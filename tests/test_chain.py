"""Natural frequencies and mode shapes of a two-mass chain.

rock | k1 | m1 | k2 | m2 | k3 | rock.  The eigenfrequencies come from
``numpy.linalg.eigh`` on the mass-normalised stiffness matrix
M^(-1/2) K M^(-1/2); started from a mode shape at rest, the chain must move as a
pure cosine at that frequency, every mass in proportion to the mode shape.

Tolerances as in test_oscillators.py: RTOL = 1e-12, whole trajectories within
TOL = 1e-9 of the amplitude.
"""

import numpy as np
import pytest

import vibrolib as vl

RTOL = 1e-12
TOL = 1e-9

M1, M2 = 1.0, 3.0               # kg
K1, K2, K3 = 1000.0, 500.0, 2000.0   # N/m
AMP = 0.01                       # m, largest modal displacement


def assert_trajectory(actual, expected, scale):
    np.testing.assert_allclose(actual, expected, rtol=0, atol=TOL * scale)


# ----------------------------------------------------------------------------- builders
def build_chain(k3=K3):
    """rock_a | k1 | m1 | k2 | m2 | k3 | rock_b (k3 = 0: m2's right side is free)."""
    rock_a, rock_b = vl.Fixed("rock_a"), vl.Fixed("rock_b")
    m1, m2 = vl.Mass("m1", m=M1), vl.Mass("m2", m=M2)
    s1, s2, s3 = vl.Spring("k1", k=K1), vl.Spring("k2", k=K2), vl.Spring("k3", k=k3)
    return vl.assemble(vl.System(
        "chain", components=[rock_a, s1, m1, s2, m2, s3, rock_b],
        connections=[vl.connect(rock_a.flange, s1.flange_a),
                     vl.connect(s1.flange_b, m1.flange_a),
                     vl.connect(m1.flange_b, s2.flange_a),
                     vl.connect(s2.flange_b, m2.flange_a),
                     vl.connect(m2.flange_b, s3.flange_a),
                     vl.connect(s3.flange_b, rock_b.flange)]))


def build_dumbbell(k):
    """Two free masses joined by one spring (no support): a rigid-body mode and one
    vibration mode."""
    m1, m2, spring = vl.Mass("m1", m=M1), vl.Mass("m2", m=M2), vl.Spring("k2", k=k)
    return vl.assemble(vl.System(
        "dumbbell", components=[m1, spring, m2],
        connections=[vl.connect(m1.flange_b, spring.flange_a),
                     vl.connect(spring.flange_b, m2.flange_a)]))


# ----------------------------------------------------------------------------- reference
def matrices(k1=K1, k2=K2, k3=K3):
    K = np.array([[k1 + k2, -k2], [-k2, k2 + k3]])
    M = np.diag([M1, M2])
    return K, M


def modes(K, M):
    """Angular eigenfrequencies (ascending) and M-orthonormal mode shapes (columns)."""
    m_half_inv = np.diag(1.0 / np.sqrt(np.diag(M)))
    lam, U = np.linalg.eigh(m_half_inv @ K @ m_half_inv)
    return np.sqrt(np.clip(lam, 0.0, None)), m_half_inv @ U


def exact_modal(t, w, phi):
    """Free vibration from x(0) = AMP phi / max|phi|, v(0) = 0: x_j = x_j(0) cos(w t)."""
    shape = AMP * phi / np.abs(phi).max()
    return shape[:, None] * np.cos(w * t)[None, :]


# ----------------------------------------------------------------------------- tests
def test_eigh_reference_matches_closed_form():
    """The reference itself: eigh's frequencies are the roots of det(K - w^2 M) = 0."""
    K, M = matrices()
    w, phi = modes(K, M)
    A = np.linalg.solve(M, K)
    tr, det = np.trace(A), np.linalg.det(A)
    closed = np.sqrt([(tr - np.sqrt(tr ** 2 - 4 * det)) / 2, (tr + np.sqrt(tr ** 2 - 4 * det)) / 2])
    np.testing.assert_allclose(w, closed, rtol=1e-12)
    np.testing.assert_allclose(phi.T @ M @ phi, np.eye(2), atol=1e-12)


@pytest.mark.parametrize("mode", [0, 1])
def test_modal_free_vibration_is_pure_cosine(mode):
    """Started in mode shape ``mode`` at rest, both masses follow x_j(0) cos(w t) at
    the eigenfrequency from eigh, for 3 periods of the slower mode."""
    K, M = matrices()
    w, phi = modes(K, M)
    x0 = AMP * phi[:, mode] / np.abs(phi[:, mode]).max()
    t_end = 3 * 2 * np.pi / w[0]
    res = vl.simulate(build_chain(), t_end, init={"m1.s": x0[0], "m2.s": x0[1]}, rtol=RTOL,
                      atol=1e-12 * AMP)
    x = exact_modal(res.t, w[mode], phi[:, mode])
    assert_trajectory(res["m1.s"], x[0], AMP)
    assert_trajectory(res["m2.s"], x[1], AMP)
    # and the spring between the masses carries k2 (x2 - x1)
    assert_trajectory(res["k2.f"], K2 * (x[1] - x[0]), K2 * AMP)


def test_general_free_vibration_is_superposition_of_modes():
    """An arbitrary start (x, v) is the sum of both modes with their own frequencies."""
    K, M = matrices()
    w, phi = modes(K, M)
    x0, v0 = np.array([0.004, -0.007]), np.array([0.3, 0.1])
    q0, qd0 = phi.T @ M @ x0, phi.T @ M @ v0          # modal coordinates (M-orthonormal)
    t_end = 3 * 2 * np.pi / w[0]
    res = vl.simulate(build_chain(), t_end,
                      init={"m1.s": x0[0], "m2.s": x0[1], "m1.v": v0[0], "m2.v": v0[1]},
                      rtol=RTOL, atol=1e-12 * AMP)
    t = res.t
    q = q0[:, None] * np.cos(np.outer(w, t)) + (qd0 / w)[:, None] * np.sin(np.outer(w, t))
    x = phi @ q
    scale = np.abs(x).max()
    assert_trajectory(res["m1.s"], x[0], scale)
    assert_trajectory(res["m2.s"], x[1], scale)


def test_free_free_dumbbell():
    """Two masses and one spring, no support: eigh gives w = 0 (rigid body) and
    w = sqrt(k (1/m1 + 1/m2)); the centre of mass drifts at constant velocity while
    the stretch oscillates at the nonzero frequency."""
    k = 1200.0
    K = np.array([[k, -k], [-k, k]])
    w, phi = modes(K, np.diag([M1, M2]))
    assert w[0] == pytest.approx(0.0, abs=1e-6)
    assert w[1] == pytest.approx(np.sqrt(k * (1 / M1 + 1 / M2)), rel=1e-12)
    v1, d0 = 0.2, 0.005                     # m1 moves, m2 at rest; initial stretch d0
    t_end = 3 * 2 * np.pi / w[1]
    res = vl.simulate(build_dumbbell(k), t_end, init={"m1.s": 0.0, "m2.s": d0, "m1.v": v1},
                      rtol=RTOL, atol=1e-12 * d0)
    t = res.t
    vc = M1 * v1 / (M1 + M2)                # centre-of-mass velocity
    xc = M2 * d0 / (M1 + M2) + vc * t       # centre of mass
    d = d0 * np.cos(w[1] * t) + (-v1) / w[1] * np.sin(w[1] * t)   # stretch x2 - x1
    scale = np.hypot(d0, v1 / w[1])
    assert_trajectory((M1 * res["m1.s"] + M2 * res["m2.s"]) / (M1 + M2), xc, vc * t_end)
    assert_trajectory(res["m2.s"] - res["m1.s"], d, scale)
    assert_trajectory(res["k2.s_rel"], d, scale)
