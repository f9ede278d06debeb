"""Fuzz tests with hypothesis (issue 5, item 4).

1. Random networks -- chains, trees and arbitrary graphs of Mass, Spring,
   Dashpot, SpringDamper, Fixed, Force, Sine, ConstantVelocityDrive, Lever,
   Plug, KelvinVoigtContact and DryFriction (and ImpulseTrain, PulseTrain, with
   periods that put some of their instants on t_end), with random connections (including
   invalid ones: a flange connected to itself or twice, a component or a number
   in place of a flange, a component missing from the network, two components
   of one name) and random parameter values within and beyond the valid ranges
   (negative, zero, NaN, infinite, huge, tiny), at construction and as run-time
   ``params`` -- are built, assembled and simulated briefly under budgets
   (``max_steps=MAX_STEPS``, ``on_failure="return"``).  Every example must end
   in a :class:`~vibrolib.Result` or a :class:`~vibrolib.VibrolibError`, never
   another exception type.  No wall-clock budget or assertion: on a loaded
   machine it would fail (or change the outcome) for reasons outside vibrolib;
   the step budget is what bounds a run.
2. Random passive networks -- masses, springs, dashpots, spring-dampers,
   levers and fixed supports, no sources, random initial positions and
   velocities -- must satisfy the energy balance
   ``E(0) - E(t) = integral of sum c v_rel^2`` at every output time, within
   ``ENERGY_TOL`` of the energy scale.

The hypothesis profile is fixed for CI: ``derandomize=True`` (the same
examples on every run), no example database, ``deadline=None`` (no wall time
is asserted), and no shrinking phase: a failing example is reported
at once, as a runnable script (see :func:`spec_script`), instead of spending
minutes shrinking it.  Examples per test: 80 (networks), 40 (energy); the file
takes about 20-30 s.  Earlier finds are kept as plain regression tests at the end.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st
from scipy.integrate import cumulative_simpson

import vibrolib as vl

# random networks leave law parameters at their defaults on purpose
pytestmark = pytest.mark.filterwarnings("ignore::vibrolib.DefaultParameterWarning")

MAX_STEPS = 3000      # step budget of every fuzz run
ENERGY_TOL = 1e-6     # energy balance, relative to max(E(0), dissipated energy);
#                       measured: < 4e-8 on the CI examples, < 5e-7 on 200 random ones

CI = settings(max_examples=60, derandomize=True, database=None, deadline=None,
              phases=[Phase.explicit, Phase.generate],
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])

# ============================================================================ value strategies
WEIRD = [0.0, -1.0, -1e-300, 1e-300, 1e300, -1e300, math.nan, math.inf, -math.inf, 1e12,
         -1e12]


def log_uniform(lo, hi):
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda x: float(10.0 ** x))


def value(valid, weird_chance=12):
    """Mostly a valid value, one time in ``weird_chance`` one of WEIRD.

    (Hypothesis favours small integers, so the valid branch is the one at 0.)"""
    return st.integers(0, weird_chance - 1).flatmap(
        lambda i: st.sampled_from(WEIRD) if i == weird_chance - 1 else valid)


def signed(lo, hi):
    return st.tuples(st.booleans(), log_uniform(lo, hi)).map(lambda p: -p[1] if p[0] else p[1])


POSITIVE_OR_ZERO = lambda lo, hi: st.one_of(st.just(0.0), log_uniform(lo, hi))  # noqa: E731

# kind -> (flanges, {parameter: valid strategy}, {option: choices})
KINDS = {
    "Mass": (("flange_a", "flange_b"), {"m": log_uniform(1e-2, 1e2)}, {}),
    "Spring": (("flange_a", "flange_b"), {"k": log_uniform(1.0, 1e6),
                                          "s_rel0": st.floats(-0.1, 0.1)}, {}),
    "Dashpot": (("flange_a", "flange_b"), {"c": POSITIVE_OR_ZERO(1e-2, 1e3)}, {}),
    "SpringDamper": (("flange_a", "flange_b"), {"k": log_uniform(1.0, 1e6),
                                                "c": POSITIVE_OR_ZERO(1e-2, 1e3)}, {}),
    "Plug": (("flange_a", "flange_b"), {"D": log_uniform(0.1, 1e4)},
             {"two_sided": (False, True)}),
    "KelvinVoigtContact": (("flange_a", "flange_b"),
                           {"k": log_uniform(1e2, 1e7), "c": POSITIVE_OR_ZERO(1e-1, 1e3),
                            "g": POSITIVE_OR_ZERO(1e-4, 1e-2)},
                           {"law": ("elastogap", "max", "linear", "quadratic")}),
    "DryFriction": (("flange_a", "flange_b"),
                    {"Fs": log_uniform(0.1, 100.0), "Fk": log_uniform(0.01, 1.0),
                     "v_s": log_uniform(1e-3, 1.0)},
                    {"law": ("exponential", "coulomb")}),
    "Lever": (("flange_a", "flange_b", "support_a", "support_b"),
              {"lam": signed(0.1, 10.0)}, {}),
    "Fixed": (("flange",), {"s0": st.floats(-1.0, 1.0)}, {}),
    "Force": (("flange",), {"F": st.floats(-100.0, 100.0)}, {}),
    "Sine": (("flange",), {"F0": st.floats(-100.0, 100.0), "f": st.floats(0.0, 100.0),
                           "phase": st.floats(-3.0, 3.0)}, {}),
    "ConstantVelocityDrive": (("flange",), {"v": st.floats(-1.0, 1.0),
                                            "s0": st.floats(-0.1, 0.1)}, {}),
    # time events; periods that make some instants fall on t_end (up to rounding)
    "ImpulseTrain": (("flange",), {"I": st.floats(-10.0, 10.0),
                                   "T": st.sampled_from([0.01, 0.007, 0.02, 0.05])}, {}),
    "PulseTrain": (("flange",), {"F0": st.floats(-100.0, 100.0),
                                 "tau": st.sampled_from([0.001, 0.003]),
                                 "T": st.sampled_from([0.01, 0.007, 0.02])}, {}),
}
TWO_FLANGED = ["Mass", "Spring", "Dashpot", "SpringDamper", "Plug", "KelvinVoigtContact",
               "DryFriction"]
ONE_FLANGED = ["Fixed", "Force", "Sine", "ConstantVelocityDrive", "ImpulseTrain",
               "PulseTrain"]
MUTATIONS = ["self", "twice", "component", "number", "outsider", "duplicate_name"]


@st.composite
def component_spec(draw, kind, name):
    flanges, params, options = KINDS[kind]
    spec = {"kind": kind, "name": name, "params": {}, "options": {}, "nodes": {}}
    for pname, valid in params.items():
        if draw(st.integers(0, 2)):            # else keep the default
            spec["params"][pname] = draw(value(valid))
    for oname, choices in options.items():
        if draw(st.booleans()):
            # the last choice of "law" is invalid; rarely drawn
            spec["options"][oname] = draw(st.sampled_from(choices[:-1]) if oname == "law"
                                          and draw(st.integers(0, 9)) < 9 else
                                          st.sampled_from(choices))
    return spec


@st.composite
def random_graph(draw):
    """Components with each flange on a random node (or left free): any topology."""
    n_nodes = draw(st.integers(1, 5))
    n_comp = draw(st.integers(1, 7))
    comps = []
    for i in range(n_comp):
        kind = draw(st.sampled_from(sorted(KINDS)))
        spec = draw(component_spec(kind, f"c{i}"))
        for fl in KINDS[kind][0]:
            if draw(st.integers(0, 5)) < 5:
                spec["nodes"][fl] = draw(st.integers(0, n_nodes - 1))
        comps.append(spec)
    return comps


@st.composite
def chain_or_tree(draw):
    """A chain of masses joined by two-flange elements, anchored at one or both ends by
    a support or a drive, with branches (an element to a support, or a source) hung on
    random masses: mostly well-posed networks, so that the runs get exercised."""
    n_mass = draw(st.integers(1, 4))
    comps, node = [], 0
    anchor = draw(st.sampled_from(["Fixed", "Fixed", "ConstantVelocityDrive", None]))
    if anchor:
        spec = draw(component_spec(anchor, "anchor"))
        spec["nodes"]["flange"] = 0
        comps.append(spec)
    mass_nodes = []
    for i in range(n_mass):
        if i or anchor:
            kind = draw(st.sampled_from(TWO_FLANGED[1:] + ["Lever"]))
            el = draw(component_spec(kind, f"e{i}"))
            el["nodes"].update(flange_a=node, flange_b=node + 1)
            if kind == "Lever":
                el["nodes"].update(support_a=-1, support_b=-1)   # -1: the ground node
            comps.append(el)
            node += 1
        mass = draw(component_spec("Mass", f"m{i}"))
        mass["nodes"]["flange_a"] = node
        comps.append(mass)
        mass_nodes.append(node)
    if draw(st.booleans()):                    # the other end to ground through an element
        kind = draw(st.sampled_from(TWO_FLANGED[1:]))
        el = draw(component_spec(kind, "end"))
        el["nodes"].update(flange_a=node, flange_b=-1)
        comps.append(el)
    for j in range(draw(st.integers(0, 3))):   # branches
        at = draw(st.sampled_from(mass_nodes))
        if draw(st.booleans()):
            src = draw(component_spec(draw(st.sampled_from(ONE_FLANGED[1:])), f"src{j}"))
            src["nodes"]["flange"] = at
        else:
            src = draw(component_spec(draw(st.sampled_from(TWO_FLANGED[1:])), f"br{j}"))
            src["nodes"].update(flange_a=at, flange_b=-1)
        comps.append(src)
    if any(-1 in c["nodes"].values() for c in comps):
        ground = draw(component_spec("Fixed", "ground"))
        ground["nodes"]["flange"] = -1
        comps.append(ground)
    return comps


@st.composite
def fuzz_case(draw, topology):
    comps = draw(topology)
    mutations = []
    if draw(st.integers(0, 4)) == 4:
        for _ in range(draw(st.integers(1, 2))):
            mutations.append((draw(st.sampled_from(MUTATIONS)),
                              draw(st.integers(0, len(comps) - 1))))
    names = [f"{c['name']}.{p}" for c in comps for p in KINDS[c["kind"]][1]]
    params = {}
    if draw(st.booleans()):
        for name in draw(st.lists(st.sampled_from(names), max_size=3, unique=True)):
            kind = next(c["kind"] for c in comps if name.startswith(c["name"] + "."))
            params[name] = draw(value(KINDS[kind][1][name.split(".", 1)[1]], weird_chance=4))
    init = {}
    masses = [c["name"] for c in comps if c["kind"] == "Mass"]
    for m in masses:
        if draw(st.booleans()):
            init[f"{m}.v"] = draw(value(st.floats(-5.0, 5.0), weird_chance=15))
        if draw(st.integers(0, 3)) == 3:
            init[f"{m}.s"] = draw(st.floats(-0.01, 0.01))
    t_end = draw(st.sampled_from([0.01, 0.05, 0.2, 1e-3, 0.07, 0.1]))
    return {"components": comps, "mutations": mutations, "params": params, "init": init,
            "t_end": t_end}


# ============================================================================ interpreting a case
def build_case(case):
    """Build the System of a fuzz case (raising whatever vibrolib raises)."""
    objs = []
    for c in case["components"]:
        cls = getattr(vl, c["kind"])
        objs.append(cls(c["name"], **c["params"], **c["options"]))
    nodes: dict = {}
    for c, obj in zip(case["components"], objs):
        for fl, node in c["nodes"].items():
            nodes.setdefault(node, []).append(getattr(obj, fl))
    connections = [vl.connect(*fls) for _, fls in sorted(nodes.items()) if len(fls) > 1]
    components = list(objs)
    for kind, i in case["mutations"]:
        obj = objs[i]
        first = next(iter(obj.ports().values()))
        if kind == "self":
            connections.append(vl.connect(first, first))
        elif kind == "twice":
            other = objs[(i + 1) % len(objs)]
            connections.append(vl.connect(first, next(iter(other.ports().values()))))
        elif kind == "component":
            connections.append(vl.connect(obj, first))
        elif kind == "number":
            connections.append(vl.connect(first, 1.0))
        elif kind == "outsider":
            stranger = vl.Spring("stranger", k=1.0)
            connections.append(vl.connect(first, stranger.flange_a))
        elif kind == "duplicate_name":
            components.append(vl.Mass(obj.name, m=1.0))
    return vl.System("fuzz", components=components, connections=connections)


def run_case(case):
    """Build, assemble and simulate a case; return the Result or the VibrolibError."""
    try:
        model = vl.assemble(build_case(case))
        return vl.simulate(model, case["t_end"], params=case["params"], init=case["init"],
                           max_steps=MAX_STEPS, on_failure="return")
    except vl.VibrolibError as exc:
        return exc


def spec_script(case) -> str:
    """A runnable script reproducing a fuzz case with the public API only."""
    lines = ["import math", "import vibrolib as vl", "nan, inf = math.nan, math.inf"]
    for c in case["components"]:
        args = [repr(c["name"])] + [f"{k}={v!r}" for k, v in {**c["params"],
                                                             **c["options"]}.items()]
        lines.append(f"{c['name']} = vl.{c['kind']}({', '.join(args)})")
    nodes: dict = {}
    for c in case["components"]:
        for fl, node in c["nodes"].items():
            nodes.setdefault(node, []).append(f"{c['name']}.{fl}")
    conns = [f"vl.connect({', '.join(fls)})" for _, fls in sorted(nodes.items())
             if len(fls) > 1]
    names = [c["name"] for c in case["components"]]
    for kind, i in case["mutations"]:
        name = names[i]
        first = f"next(iter({name}.ports().values()))"
        other = f"next(iter({names[(i + 1) % len(names)]}.ports().values()))"
        conns.append({"self": f"vl.connect({first}, {first})",
                      "twice": f"vl.connect({first}, {other})",
                      "component": f"vl.connect({name}, {first})",
                      "number": f"vl.connect({first}, 1.0)",
                      "outsider": f"vl.connect({first}, vl.Spring('stranger').flange_a)",
                      }.get(kind, "None"))
        if kind == "duplicate_name":
            conns.pop()
            names.append(f"vl.Mass({name!r})")
    lines.append(f"system = vl.System('fuzz', components=[{', '.join(names)}],")
    lines.append(f"                   connections=[{', '.join(conns)}])")
    lines.append("model = vl.assemble(system)")
    lines.append(f"res = vl.simulate(model, {case['t_end']!r}, params={case['params']!r}, "
                 f"init={case['init']!r},")
    lines.append(f"                  max_steps={MAX_STEPS}, on_failure='return')")
    lines.append("print(res, res.message)")
    return "\n".join(lines)


# ============================================================================ the tests
def check_case(case, inside_hypothesis=True):
    """The property: a Result or a VibrolibError, nothing else."""
    if inside_hypothesis:
        note(spec_script(case))
    try:
        outcome = run_case(case)
    except Exception as exc:          # the property under test: nothing else escapes
        raise AssertionError(f"{type(exc).__name__} escaped vibrolib: {exc}\n"
                             f"Reproduce with:\n{spec_script(case)}") from exc
    if isinstance(outcome, vl.VibrolibError):
        assert str(outcome).strip()
        return
    res = outcome
    assert isinstance(res, vl.Result)
    assert np.all(np.diff(res.t) >= 0)
    if res.success:
        assert res.status == "ok" and res.t[-1] == case["t_end"]
    else:
        assert res.status in ("failed", "interrupted")
        assert isinstance(res.error, vl.VibrolibError) and res.message
        assert res.error.result is res


@pytest.mark.slow
@settings(CI, max_examples=80)
@given(fuzz_case(random_graph()))
def test_random_graphs_end_in_a_result_or_a_vibrolib_error(case):
    """Any topology (most are singular or over-determined), any values."""
    check_case(case)


def _c(kind, name, nodes, **params):
    """A component of a hand-written case (explicit examples below)."""
    return {"kind": kind, "name": name, "params": params, "options": {}, "nodes": nodes}


# Found by fuzzing (random seeds): a huge unstretched length makes Newton's iteration
# at initialisation overflow exp() in the friction law; OverflowError escaped.
OVERFLOW_IN_INITIALISATION = {
    "components": [
        _c("Fixed", "anchor", {"flange": 0}, s0=-0.7633325874323149),
        _c("Spring", "e0", {"flange_a": 0, "flange_b": 1}, s_rel0=1e300),
        _c("Mass", "m0", {"flange_a": 1}, m=94.00132860558762),
        _c("Plug", "e1", {"flange_a": 1, "flange_b": 2}, D=1.0),
        _c("Mass", "m1", {"flange_a": 2}, m=0.02482571158758746),
        _c("Spring", "e2", {"flange_a": 2, "flange_b": 3}, k=94.00132860558762),
        _c("Mass", "m2", {"flange_a": 3}, m=94.00132860558762),
        _c("DryFriction", "end", {"flange_a": 3, "flange_b": -1}, Fs=1.0,
           v_s=0.027530096341732722),
        _c("Fixed", "ground", {"flange": -1}, s0=0.0)],
    "mutations": [], "params": {}, "init": {}, "t_end": 0.05}

# An impulse one rounding error before t_end (0.01 + 9 * 0.01 < 0.1): KeyError -60
# (IDA's "tout too close to t0", unknown to scikit-sundae) escaped.
IMPULSE_AT_T_END = {
    "components": [
        _c("Fixed", "rock", {"flange": 0}),
        _c("Spring", "spring", {"flange_a": 0, "flange_b": 1}, k=100.0),
        _c("Mass", "bit", {"flange_a": 1}),
        _c("ImpulseTrain", "blow", {"flange": 1}, I=1.0, T=0.01)],
    "mutations": [], "params": {}, "init": {}, "t_end": 0.1}


@pytest.mark.slow
@settings(CI, max_examples=80)
@given(fuzz_case(chain_or_tree()))
def test_random_chains_and_trees_end_in_a_result_or_a_vibrolib_error(case):
    """Mostly well-posed chains and trees (so that most examples run), any values."""
    check_case(case)


@pytest.mark.parametrize("case", [OVERFLOW_IN_INITIALISATION, IMPULSE_AT_T_END],
                         ids=["overflow-in-initialisation", "impulse-at-t_end"])
def test_earlier_fuzz_finds(case):
    """Cases found by fuzzing with random seeds, kept as regressions (separate from
    the hypothesis tests, so that a known failure does not stop their search)."""
    check_case(case, inside_hypothesis=False)


# ----------------------------------------------------------------------------- energy
@st.composite
def passive_network(draw):
    """Masses joined to each other and to the ground by springs, dashpots and
    spring-dampers, and by levers (an acyclic tree: lever input before output, each
    mass the output of at most one lever); random initial state of the free masses."""
    n = draw(st.integers(1, 4))
    masses = [draw(log_uniform(0.2, 5.0)) for _ in range(n)]
    elements = []
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["Spring", "Dashpot", "SpringDamper"]))
        a = draw(st.integers(0, n - 1))
        b = draw(st.sampled_from([j for j in range(n) if j != a] + [-1]))
        k = draw(log_uniform(1.0, 2000.0))
        c = draw(st.one_of(st.just(0.0), log_uniform(0.01, 5.0)))
        elements.append((kind, a, b, k, c))
    levers, driven = [], set()
    for _ in range(draw(st.integers(0, 2))):
        if n < 2:
            break
        out = draw(st.integers(1, n - 1))
        if out in driven:
            continue
        driven.add(out)
        levers.append((draw(st.integers(0, out - 1)), out, draw(signed(0.3, 3.0))))
    init = {}
    for i in range(n):
        if i not in driven:
            init[f"m{i}.v"] = draw(st.floats(-1.0, 1.0))
            init[f"m{i}.s"] = draw(st.floats(-0.05, 0.05))
    return {"masses": masses, "elements": elements, "levers": levers, "init": init}


def build_passive(net):
    masses = [vl.Mass(f"m{i}", m=m) for i, m in enumerate(net["masses"])]
    ground = vl.Fixed("ground")
    at = {i: [m.flange_a] for i, m in enumerate(masses)}
    at[-1] = [ground.flange]
    elements = []
    for j, (kind, a, b, k, c) in enumerate(net["elements"]):
        params = {"Spring": {"k": k}, "Dashpot": {"c": c},
                  "SpringDamper": {"k": k, "c": c}}[kind]
        el = getattr(vl, kind)(f"{kind.lower()}_{j}", **params)
        at[a].append(el.flange_a)
        at[b].append(el.flange_b)
        elements.append(el)
    levers = []
    for j, (a, b, lam) in enumerate(net["levers"]):
        lever = vl.Lever(f"lever_{j}", lam=lam)
        at[a].append(lever.flange_a)
        at[b].append(lever.flange_b)
        at[-1] += [lever.support_a, lever.support_b]
        levers.append(lever)
    conns = [vl.connect(*fls) for fls in at.values() if len(fls) > 1]
    system = vl.System("passive", components=masses + [ground] + elements + levers,
                       connections=conns)
    return vl.assemble(system), masses, elements


def passive_script(net) -> str:
    return f"net = {net!r}\nmodel, masses, elements = build_passive(net)  # tests/test_fuzz.py"


@pytest.mark.slow
@settings(CI, max_examples=40)
@given(passive_network())
def test_random_passive_networks_balance_energy(net):
    """E(0) - E(t) = dissipated energy, at every output time.

    E = sum m v^2 / 2 + sum k s_rel^2 / 2 (springs and spring-dampers; levers
    store nothing); dissipation = integral of sum c v_rel^2 (dashpots and
    spring-dampers), by cumulative Simpson on 4001 points over 0.5 s (the fastest
    mode, sqrt(k lam^2 / m) < 300 rad/s, has > 50 points per period: quadrature
    error < 1e-7 of the dissipated energy).  Run at rtol = 1e-10."""
    note(passive_script(net))
    model, masses, elements = build_passive(net)
    t_end = 0.5
    t_eval = np.linspace(0.0, t_end, 4001)
    res = vl.simulate(model, t_end, init=net["init"], t_eval=t_eval, rtol=1e-10, atol=1e-12,
                      max_steps=100_000)
    assert res.success, res.message
    kinetic = sum(m.m * m.v ** 2 / 2 for m in masses)
    elastic = sum(e.k * e.s_rel ** 2 / 2 for e in elements
                  if isinstance(e, (vl.Spring, vl.SpringDamper)))
    power = sum(e.c * e.v_rel ** 2 for e in elements
                if isinstance(e, (vl.Dashpot, vl.SpringDamper)))
    t = res.t
    E = res.evaluate(kinetic) + (res.evaluate(elastic) if elastic != 0 else 0.0)
    P = res.evaluate(power) if power != 0 else np.zeros_like(t)
    dissipated = np.concatenate([[0.0], cumulative_simpson(P, x=t)])
    scale = max(E[0], dissipated[-1], 1e-10)   # 1e-10 J: energies at the atol level
    imbalance = E[0] - E - dissipated
    assert np.max(np.abs(imbalance)) <= ENERGY_TOL * scale, (
        f"energy imbalance {np.max(np.abs(imbalance)):.3g} (scale {scale:.3g}) at "
        f"t = {t[np.argmax(np.abs(imbalance))]:.4g} s\n{passive_script(net)}")
    assert np.all(P >= -1e-12)


# ----------------------------------------------------------------------------- regressions
@pytest.mark.parametrize("law", ["elastogap", "max", "linear"])
def test_fuzz_builder_smoke(law):
    """The fuzz builder itself: a hand-written case in the spec format runs."""
    case = {"components": [
        {"kind": "Fixed", "name": "rock", "params": {}, "options": {}, "nodes": {"flange": 0}},
        {"kind": "KelvinVoigtContact", "name": "contact", "params": {"k": 1e5, "c": 10.0},
         "options": {"law": law}, "nodes": {"flange_a": 1, "flange_b": 0}},
        {"kind": "Mass", "name": "bit", "params": {"m": 1.0}, "options": {},
         "nodes": {"flange_a": 1}}],
        "mutations": [], "params": {}, "init": {"bit.v": 1.0}, "t_end": 0.05}
    res = run_case(case)
    assert isinstance(res, vl.Result) and res.success, getattr(res, "message", res)
    assert [e.guard for e in res.events][:1] == ["touch"]
    assert "vl.KelvinVoigtContact('contact', k=100000.0, c=10.0, law=" in spec_script(case)


def test_overflow_in_initialisation_is_a_vibrolib_error():
    """m a = 100 exp(a / 10) has no solution: Newton's iteration for the initial
    acceleration diverges and exp() overflows.  Expected an InitializationError (the
    escape is OverflowError from initialization.newton, which guards against
    non-finite residuals but not against ArithmeticError)."""
    import sympy as sp
    bit = vl.Mass("bit", m=1.0)
    push = vl.PrescribedForce("push", force=100 * sp.exp(vl.der(bit.v) / 10))
    model = vl.assemble(vl.System("net", components=[bit, push],
                                  connections=[vl.connect(bit.flange_a, push.flange)]))
    with pytest.raises(vl.InitializationError, match="initialisation"):
        vl.simulate(model, 0.01, on_failure="return")


def test_over_specified_start_with_many_hybrid_components():
    """Four contacts in a chain (4^4 = 256 mode combinations) and an over-specified
    start (out.v is tied to m3.v by the lever): an InitializationError naming out.v.
    The run's wall-clock budget (2 s) stops the search of the initial modes (without
    it: 64 modes compiled, 13-26 s); that it stops *in time* is a timing claim and
    is not asserted here (it would fail on a loaded machine)."""
    rock = vl.Fixed("rock")
    comps, conns, prev = [rock], [], rock.flange
    for i in range(4):
        contact, mass = vl.KelvinVoigtContact(f"contact{i}", k=1e4, c=1.0), vl.Mass(f"m{i}", m=1.0)
        comps += [contact, mass]
        conns += [vl.connect(prev, contact.flange_b), vl.connect(contact.flange_a,
                                                                 mass.flange_a)]
        prev = mass.flange_b
    lever, out, g1, g2 = vl.Lever("lever", lam=2.0), vl.Mass("out", m=1.0), vl.Fixed("g1"), \
        vl.Fixed("g2")
    comps += [lever, out, g1, g2]
    conns += [vl.connect(prev, lever.flange_a), vl.connect(lever.flange_b, out.flange_a),
              vl.connect(lever.support_a, g1.flange), vl.connect(lever.support_b, g2.flange)]
    model = vl.assemble(vl.System("net", components=comps, connections=conns))
    with pytest.raises(vl.InitializationError, match=r"over-specified.*out\.v"):
        vl.simulate(model, 0.01, init={"m3.v": 1.0, "out.v": 1.0}, max_wall_time=2.0)
