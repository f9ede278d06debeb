"""C source of IDA's callbacks for one compiled mode.

The residual, the Jacobian values and the root functions are printed from the
same common-subexpression elimination as the Python functions of
:mod:`~vibrolib.assembly.codegen` (``mode.residual_plan``, the root function's
``plan``), with the same care: floats exactly (``repr``), ``sign`` as
``_copysign_sign`` (0 at 0), ``DiracDelta`` as 0, powers as the Python printer
writes them (``pow`` for integer and non-integer exponents alike: CPython's
``float ** int`` calls the same ``pow``).  The functions have IDA's own
signatures and read everything else from a ``vl_data`` struct passed as IDA's
user data: the accessors of the vectors' and the matrix's data (function
pointers taken from the loaded SUNDIALS libraries, so that nothing here needs
the SUNDIALS headers), the parameters, the guard shifts, the Jacobian's flat
indices, evaluation counters and the flags the integrator reads after a call.

:data:`HEADER` is the struct as C declares it;
:class:`vibrolib.solvers.sundials.CallbackData` mirrors it for ctypes.
"""

from __future__ import annotations

import math

import sympy as sp
from sympy.printing.c import C99CodePrinter

from .codegen import cse_lines

HEADER = r"""
#include <math.h>
#include <string.h>

typedef struct {
    double *(*vdata)(void *);   /* N_VGetArrayPointer_Serial */
    double *(*mdata)(void *);   /* SUNDenseMatrix_Data or SUNBandMatrix_Data */
    const double *p;            /* parameters */
    const double *s;            /* shifts of the root functions */
    const int *jflat;           /* the Jacobian pattern's flat indices in the matrix data */
    long nres;                  /* residual evaluations */
    long njac;                  /* Jacobian evaluations */
    int halt;                   /* end a batch of vl_record after this step */
    int err;                    /* 1 a Python callback raised, 2 residual, 3 Jacobian not finite */
    double err_t;
    int nonfinite;              /* a guard was not finite (at nonfinite_t) */
    double nonfinite_t;
} vl_data;
"""

ERR_PYTHON, ERR_RESIDUAL, ERR_JACOBIAN = 1, 2, 3
"""Values of ``vl_data.err``."""


class UnprintableError(ValueError):
    """An expression the C printer cannot print (the Python callbacks are used)."""


class _CPrinter(C99CodePrinter):
    """C99 with the model's array references and the Python printers' conventions."""

    def __init__(self, refs):
        super().__init__({"order": "none"})
        self.refs = refs

    def _print_Symbol(self, expr):
        ref = self.refs.get(expr)
        return ref if ref is not None else super()._print_Symbol(expr)

    _print_Dummy = _print_Symbol

    def _print_Float(self, expr):
        value = float(expr)
        if math.isnan(value):
            return "NAN"
        if math.isinf(value):      # (the Python printers' ``inf``: math.inf)
            return "INFINITY" if value > 0 else "(-INFINITY)"
        # repr is exact and always a double literal (0.1, 5.0, 1e-05)
        return repr(value)

    def _print_DiracDelta(self, expr):
        # as the Python printers: zero wherever it is defined (the jump needs an event)
        return "0.0"

    def _print_sign(self, expr):
        return f"vl_sign({self._print(expr.args[0])})"

    def _print_Pow(self, expr, rational=False):
        # as _ScalarPrinter/PythonCodePrinter: sqrt for 1/2, 1/sqrt for -1/2, 1/x for -1,
        # pow() otherwise (CPython's ** on floats is libm's pow)
        base, exp = expr.base, expr.exp
        b = self.parenthesize(base, 1000) if exp == -1 else self._print(base)
        if exp == sp.S.Half:
            return f"sqrt({self._print(base)})"
        if exp == -sp.S.Half:
            return f"1.0/sqrt({self._print(base)})"
        if exp == -1:
            return f"1.0/{b}"
        return f"pow({self._print(base)}, {self._print(exp)})"

    def _print_Integer(self, expr):
        # doubles throughout: no integer division can arise from a printed constant
        return f"{int(expr)}.0"

    def _print_Rational(self, expr):
        return f"{int(expr.p)}.0/{int(expr.q)}.0"

    def doprint_checked(self, expr) -> str:
        self._not_supported = set()
        try:
            text = self.doprint(expr)
        except NotImplementedError as exc:   # sympy's strict printers raise this
            raise UnprintableError(f"no C form for {str(exc).splitlines()[0]}") from exc
        if self._not_supported:
            names = ", ".join(sorted(str(e.func) for e in self._not_supported))
            raise UnprintableError(f"no C form for {names}")
        return text


