"""A regular sweep window of :class:`vibrolib.solvers.exact.ExactSolver` in one C call.

A window of the Taylor path (:meth:`ExactSolver._grid_sweeps`,
:meth:`ExactSolver._sweep_coefs`) is some 160 000 multiply-adds on matrices of a few
rows (scene A: ``N = 4``, 27 columns of ``z``, 38 of the guards' coefficients), cut
by numpy into some sixty calls whose overhead costs twice the arithmetic.  This
kernel does the same arithmetic in one call: the augmented states at the grid
points (powers of ``expm(Aug h)`` from each block's first point), the sweeps'
phases and their sines on the grid and the quadrature nodes, the sweeps' response
``x_sw`` (the same block sums ``X_i = Phi_A^i X_0 + sum Phi_A^(i-1-l) b_l``),
the Taylor coefficients of ``sin theta`` (the same doubling of the powers of
``theta' h``), the rows ``z`` and the guards' polynomials ``z C``.

Every product is summed in the order of its terms (an ``axpy`` over the output's
columns, which the compiler vectorises without reordering a sum); BLAS sums in
blocks, so the two paths differ by rounding (a few ulps of the sum of the terms'
sizes, ``tests/test_exact_kernel.py``).  The phases and the doubling are the same
operations as numpy's, so they agree exactly; ``sin`` and ``cos`` are the C
library's, which numpy uses too on most machines (else within an ulp).

Compiled once through :mod:`vibrolib.assembly.cbuild` (cached on disk); without a
compiler, or with ``VIBROLIB_COMPILE=0``, :func:`kernel` gives ``None`` and the
solver keeps its numpy path.
"""

from __future__ import annotations

import ctypes

import numpy as np

from ..assembly import cbuild

