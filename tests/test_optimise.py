"""ride optimise: the three methods on analytic problems with known optima, the seat
preset on the ride model (small budgets), determinism, resume and clear errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

import optimise
from optimise import (
    FEAS_TOL,
    LinearConstraint,
    Problem,
    StaticDeflectionConstraint,
    Variable,
    load_problem,
)
from optimise._evaluator import Evaluator
from optimise._problem import GRAVITY, static_deflection_m
from ridecore import ParameterError, evaluate, hunting_speed, load_design
from ridecore.cli import main

METHODS = ("de", "local", "surrogate")
#: analytic budgets: DE needs generations of 10 D members; the gradient and model
#: methods converge in far fewer (measured: < 300 for every problem below)
ANALYTIC_BUDGET = {"de": 1500, "local": 400, "surrogate": 300}
#: accuracy in x each method reaches within those budgets: DE converges by
#: selection (measured ~1e-6, 1e-3 leaves room for another seed); local uses
#: forward differences with h = 1e-6 (error ~1e-6); the trust region stops at
#: DELTA_MIN = 1e-6 of each range (range 10 -> 1e-5)
X_TOL = {"de": 1e-3, "local": 1e-4, "surrogate": 1e-4}

_A = np.array([[3.0, 1.0, 0.5], [1.0, 2.0, 0.3], [0.5, 0.3, 1.5]])  # SPD


def convex_quadratic(x):
    """(z - z*)^T A (z - z*) with z = (x1, x2, ln k_3): minimum 0 at (1, -2, 1)."""
    d = np.array([x[0] - 1.0, x[1] + 2.0, np.log(x[2])])
    return float(d @ _A @ d)


def rosenbrock(x):
    return float((1.0 - x[0]) ** 2 + 100.0 * (x[1] - x[0] ** 2) ** 2)


def distance_squared(x):
    return float((x[0] - 2.0) ** 2 + (x[1] - 2.0) ** 2)


def quadratic_problem():
    # k_3 is log-scaled (the stiffness coordinate), so the log transform is on the path
    return Problem("quadratic", (Variable("x1", -5, 5), Variable("x2", -5, 5),
                                 Variable("k_3", 0.1, 10.0, scale="log")), func=convex_quadratic)


def rosenbrock_problem():
    # the upper bound x <= 0.5 cuts off the free minimum (1, 1): the constrained one
    # is on the bound, at (0.5, 0.25) with f = 0.25, reached along the curved valley
    return Problem("rosenbrock", (Variable("x", -2, 0.5), Variable("y", -1, 3)), func=rosenbrock)


def linear_problem():
    # min |x - (2, 2)|^2 s.t. x + y <= 2 (as -x - y >= -2): the projection (1, 1), f = 2
    return Problem("linear", (Variable("x", -3, 3), Variable("y", -3, 3)), func=distance_squared,
                   linear=(LinearConstraint((("x", -1.0), ("y", -1.0)), -2.0, "x + y <= 2"),))


ANALYTIC = {
    "quadratic": (quadratic_problem, np.array([1.0, -2.0, 1.0]), 0.0),
    "rosenbrock": (rosenbrock_problem, np.array([0.5, 0.25]), 0.25),
    "linear": (linear_problem, np.array([1.0, 1.0]), 2.0),
}


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", list(ANALYTIC))
def test_each_method_finds_the_known_optimum(name, method):
    make, x_star, f_star = ANALYTIC[name]
    r = optimise.optimise(make(), method, budget=ANALYTIC_BUDGET[method], seed=3)
    assert r.feasible
    assert r.evaluations <= ANALYTIC_BUDGET[method]
    x = np.array(list(r.x.values()))
    np.testing.assert_allclose(x, x_star, atol=X_TOL[method])
    # f is quadratic about the optimum, so an x error e gives ~|A| e^2 in f (e = 1e-3 ->
    # 1e-5); the linear problem's f is first order along the constraint: 4 e
    assert abs(r.objective - f_star) <= 4 * X_TOL[method] + 1e-6
    assert all(c.margin >= -FEAS_TOL for c in r.constraints)


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_same_result_and_the_result_object(method):
    a = optimise.optimise(rosenbrock_problem(), method, budget=60, seed=7)
    b = optimise.optimise(rosenbrock_problem(), method, budget=60, seed=7)
    assert a.x == b.x and a.objective == b.objective
    assert [e.x for e in a.history] == [e.x for e in b.history]
    # the history is the evaluations in order; best_so_far is monotone and ends at the optimum
    best = a.best_so_far()
    assert np.all(np.diff(best[np.isfinite(best)]) <= 0)
    assert best[-1] == a.objective
    assert a.history[0].x == tuple(a.baseline.x)
    assert 1 <= a.evaluations_to_within(0.01) <= a.evaluations
    json.dumps(a.to_dict())  # serialisable


def test_de_seed_changes_the_search():
    a = optimise.optimise(rosenbrock_problem(), "de", budget=60, seed=1)
    b = optimise.optimise(rosenbrock_problem(), "de", budget=60, seed=2)
    assert [e.x for e in a.history[1:]] != [e.x for e in b.history[1:]]


def test_budget_is_respected_and_baseline_is_first():
    p = quadratic_problem()
    for method in METHODS:
        r = optimise.optimise(p, method, budget=17, seed=0)
        assert r.evaluations <= 17
        np.testing.assert_array_equal(r.history[0].x, p.x_base)


def test_resume_replays_the_history(tmp_path):
    first = tmp_path / "first.jsonl"
    optimise.optimise(rosenbrock_problem(), "surrogate", budget=20, store=first)
    full = optimise.optimise(rosenbrock_problem(), "surrogate", budget=45)
    resumed = optimise.optimise(rosenbrock_problem(), "surrogate", budget=45, resume_from=first,
                                store=tmp_path / "second.jsonl")
    assert resumed.n_computed == resumed.evaluations - 20  # the first 20 came from the file
    assert resumed.x == full.x and resumed.objective == full.objective
    with pytest.raises(ParameterError, match="problem hash"):
        Evaluator(quadratic_problem(), 10, resume_from=first)


# ---------------------------------------------------------------------------
# problems and their errors
# ---------------------------------------------------------------------------


def test_bounds_lower_above_upper_is_an_error():
    with pytest.raises(ParameterError, match=r"k_23_z: expected lower bound < upper bound"):
        Variable("k_23_z", 5e4, 1e4, "N/m")


def test_unknown_variable_name_suggests_the_closest(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('[variables]\nk_23z = { lower = 1e4, upper = 1e5 }\n')
    with pytest.raises(ParameterError, match=r"unknown design variable 'k_23z'.*'k_23_z'"):
        load_problem(f)


def test_infeasible_constraint_sets_are_errors():
    paper = load_design("paper")
    seat = (Variable("k_23_z", 1e4, 1e5, "N/m", "log"),)
    # the cushion sags 7.9 mm even at its stiffest bound, 100 kN/m
    with pytest.raises(ParameterError, match=r"static deflection.*infeasible"):
        Problem("s", seat, base=paper, static_deflection=StaticDeflectionConstraint(("seat",), 0.005))
    with pytest.raises(ParameterError, match=r"linear constraint.*infeasible"):
        Problem("s", seat, base=paper, linear=(LinearConstraint((("k_23_z", 1.0),), 2e5),))
    # each feasible alone, not together: k_56_z + k_45_z <= 1 MN/m leaves at best
    # 184 mm of static deflection (stiffnesses in proportion to sqrt(load)) > 150 mm
    susp = (Variable("k_56_z", 0.265e6, 1.06e6, "N/m", "log"),
            Variable("k_45_z", 0.47e6, 1.88e6, "N/m", "log"))
    with pytest.raises(ParameterError, match="cannot all hold together"):
        Problem("s", susp, base=paper,
                static_deflection=StaticDeflectionConstraint(("side_bearer", "secondary", "primary"), 0.15),
                linear=(LinearConstraint((("k_56_z", -1.0), ("k_45_z", -1.0)), -1.0e6),))


def test_cli_unknown_problem_is_one_line_error(tmp_path, capsys):
    assert main(["optimise", "seats", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "ride: error: unknown optimisation problem 'seats'" in err and "'seat'" in err
    assert "Traceback" not in err


def test_static_deflection_counts_elements_and_shares():
    v = load_design("paper").values()
    carbody = v["m_3"] + v["m_1"] + v["m_2"] + sum(v[m] for m in ("m_a", "m_b", "m_c", "m_d", "m_e"))
    # by hand: half the carbody on each bogie's 4 bolster springs, plus the bolster
    bolster = (carbody / 2 + v["m_4"]) * GRAVITY / 4 / v["k_45_z"]
    primary = (carbody / 2 + v["m_4"] + v["m_5"]) * GRAVITY / 4 / v["k_56_z"]
    # equal up to summation order (1e-15 relative)
    assert static_deflection_m(v, ["secondary"]) == pytest.approx(bolster, rel=1e-12)
    assert static_deflection_m(v, ["secondary", "primary"]) == pytest.approx(bolster + primary, rel=1e-12)
    # the paper's springs: 45 mm on the bolster springs, 92 mm on the axle boxes,
    # both inside their bump-stop clearances (d_45_z = 115.6 mm, d_56_z = 112.1 mm)
    assert bolster < v["d_45_z"] and primary < v["d_56_z"]


def test_static_deflection_agrees_with_the_models_static_solve():
    """The closed-form load paths against K delta = -g M 1_z of the whole model."""
    static = pytest.importorskip("ridecore._static")
    from ridecore import build_model

    d = load_design("paper")
    v = d.values()
    el = static.static_elongations(build_model(d), ["side_bearer_z_b1_L", "bolster_z_b1_L",
                                                    "primary_z_w1_L", "cushion_z"])
    # 0.5 %: the model shares the seat and passenger unevenly between the bogies
    # (the seat is 7.3 m from the centre) and couples roll and pitch
    for stage, e in zip(("side_bearer", "secondary", "primary"), el[:3]):
        assert static_deflection_m(v, [stage]) == pytest.approx(-e, rel=5e-3)
    # the seat formula puts the whole passenger on the cushion; in the model the
    # backrest carries part of it, so the formula's sag is larger (conservative)
    assert static_deflection_m(v, ["seat"]) > -el[3] > 0


def test_presets_load_with_their_constraints():
    seat, susp = load_problem("seat"), load_problem("suspension")
    assert set(seat.names) == {"k_23_z", "c_23_z", "k_13_z", "c_13_z", "k_23_y"}
    assert all(v.scale == "log" for v in seat.variables)
    assert [c.name for c in susp.constraints] == [
        "working_space.primary_z", "working_space.bolster_z", "static_deflection", "hunting_speed",
        "curving.carbody_lateral_m", "curving.flexibility", "curving.secondary_lateral_m",
        "modes.carbody_in_band", "modes.min_carbody_zeta"]
    assert susp.curving.cant_deficiency_m == 0.150 and susp.modes.min_zeta == 0.05
    assert susp.hunting.required_kmh == 170.0


def test_hunting_margin_matches_the_full_sweep():
    """The windowed search gives the same critical speed as hunting_speed's full sweep."""
    p = load_problem("suspension")
    x = p.x_base.copy()
    x[p.names.index("k_56_y")] = 1.0e6  # soft axle guides: hunting near 165 km/h
    row = dict(zip(p.outputs, p.model_function()(x[None, :]).Y[0]))
    full = hunting_speed(load_design("paper").with_overrides({"k_56_y": 1.0e6}))
    # both bisect to tol 0.5-1 km/h, from different brackets
    assert abs(row["hunting_speed_kmh"] - full.speed_kmh) <= 1.5
    assert row["hunting_speed_kmh"] < p.hunting.required_kmh  # infeasible there