_PRELUDE = HEADER + r"""
static inline double vl_sign(double x) { return x == 0 ? 0.0 : copysign(1.0, x); }
"""


def _body(printer, replacements, used):
    return cse_lines(replacements, used, lambda sym, expr:
                     f"    const double {sym} = {printer.doprint_checked(expr)};")


def mode_source(refs, residual_plan, root_plan=None, directions=(), margin=0.0) -> str:
    """C source of ``vl_res``, ``vl_jac``, ``vl_res_arrays``, ``vl_jac_parts`` (see
    :func:`_arrays`) and (with ``root_plan``) ``vl_roots``.

    Parameters
    ----------
    refs : dict
        Symbol -> array reference (``y[i]``, ``yp[i]``, ``p[k]``, ``t``).
    residual_plan : tuple
        ``(replacements, residuals, jacobian_values)`` of the mode's CSE.
    root_plan : tuple or None
        ``(replacements, reduced)``: the guards then their rates, as in
        :meth:`~vibrolib.assembly.codegen.Program.root_function`.
    directions, margin
        As for the Python root function.

    Raises
    ------
    UnprintableError
        If an expression has no C form here.
    """
    pr = _CPrinter(refs)
    repl, res, jac = residual_plan
    lines = [_PRELUDE]
    head = ["    vl_data *ud = (vl_data *)udv;",
            "    const double *y = ud->vdata(yv), *yp = ud->vdata(ypv), *p = ud->p;",
            "    (void)t; (void)y; (void)yp; (void)p;"]
    lines.append("int vl_res(double t, void *yv, void *ypv, void *rv, void *udv)\n{")
    lines += head
    lines.append("    double *out = ud->vdata(rv);")
    lines.append("    ud->nres++;")
    lines += _body(pr, repl, res)
    lines += [f"    out[{i}] = {pr.doprint_checked(e)};" for i, e in enumerate(res)]
    # a residual that is not finite fails the call, as a domain error of the Python
    # functions does (math.sqrt of a negative number raises there)
    lines.append(f"    for (int i = 0; i < {len(res)}; i++)")
    lines.append("        if (!isfinite(out[i])) { ud->err = 2; ud->err_t = t; return -1; }")
    lines.append("    return 0;\n}\n")
    lines.append("int vl_jac(double t, double cj, void *yv, void *ypv, void *rv, void *J,"
                 " void *udv, void *t1, void *t2, void *t3)\n{")
    lines += head
    lines += ["    double *a = ud->mdata(J);", "    const int *f = ud->jflat;",
              "    (void)cj; (void)rv; (void)t1; (void)t2; (void)t3;", "    ud->njac++;"]
    lines += _body(pr, repl, jac)
    for i, e in enumerate(jac):
        lines.append(f"    a[f[{i}]] = {pr.doprint_checked(e)};")
        lines.append(f"    if (!isfinite(a[f[{i}]])) {{ ud->err = 3; ud->err_t = t; "
                     "return -1; }")
    lines.append("    return 0;\n}\n")
    lines.append(_arrays(pr, repl, res, jac))
    if root_plan is not None:
        lines.append(_roots(pr, root_plan, directions, margin))
    return "\n".join(lines) + "\n"


def jacobian_parts(jac):
    """``(dF/dy, dF/dy')`` on the pattern from the IDA Jacobian's values ``a + cj b``
    (the expressions codegen built them from: ``b`` is the coefficient of the
    symbol ``cj``, which appears once per entry), or ``None`` where an entry is not
    of that form."""
    cj = sp.Symbol("cj")
    jy, jyp = [], []
    for e in jac:
        rest, coeff = [], []
        for term in sp.Add.make_args(e):
            if term.has(cj):
                coeff.append(term.xreplace({cj: sp.S.One}))
            else:
                rest.append(term)
        a = sp.Add(*rest) if rest else sp.S.Zero
        b = coeff[0] if len(coeff) == 1 else (sp.S.Zero if not coeff else None)
        if b is None or b.has(cj) or a.has(cj) or (a + cj * b if b != 0 else a) != e:
            return None
        jy.append(a)
        jyp.append(b)
    return jy, jyp


