"""What a failed run says: which equation, guard, unknown or parameter is at fault.

A failure message names the modes, the last step, the equations whose residual
or Jacobian is not finite or is violated most by one more step, the guards that
cannot be evaluated, and, for an error-test failure at tight tolerances, that
this is the precision limit of double precision and what to change.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationError


class Diagnostics:
    """Messages for the failures of one run (``model``, parameter vector ``p``)."""

    def __init__(self, model, p, tolerances, label="IDA"):
        self.label = label              # the integrator, as messages name it
        self.model = model
        self.p = p
        self.tol = tolerances

    def mode_names(self, mode) -> str:
        return ", ".join(f"{c.path}={m}" for c, m in zip(self.model.hybrid, mode.key)) \
            or "no hybrid components"

    def precision_hint(self, mode, solver, r):
        """For an error-test failure: the unknown whose local error failed, and whether
        the tolerances are at the limit of double precision."""
        native = getattr(solver, "native", None)
        if r.status not in (-3, -4) or native is None:
            return None
        errs = native.weighted_local_errors()
        if errs is None or not errs.size:
            return None
        i = int(np.argmax(errs))
        name = mode.names[i]
        scale = max(abs(float(r.y[i])), self.tol.magnitude.get(mode.y_syms[i], 0.0))
        atol = float(solver.atol_now[i])
        rtol = self.tol.rtol
        eps = np.finfo(float).eps
        tight = rtol <= 1e-11 or atol <= 1e3 * eps * scale
        lines = [f"  The local error of {name} failed IDA's error test ({errs[i]:.3g} times "
                 f"its weight; |{name}| up to {scale:.3g}, atol {atol:.3g})."]
        if tight:
            lines.append(f"  This is the precision limit: rtol = {rtol:g} with atol = "
                         f"{atol:.3g} asks for {name} to within a few hundred ulps of its "
                         f"largest value. Use rtol >= 1e-10, or give {name} a larger "
                         f"absolute tolerance (atol={{'{name}': "
                         f"{max(atol * 10, 1e3 * eps * scale):.1g}}}).")
        return "\n".join(lines)

    def diagnose(self, mode, t, y, yp, what, h=None, numeric_error=False,
                 precision=None) -> str:
        lines = [f"{self.label[:1].upper()}{self.label[1:]} failed at t = {t:.12g} s: {what}."]
        lines.append(f"  Modes: {self.mode_names(mode)}.")
        lines.append(f"  Last step size: {h:.3g} s." if h else
                     "  Last step size: none (the failure is at the first step).")
        if numeric_error:
            # which function raised: the guards, or the residual at a trial point
            step = h if h else 1e-6 * max(1.0, abs(t))
            culprits = self._raising_guards(mode, t, y, yp, step)
            if culprits:
                lines.append("  The guard(s) " + ", ".join(culprits) + " cannot be evaluated "
                             "near this state.")
            trial = self._failing_equation(mode, t + step, np.asarray(y) + step *
                                           np.asarray(yp), yp)
            lines.append(f"  Equations undefined after a trial step of {step:.3g} s: {trial}.")
        try:
            y = np.asarray(y, float)
            yp = np.asarray(yp, float)
            res = np.zeros(mode.n)
            mode.residual(t, y, yp, self.p, res)
            bad = np.flatnonzero(~np.isfinite(res))
            if bad.size:
                lines.append("  Non-finite residual in: " + "; ".join(
                    mode.describe_equation(i) for i in bad[:5]) + ".")
            elif res.size:
                # one more step along y' shows which equation the step violates most
                step = h if h else 1e-6 * max(1.0, abs(t))
                trial = np.zeros(mode.n)
                mode.residual(t + step, y + step * yp, yp, self.p, trial)
                i = int(np.argmax(np.abs(trial)))
                if not np.all(np.isfinite(trial)):
                    i = int(np.flatnonzero(~np.isfinite(trial))[0])
                    lines.append(f"  A step of {step:.3g} s makes the residual non-finite in "
                                 f"{mode.describe_equation(i)}.")
                else:
                    lines.append(f"  Largest residual {trial[i]:.3g} (after a trial step of "
                                 f"{step:.3g} s) in {mode.describe_equation(i)}.")
            jac = np.zeros(mode.nnz)
            mode.jacobian(t, y, yp, self.p, 1.0 / (h if h else 1e-6), jac)
            badj = np.flatnonzero(~np.isfinite(jac))
            if badj.size:
                rows = sorted({int(mode.jac_rows[k]) for k in badj})
                lines.append("  Non-finite Jacobian entries in: " + "; ".join(
                    mode.describe_equation(i) for i in rows[:5]) + ".")
        except (ArithmeticError, ValueError) as exc:
            lines.append(f"  The residual cannot be evaluated there ({exc}); equations: "
                         + self._failing_equation(mode, t, y, yp))
        if not np.all(np.isfinite(y)):
            bad = [mode.names[i] for i in np.flatnonzero(~np.isfinite(np.asarray(y)))[:5]]
            lines.append("  Non-finite values of: " + ", ".join(bad) + ".")
        if precision:
            lines.append(precision)
        else:
            lines.append("  Try a smaller max_step or a looser rtol/atol, or check the "
                         "parameters of the components named above.")
        return "\n".join(lines)

    def nonfinite_guards(self, mode, g, t, y, yp, result):
        """A NaN guard never changes sign: root finding would silently stop."""
        if np.all(np.isfinite(g)):
            g = np.full(len(mode.guards), np.nan)   # it was not finite inside the step
        bad = [gi.label for gi, v in zip(mode.guards, g) if not math.isfinite(v)]
        raise SimulationError(self.diagnose(
            mode, t, y, yp, "the guard(s) " + ", ".join(bad) + " of component(s) "
            + ", ".join(sorted({gi.component.describe() for gi in mode.guards
                                if gi.label in bad}))
            + " are not finite; no switch could be detected"), result)

    def check_time_scale(self, mode, fastest, span, result):
        """Refuse a run whose fastest time scale is absurdly short for its length
        (k3 = 1e300 N/m: 1e-150 s against 0.2 s): it could only end in a step-size
        collapse; name the parameters with extreme values."""
        if not (math.isfinite(fastest) and span / fastest > 1e13):
            return
        p, model = self.p, self.model
        extreme = [f"{name} = {p[model.p_index[sym]]:g}"
                   for name, sym in model.parameter_names().items()
                   if not 1e-30 <= abs(p[model.p_index[sym]]) <= 1e30
                   and p[model.p_index[sym]] != 0]
        raise SimulationError(
            f"the fastest time scale of {model.mode_label(mode.key)} is {fastest:.3g} s "
            f"(from the eigenvalues of its linearisation): {span:g} s would take more than "
            f"{span / fastest:.1e} steps. "
            + ("Parameters at extreme values: " + ", ".join(extreme) + "; "
               if extreme else "")
            + "check the parameters (valid values give time scales far above 1e-13 of the "
            "run)", result)

    def _raising_guards(self, mode, t, y, yp, step):
        out = []
        for gi, expr in zip(mode.guards, mode.guard_exprs):
            for tau, yy in ((t, np.asarray(y)), (t + step, np.asarray(y) + step * np.asarray(yp))):
                try:
                    v = complex(mode.exact_value(expr, tau, yy, yp, self.p))
                    if not (math.isfinite(v.real) and v.imag == 0):
                        raise ValueError
                except (TypeError, ValueError, ArithmeticError):
                    out.append(f"{gi.label} of {gi.component.describe()}")
                    break
        return out

    def _failing_equation(self, mode, t, y, yp) -> str:
        """Equations whose value is not a finite real number at (t, y, yp), by component."""
        out = []
        for i, expr in enumerate(mode.equations):
            try:
                v = complex(mode.exact_value(expr, t, y, yp, self.p))
                ok = math.isfinite(v.real) and v.imag == 0
            except (TypeError, ValueError, ArithmeticError):
                ok = False
            if not ok:
                out.append(mode.describe_equation(i))
        return "; ".join(out[:5]) or "none found"
