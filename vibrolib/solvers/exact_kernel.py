"""A regular sweep window of :class:`vibrolib.solvers.exact.ExactSolver` in one C call.

A window of the Taylor path (:meth:`ExactSolver._grid_sweeps`,
:meth:`ExactSolver._sweep_coefs`, the screen of :meth:`ExactSolver._scan_fast`)
is some 160 000 multiply-adds on matrices of a few rows (scene A: ``N = 4``, 27
columns of ``z``, 38 of the guards' coefficients), cut by numpy into some eighty
calls whose overhead costs twice the arithmetic.  ``vibrolib_sweep_window`` does
it in one call: the augmented states at the grid points (powers of ``expm(Aug h)``
from each block's first point, as numpy's blocks), the sweeps' phases and their
sines on the grid and the quadrature nodes, the sweeps' response ``x_sw`` (by
its recurrence ``X_(i+1) = Phi_A X_i + b_i``; numpy sums the same terms in blocks),
the Taylor coefficients of ``sin theta`` (the same doubling of the powers of
``theta' h``), the rows ``z``, the guards' values and rates on every row, and the
scan's screen: releases of the restart offsets, sign changes into the firing
side, maxima (rate from + to -) whose polynomial can reach it (the same 17-point
and curvature bound), none after the first crossing.  The whole polynomials are
computed only on the rows of the candidates (nothing else reads them).

The window is computed :data:`CHUNK` rows at a time, each chunk screened before
the next: it stops at the end of the first chunk with a candidate.  A switch some
ten grid intervals after a restart (scene A under a sweep: half of them at about
10, half at about 40) then costs 16 or 48 rows, not the 64 of the window; a
candidate that is no root (a maximum that stays below its floor) ends the window
there, and the next one starts from its last row.  Nothing of root isolation
changes: the grid, the extrema check and the graze floor are those of
``_scan_fast``.

``vibrolib_poly_root`` is :meth:`ExactSolver._poly_root` and
:meth:`ExactSolver._newton` (Newton's method on a candidate's polynomial, kept in
its bracket, to adjacent instants) with the same operations in the same order
(``-ffp-contract=off``: no fused multiply-adds; Python's ``min`` and ``max`` on
NaN), so it returns the same instants bit for bit (``tests/test_exact_kernel.py``).

Every product is summed in the order of its terms, eight columns at once in
registers; BLAS sums in blocks, so the window's rows and polynomials differ from
numpy's by rounding (at most 14 ulps of the sum of the sizes of the terms in the
test's run, which allows 64).  The phases and the doubling are the same
operations as numpy's; ``sin`` and ``cos`` are the C library's, as numpy's on
x86-64 (they agree bit for bit on this machine).  Over the 5194 switches of the
1 Hz/s sweep of Fig. 3 the switching instants agree with the numpy path's to 14
ulps (1.8e-13 s at 82 s), and x3, x4 to 3.8e-13 of their size: the run's
sensitivity to rounding, not the kernel's error (summing ``x_sw`` by the
recurrence inside the numpy path alone moves them 4.1e-13; against the ladder
path's closed form both paths are 4.4e-13 and 4.8e-13 off on the benchmark's
short case, ``benchmarks/exact_sweep.py``).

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
#include <stdint.h>
#include <string.h>

/* out[j] = sum_r x[r] B[r, j] (j < cols; B row-major, rows x cols), each sum in the
   order of r; eight columns at once in registers, in pairs (GCC's vector extension:
   SSE2 on any x86-64, NEON on ARM): the sums are independent chains, so the
   additions pipeline, and each element's operations are the scalar ones */
typedef double v2d __attribute__((vector_size(16), aligned(8)));

static void vecmat(const double *restrict x, const double *restrict B, int64_t rows,
                   int64_t cols, int64_t stride, double *restrict out)
{
    int64_t j = 0, r;
    if (cols < 8) {
        for (; j < cols; j++) {
            double a0 = 0.0;
            for (r = 0; r < rows; r++) a0 += x[r] * B[r * stride + j];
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
        for (r = 0; r < rows; r++, b += stride) {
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

/* coefs[i] = Z[i] C for all the guards' coefficients (K m), constant parts added */
static void full_row(const double *z, const double *C, const double *gc, int64_t width,
                     int64_t Km, int64_t m, double *out)
{
    int64_t j;
    vecmat(z, C, width, Km, Km, out);
    for (j = 0; j < m; j++) out[j] += gc[j];
}

/* Can the maximum of guard k's polynomial on an interval (coefficients c[j m],
   j < K) reach the firing side?  Its largest value on the 17 points of `samples`
   (K, 17), plus sum |c_j| curv_j / 2048 (what a maximum between two of them adds),
   above the shift (ExactSolver._scan_fast). */
static int reaches(const double *c, int64_t m, int64_t K, double d, double shift,
                   const double *samples, const double *curv)
{
    double top = -INFINITY, bend = 0.0;
    int64_t p, j;
    for (p = 0; p < 17; p++) {
        double v = 0.0;
        for (j = 0; j < K; j++) v += c[j * m] * samples[j * 17 + p];
        v *= d;
        if (v > top) top = v;
    }
    for (j = 0; j < K; j++) bend += fabs(c[j * m]) * curv[j];
    return top - shift + bend / 2048.0 > 0.0;
}

/* A regular window of ExactSolver's Taylor path, computed chunk by chunk of
   `chunk` rows and screened as it goes; it stops at the end of the first chunk
   that holds a candidate (or at n intervals).

   dims: N, nx, m, K, nq, nsw, width, block, rows_u, chunk, every
   pack: the constant tables at offsets off[]:
     off[0] powers (block + 1, N, N)     off[1] PA (block + 1, nx, nx)
     off[2] U1 (rows_u, nq + 1)          off[3] C (width, K m)
     off[4] gc (m)                       off[5] samples (K, 17)
     off[6] curv (K)                     off[7] dirs (m)
     per sweep q (off[8 + 4 q] ...): U2 (rows_u, nq + 1), D2 (rows_u),
                                     V (nq, nx), Mri (2 K1, K1) by columns: their
                                     starts (K1 + 1), rows, values (nonzero)
   phase: per sweep (theta_a, theta'_a); h: the grid step; n: intervals at most
   w_a (N), x_a (nx): the first row's augmented state and sweeps' response
   offsets (m): the restart offsets
   out: Z (n + 1, width), coefs (n + 1, K m) (whole on the candidates' rows, else
        the first two coefficients: values and rates), release (m), cand (n m),
        counts: [intervals computed, candidates]
   work: (n + 1) (nq + 1 + 2 K1 + 1) + n nx + 1 doubles */
void vibrolib_sweep_window(const int64_t *dims, const int64_t *off, const double *pack,
                           const double *phase, double h, int64_t n, const double *w_a,
                           const double *x_a, const double *offsets, double *Z,
                           double *coefs, int64_t *release, int64_t *cand, int64_t *counts,
                           double *work)
{
    const int64_t N = dims[0], nx = dims[1], m = dims[2], K = dims[3], nq = dims[4];
    const int64_t nsw = dims[5], width = dims[6], block = dims[7];
    const int64_t chunk = dims[9], every = dims[10];
    const int64_t K1 = K + 1, nc = nq + 1, Km = K * m, R = n + 1;
    const double *powers = pack + off[0], *PA = pack + off[1], *U1 = pack + off[2];
    const double *C = pack + off[3], *gc = pack + off[4], *samples = pack + off[5];
    const double *curv = pack + off[6], *dirs = pack + off[7];
    double *SN = work;                          /* (R, nc) */
    double *U = SN + R * nc;                    /* (2 K1, R) */
    double *B = U + 2 * K1 * R;                 /* (n, nx) */
    char *full = (char *)(B + n * nx + 1);      /* (R): whole polynomial computed */
    int64_t i, j, r, c, q, k, ncand = 0, first = -1, lo = 0, hi;

    for (k = 0; k < m; k++) release[k] = -1;
    for (c = 0; c < N; c++) Z[c] = w_a[c];
    for (r = 0; r < nx; r++) Z[N + r] = x_a[r];
    for (lo = 0; lo < R; lo = hi) {
        hi = lo + chunk < R ? lo + chunk : R;     /* rows [lo, hi) */
        /* augmented states: W[i0 + j] = powers[j] W[i0], blocks of `block` rows */
        for (i = lo > 0 ? lo : 1; i < hi; i++) {
            const int64_t i0 = ((i - 1) / block) * block, jj = i - i0;
            const double *P = powers + jj * N * N, *w0 = Z + i0 * width;
            double *row = Z + i * width;
            for (r = 0; r < N; r++) {
                double s = 0.0;
                for (c = 0; c < N; c++) s += P[r * N + c] * w0[c];
                row[r] = s;
            }
        }
        for (q = 0; q < nsw; q++) {
            const double *U2 = pack + off[8 + 4 * q], *D2 = pack + off[9 + 4 * q];
            const double *V = pack + off[10 + 4 * q], *Mp = pack + off[11 + 4 * q];
            const double *Mr = Mp + K1 + 1, *Mv = Mr + (int64_t)Mp[K1];
            const double th_a = phase[2 * q], dth_a = phase[2 * q + 1];
            /* TH = dth_a U1 + U2 + th_a (as numpy), its sines at the grid points and
               the quadrature nodes after them */
            for (i = lo; i < hi; i++) {
                for (c = 0; c < nc; c++)
                    SN[i * nc + c] = sin((dth_a * U1[i * nc + c] + U2[i * nc + c]) + th_a);
                U[i] = SN[i * nc];
                U[R + i] = cos((dth_a * U1[i * nc] + U2[i * nc]) + th_a);
            }
            /* b_i (+)= sum_c sin(TH[i, 1 + c]) V[c], for the intervals from rows lo..hi-1 */
            for (i = lo; i < hi && i < n; i++) {
                double *b = B + i * nx;
                for (r = 0; r < nx; r++) {
                    double acc = 0.0;
                    for (c = 0; c < nq; c++) acc += SN[i * nc + 1 + c] * V[c * nx + r];
                    b[r] = q ? b[r] + acc : acc;
                }
            }
            /* U[2 j + (0, 1)] = (sin, cos) theta (theta' h)^j, by the doubling of
               _sigma_coefs (the same products) */
            for (i = lo; i < hi; i++) {
                double bp = (dth_a + D2[i]) * h;
                int64_t have = 1;
                while (have < K1) {
                    int64_t take = have < K1 - have ? have : K1 - have;
                    for (j = 0; j < take; j++) {
                        U[(2 * (have + j)) * R + i] = U[(2 * j) * R + i] * bp;
                        U[(2 * (have + j) + 1) * R + i] = U[(2 * j + 1) * R + i] * bp;
                    }
                    have += take;
                    if (have < K1) bp = bp * bp;
                }
                /* sigma's coefficients: S = sum_r U[r, i] Mri[r, :], over the
                   nonzero entries of Mri (a seventh of them: the phase series is
                   triangular, every other power of theta' h in each), column by
                   column in the order of r: the dense sum's value, its zeros
                   skipped */
                double *S = Z + i * width + N + nx + q * K1;
                for (j = 0; j < K1; j++) {
                    double acc = 0.0;
                    for (int64_t e = (int64_t)Mp[j]; e < (int64_t)Mp[j + 1]; e++)
                        acc += U[(int64_t)Mr[e] * R + i] * Mv[e];
                    S[j] = acc;
                }
            }
        }
        /* x_sw: X[i + 1] = Phi_A X[i] + b_i (Phi_A = PA[1]) */
        for (i = lo > 0 ? lo : 1; i < hi; i++) {
            const double *P = PA + nx * nx, *x0 = Z + (i - 1) * width + N;
            const double *b = B + (i - 1) * nx;
            double *x = Z + i * width + N;
            for (r = 0; r < nx; r++) {
                double s = 0.0;
                for (c = 0; c < nx; c++) s += P[r * nx + c] * x0[c];
                x[r] = s + b[r];
            }
        }
        /* the guards' values and rates at the grid points (their polynomials'
           first two coefficients); the whole polynomials of the candidates' rows
           only, below (nothing else reads the others) */
        for (i = lo; i < hi; i++) {
            double *out = coefs + i * Km;
            vecmat(Z + i * width, C, width, 2 * m, Km, out);
            for (j = 0; j < m; j++) out[j] += gc[j];
            full[i] = 0;
        }
        /* the screen of the intervals ending in these rows (i + 1 < hi) */
        for (i = lo; i < hi; i++)       /* releases first: rows in order */
            for (k = 0; k < m; k++)
                if (release[k] < 0 && offsets[k] != 0.0
                        && dirs[k] * coefs[i * Km + k] < -fabs(offsets[k]))
                    release[k] = i;
        for (i = lo > 0 ? lo - 1 : 0; i + 1 < hi && first < 0; i++) {
            for (k = 0; k < m; k++) {
                const double d = dirs[k];
                const int sh0 = release[k] < 0 || i < release[k];
                const int sh1 = release[k] < 0 || i + 1 < release[k];
                const double v0 = d * coefs[i * Km + k], v1 = d * coefs[(i + 1) * Km + k];
                const double s0 = sh0 ? v0 - d * offsets[k] : v0;
                const double s1 = sh1 ? v1 - d * offsets[k] : v1;
                if (!(s0 <= 0.0)) continue;
                const int crossing = s1 > 0.0;
                if (!crossing && !every && !(d * coefs[i * Km + m + k] > 0.0
                                             && d * coefs[(i + 1) * Km + m + k] < 0.0))
                    continue;
                if (!full[i]) {
                    full_row(Z + i * width, C, gc, width, Km, m, coefs + i * Km);
                    full[i] = 1;
                }
                if (crossing) {
                    cand[ncand++] = 2 * (i * m + k) + 1;
                    first = i;
                    continue;
                }
                if (reaches(coefs + i * Km + k, m, K, d, sh0 ? d * offsets[k] : 0.0,
                            samples, curv))
                    cand[ncand++] = 2 * (i * m + k);
            }
        }
        if (ncand) break;
    }
    counts[0] = (hi < R ? hi : R) - 1;
    counts[1] = ncand;
}

/* ExactSolver._poly_root and _newton (the same operations in the same order, so
   the same instants bit for bit), for sweeps without ramps.  The polynomial is
   coef[j stride], j < K, in s = (tau - tau_i) / h. */
static double pymin(double a, double b) { return b < a ? b : a; }
static double pymax(double a, double b) { return b > a ? b : a; }

static void horner(const double *rc, int64_t n, double x, double *v, double *dv)
{
    double a = 0.0, da = 0.0;
    int64_t i;
    for (i = 0; i < n; i++) {
        da = da * x + a;
        a = a * x + rc[i];
    }
    *v = a;
    *dv = da;
}

static double newton(const double *rc, int64_t n, double a, double fa, double b, double fb,
                     double tau_i, double h, double shift, double t_rel, double tol,
                     int has_tol, double t0)
{
    const double ulp = 1.0 / 4503599627370496.0;      /* 2^-52 */
    double x = fb != fa ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
    double fx, dfx, xn, eps;
    int64_t refused = 0, it;
    if (!(a < x && x < b)) x = 0.5 * (a + b);
    for (it = 0; it < 200; it++) {
        eps = has_tol ? tol : ulp * fabs(t0 + b);
        if (b - a <= eps) return b;
        horner(rc, n, (x - tau_i) / h, &fx, &dfx);
        if (x < t_rel) fx -= shift;
        if (fx > 0) { b = x; fb = fx; } else { a = x; fa = fx; }
        if (b - a <= eps) return b;
        int ok;
        xn = dfx != 0.0 ? x - fx * h / dfx : NAN;
        if (fx > 0) {
            ok = a < xn && xn <= x;
            xn = pymin(xn, x - 0.5 * eps);
        } else {
            ok = x <= xn && xn < b;
            xn = pymax(xn, x + 0.5 * eps);
        }
        if (!(ok && a < xn && xn < b)) {
            refused += 1;
            xn = (refused % 2 && fb > fa) ? b - fb * (b - a) / (fb - fa) : 0.5 * (a + b);
            xn = pymin(pymax(xn, a + 0.5 * eps), b - 0.5 * eps);
            if (!(a < xn && xn < b)) xn = 0.5 * (a + b);
        }
        x = xn;
    }
    while (b - a > (has_tol ? tol : ulp * fabs(t0 + b))) {
        x = 0.5 * (a + b);
        if (!(a < x && x < b)) break;
        horner(rc, n, (x - tau_i) / h, &fx, &dfx);
        if (x < t_rel) fx -= shift;
        if (fx > 0) b = x; else a = x;
    }
    return b;
}

/* Returns 1 and *tau for a root, 0 for none (a maximum that does not reach). */
int64_t vibrolib_poly_root(const double *coef, int64_t K, int64_t stride, double d, double off,
                        double t_rel, double tau_i, double tau_j, double h, int64_t crossing,
                        double end0, double end1, double floor_, double t0, double *tau)
{
    double rc[128], rd[128], fa, fb, dummy;
    int64_t j;
    if (K > 128) return -1;
    for (j = 0; j < K; j++) rc[j] = d * coef[(K - 1 - j) * stride];
    if (!crossing) {
        /* -p'(s), reversed: rd[i] = -(K - 1 - i) rc'[K - 1 - i] */
        for (j = 0; j < K - 1; j++) {
            int64_t e = K - 1 - j;
            rd[j] = (double)(-e) * (d * coef[e * stride]);
        }
        const double span = (tau_j - tau_i) / h;
        horner(rd, K - 1, 0.0, &fa, &dummy);
        horner(rd, K - 1, span, &fb, &dummy);
        const double a = tau_i;
        if (!(fa <= 0 && 0 < fb)) return 0;
        double b = newton(rd, K - 1, a, fa, tau_j, fb, tau_i, h, 0.0, INFINITY,
                          1e-12 * (tau_j - a), 1, t0);
        horner(rc, K, (b - tau_i) / h, &fb, &dummy);
        if (b < t_rel) fb -= d * off;
        if (!(fb > floor_)) return 0;
        tau_j = b;
    } else {
        fb = end1;
    }
    fa = end0;
    *tau = newton(rc, K, tau_i, fa, tau_j, fb, tau_i, h, d * off, t_rel, 0.0, 0, t0);
    return 1;
}
"""