def _arrays(pr, repl, res, jac):
    """``vl_res_arrays`` and (where the Jacobian splits, :func:`jacobian_parts`)
    ``vl_jac_parts``: the residual and the Jacobian's two parts on plain arrays (the
    Newton iterations of re-initialisation, :mod:`vibrolib.solvers.initialization`),
    with the expressions of ``vl_res`` and of the Python ``jacobian_parts``.
    ``vl_res_arrays`` returns -1 where a residual is not finite (its values are
    written)."""
    args = "double t, const double *y, const double *yp, const double *p"
    lines = [f"int vl_res_arrays({args}, double *out)\n{{",
             "    (void)t; (void)y; (void)yp; (void)p;"]
    lines += _body(pr, repl, res)
    lines += [f"    out[{i}] = {pr.doprint_checked(e)};" for i, e in enumerate(res)]
    lines.append(f"    for (int i = 0; i < {len(res)}; i++)")
    lines.append("        if (!isfinite(out[i])) return -1;")
    lines.append("    return 0;\n}\n")
    parts = jacobian_parts(jac)
    if parts is not None:
        jy, jyp = parts
        lines.append(f"int vl_jac_parts({args}, double *jy, double *jyp)\n{{")
        lines.append("    (void)t; (void)y; (void)yp; (void)p;")
        lines += _body(pr, repl, jy + jyp)
        lines += [f"    jy[{i}] = {pr.doprint_checked(e)};" for i, e in enumerate(jy)]
        lines += [f"    jyp[{i}] = {pr.doprint_checked(e)};" for i, e in enumerate(jyp)]
        lines.append("    return 0;\n}\n")
    return "\n".join(lines)


def _roots(pr, plan, directions, margin):
    """``vl_roots``: the same values as ``Program.root_function`` (its docstring)."""
    repl, reduced = plan
    n = len(reduced)
    lines = ["int vl_roots(double t, void *yv, void *ypv, double *out, void *udv)\n{",
             "    vl_data *ud = (vl_data *)udv;",
             "    const double *y = ud->vdata(yv), *yp = ud->vdata(ypv), *p = ud->p;",
             "    const double *s = ud->s;",
             "    (void)t; (void)y; (void)yp; (void)p;"]
    lines += _body(pr, repl, reduced)
    for i, e in enumerate(reduced):
        lines.append(f"    const double _r{i} = {pr.doprint_checked(e)};")
    for i in range(n):
        lines.append(f"    out[{i}] = _r{i} - s[{i}];")
    scale = repr(1.0 + float(margin))
    for k, d in enumerate(directions):
        lines.append(f"    out[{n + k}] = s[{k}] != 0.0 ? {float(d)!r} * _r{k} + "
                     f"fabs(s[{k}]) * {scale} : 1.0;")
    total = " + ".join(f"(_r{i} - s[{i}])" for i in range(n)) if n else "0.0"
    lines.append(f"    const double total = {total};")
    # a NaN guard never changes sign: the loop must stop the run (as in ida.py)
    lines.append("    if (!isfinite(total)) { ud->nonfinite = 1; ud->nonfinite_t = t; "
                 "ud->halt = 1; }")
    lines.append("    return 0;\n}\n")
    return "\n".join(lines)