SOURCE = r"""
#include <math.h>
#include <string.h>

/* out[j] = sum_r x[r] B[r, j] (j < cols; B row-major, rows x cols), each sum in the
   order of r; eight columns at once in registers, in pairs (GCC's vector extension:
   SSE2 on any x86-64, NEON on ARM): the sums are independent chains, so the
   additions pipeline, and each element's operations are the scalar ones */
typedef double v2d __attribute__((vector_size(16), aligned(8)));

static void vecmat(const double *restrict x, const double *restrict B, long rows,
                   long cols, double *restrict out)
{
    long j = 0, r;
    if (cols < 8) {
        for (; j < cols; j++) {
            double a0 = 0.0;
            for (r = 0; r < rows; r++) a0 += x[r] * B[r * cols + j];
            out[j] = a0;
        }
        return;
    }
    for (;;) {
        /* the last block is the last eight columns: it overlaps the one before,
           whose columns it computes again by the same operations */
        if (j + 8 > cols) j = cols - 8;
        v2d a0 = {0.0, 0.0}, a1 = a0, a2 = a0, a3 = a0;
        const double *b = B + j;
        for (r = 0; r < rows; r++, b += cols) {
            const v2d v = {x[r], x[r]};
            a0 += v * *(const v2d *)b;
            a1 += v * *(const v2d *)(b + 2);
            a2 += v * *(const v2d *)(b + 4);
            a3 += v * *(const v2d *)(b + 6);
        }
        *(v2d *)(out + j) = a0;
        *(v2d *)(out + j + 2) = a1;
        *(v2d *)(out + j + 4) = a2;
        *(v2d *)(out + j + 6) = a3;
        j += 8;
        if (j >= cols) break;
    }
}

/* dims: N, nx, m, K, nq, nsw, width, block, rows_u
   pack: the window's constant tables at offsets off[]:
     off[0] powers (block + 1, N, N)     off[1] PA (block + 1, nx, nx)
     off[2] U1 (rows_u, nq + 1)          off[3] C (width, K m)
     off[4] gc (m)
     per sweep q (off[5 + 4 q] ...): U2 (rows_u, nq + 1), D2 (rows_u),
                                     V (nq, nx), Mri (2 K1, K1)
   phase: per sweep (theta_a, theta'_a); h: the grid step
   n: intervals (n + 1 rows); w_a (N), x_a (nx)
   out: Z (n + 1, width), coefs (n + 1, K m), work: (n + 1) (nq + 1 + 2 K1 + nx) */
void vibrolib_sweep_window(const long *dims, const long *off, const double *pack,
                           const double *phase, double h, long n, const double *w_a,
                           const double *x_a, double *Z, double *coefs, double *work)
{
    const long N = dims[0], nx = dims[1], m = dims[2], K = dims[3], nq = dims[4];
    const long nsw = dims[5], width = dims[6], block = dims[7];
    const long K1 = K + 1, nc = nq + 1, Km = K * m;
    const double *powers = pack + off[0], *PA = pack + off[1], *U1 = pack + off[2];
    const double *C = pack + off[3], *gc = pack + off[4];
    double *SN = work;                          /* (n + 1, nc) */
    double *U = SN + (n + 1) * nc;              /* (2 K1, n + 1) */
    double *B = U + 2 * K1 * (n + 1);           /* (n, nx) */
    long i, j, r, c, q;

    /* augmented states: W[i0 + j] = powers[j] W[i0], blocks of `block` intervals */
    for (c = 0; c < N; c++) Z[c] = w_a[c];
    for (long i0 = 0; i0 < (n > 1 ? n : 1); i0 += block) {
        long L = n - i0 < block ? n - i0 : block;
        const double *w0 = Z + i0 * width;
        double tmp[64];
        for (c = 0; c < N; c++) tmp[c] = w0[c];
        for (j = 1; j <= L; j++) {
            const double *P = powers + j * N * N;
            double *row = Z + (i0 + j) * width;
            for (r = 0; r < N; r++) {
                double s = 0.0;
                for (c = 0; c < N; c++) s += P[r * N + c] * tmp[c];
                row[r] = s;
            }
        }
    }
    for (i = 0; i < n * nx; i++) B[i] = 0.0;
    for (q = 0; q < nsw; q++) {
        const double *U2 = pack + off[5 + 4 * q], *D2 = pack + off[6 + 4 * q];
        const double *V = pack + off[7 + 4 * q], *Mri = pack + off[8 + 4 * q];
        const double th_a = phase[2 * q], dth_a = phase[2 * q + 1];
        /* TH = dth_a U1 + U2 + th_a, its sines (grid points and nodes) */
        for (i = 0; i <= n; i++)
            for (c = 0; c < nc; c++)
                SN[i * nc + c] = sin((dth_a * U1[i * nc + c] + U2[i * nc + c]) + th_a);
        /* b_i += sum_c sin(TH[i, 1 + c]) V[c] (row order of numpy's product) */
        for (i = 0; i < n; i++) {
            double *b = B + i * nx;
            double acc[64];
            for (r = 0; r < nx; r++) acc[r] = 0.0;
            for (c = 0; c < nq; c++) {
                const double s = SN[i * nc + 1 + c];
                for (r = 0; r < nx; r++) acc[r] += s * V[c * nx + r];
            }
            for (r = 0; r < nx; r++) b[r] = q ? b[r] + acc[r] : acc[r];
        }
        /* U[2 j + (0, 1)] = (sin, cos) theta (theta' h)^j, by doubling as numpy */
        double *bp = SN;    /* reuse: the grid's sines are copied first */
        for (i = 0; i <= n; i++) {
            U[i] = SN[i * nc];
            U[(n + 1) + i] = cos((dth_a * U1[i * nc] + U2[i * nc]) + th_a);
        }
        for (i = 0; i <= n; i++) bp[i] = (dth_a + D2[i]) * h;
        long have = 1;
        while (have < K1) {
            long take = have < K1 - have ? have : K1 - have;
            for (j = 0; j < take; j++)
                for (i = 0; i <= n; i++) {
                    U[(2 * (have + j)) * (n + 1) + i] = U[(2 * j) * (n + 1) + i] * bp[i];
                    U[(2 * (have + j) + 1) * (n + 1) + i] = U[(2 * j + 1) * (n + 1) + i] * bp[i];
                }
            have += take;
            if (have < K1)
                for (i = 0; i <= n; i++) bp[i] = bp[i] * bp[i];
        }
        /* sigma's coefficients: S[i, :] = sum_r U[r, i] Mri[r, :] */
        for (i = 0; i <= n; i++) {
            double *S = Z + i * width + N + nx + q * K1;
            double u[2 * K1];
            for (r = 0; r < 2 * K1; r++) u[r] = U[r * (n + 1) + i];
            vecmat(u, Mri, 2 * K1, K1, S);
        }
    }
    /* x_sw: X[i + 1] = Phi_A X[i] + b_i (Phi_A = PA[1]) */
    for (r = 0; r < nx; r++) Z[N + r] = x_a[r];
    {
        const double *P = PA + nx * nx;
        for (i = 0; i < n; i++) {
            const double *x0 = Z + i * width + N, *b = B + i * nx;
            double *x = Z + (i + 1) * width + N;
            for (r = 0; r < nx; r++) {
                double s = 0.0;
                for (c = 0; c < nx; c++) s += P[r * nx + c] * x0[c];
                x[r] = s + b[r];
            }
        }
    }
    /* the guards' polynomials: coefs[i] = Z[i] C, constant parts added */
    for (i = 0; i <= n; i++) {
        const double *z = Z + i * width;
        double *out = coefs + i * Km;
        vecmat(z, C, width, Km, out);
        for (j = 0; j < m; j++) out[j] += gc[j];
    }
}
"""

