"""``vibrolib simulate ... --estimate-error``: each reported number's error.

The estimated error of an IDA run of scene A (against the exact solver) is
compared with its true error against the independent closed form of
references/scene_a.py (:class:`SceneAExact`, no vibrolib inside); a run of
the exact solver reports its dependence on the tolerances (zero to rounding);
scene B (a non-linear friction law, refused by the exact solver) is compared
with IDA at rtol / 100.  Short runs (0.15-0.3 s): seconds each.
"""

import json
import math

import pytest

from vibrolib.cli import main

from references.scene_a import SceneAExact, impulse_train

T_END = 0.3


def run_json(capfd, *argv):
    code = main(list(argv) + ["--json", "--quiet"])
    out, err = capfd.readouterr()
    return code, (json.loads(out) if out.strip() else None), err


def _keys_complete(report):
    errors = report["errors"]
    metrics = set(report["metrics"]) - {"window"}
    assert set(errors["metrics"]) == metrics        # every reported metric carries its error
    assert set(errors["final"]) == set(report["final"])
    assert set(errors["trajectory"]) == set(report["final"])
    return errors


def test_ida_on_scene_a_against_the_exact_solver_and_the_closed_form(capfd):
    rtol = 1e-6
    code, report, _ = run_json(capfd, "simulate", "penetration", "--t-end", str(T_END),
                               "--rtol", str(rtol), "--estimate-error")
    assert code == 0
    errors = _keys_complete(report)
    assert errors["reference"] == "exact" and errors["reference_solver"] == "exact"
    assert "note" not in errors
    x3 = report["final"]["x3"]
    est = errors["final"]["x3"]
    assert 0 < est < 1e3 * rtol * abs(x3)
    # the true error, against the closed form (m1 10 kg, k3 5 MN/m, D 100 kN, zeta 0.5,
    # 600 N s at 10 Hz: the scene's defaults)
    ref = SceneAExact(10.0, 5e6, 1e5, 2 * 0.5 * math.sqrt(5e6 * 10.0)).run(
        T_END, impulses=impulse_train(600.0, 10.0, T_END))
    true_x3 = abs(x3 - ref.final["x"])
    true_x4 = abs(report["final"]["x4"] - ref.final["x4"])
    assert est == pytest.approx(true_x3, rel=1e-3, abs=1e-13)
    assert errors["final"]["x4"] == pytest.approx(true_x4, rel=1e-3, abs=1e-13)
    # the same event sequence as the reference, the instants within 1e3 rtol of the period
    assert errors["events_match"] and 0 < errors["events_s"] < 1e3 * rtol * 0.1
    assert errors["metrics"]["p_over_d"] == 0               # a parameter, no solver error
    assert errors["metrics"]["slip_episodes"] == 0


def test_exact_solver_reports_its_dependence_on_the_tolerances(capfd):
    code, report, _ = run_json(capfd, "simulate", "penetration", "--t-end", str(T_END),
                               "--rtol", "1e-6", "--solver", "exact", "--estimate-error")
    assert code == 0
    errors = _keys_complete(report)
    # exact against exact would be 0 by construction: the reference is the exact solver
    # with its guard bands 100 times tighter, and the JSON says what that measures
    assert errors["reference"] == "rtol=1e-08" and errors["reference_solver"] == "exact"
    assert "guard bands" in errors["note"] and "not its rounding error" in errors["note"]
    x3 = report["final"]["x3"]
    assert errors["final"]["x3"] <= 1e-12 * abs(x3)
    assert errors["trajectory"]["x4"] <= 1e-12 * abs(report["final"]["x4"])
    assert errors["events_match"] and errors["events_s"] <= 1e-12


def test_non_linear_scene_against_rtol_over_100(capfd):
    rtol = 1e-6
    code, report, _ = run_json(capfd, "simulate", "self-excited", "--set", "variant=rigid",
                               "--t-end", "0.15", "--rtol", str(rtol), "--estimate-error")
    assert code == 0
    errors = _keys_complete(report)
    assert errors["reference"] == "rtol=1e-08" and errors["reference_solver"] == "ida"
    assert errors["reference_rtol"] == pytest.approx(rtol / 100)
    # a real difference, of the order the tolerance allows (striker travel ~ 4 mm)
    s = abs(report["final"]["striker.s"])
    assert 0 < errors["final"]["striker.s"] < 1e3 * rtol * s
    assert errors["metrics"]["impacts"] == 0 and errors["events_match"]
    assert errors["metrics"]["rop"] is None            # rigid anvil: no medium, no ROP


def test_text_output_shows_the_errors(capsys):
    code = main(["simulate", "penetration", "--t-end", "0.2", "--rtol", "1e-6",
                 "--estimate-error", "--quiet"])
    out = capsys.readouterr().out
    assert code == 0
    assert "errors:  against exact (exact at rtol 1e-08)" in out
    for part in ("final:      x3=", "trajectory: x3=", "metrics:    rop=", "sampling:   rop=",
                 "events:     instants"):
        assert part in out, part


