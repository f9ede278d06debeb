"""The ``vibrolib`` command line: list the scenes, simulate one, render the figures.

::

    vibrolib scenes
    vibrolib simulate penetration --set excitation=pulse --set F0=2.5e5 --json
    vibrolib simulate self-excited --set f=15 --t-end 2 --out run.csv
    vibrolib simulate penetration --rtol 1e-6 --estimate-error --json
    vibrolib sweep penetration --grid k3=1e6,2e6,5e6 --grid I=200,400,600 --out r.csv
    vibrolib figures --out figures --quick

Exit status: 0 on success, 1 when a simulation (or a case of a sweep) fails
(its partial output is still written), 2 for a usage error (unknown
parameter, invalid value, an output path that cannot be written), 128 + the
signal after Ctrl-C (130) or SIGTERM (143), 141 when stdout's reader went
away.  User errors print one message, no traceback (``--debug`` shows it).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import threading

from .errors import ParameterError, SimulationError, VibrolibError
from .ui import ProgressBar, UsageError, c_stdout_to

# the numerical libraries (sympy, scipy, SUNDIALS) are imported inside the commands,
# after the signal handlers are in place: Ctrl-C while they load ends cleanly
EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2
EXIT_PIPE = 128 + 13            # what a shell reports for a writer killed by SIGPIPE

__all__ = ["main", "build_parser", "UsageError", "ProgressBar", "parse_settings"]


# ----------------------------------------------------------------------------- signals
class Signals:
    """SIGINT and SIGTERM during a command: the first one interrupts, later ones wait.

    The first signal raises :class:`KeyboardInterrupt` wherever Python is (inside
    :func:`vibrolib.simulate` the run stops and returns its partial result with
    status ``"interrupted"``).  Once the outputs are being written
    (:meth:`hold`), and after the first signal, further signals are only
    recorded, so that a second Ctrl-C or a SIGTERM cannot lose the partial
    JSON and CSV.
    """

    def __init__(self):
        self.received = None        # the first signal's number
        self.armed = False
        self._saved = {}

    def _handler(self, signum, frame):
        if self.received is None:
            self.received = signum
        if self.armed:
            self.armed = False
            raise KeyboardInterrupt

    def install(self):
        """Handle the signals; recording only until :meth:`arm`."""
        self.received, self.armed = None, False
        if threading.current_thread() is not threading.main_thread():
            return self                 # signal handlers live in the main thread only
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._saved[sig] = signal.signal(sig, self._handler)
        return self

    def arm(self):
        """From now on the first signal interrupts (or has already: then interrupt now)."""
        if self.received is not None:
            raise KeyboardInterrupt
        self.armed = True

    def hold(self):
        """From now on, signals are recorded but do not interrupt."""
        self.armed = False

    def restore(self):
        self.armed = False
        for sig, old in self._saved.items():
            signal.signal(sig, old)
        self._saved = {}

    def exit_status(self) -> int:
        return 128 + (self.received or signal.SIGINT)


SIGNALS = Signals()


# ----------------------------------------------------------------------------- outputs
def check_output_file(path: str, option: str = "--out"):
    """Refuse, before any run, an output file that cannot be written."""
    if os.path.isdir(path):
        raise UsageError(f"{option} {path!r} is a directory; give a file name, e.g. "
                         f"{os.path.join(path, 'run.csv')!r}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"{option} {path!r}: the folder {folder!r} does not exist; create it "
                         "or give a path in an existing folder")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"{option} {path!r}: the folder {folder!r} is not writable")


def check_output_dir(path: str, option: str = "--out"):
    """Refuse an output directory that is an existing file (a missing one is created)."""
    if os.path.exists(path) and not os.path.isdir(path):
        raise UsageError(f"{option} {path!r} is a file, not a directory; give a directory "
                         "for the PNG files (it is created if missing)")


def _debug_from_env() -> bool:
    """``VIBROLIB_DEBUG`` means on only for 1, true or yes (``0`` is off)."""
    return os.environ.get("VIBROLIB_DEBUG", "").strip().lower() in ("1", "true", "yes", "on")


# ----------------------------------------------------------------------------- scenes
def _scene(name):
    """The registered scene ``name`` (:class:`~vibrolib.scenes.base.SceneEntry`)."""
    from .scenes import find
    try:
        return find(name)
    except ParameterError as exc:
        raise UsageError(str(exc)) from None


def _format_value(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def cmd_scenes(args) -> int:
    """``vibrolib scenes``: every scene with its parameters, defaults and units."""
    from .scenes import registry
    out = []
    for scene in registry().values():
        out.append(f"{scene.name}: {scene.summary}")
        if scene.choice:
            out.append(f"  {scene.choice} = " + " | ".join(scene.classes)
                       + f"   (default {scene.default})")
        for name, option in scene.build_options.items():
            default = next(cls._declarations[name].default for cls in scene.classes.values()
                           if name in cls.build_options)
            out.append(f"  {name} = {_format_value(default)} [{option.unit}]   "
                       f"{option.description}")
        for choice, cls in scene.classes.items():
            if scene.choice:
                out.append(f"  {scene.choice}={choice}:")
            system = cls(scene.name.replace("-", "_"))
            for name, decl in cls.declared_parameters().items():
                out.append(f"    {name:6s} = {_format_value(system.value(name)):>10s} "
                           f"[{decl.unit}]  {decl.description}"
                           + system.parameter_note(name))
        out.append("")
    out.append("Set any of them with: vibrolib simulate SCENE --set NAME=VALUE")
    print("\n".join(out))
    return EXIT_OK


def parse_pairs(pairs, option="--set") -> dict:
    """``NAME=VALUE`` texts -> ``{name: text}``."""
    raw = {}
    for pair in pairs or []:
        if "=" not in pair:
            raise UsageError(f"{option} {pair!r}: expected NAME=VALUE, e.g. {option} k3=2e6")
        name, value = pair.split("=", 1)
        raw[name.strip()] = value.strip()
    return raw


def parse_settings(scene, pairs) -> tuple[str, dict, dict]:
    """``--set NAME=VALUE`` pairs -> (choice, build options, parameter values).

    Raises :class:`UsageError` naming the parameter and listing the valid ones.
    """
    try:
        return scene.resolve(parse_pairs(pairs))
    except ParameterError as exc:
        raise UsageError(str(exc)) from None


def check_tolerances(args):
    for name, value in (("--rtol", args.rtol), ("--atol", args.atol)):
        if not (math.isfinite(value) and value > 0):
            raise UsageError(f"invalid value for {name}: {value:g}; valid: a positive number")
    if not args.rtol <= 0.1:
        raise UsageError(f"invalid value for --rtol: {args.rtol:g}; valid: 1e-14 .. 0.1")
    if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
        raise UsageError(f"invalid value for --t-end: {args.t_end:g}; valid: > 0 [s]")
    if args.max_steps is not None and args.max_steps < 1:
        raise UsageError(f"invalid value for --max-steps: {args.max_steps}; valid: >= 1")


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
    from .scenes import metrics, model_for, report as make_report, run
    from .scenes.common import parameter_values
    scene = _scene(args.scene)
    choice, options, params = parse_settings(scene, args.set)
    if args.out:
        check_output_file(args.out)
    check_tolerances(args)
    # assembled with the defaults, the values passed at run time: exactly what a
    # sweep does, so that its rows equal separate runs
    try:
        model = model_for(scene.scene_class(choice), options)
    except ParameterError as exc:
        raise UsageError(f"invalid parameters: {exc}") from None
    system = model.system
    t_end = args.t_end if args.t_end is not None else \
        system.default_t_end(parameter_values(system, params))
    window = _window(args.window, t_end)
    if args.estimate_error:
        from .work_precision import error_reference
        try:
            error_reference(model, args.solver, args.rtol)     # refused before any run
        except ParameterError as exc:
            raise UsageError(f"--estimate-error: {exc}") from None
    bar = ProgressBar(f"{scene.name}", enabled=not args.quiet)
    try:
        # SUNDIALS prints its warnings on the C stdout: keep stdout for our report
        with c_stdout_to("stderr"):
            result = run(model, t_end, params=params, rtol=args.rtol, atol=args.atol,
                         solver=args.solver, progress=bar.simulation, on_failure="return",
                         max_steps=args.max_steps)
    except ParameterError as exc:
        raise UsageError(str(exc)) from None
    finally:
        SIGNALS.hold()          # a second Ctrl-C or a SIGTERM must not lose the outputs
        bar.close()
    report = make_report(scene, choice, model, params, result, t_end, window,
                         solver=args.solver, rtol=args.rtol, atol=args.atol)
    if args.estimate_error and result.status != "interrupted":
        from .work_precision import estimate_errors
        SIGNALS.arm()           # the reference run can be interrupted like the run
        try:
            with c_stdout_to("stderr"):
                report["errors"] = estimate_errors(model, result, t_end, params=params,
                                                   solver=args.solver, rtol=args.rtol,
                                                   atol=args.atol, window=window)
        except KeyboardInterrupt:
            report["errors"] = {"error": "interrupted"}
        finally:
            SIGNALS.hold()
    if args.out:
        result.to_csv(args.out, metrics.output_names(model))
    if args.json:
        print(json.dumps(_clean(report), allow_nan=False))
    else:
        print(_human(report))
    sys.stdout.flush()
    if result.status == "interrupted":
        reached = report["t_reached"]
        print("vibrolib: interrupted" + (f" at t = {reached:.6g} s" if reached is not None else "")
              + (f"; partial output written to {args.out}" if args.out else ""),
              file=sys.stderr)
        return SIGNALS.exit_status()
    if not result.success:
        print(f"vibrolib: the simulation failed: {result.message}", file=sys.stderr)
        if args.out:
            print(f"vibrolib: partial output written to {args.out}", file=sys.stderr)
        return EXIT_FAILED
    if SIGNALS.received is not None:        # arrived while the outputs were written
        print("vibrolib: interrupted (the run had finished; output complete)", file=sys.stderr)
        return SIGNALS.exit_status()
    return EXIT_OK


def _human(report) -> str:
    lines = [f"scene {report['scene']}  t_end = {report['t_end']:g} s  "
             f"({report['solver']['name']} rtol = {report['solver']['rtol']:g}, atol = "
             f"{report['solver']['atol']:g})"]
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
    if "errors" in report:
        lines.extend(_human_errors(report["errors"]))
    for text in report.get("warnings", ()):
        lines.append(f"WARNING: {text}")
    if "error" in report:
        lines.append(f"FAILED:  {report['error']}")
    return "\n".join(lines)


def _human_errors(errors) -> list:
    """The ``errors`` of ``--estimate-error`` as text lines."""
    def fmt(value):
        return "-" if value is None else format(value, ".2g")
    head = (f"errors:  against {errors['reference']} ({errors['reference_solver']} at rtol "
            f"{errors['reference_rtol']:g}); absolute, in each number's unit")
    if "error" in errors:
        return [head + f": not estimated, {errors['error']}"]
    lines = [head]
    lines.append("  final:      " + "  ".join(f"{k}={fmt(v)}" for k, v in errors["final"].items()))
    lines.append("  trajectory: " + "  ".join(f"{k}={fmt(v)}"
                                            for k, v in errors["trajectory"].items())
                 + "  (largest over the output instants)")
    lines.append("  metrics:    " + "  ".join(f"{k}={fmt(v)}"
                                            for k, v in errors["metrics"].items()))
    if "sampling" in errors:
        lines.append("  sampling:   " + "  ".join(f"{k}={fmt(v)}"
                                                for k, v in errors["sampling"].items())
                     + f"  (each metric from the output instants against "
                       f"{errors['sampling_refine']}x finer ones)")
    lines.append("  events:     " + (f"instants within {fmt(errors['events_s'])} s"
                                     if errors["events_match"] else
                                     "the sequence of events differs from the reference's"))
    if "note" in errors:
        lines.append(f"  note: {errors['note']}")
    return lines


def cmd_sweep(args) -> int:
    """``vibrolib sweep SCENE --grid NAME=v1,v2 ...``: a parameter study, one row per case."""
    from .sweep import SweepInterrupted, sweep, table_cases
    scene = _scene(args.scene)
    if args.out:
        check_output_file(args.out)
    check_tolerances(args)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"invalid value for --workers: {args.workers}; valid: >= 1")
    grid = {}
    for pair in args.grid:
        if "=" not in pair or not pair.split("=", 1)[1].strip():
            raise UsageError(f"--grid {pair!r}: expected NAME=V1,V2,..., e.g. --grid "
                             "k3=1e6,2e6,5e6")
        name, values = pair.split("=", 1)
        if name.strip() in grid:
            raise UsageError(f"--grid {name.strip()} given twice; list all its values in one "
                             "--grid")
        grid[name.strip()] = [v.strip() for v in values.split(",")]
    fixed = parse_pairs(args.set)
    try:
        rows = table_cases(args.table) if args.table else [{}]
        from .sweep import grid_cases
        combos = grid_cases(grid) if grid else [{}]
        cases = [{**row, **combo} for row in rows for combo in combos]
        window = _window(args.window, args.t_end or math.inf)
        with c_stdout_to("stderr"):
            table = sweep(scene.name, cases, fixed=fixed, workers=args.workers,
                          executor=args.scheduler, t_end=args.t_end, window=window,
                          rtol=args.rtol, atol=args.atol, solver=args.solver,
                          max_steps=args.max_steps, out=args.out, progress=not args.quiet)
    except ParameterError as exc:
        raise UsageError(str(exc)) from None
    except SweepInterrupted as exc:
        where = f", written to {args.out}; run the same command again to compute the rest" \
            if args.out else ""
        print(f"vibrolib: sweep interrupted: {len(exc.rows)} of {len(exc.rows) + exc.remaining}"
              f" cases finished{where}", file=sys.stderr)
        return SIGNALS.exit_status()
    failed = int((table["status"] != "ok").sum())
    if args.out is None:
        table.to_csv(sys.stdout, index=False, float_format=None)
    if not args.quiet or failed:
        print(f"vibrolib: {len(table)} cases, {len(table) - failed} ok, {failed} failed"
              + (f"; rows in {args.out}" if args.out else ""), file=sys.stderr)
    return EXIT_FAILED if failed else EXIT_OK


def cmd_figures(args) -> int:
    """``vibrolib figures``: render the paper's figures 3 to 15 as PNG files."""
    from .figures import render_all
    if args.jobs is not None and args.jobs < 1:
        raise UsageError(f"invalid value for --workers: {args.jobs}; valid: >= 1")
    check_output_dir(args.out)
    written = render_all(args.out, quick=args.quick, jobs=args.jobs, quiet=args.quiet,
                         only=args.only, scheduler=args.scheduler)
    if not args.quiet:
        from .figures import FIGURES
        for path in written:
            # each file with the solver and tolerances that made it
            number = int(os.path.basename(path)[3:5])
            print(f"{path}  ({FIGURES[number].accuracy()})")
    return EXIT_OK


