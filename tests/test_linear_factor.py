"""The LU factorisation of re-initialisation and initialisation (``_factor``):
singular means a condition number of the equilibrated matrix above 1e14 (SVD);
a cheap LAPACK estimate decides first where it is far from that limit."""

import numpy as np
import pytest

from vibrolib.solvers import initialization as ini


def matrix(cond, n=12, seed=0):
    """``U diag(s) V^T`` with singular values from 1 down to ``1/cond``, rows scaled
    by 1e-6..1e6 (equilibration removes that scaling, not the conditioning)."""
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    A = U @ np.diag(np.logspace(0, -np.log10(cond), n)) @ V.T
    return np.logspace(-6, 6, n)[:, None] * A


@pytest.mark.parametrize("cond", [1e15, 1e17])
def test_near_singular_is_refused(cond):
    with pytest.raises(np.linalg.LinAlgError, match="singular"):
        ini._factor(matrix(cond))


@pytest.mark.parametrize("cond", [1e2, 1e9, 1e12])
def test_regular_is_solved_like_numpy(cond):
    A = matrix(cond)
    b = A @ np.linspace(1.0, 2.0, A.shape[0])
    x = ini._factor(A)(b)
    np.testing.assert_allclose(x, np.linalg.solve(A, b), rtol=1e-15 * cond * 100)


def test_well_conditioned_skips_the_svd(monkeypatch):
    """Far below the limit the estimate answers: the SVD is not computed (it costs
    about ten LU factorisations); near the limit it is."""
    calls = []
    real = np.linalg.cond

    def counting(a, *args):
        calls.append(a.shape)
        return real(a, *args)

    monkeypatch.setattr(np.linalg, "cond", counting)
    ini._factor(matrix(1e3))
    assert calls == []
    ini._factor(matrix(1e12))
    assert calls == [(12, 12)]