def test_no_reference_tighter_than_1e_14(capfd):
    code, report, err = run_json(capfd, "simulate", "self-excited", "--set", "variant=rigid",
                                 "--t-end", "0.05", "--rtol", "1e-13", "--estimate-error")
    assert code == 2 and report is None                   # refused before any run
    assert "--estimate-error" in err and "rtol / 100 = 1e-15" in err and \
        "valid: rtol >= 1e-12" in err
    # scene A needs no tighter run: the exact solver is its reference at any rtol
    code, report, _ = run_json(capfd, "simulate", "penetration", "--t-end", "0.05",
                               "--rtol", "1e-13", "--estimate-error")
    assert code == 0 and report["errors"]["reference"] == "exact"


def test_the_exact_solver_refuses_scene_b_by_name(capfd):
    code, report, err = run_json(capfd, "simulate", "self-excited", "--set", "variant=rigid",
                                 "--t-end", "0.05", "--solver", "exact", "--estimate-error")
    assert code == 2 and report is None
    # the drive's ramp is linear forcing now; the falling friction law is not
    assert "DryFriction 'friction': mode 'slip_pos'" in err and "use solver='ida'" in err


def test_sampling_error_of_a_peak_against_the_closed_form():
    """A peak between two output instants is read from the cubic through the values
    and rates at both (vibrolib/scenes/hermite.py); ``sampling`` says how far that
    still is, the reference read at the run's instants against four times finer
    ones.  Scene A without slip (D out of reach), 277 output instants over 0.3 s
    (9.5 per period of the bit on the medium): the medium's peak force k3 x3
    (194.0 kN at 0.20196 s, the closed form's crest) falls between two of them.
    The stored points alone gave 191.9 kN (1.1 % off, a sampling estimate of
    1.9 kN); the cubics give it within 1e-4 (measured 7.7e-5: 15 N, the cubic's
    h^4 error on so coarse a grid), and the estimate equals that true error to
    2 % (its 4x finer cubics are 256 times closer), both closed-form checks with
    no vibrolib in the closed form.  The solver's error (the reference at the
    same instants) stays of another, smaller size."""
    import numpy as np
    from vibrolib.scenes import metrics, penetration, run
    from vibrolib.work_precision import estimate_errors, refined
    params = dict(D=1e12)
    t_end = 0.3
    grid = np.linspace(0.0, t_end, 277)
    model = penetration("impulse")
    res = run(model, t_end, params=params, rtol=1e-8, t_eval=grid)
    errors = estimate_errors(model, res, t_end, params=params, rtol=1e-8)
    ref = SceneAExact(10.0, 5e6, 1e12, 2 * 0.5 * math.sqrt(5e6 * 10.0)).run(
        t_end, impulses=impulse_train(600.0, 10.0, t_end))

    def x3(times):
        return ref.evaluate(times)[0]
    # the closed form's crest in the window (the second half), to 1e-10
    times = np.linspace(t_end / 2, t_end, 300001)
    i = int(np.argmax(x3(times)))
    crest = 5e6 * float(x3(np.linspace(times[i - 1], times[i + 1], 100001)).max())

    def sampled(times):
        return 5e6 * float(np.max(x3(times[times >= t_end / 2])))
    old_sampling = sampled(refined(grid)) - sampled(grid)
    assert crest - sampled(grid) > 1e-2 * crest               # the grid misses the crest
    got = metrics.peak(res, "medium.spring.F")
    assert got == pytest.approx(crest, rel=1e-4)
    assert errors["sampling"]["peak_medium_force"] == pytest.approx(crest - got, rel=2e-2)
    assert errors["sampling"]["peak_medium_force"] < 1e-2 * old_sampling
    assert errors["metrics"]["peak_medium_force"] < 1e-2 * errors["sampling"][
        "peak_medium_force"]
    assert errors["sampling"]["slip_episodes"] == 0 and errors["sampling_refine"] == 4


def test_sampling_error_of_scene_b_below_the_solvers():
    """Scene B coupled, 0.6 s at rtol 1e-8 on the solver's own steps: the contact
    force's peak and mean, read from the Hermite cubics, move by less between the
    run's instants and four times finer ones than a tenth of the solver's error
    (measured: peak 1.8e-6 N against 5.4e-5 N, mean 2.5e-9 N against 1.0e-7 N;
    over 1 s with the stored points alone the sampling was 4.8e-3 N against
    6.4e-5 N and 1.2e-4 N against 1.9e-7 N, 75 and 600 times the solver's)."""
    from vibrolib.scenes import run, self_excited
    from vibrolib.work_precision import estimate_errors
    model = self_excited("coupled")
    res = run(model, 0.6, rtol=1e-8)
    errors = estimate_errors(model, res, 0.6, rtol=1e-8)
    for key in ("peak_contact_force", "mean_contact_force", "p_over_d"):
        assert 0 < errors["sampling"][key] < 0.1 * errors["metrics"][key], key
