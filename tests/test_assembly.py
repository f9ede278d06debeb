"""Assembly and solver properties: run-time parameters, structural zeros, linear
solvers, index reduction, statistics and on-demand outputs."""

import numpy as np
import pytest

import vibrolib as vl
from vibrolib.assembly import model as model_module
from vibrolib.solvers.ida import choose_linear_solver


def chain(n, k=1e4, m=1.0, c=None):
    """Fixed top, then n x (Spring or SpringDamper, Mass): a lumped drill string."""
    top = vl.Fixed("top")
    comps, conns, prev = [top], [], top.flange
    for i in range(n):
        el = vl.Spring(f"k{i}", k=k) if c is None else vl.SpringDamper(f"k{i}", k=k, c=c)
        mass = vl.Mass(f"m{i}", m=m)
        comps += [el, mass]
        conns += [vl.connect(prev, el.flange_a), vl.connect(el.flange_b, mass.flange_a)]
        prev = mass.flange_b
    return vl.System("chain", components=comps, connections=conns)


def oscillator(k=100.0, m=1.0, c=0.0):
    bit, rock = vl.Mass("bit", m=m), vl.Fixed("rock")
    sd = vl.SpringDamper("sd", k=k, c=c)
    return vl.System("osc", components=[bit, sd, rock],
                     connections=[vl.connect(bit.flange_b, sd.flange_a),
                                  vl.connect(sd.flange_b, rock.flange)])


def test_parameter_change_repeats_no_symbolic_work(monkeypatch):
    """A new parameter value reuses the compiled mode: no CompiledMode is built."""
    model = vl.assemble(oscillator(c=0.5))
    built = []
    real = model_module.CompiledMode.__init__

    def counting(self, *a, **kw):
        built.append(a)
        real(self, *a, **kw)

    monkeypatch.setattr(model_module.CompiledMode, "__init__", counting)
    for k in (50.0, 100.0, 400.0):
        res = vl.simulate(model, 1.0, params={"sd.k": k}, init={"bit.s": 0.01},
                          rtol=1e-10, atol=1e-13)
        w0 = np.sqrt(k)
        z = 0.5 / (2 * w0)
        wd = w0 * np.sqrt(1 - z * z)
        t = res.t
        exact = 0.01 * np.exp(-z * w0 * t) * (np.cos(wd * t) + z * w0 / wd * np.sin(wd * t))
        np.testing.assert_allclose(res["bit.s"], exact, rtol=0, atol=1e-10)
    assert built == []


def test_structural_zero_compiles_its_own_mode():
    """c = 0 in a run removes the dashpot from the structure (compiled once, cached)."""
    model = vl.assemble(oscillator(c=0.5))
    before = len(model._modes)
    res = vl.simulate(model, 0.5, params={"sd.c": 0.0}, init={"bit.s": 0.01},
                      rtol=1e-11, atol=1e-14)
    assert len(model._modes) == before + 1
    np.testing.assert_allclose(res["bit.s"], 0.01 * np.cos(10.0 * res.t), atol=1e-10)
    vl.simulate(model, 0.5, params={"sd.c": 0.0}, init={"bit.s": 0.01})
    assert len(model._modes) == before + 1


def test_unknown_run_parameter_is_named():
    model = vl.assemble(oscillator())
    with pytest.raises(vl.ParameterError, match=r"unknown parameter 'sd\.kk'.*did you mean 'sd\.k'"):
        vl.simulate(model, 0.1, params={"sd.kk": 1.0})
    with pytest.raises(vl.ParameterError, match=r"parameter k = -1 is out of range; valid: >= 0"):
        vl.simulate(model, 0.1, params={"sd.k": -1.0})


@pytest.mark.slow
@pytest.mark.parametrize("n", [60, 150])
def test_long_chain_uses_band_and_matches_dense(n):
    """A long chain is banded (bandwidth independent of n); band, sparse and dense agree."""
    model = vl.assemble(chain(n, c=2.0))
    mode = model.mode(())
    assert mode.lband + mode.uband <= 6
    assert choose_linear_solver(mode) == "band"
    runs = {}
    for solver in ("band", "sparse", "dense"):
        runs[solver] = vl.simulate(model, 0.05, init={f"m{n - 1}.v": 1.0}, rtol=1e-9,
                                   atol=1e-12, t_eval=np.linspace(0, 0.05, 11),
                                   linear_solver=solver)
    for solver in ("band", "sparse"):
        np.testing.assert_allclose(runs[solver][f"m{n - 1}.s"], runs["dense"][f"m{n - 1}.s"],
                                   rtol=0, atol=1e-9 * 0.05)


def test_statistics_are_counted():
    model = vl.assemble(oscillator(c=0.1))
    res = vl.simulate(model, 1.0, init={"bit.s": 0.01}, rtol=1e-8)
    st = res.stats
    assert st.steps > 10 and st.residual_evals >= st.steps and st.jacobian_evals >= 1
    assert st.runtime_s > 0
    assert res.t.size == st.steps + 1   # every internal step stored, plus t0