# ----------------------------------------------------------------------------- main
def _run_options(p, runs: str):
    """Tolerances, metrics window and integrator: the same for simulate and sweep."""
    p.add_argument("--rtol", type=float, default=1e-8, help="relative tolerance (1e-8)")
    p.add_argument("--atol", type=float, default=1e-10, help="absolute tolerance (1e-10)")
    p.add_argument("--window", default=None, metavar="T1:T2",
                   help=f"metrics window [s] (default: the second half of {runs})")
    p.add_argument("--solver", default="ida", metavar="NAME",
                   help="integrator: ida, or exact for networks whose every mode is linear")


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
    _run_options(p, "the run")
    p.add_argument("--max-steps", type=int, default=None, metavar="N",
                   help="stop (as a failed run, output kept) after N solver steps")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument("--estimate-error", action="store_true",
                   help="also run a reference (the exact solver where it applies, else "
                        "rtol/100) and report each number's difference to it ('errors')")
    p.add_argument("--out", default=None, metavar="FILE", help="write the time series as CSV")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("sweep", help="a parameter study: one run per case, one row each")
    p.add_argument("scene", help="a scene of 'vibrolib scenes'")
    p.add_argument("--grid", action="append", default=[], metavar="NAME=V1,V2,...",
                   help="values of one parameter (repeatable: every combination)")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="a value common to every case (repeatable)")
    p.add_argument("--table", default=None, metavar="FILE.csv",
                   help="cases as CSV rows, one column per parameter (and t_end)")
    p.add_argument("--t-end", type=float, default=None, metavar="S",
                   help="end time [s] of every run (default: the scene's)")
    _run_options(p, "each run")
    p.add_argument("--max-steps", type=int, default=None, metavar="N",
                   help="step budget of each run (a case over it fails, its row kept)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="local worker processes (default: up to 2; 1: this process)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run on a Dask cluster, e.g. tcp://10.0.0.1:8786 (pip install "
                        "'vibrolib[dask]')")
    p.add_argument("--out", default=None, metavar="FILE.csv",
                   help="results CSV, written as cases finish; an existing one is resumed "
                        "(FILE.parquet: Parquet, needs pyarrow)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_sweep)

    from .work_precision import add_parser as add_work_precision
    add_work_precision(sub)

    p = sub.add_parser("figures", help="render the paper's figures 3-15 as PNG files")
    p.add_argument("--out", default="figures", metavar="DIR", help="output directory")
    p.add_argument("--quick", action="store_true",
                   help="coarse sweeps and grids: all figures in under 2 minutes")
    p.add_argument("--workers", "--jobs", dest="jobs", type=int, default=None, metavar="N",
                   help="worker processes (default: up to 2)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run the parameter studies (Figs. 10, 11, 13) on a Dask cluster")
    p.add_argument("--only", default=None, metavar="LIST",
                   help="comma-separated figure numbers, e.g. 3,4,12")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no file list")
    p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                   help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_figures)
    return parser


def _import_numerics():
    """Import what every command needs: the scenes, and through them sympy, scipy, IDA."""
    from . import scenes  # noqa: F401


def main(argv=None) -> int:
    """Run one command; returns the exit status (0 ok, 1 failed run, 2 usage, 130 Ctrl-C)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_USAGE
    debug = args.debug or _debug_from_env()
    SIGNALS.install()
    try:
        # a signal while the numerical libraries load is only recorded (interrupting
        # an import leaves half-initialised modules and numpy turns it into an
        # ImportError); it ends the command right after
        _import_numerics()
        SIGNALS.arm()
        code = args.func(args)
        sys.stdout.flush()          # a closed pipe shows here, not at the interpreter's exit
        return code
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
        # while importing or assembling (a run itself returns its partial result)
        if debug:
            raise
        print("vibrolib: interrupted", file=sys.stderr)
        return SIGNALS.exit_status()
    except BrokenPipeError:
        # the reader closed stdout (``| head -c 5``): stop quietly, and keep Python's
        # final flush of stdout from failing again at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_PIPE
    finally:
        SIGNALS.restore()


if __name__ == "__main__":
    sys.exit(main())