LIMIT = 64
"""Largest ``N`` and ``nx`` the kernel is used for (scene A: 4 and 3): a cap on the
size of the systems it was written and tested for (its loops are dense), not a
buffer size; larger modes take the numpy window."""

CHUNK = 16
"""Rows computed between two screens (a window stops at the end of the first chunk
that holds a candidate).  Events of scene A's sweeps come some ten grid intervals
after a restart: a chunk of 16 holds half of them, three the rest."""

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
            fn.argtypes = [ctypes.c_void_p] * 4 + [ctypes.c_double, ctypes.c_int64] + \
                [ctypes.c_void_p] * 9
            _STATE["lib"] = fn
            pr = lib.vibrolib_poly_root
            pr.restype = ctypes.c_int64
            pr.argtypes = [ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64] + \
                [ctypes.c_double] * 6 + [ctypes.c_int64] + [ctypes.c_double] * 4 + \
                [ctypes.c_void_p]
            _STATE["poly_root"] = pr
        _STATE["reason"] = reason
    if cbuild.disabled_reason():
        return None
    return _STATE["lib"]


class WindowKernel:
    """The constant tables of one (mode, ``h``) packed for the kernel, and the call.

    The window is computed :data:`CHUNK` rows at a time and stops at the end of the
    first chunk that holds a candidate: a switch some ten grid intervals after a
    restart costs some sixteen rows, not the window's 64."""

    def __init__(self, fn, N, nx, m, sd, powers, gc, sweeps, block, samples, curv, dirs,
                 every):
        K = sd["K"]
        nq = sd["nodes"].size
        nsw = len(sweeps)
        K1 = K + 1
        width = N + nx + nsw * K1
        rows_u = sd["U1"].shape[0]
        parts = [powers[:block + 1], sd["PA"][:block + 1], sd["U1"], sd["C"], gc,
                 samples[:K], curv[:K], dirs]
        for q in range(nsw):
            Mri = np.asarray(sd["Mri"][q], float)
            rows, cols = np.nonzero(Mri.T)          # column by column, rows in order
            starts = np.searchsorted(rows, np.arange(K1 + 1))
            sparse = np.concatenate([starts, cols, Mri.T[rows, cols]])
            parts += [sd["U2"][q], sd["D2"][q], sd["V"][q], sparse]
        parts = [np.ascontiguousarray(x, dtype=float).ravel() for x in parts]
        self.pack = np.concatenate(parts)
        self.off = np.cumsum([0] + [x.size for x in parts[:-1]]).astype(np.int64)
        self.dims = np.array([N, nx, m, K, nq, nsw, width, block, rows_u, CHUNK,
                              int(bool(every))], dtype=np.int64)
        self.width, self.K, self.m, self.nx, self.nq, self.K1 = width, K, m, nx, nq, K1
        self.N, self.nsw = N, nsw
        self.fn = fn
        # buffers for the longest window, their addresses taken once (numpy's
        # ``ctypes.data`` costs microseconds a call)
        R = rows_u
        self._z = np.empty((R, width))
        self._coefs = np.empty((R, K, m))
        self._cand = np.empty(R * m, dtype=np.int64)
        self._work = np.empty(R * (nq + 2 + 2 * K1) + R * nx + 1)
        self._in = np.empty(N + nx + m + 2 * nsw)
        self._release = np.empty(m, dtype=np.int64)
        self._counts = np.empty(2, dtype=np.int64)
        self.coefs_addr = self._coefs.ctypes.data
        base = self._in.ctypes.data
        step = self._in.itemsize
        self._pre = (self.dims.ctypes.data, self.off.ctypes.data, self.pack.ctypes.data,
                     base + (N + nx + m) * step)
        self._post = (base, base + N * step, base + (N + nx) * step, self._z.ctypes.data,
                      self._coefs.ctypes.data, self._release.ctypes.data,
                      self._cand.ctypes.data, self._counts.ctypes.data,
                      self._work.ctypes.data)

    def __call__(self, n, h, phase, w_a, x_a, offsets):
        """``(n_done, Z, coefs, release, candidates)``: the window of at most ``n``
        intervals from ``(w_a, x_a)`` (``phase``: per sweep ``(theta, theta')`` at
        its first instant, ``offsets``: the restart offsets), computed up to the end
        of the first chunk with a candidate: ``n_done`` intervals, the rows ``Z`` and
        the guards' polynomials ``coefs`` (``n_done + 1`` rows; whole on the rows of
        candidates, else their first two coefficients, values and rates; a view of
        a buffer that the next call overwrites), per guard the first row where its
        offset is released (or -1), and the candidates of
        :meth:`ExactSolver._scan_fast`'s screen (crossings, maxima that can reach the
        firing side) as ``2 (i m + k) + crossing`` in time order, none after the
        first crossing."""
        if n + 1 > self._z.shape[0]:
            raise ValueError(f"a window of {n} intervals is longer than the kernel's "
                             f"tables ({self._z.shape[0] - 1})")
        N, nx, m = self.N, self.nx, self.m
        buf = self._in
        buf[:N] = w_a
        buf[N:N + nx] = x_a
        buf[N + nx:N + nx + m] = offsets
        buf[N + nx + m:] = phase
        if self.dims[9] != CHUNK:       # (tests set it)
            self.dims[9] = CHUNK
        self.fn(*self._pre, h, n, *self._post)
        n_done, nc = self._counts.tolist()
        R = n_done + 1
        return (n_done, self._z[:R].copy(), self._coefs[:R], self._release.tolist(),
                self._cand[:nc].tolist())


def poly_root(address, K, stride, d, off, t_rel, tau_i, tau_j, h, crossing, ends, floor,
              t0):
    """:meth:`ExactSolver._poly_root` (no ramps) compiled: the polynomial's ``K``
    coefficients at ``address`` (doubles ``stride`` apart), guard direction ``d``,
    offset ``off`` up to ``t_rel``; the root's instant, or ``None``."""
    tau = ctypes.c_double()         # (per call: runs may share a process's threads)
    got = _STATE["poly_root"](address, K, stride, d, off, t_rel, tau_i, tau_j, h,
                              int(crossing), ends[0], ends[1], floor, t0, ctypes.byref(tau))
    if got < 0:
        raise ValueError(f"a polynomial of {K} coefficients is longer than the kernel's")
    return tau.value if got else None