RECORD_SOURCE = HEADER + r"""
typedef int (*vl_solve_fn)(void *, double, double *, void *, void *, int);
typedef int (*vl_roots_fn)(double, void *, void *, double *, void *);
typedef int (*vl_rootinfo_fn)(void *, int *);

/* What vl_record needs to step through an extremum root that the hybrid loop would
   dismiss (IDASolver.record): the compiled roots, IDAGetRootInfo, the layout of the
   root functions (m guards, then nrates rates of the guards rate_index[], then the
   band exits), the guards' directions, work buffers, and the end of the run. */
typedef struct {
    vl_roots_fn roots;
    vl_rootinfo_fn rootinfo;
    int m, nrates, nroots;
    const int *rate_index;
    const double *dirs;
    double *g;
    int *info;
    double t_end, t_end_rounding;
    long passed;                /* extremum roots stepped through */
} vl_skip;

/* Whether the root return at t has only extremum roots, each of a guard that is on
   its non-firing side there (d g < 0: guards.missed_crossing finds no crossing
   then), no guard shifted, and t not at the end of the run: the loop would go on
   at once with the same IDA call. */
static int vl_dismissed(vl_skip *sk, vl_data *ud, void *mem, double t, void *yret,
                        void *ypret)
{
    int i, any = 0;
    if (!(sk->t_end - t > sk->t_end_rounding))
        return 0;
    for (i = 0; i < sk->m; i++)
        if (ud->s[i] != 0.0)
            return 0;
    if (sk->rootinfo(mem, sk->info) != 0)
        return 0;
    for (i = 0; i < sk->m; i++)
        if (sk->info[i] != 0)
            return 0;
    for (i = sk->m + sk->nrates; i < sk->nroots; i++)
        if (sk->info[i] != 0)
            return 0;
    if (sk->roots(t, yret, ypret, sk->g, ud) != 0 || ud->halt)
        return 0;
    for (i = 0; i < sk->nrates; i++) {
        if (sk->info[sk->m + i] == 0)
            continue;
        int k = sk->rate_index[i];
        if (!(sk->dirs[k] * sk->g[k] < 0.0))
            return 0;
        any = 1;
    }
    return any;
}

/* IDA_ONE_STEP calls towards tstop, the end of each step copied into the rows
   T[k], Y[k*n..], YP[k*n..], until a root, the stop, a failure, a halt request
   or maxk rows (NativeIDA.record in sundials.py states the contract); with sk,
   the dismissed extremum roots (vl_dismissed) do not end the batch. */
int vl_record(vl_data *ud, void *mem, vl_solve_fn solve, double tstop, int maxk, int n,
              double *T, double *Y, double *YP, void *yret, void *ypret,
              const double *y, const double *yp, int *flag_out, double *t_out,
              vl_skip *sk)
{
    int flag = 0, k;
    double t = NAN;
    size_t row = (size_t)n * sizeof(double);
    ud->halt = 0;
    for (k = 0; k < maxk; k++) {
        flag = solve(mem, tstop, &t, yret, ypret, 2 /* IDA_ONE_STEP */);
        if (ud->err || flag < 0)
            break;
        T[k] = t;
        memcpy(Y + (size_t)k * n, y, row);
        memcpy(YP + (size_t)k * n, yp, row);
        if (flag == 2 && sk != NULL && t != tstop && !ud->halt
                && vl_dismissed(sk, ud, mem, t, yret, ypret)) {
            sk->passed++;
            continue;
        }
        if (flag != 0 || t == tstop || ud->halt) {
            k++;
            break;
        }
    }
    *flag_out = flag;
    *t_out = t;
    return k;
}

/* The identity as a vector or matrix accessor: the tests call the callbacks with
   plain arrays in place of N_Vectors and SUNMatrices. */
double *vl_identity(void *v) { return (double *)v; }
"""


