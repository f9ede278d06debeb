"""The ``vibrolib`` command line: list the scenes, simulate one, render the figures.

::

    vibrolib scenes
    vibrolib simulate penetration --set excitation=pulse --set F0=2.5e5 --json
    vibrolib simulate self-excited --set f=15 --t-end 2 --out run.csv
    vibrolib figures --out figures --quick

Exit status: 0 on success, 1 when a simulation fails (its partial output is
still written), 2 for a usage error (unknown parameter, invalid value).  User
errors print one message, no traceback (``--debug`` shows it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

from .errors import ParameterError, SimulationError, VibrolibError

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A mistake in the command line (exit status 2)."""


# ----------------------------------------------------------------------------- progress
class ProgressBar:
    """A one-line progress bar on stderr, shown only on a terminal.

    It appears once a task has run for ``delay`` seconds (short runs stay
    silent) and is hidden when stderr is not a TTY or with ``--quiet``.
    """

    def __init__(self, label: str, enabled: bool = True, delay: float = 1.0, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.label, self.delay = label, delay
        self.t0 = time.perf_counter()
        self.shown = False

    def update(self, fraction: float, detail: str = ""):
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.t0
        if elapsed < self.delay:
            return
        fraction = min(max(fraction, 0.0), 1.0)
        width = 30
        filled = int(round(fraction * width))
        bar = "#" * filled + "." * (width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {100 * fraction:5.1f}%  {detail}"
                          f"  {elapsed:6.1f} s ")
        self.stream.flush()
        self.shown = True

    def simulation(self, t, t_end):
        """``progress`` callback for :func:`vibrolib.simulate`."""
        self.update(t / t_end if t_end else 1.0, f"t = {t:.4g} / {t_end:.4g} s")

    def close(self):
        if self.shown:
            self.stream.write("\r" + " " * 100 + "\r")
            self.stream.flush()


# ----------------------------------------------------------------------------- scenes
def _scenes():
    from .scenes import SCENES
    return SCENES


def _format_value(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def cmd_scenes(args) -> int:
    """``vibrolib scenes``: every scene with its parameters, defaults and units."""
    from .scenes.self_excited import SCALING
    out = []
    for scene in _scenes().values():
        out.append(f"{scene.name}: {scene.summary}")
        out.append(f"  {scene.choice} = " + " | ".join(scene.classes)
                   + f"   (default {scene.default})")
        if scene.name == "self-excited":
            out.append("  f = 10 [Hz]   target impact frequency: selects k1 k2 c2 v v_s g k_c c_c "
                       "by the scaling rule (a = f/10: stiffness a^2, damping a, velocity 1/a, "
                       "length 1/a^2); 5, 10, 15 Hz give the table of SCENES.md")
        for choice, cls in scene.classes.items():
            out.append(f"  {scene.choice}={choice}:")
            system = cls(scene.name.replace("-", "_"))
            for name, decl in scene.parameters(choice).items():
                scaled = " (scaled with f)" if scene.name == "self-excited" and \
                    name in SCALING else ""
                out.append(f"    {name:6s} = {_format_value(system.value(name)):>10s} "
                           f"[{decl.unit}]  {decl.description}{scaled}")
        out.append("")
    out.append("Set any of them with: vibrolib simulate SCENE --set NAME=VALUE")
    print("\n".join(out))
    return EXIT_OK


def parse_settings(scene, pairs) -> tuple[str, dict, dict]:
    """``--set NAME=VALUE`` pairs -> (choice, build options, parameter values).

    Raises :class:`UsageError` naming the parameter and listing the valid ones.
    """
    raw = {}
    for pair in pairs or []:
        if "=" not in pair:
            raise UsageError(f"--set {pair!r}: expected NAME=VALUE, e.g. --set k3=2e6")
        name, value = pair.split("=", 1)
        raw[name.strip()] = value.strip()
    choice = raw.pop(scene.choice, scene.default)
    if choice not in scene.classes:
        raise UsageError(f"invalid value for parameter {scene.choice}: {choice!r}; valid "
                         f"values: " + ", ".join(scene.classes))
    declared = scene.parameters(choice)
    valid = scene.settable(choice)
    options, params = {}, {}
    for name, text in raw.items():
        if name not in valid:
            from .errors import did_you_mean
            raise UsageError(f"unknown parameter '{name}'{did_you_mean(name, valid)} for "
                             f"{scene.name} ({scene.choice}={choice}); valid parameters: "
                             + ", ".join(valid))
        try:
            number = float(text)
        except ValueError:
            number = None
        if number is None or not math.isfinite(number):
            where = declared[name] if name in declared else None
            unit = f" [{where.unit}]" if where is not None else " [Hz]"
            raise UsageError(f"invalid value for parameter {name}: {text!r} is not a finite "
                             f"number; expected a number{unit}")
        if name in scene.build_options:
            if not number > 0:
                raise UsageError(f"invalid value for parameter {name}: {text} is out of range; "
                                 "valid: > 0 [Hz]")
            options[name] = number
        else:
            try:
                params[name] = declared[name].check(number, f"parameter {name}")
            except ParameterError as exc:
                raise UsageError(f"invalid value for {exc}") from None
    return choice, options, params


def _window(text, t_end):
    if text is None:
        return None
    try:
        t1, t2 = (float(x) for x in text.split(":"))
    except ValueError:
        raise UsageError(f"--window {text!r}: expected T1:T2 in seconds, e.g. --window "
                         "0.5:1.0") from None
    if not (0 <= t1 < t2 <= t_end):
        raise UsageError(f"--window {text}: need 0 <= T1 < T2 <= t_end = {t_end:g} s")
    return t1, t2


def _clean(value):
    """JSON-safe numbers: NaN and infinities become null."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item"):       # numpy scalars
        return _clean(value.item())
    return value


def cmd_simulate(args) -> int:
    """``vibrolib simulate SCENE ...``: one run, its metrics, optionally JSON and CSV."""
    from .scenes import metrics, run
    from .scenes.common import parameter_values
    scenes = _scenes()
    if args.scene not in scenes:
        raise UsageError(f"unknown scene '{args.scene}'; valid scenes: " + ", ".join(scenes))
    scene = scenes[args.scene]
    choice, options, params = parse_settings(scene, args.set)
    for name, value in (("--rtol", args.rtol), ("--atol", args.atol)):
        if not (math.isfinite(value) and value > 0):
            raise UsageError(f"invalid value for {name}: {value:g}; valid: a positive number")
    if not args.rtol <= 0.1:
        raise UsageError(f"invalid value for --rtol: {args.rtol:g}; valid: 1e-14 .. 0.1")
    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise UsageError(f"invalid value for --t-end: {args.t_end:g}; valid: > 0 [s]")
    try:
        model = scene.builder(choice, **options, **params)
    except ParameterError as exc:
        raise UsageError(f"invalid parameters: {exc}") from None
    system = model.system
    value = parameter_values(system)
    t_end = args.t_end if args.t_end is not None else system.default_t_end(value)
    window = _window(args.window, t_end)
    if args.max_steps is not None and args.max_steps < 1:
        raise UsageError(f"invalid value for --max-steps: {args.max_steps}; valid: >= 1")
    bar = ProgressBar(f"{scene.name}", enabled=not args.quiet)
    try:
        # SUNDIALS prints its warnings on the C stdout: keep stdout for our report
        with _c_stdout_to_stderr(True):
            result = run(model, t_end, rtol=args.rtol, atol=args.atol, solver=args.solver,
                         progress=bar.simulation, on_failure="return",
                         max_steps=args.max_steps)
    except ParameterError as exc:
        raise UsageError(str(exc)) from None
    finally:
        bar.close()
    report = {
        "scene": scene.name,
        "params": {scene.choice: choice, **{k: getattr(system, k) for k in scene.build_options},
                   **{k: system.value(k) for k in scene.parameters(choice)}},
        "t_end": t_end,
        "final": metrics.final_values(model, result) if result.t.size else {},
        "metrics": metrics.scene_metrics(model, result, window) if result.t.size else {},
        "events": len(result.events),
        "stats": {k: result.stats.as_dict()[k]
                  for k in ("steps", "residual_evals", "jacobian_evals", "runtime_s")},
        "solver": {"name": args.solver, "rtol": args.rtol, "atol": args.atol},
    }
    if not result.success:
        report["error"] = result.message
    if args.out:
        result.to_csv(args.out, metrics.output_names(model))
    if args.json:
        print(json.dumps(_clean(report), allow_nan=False))
    else:
        print(_human(report))
    if not result.success:
        print(f"vibrolib: the simulation failed: {result.message}", file=sys.stderr)
        if args.out:
            print(f"vibrolib: partial output written to {args.out}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


class _c_stdout_to_stderr:
    """Send what C libraries write to file descriptor 1 to stderr (when ``active``)."""

    def __init__(self, active: bool):
        self.active = active

    def __enter__(self):
        if self.active:
            sys.stdout.flush()
            self.saved = os.dup(1)
            os.dup2(2, 1)
        return self

    def __exit__(self, *exc):
        if self.active:
            sys.stdout.flush()
            os.dup2(self.saved, 1)
            os.close(self.saved)
        return False


def _human(report) -> str:
    lines = [f"scene {report['scene']}  t_end = {report['t_end']:g} s  "
             f"(IDA rtol = {report['solver']['rtol']:g}, atol = {report['solver']['atol']:g})"]
    lines.append("params:  " + "  ".join(f"{k}={_format_value(v)}"
                                         for k, v in report["params"].items()))
    lines.append("final:   " + "  ".join(f"{k}={v:.9g}" for k, v in report["final"].items()))
    m = dict(report["metrics"])
    window = m.pop("window", None)
    lines.append("metrics: " + "  ".join(f"{k}={'-' if v is None else format(v, '.6g')}"
                                         for k, v in m.items())
                 + (f"  (window {window[0]:g}..{window[1]:g} s)" if window else ""))
    st = report["stats"]
    lines.append(f"events:  {report['events']}   steps {st['steps']}, residuals "
                 f"{st['residual_evals']}, Jacobians {st['jacobian_evals']}, "
                 f"{st['runtime_s']:.3g} s wall")
    if "error" in report:
        lines.append(f"FAILED:  {report['error']}")
    return "\n".join(lines)


def cmd_figures(args) -> int:
    """``vibrolib figures``: render the paper's figures 3 to 15 as PNG files."""
    from .figures import render_all
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"invalid value for --jobs: {args.jobs}; valid: >= 1")
    written = render_all(args.out, quick=args.quick, jobs=args.jobs, quiet=args.quiet,
                         only=args.only)
    if not args.quiet:
        for path in written:
            print(path)
    return EXIT_OK


# ----------------------------------------------------------------------------- main
def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vibrolib", description="Scenes and figures of the vibro-impact penetration paper.")
    parser.add_argument("--debug", action="store_true", help="show tracebacks of errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("scenes", help="list the scenes, their parameters, defaults and units")
    p.set_defaults(func=cmd_scenes)

    p = sub.add_parser("simulate", help="simulate one scene and report its metrics")
    p.add_argument("scene", help="penetration or self-excited")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter value (repeatable); also excitation=..., variant=..., f=...")
    p.add_argument("--t-end", type=float, default=None, metavar="S",
                   help="end time [s] (default: the scene's)")
    p.add_argument("--rtol", type=float, default=1e-8, help="IDA relative tolerance (1e-8)")
    p.add_argument("--atol", type=float, default=1e-10, help="IDA absolute tolerance (1e-10)")
    p.add_argument("--window", default=None, metavar="T1:T2",
                   help="metrics window [s] (default: the second half of the run)")
    p.add_argument("--solver", default="ida", metavar="NAME", help="integrator (ida)")
    p.add_argument("--max-steps", type=int, default=None, metavar="N",
                   help="stop (as a failed run, output kept) after N solver steps")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--out", default=None, metavar="FILE", help="write the time series as CSV")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("figures", help="render the paper's figures 3-15 as PNG files")
    p.add_argument("--out", default="figures", metavar="DIR", help="output directory")
    p.add_argument("--quick", action="store_true",
                   help="coarse sweeps and grids: all figures in under 2 minutes")
    p.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="worker processes (default: up to 2)")
    p.add_argument("--only", default=None, metavar="LIST",
                   help="comma-separated figure numbers, e.g. 3,4,12")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no file list")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_figures)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    debug = args.debug or bool(os.environ.get("VIBROLIB_DEBUG"))
    try:
        return args.func(args)
    except UsageError as exc:
        if debug:
            raise
        print(f"vibrolib: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except (SimulationError, VibrolibError) as exc:
        if debug:
            raise
        print(f"vibrolib: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("vibrolib: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