# ---------------------------------------------------------------------------
# the ride model (small budgets: ~0.05-0.1 s per evaluation)
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_seat_optimum_not_worse_and_inside_every_bound(method):
    p = load_problem("seat")
    r = optimise.optimise(p, method, budget=30, seed=1)
    assert r.feasible and r.evaluations <= 30
    assert r.objective <= r.baseline_objective
    for v in r.variables:
        assert v.lower <= v.optimum <= v.upper
    sag = static_deflection_m({**p.base.values(), **r.x}, ["seat"])
    assert sag <= 0.040 * (1 + FEAS_TOL)


def test_seat_de_identical_for_one_and_two_workers():
    p = load_problem("seat")
    a = optimise.optimise(p, "de", budget=16, seed=5, n_jobs=1)
    b = optimise.optimise(p, "de", budget=16, seed=5, n_jobs=2)
    assert [e.x for e in a.history] == [e.x for e in b.history]
    assert [e.outputs for e in a.history] == [e.outputs for e in b.history]


def test_cli_seat_writes_a_design_that_reproduces_a_v(tmp_path, capsys):
    rc = main(["optimise", "seat", "--method", "surrogate", "--budget", "25", "--jobs", "1",
               "--seed", "2", "--out", str(tmp_path), "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    out = json.loads(cap.out)
    assert set(out) >= {"baseline", "optimum", "evaluations", "design_file"}
    assert out["optimum"]["a_v"] <= out["baseline"]["a_v"]
    assert out["evaluations"] <= 25
    folder = tmp_path / next(p.name for p in tmp_path.iterdir())
    design = load_design(folder)  # a folder with optimised.toml is a design reference
    for name, value in out["optimum"]["variables"].items():
        assert design[name] == value  # written with repr: exact round trip
    # exactly the reported a_v: same values, same code, one BLAS thread as the batch engine
    with threadpool_limits(1):
        assert evaluate(design).a_v == out["optimum"]["a_v"]
    with (folder / "history.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == out["evaluations"]
    assert float(rows[-1]["best_so_far"]) == out["optimum"]["a_v"]
    assert (folder / "convergence.png").stat().st_size > 0
    # the human-readable table of the same run, resumed from its history: nothing recomputed
    rc = main(["optimise", "seat", "--method", "surrogate", "--budget", "25", "--jobs", "1",
               "--seed", "2", "--out", str(tmp_path), "--resume", str(folder)])
    table = capsys.readouterr().out
    assert rc == 0
    assert "(0 computed)" in table and "at bound" in table and "comfort" in table


def test_custom_toml_problem_with_linear_and_working_space(tmp_path):
    f = tmp_path / "primary.toml"
    f.write_text(
        'name = "primary"\n'
        '[objective]\nmetric = "a_wz"\nspeeds_kmh = [80.0, 100.0]\n'
        '[variables]\n'
        'k_56_z = { lower = 0.3e6, upper = 1.0e6 }\n'
        'z_56 = { lower = 0.15, upper = 0.25 }\n'
        '[constraints.working_space]\nstages = ["primary_z"]\n'
        '[[constraints.linear]]\nname = "total primary stiffness per bogie"\n'
        'coefficients = { k_56_z = 4.0 }\nlower = 2.0e6\n')
    p = load_problem(f)
    assert [v.scale for v in p.variables] == ["log", "linear"]  # k_* log, a height linear
    assert p.variables[0].unit == "N/m"
    assert [c.name for c in p.constraints] == [
        "working_space.primary_z", "linear: total primary stiffness per bogie"]
    # SI: 4 x 0.529 MN/m = 2.116 MN/m against 2 MN/m, a margin of 5.8 % of the bound
    g = p.model_free_margins(p.x_base[None, :])[0]
    assert np.isnan(g[0])  # needs the model
    assert g[1] == pytest.approx((4 * p.base["k_56_z"] - 2.0e6) / 2.0e6, rel=1e-12)
    # the objective is the mean over the speeds, the working space the worst speed
    row = dict(zip(p.outputs, p.model_function()(p.x_base[None, :]).Y[0]))
    ms = [evaluate(p.base, speed_kmh=v) for v in (80.0, 100.0)]
    assert row["objective"] == pytest.approx(np.mean([m.a_wz for m in ms]), rel=1e-12)
    assert row["working_space.primary_z"] == pytest.approx(
        max(m.working_space["primary_z"] for m in ms), rel=1e-12)


def test_unknown_keys_in_problem_files_are_errors(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('[variables]\nk_23_z = { lower = 1e4, upper = 1e5 }\n'
                 '[constraints.static_deflections]\nlimit_m = 0.04\n')
    with pytest.raises(ParameterError, match=r"unknown constraint 'static_deflections'"):
        load_problem(f)
    f.write_text('[objective]\nmetric = "a_vv"\n[variables]\nk_23_z = { lower = 1e4, upper = 1e5 }\n')
    with pytest.raises(ParameterError, match=r"objective metric.*'a_v'"):
        load_problem(f)