NEWTON_SOURCE = r"""
#include <math.h>
#include <stdint.h>
#include <string.h>

typedef int (*vl_res_fn)(double, const double *, const double *, const double *, double *);
typedef int (*vl_parts_fn)(double, const double *, const double *, const double *, double *,
                           double *);
typedef void (*vl_getrf_fn)(int *, int *, double *, int *, int *, int *);
typedef void (*vl_getrs_fn)(char *, int *, int *, double *, int *, int *, double *, int *,
                            int *);
typedef void (*vl_gecon_fn)(char *, int *, double *, int *, double *, double *, double *,
                            int *, int *);

/* One re-initialisation plan (vibrolib.solvers.initialization._ReinitPlan) for the
   Newton iteration in C (vibrolib.solvers.cnewton mirrors this struct): n residuals
   and n unknowns x = [y[alg], y'[dif]]; the pattern's entries y_sel (of dF/dy) and
   yp_sel (of dF/dy') go to the flat places y_flat, yp_flat of the row-major matrix A;
   LAPACK's getrf, getrs, gecon are scipy's (cython_lapack); the buffers are the
   plan's numpy arrays. */
typedef struct {
    int n, na, ny, nyp;
    const int64_t *alg, *dif, *y_sel, *y_flat, *yp_sel, *yp_flat;   /* numpy int64 */
    vl_res_fn res;
    vl_parts_fn parts;
    vl_getrf_fn getrf;
    vl_getrs_fn getrs;
    vl_gecon_fn gecon;
    double *y, *yp, *jy, *jyp;
    double *f, *fn, *f0, *ax0, *dx, *v, *w, *xn, *start;
    double *A, *absA, *last, *lu, *scaled, *r, *c, *work;
    int *ipiv, *iwork;
    int have_last;
    long factorizations, reused;
    double cond_limit;
} vl_newton;

enum { VL_OK = 0, VL_START = 1, VL_NONFINITE = 2, VL_ZERO = 3, VL_COND = 4, VL_LAPACK = 5,
       VL_NO_PROGRESS = 6, VL_MAX_ITER = 7 };

static void vl_set(vl_newton *d, const double *x)
{
    for (int k = 0; k < d->na; k++) d->y[d->alg[k]] = x[k];
    for (int k = d->na; k < d->n; k++) d->yp[d->dif[k - d->na]] = x[k];
}

/* The factor of A, judged as initialization._factor judges it (finite, no zero row
   or column, the equilibrated matrix's condition estimate far below the limit); A
   equal bit for bit to the matrix factored last keeps its factor.  Anything that
   _factor would send to the SVD or refuse is left to it (the return value). */
static int vl_factor(vl_newton *d)
{
    int n = d->n, info = 0, i, j;
    size_t bytes = (size_t)n * n * sizeof(double);
    if (d->have_last && memcmp(d->A, d->last, bytes) == 0) {
        d->reused++;
        return VL_OK;
    }
    d->have_last = 0;
    for (i = 0; i < n * n; i++)
        if (!isfinite(d->A[i])) return VL_NONFINITE;
    for (i = 0; i < n; i++) {
        double m = 0.0;
        for (j = 0; j < n; j++) { double a = fabs(d->A[i * n + j]); if (a > m) m = a; }
        if (!(m > 0.0)) return VL_ZERO;
        d->r[i] = m;
    }
    for (j = 0; j < n; j++) {
        double m = 0.0;
        for (i = 0; i < n; i++) {
            double a = fabs(d->A[i * n + j] / d->r[i]);
            if (a > m) m = a;
        }
        if (!(m > 0.0)) return VL_ZERO;
        d->c[j] = m;
    }
    double anorm = 0.0;
    for (j = 0; j < n; j++) {                 /* column-major, as LAPACK reads it */
        double s = 0.0;
        for (i = 0; i < n; i++) {
            double e = d->A[i * n + j] / d->r[i] / d->c[j];
            d->scaled[i + j * n] = e;
            s += fabs(e);
        }
        if (s > anorm || j == 0) anorm = s;
    }
    d->getrf(&n, &n, d->scaled, &n, d->ipiv, &info);
    double rcond = 0.0;
    if (info == 0) {
        char norm = '1';
        d->gecon(&norm, &n, d->scaled, &n, &anorm, &rcond, d->work, d->iwork, &info);
        if (info != 0) rcond = 0.0;
    }
    if (!(rcond * d->cond_limit > n)) return VL_COND;
    for (j = 0; j < n; j++)
        for (i = 0; i < n; i++) d->lu[i + j * n] = d->A[i * n + j];
    d->getrf(&n, &n, d->lu, &n, d->ipiv, &info);
    if (info != 0) return VL_LAPACK;
    memcpy(d->last, d->A, bytes);
    d->have_last = 1;
    d->factorizations++;
    return VL_OK;
}

static int vl_lu_solve(vl_newton *d, double *b)
{
    int n = d->n, one = 1, info = 0;
    char trans = 'N';
    d->getrs(&trans, &n, &one, d->lu, &n, d->ipiv, b, &n, &info);
    return info == 0 ? VL_OK : VL_LAPACK;
}

static double vl_wnorm(const double *v, const double *w, double *tmp, int n)
{
    double s = 0.0;
    for (int i = 0; i < n; i++) tmp[i] = v[i] / w[i];
    for (int i = 0; i < n; i++) s += tmp[i] * tmp[i];
    return sqrt(s);
}

/* initialization.newton's iteration where it converges on its ordinary path (the
   same steps, tests and arithmetic); VL_OK with the solution in x, else the reason
   it stopped (x undefined): the caller then runs initialization.newton, which
   handles every other case (no progress, plain Newton steps, the held terms'
   floor, the SVD) and reports what is wrong. */
int vl_newton_solve(vl_newton *d, double t, const double *p, double rtol,
                    const double *atol, double *x, int max_iter)
{
    int n = d->n, i, it, k;
    const double ulps = 1e3 * 2.220446049250313e-16;
    vl_set(d, x);
    if (d->res(t, d->y, d->yp, p, d->f) != 0) return VL_START;
    for (i = 0; i < n; i++) { d->f0[i] = fabs(d->f[i]); d->ax0[i] = fabs(x[i]); }
    for (it = 0; it < max_iter; it++) {
        vl_set(d, x);
        d->parts(t, d->y, d->yp, p, d->jy, d->jyp);
        memset(d->A, 0, (size_t)n * n * sizeof(double));
        for (k = 0; k < d->ny; k++) d->A[d->y_flat[k]] = d->jy[d->y_sel[k]];
        for (k = 0; k < d->nyp; k++) d->A[d->yp_flat[k]] = d->jyp[d->yp_sel[k]];
        if ((k = vl_factor(d)) != VL_OK) return k;
        for (i = 0; i < n; i++) d->dx[i] = -d->f[i];
        if ((k = vl_lu_solve(d, d->dx)) != VL_OK) return k;
        for (i = 0; i < n * n; i++) d->absA[i] = fabs(d->A[i]);
        /* (a NaN or an infinity makes numpy's max and the tests below take other
           branches than a C loop would: such a solve is newton()'s) */
        double big = 0.0;
        for (i = 0; i < n; i++) {
            d->w[i] = rtol * fabs(x[i]) + atol[i];
            double e = fabs(d->dx[i]) / d->w[i];
            if (!isfinite(e)) return VL_LAPACK;
            if (e > big || i == 0) big = e;
        }
        if (big < 1e-3) {
            for (i = 0; i < n; i++) x[i] = x[i] + d->dx[i];
            return VL_OK;
        }
        double norm_dx = vl_wnorm(d->dx, d->w, d->v, n), lam = 1.0;
        int accepted = 0;
        for (int ls = 0; ls < 30; ls++) {
            for (i = 0; i < n; i++) d->xn[i] = x[i] + lam * d->dx[i];
            vl_set(d, d->xn);
            if (d->res(t, d->y, d->yp, p, d->fn) == 0) {
                for (i = 0; i < n; i++) d->v[i] = -d->fn[i];
                if ((k = vl_lu_solve(d, d->v)) != VL_OK) return k;
                double bar = vl_wnorm(d->v, d->w, d->v, n);
                if (bar <= (1 - lam / 4) * norm_dx || norm_dx == 0) { accepted = 1; break; }
            }
            lam *= 0.5;
        }
        if (!accepted) return VL_NO_PROGRESS;
        memcpy(d->start, x, (size_t)n * sizeof(double));
        memcpy(x, d->xn, (size_t)n * sizeof(double));
        memcpy(d->f, d->fn, (size_t)n * sizeof(double));
        int small = 1, zero = 1, floor_ok = 1;
        big = 0.0;
        for (i = 0; i < n; i++) {
            d->w[i] = rtol * fabs(x[i]) + atol[i];
            double e = fabs(lam * d->dx[i]) / d->w[i];
            if (!isfinite(e)) return VL_LAPACK;
            if (e > big || i == 0) big = e;
            if (d->f[i] != 0.0) zero = 0;
        }
        small = big < 1e-3;
        if (!small && !zero) {
            /* the rounding floor at the step's start (initialization._floor) */
            for (i = 0; i < n; i++) d->v[i] = fabs(d->start[i]) + d->ax0[i];
            for (i = 0; i < n && floor_ok; i++) {
                double s = 0.0;
                for (int j = 0; j < n; j++) s += d->absA[i * n + j] * d->v[j];
                if (!(fabs(d->f[i]) <= ulps * (s + d->f0[i]))) floor_ok = 0;
            }
        }
        if (small || zero || floor_ok) return VL_OK;
    }
    return VL_MAX_ITER;
}
"""
"""Newton's method of re-initialisation in C (:mod:`vibrolib.solvers.cnewton`): the
ordinary path of :func:`vibrolib.solvers.initialization.newton` for the dense square
systems of a :class:`~vibrolib.solvers.initialization._ReinitPlan`, calling the mode's
``vl_res_arrays`` and ``vl_jac_parts`` and scipy's LAPACK."""
