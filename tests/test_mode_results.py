"""Modes as results: result["friction.mode"] is the mode of a hybrid component as
integer codes over result.t, result.mode_codes("friction") maps them to the names in
the order of the component's modes(); on the stick-slip oscillator of
test_friction.py (drive -> spring -> block on Coulomb friction) the codes switch
exactly at the logged events, the block is stuck until Fs / (k v) and slips forward
only."""

import numpy as np
import pytest

import vibrolib as vl

M, K, V, FS, FK = 1.0, 100.0, 0.1, 2.0, 1.0


@pytest.fixture(scope="module")
def res():
    drive, spring = vl.ConstantVelocityDrive("drive", v=V), vl.Spring("spring", k=K)
    block, ground = vl.Mass("block", m=M), vl.Fixed("ground")
    friction = vl.DryFriction("friction", Fs=FS, Fk=FK, law="coulomb")
    model = vl.assemble(vl.System(
        "stick_slip", components=[drive, spring, block, friction, ground],
        connections=[vl.connect(drive.flange, spring.flange_b),
                     vl.connect(spring.flange_a, block.flange_b),
                     vl.connect(block.flange_a, friction.flange_a),
                     vl.connect(friction.flange_b, ground.flange)]))
    return vl.simulate(model, 1.0, rtol=1e-10, atol=1e-12)


def test_mode_codes_follow_the_modes_dict(res):
    assert res.mode_codes("friction") == {0: "stuck", 1: "slip_pos", 2: "slip_neg"}


def test_mode_trajectory_switches_at_the_events(res):
    mode = res["friction.mode"]
    codes = {v: k for k, v in res.mode_codes("friction").items()}
    assert mode.shape == res.t.shape and mode.dtype.kind == "i"
    assert set(np.unique(mode)) == {codes["stuck"], codes["slip_pos"]}
    t_break = FS / (K * V)
    assert np.all(mode[res.t < t_break] == codes["stuck"])
    # every switch of the code is an event, with the mode before and after it
    changes = np.flatnonzero(np.diff(mode) != 0)
    guard_events = [e for e in res.events if e.component == "friction"]
    assert len(changes) == len(guard_events) >= 3
    for i, e in zip(changes, guard_events):
        assert res.t[i] == res.t[i + 1] == e.t
        assert res.mode_codes("friction")[int(mode[i])] == e.mode_before
        assert res.mode_codes("friction")[int(mode[i + 1])] == e.mode_after
    assert guard_events[0].t == pytest.approx(t_break, rel=1e-9)


def test_slip_only_while_the_code_says_so(res):
    mode, v = res["friction.mode"], res["block.v"]
    stuck = mode == 0
    assert np.abs(v[stuck]).max() <= 1e-9
    assert v[~stuck].min() >= -1e-9


def test_unknown_hybrid_component(res):
    with pytest.raises(KeyError, match=r"'spring' is not a hybrid component of this model; "
                                       r"its hybrid components are: friction"):
        res.mode_codes("spring")
    with pytest.raises(KeyError, match=r"no variable named 'spring.mode'"):
        res["spring.mode"]


def test_variables_read_over_many_segments_are_each_segments_own():
    """A result evaluates a variable once per mode and parameter set over all the
    segments of that mode (a sweep run has thousands of segments, few modes); every
    instant must get its own segment's value, in order: equal, bit for bit, to
    evaluating each segment alone, for every variable and a derived expression."""
    import numpy as np
    from vibrolib.scenes import penetration, run
    # pulses: the edges change an input, so one mode holds segments of two parameter
    # vectors (grouped apart)
    pulses = run(penetration("pulse"), 0.5)
    sets = {}
    for seg in pulses.segments:
        sets.setdefault(seg.mode.key, set()).add(seg.p.tobytes())
    assert max(len(v) for v in sets.values()) >= 2
    res = run(penetration("impulse"), 0.5, solver="exact", max_step=0.0,
              t_eval=np.linspace(0.0, 0.5, 1001))
    modes = {seg.mode.key for seg in res.segments}
    assert len(res.segments) >= 15 and len(modes) >= 2
    for run_ in (res, pulses):
        for name in run_.names():
            sym = run_._symbol(name)
            parts = [seg.mode.evaluator([sym])(*seg.arrays(), seg.p)[0]
                     for seg in run_.segments if seg.t]
            assert np.array_equal(run_[name], np.concatenate(parts)), name
    expr = res._symbol("bit.v") ** 2 * res._symbol("m1") / 2
    parts = [seg.mode.expression_evaluator([expr])(*seg.arrays(), seg.p)[0]
             for seg in res.segments if seg.t]
    assert np.array_equal(res.evaluate(expr), np.concatenate(parts))
    assert res["m1"].shape == res.t.shape and np.all(res["m1"] == 10.0)