def test_output_grid_and_eliminated_variables():
    """With t_eval the output lies exactly on the grid; eliminated forces are computed."""
    model = vl.assemble(oscillator(c=0.0))
    grid = np.linspace(0.0, 1.0, 7)
    res = vl.simulate(model, 1.0, init={"bit.s": 0.02}, t_eval=grid, rtol=1e-11, atol=1e-14)
    np.testing.assert_array_equal(res.t, grid)
    np.testing.assert_allclose(res["sd.f"], -100.0 * res["bit.s"], atol=1e-9)
    np.testing.assert_allclose(res["rock.flange.f"], 100.0 * res["bit.s"], atol=1e-9)


def test_index_reduction_lever_between_masses():
    """Lever between two masses: constraint differentiated, states a.s, a.v or b.s, b.v."""
    a, b = vl.Mass("a", m=2.0), vl.Mass("b", m=0.5)
    lev, g1, g2 = vl.Lever("lev", lam=3.0), vl.Fixed("g1"), vl.Fixed("g2")
    spring = vl.Spring("spring", k=40.0)
    system = vl.System("lev", components=[a, b, lev, g1, g2, spring], connections=[
        vl.connect(spring.flange_a, g1.flange, lev.support_a),
        vl.connect(spring.flange_b, a.flange_a), vl.connect(a.flange_b, lev.flange_a),
        vl.connect(lev.flange_b, b.flange_a), vl.connect(lev.support_b, g2.flange)])
    model = vl.assemble(system)
    mode = model.mode(())
    assert int(mode.differential.sum()) == 2          # one degree of freedom
    res = vl.simulate(model, 2.0, init={"a.s": 0.1}, rtol=1e-11, atol=1e-14)
    w = np.sqrt(40.0 / (2.0 + 9.0 * 0.5))               # equivalent mass m_a + lam^2 m_b
    np.testing.assert_allclose(res["a.s"], 0.1 * np.cos(w * res.t), atol=1e-9)
    np.testing.assert_allclose(res["b.s"], 0.3 * np.cos(w * res.t), atol=3e-9)


def test_over_specified_initial_values_are_named():
    model = vl.assemble(oscillator())
    with pytest.raises(vl.InitializationError, match=r"over-specified.*sd\.f"):
        vl.simulate(model, 0.1, init={"bit.s": 0.01, "sd.f": 3.0})


def test_initial_value_on_a_force_solves_the_position():
    model = vl.assemble(oscillator(k=100.0))
    res = vl.simulate(model, 0.1, init={"sd.f": -2.0}, rtol=1e-10)
    assert res["bit.s"][0] == pytest.approx(0.02, rel=1e-12)


def test_dataframe_or_clear_import_error():
    model = vl.assemble(oscillator())
    res = vl.simulate(model, 0.05, init={"bit.s": 0.01})
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pip install pandas"):
            res.to_dataframe(["bit.s"])
    else:
        df = res.to_dataframe(["bit.s"])
        assert list(df.columns) == ["t", "bit.s"] and len(df) == res.t.size


def test_unknown_output_name_suggests():
    model = vl.assemble(oscillator())
    res = vl.simulate(model, 0.05, init={"bit.s": 0.01})
    with pytest.raises(KeyError, match=r"did you mean 'bit\.s'"):
        res["bit.ss"]


def forced_chain(n):
    """chain(n) with dashpots, shaken at its free end by a sine force."""
    system = chain(n, c=3.0)
    shaker = vl.Sine("shaker", F0=2.0, f=7.0)
    return vl.System("forced", components=[system, shaker],
                     connections=[vl.connect(system.children[f"m{n - 1}"].flange_b,
                                             shaker.flange)])


@pytest.mark.slow
def test_linear_fast_path_matches_generated_residual(monkeypatch):
    """Large linear modes use A y + B y' + c(t) by sparse products: the same solution
    as the generated residual (forced, damped chain of 80 segments)."""
    from vibrolib.solvers import ida as ida_module
    n = 80
    runs = {}
    for threshold in (10 ** 9, 64):
        monkeypatch.setattr(ida_module, "LINEAR_FAST_PATH_MIN_SIZE", threshold)
        model = vl.assemble(forced_chain(n))
        assert model.mode(()).linear and model.mode(()).offset_varies
        runs[threshold] = vl.simulate(model, 0.3, rtol=1e-10, atol=1e-13,
                                      t_eval=np.linspace(0, 0.3, 31))
    ref = runs[10 ** 9][f"chain.m{n - 1}.s"]
    assert np.max(np.abs(ref)) > 1e-5
    np.testing.assert_allclose(runs[64][f"chain.m{n - 1}.s"], ref, rtol=0,
                               atol=1e-9 * np.max(np.abs(ref)))