LIMIT = 64
"""Largest ``N`` and ``nx`` the kernel's stack buffers take (scene A: 4 and 3)."""

_STATE = {"lib": None, "reason": None, "tried": False}


def kernel():
    """The compiled window function, or ``None`` (no compiler, ``VIBROLIB_COMPILE=0``,
    or a failed build: the numpy path is used)."""
    if not _STATE["tried"]:
        _STATE["tried"] = True
        lib, reason = cbuild.build(SOURCE, "vibrolib_sweep_window")
        if lib is not None:
            fn = lib.vibrolib_sweep_window
            fn.restype = None
            fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_double, ctypes.c_long] + \
                [ctypes.c_void_p] * 5
            _STATE["lib"] = fn
        _STATE["reason"] = reason
    if cbuild.disabled_reason():
        return None
    return _STATE["lib"]


class WindowKernel:
    """The constant tables of one (mode, ``h``) packed for the kernel, and the call."""

    def __init__(self, fn, N, nx, m, sd, powers, gc, sweeps, block):
        K = sd["K"]
        nq = sd["nodes"].size
        nsw = len(sweeps)
        K1 = K + 1
        width = N + nx + nsw * K1
        rows_u = sd["U1"].shape[0]
        parts = [np.ascontiguousarray(powers[:block + 1], float).ravel(),
                 np.ascontiguousarray(sd["PA"][:block + 1], float).ravel(),
                 np.ascontiguousarray(sd["U1"], float).ravel(),
                 np.ascontiguousarray(sd["C"], float).ravel(),
                 np.ascontiguousarray(gc, float).ravel()]
        for q in range(nsw):
            parts += [np.ascontiguousarray(sd["U2"][q], float).ravel(),
                      np.ascontiguousarray(sd["D2"][q], float).ravel(),
                      np.ascontiguousarray(sd["V"][q], float).ravel(),
                      np.ascontiguousarray(sd["Mri"][q], float).ravel()]
        offs = np.cumsum([0] + [p.size for p in parts[:-1]])
        self.pack = np.concatenate(parts)
        self.off = np.array(offs, dtype=np.int64)
        self.dims = np.array([N, nx, m, K, nq, nsw, width, block, rows_u], dtype=np.int64)
        self.width, self.K, self.m, self.N, self.nx, self.nq, self.K1 = \
            width, K, m, N, nx, nq, K1
        self.nsw = nsw
        self.fn = fn
        self._args = (self.dims.ctypes.data, self.off.ctypes.data, self.pack.ctypes.data)
        self.rows_max = rows_u

    def __call__(self, n, h, phase, w_a, x_a):
        """``(Z, coefs)`` of a regular window of ``n`` intervals from ``(w_a, x_a)``;
        ``phase``: per sweep ``(theta, theta')`` at its first instant."""
        Z = np.empty((n + 1, self.width))
        coefs = np.empty((n + 1, self.K, self.m))
        work = np.empty((n + 1) * (self.nq + 1 + 2 * self.K1 + self.nx))
        ph = np.array(phase, dtype=float)
        w_a = np.ascontiguousarray(w_a, dtype=float)
        x_a = np.ascontiguousarray(x_a, dtype=float)
        self.fn(*self._args, ph.ctypes.data, h, n, w_a.ctypes.data, x_a.ctypes.data,
                Z.ctypes.data, coefs.ctypes.data, work.ctypes.data)
        return Z, coefs
