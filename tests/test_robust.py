"""Robust design (issue 16): a statistic of the objective under a fixed scatter sample
(common random numbers), probabilistic constraints, through the one Evaluator.

Analytic checks: f(x, xi) = (x - xi)^2 + A x^2 with xi ~ N(MU, SIG) has
E f = (x - MU)^2 + SIG^2 + A x^2 and Var f = 4 (x - MU)^2 SIG^2 + 2 SIG^4 (z and
z^2 of a standard normal are uncorrelated, Var z^2 = 2), so mean + K std is known
in closed form; its minimiser is found here to 1e-12 by a bounded scalar search.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar
from scipy.stats import norm, qmc

import optimise
from optimise import Problem, Variable, WorkingSpaceConstraint
from optimise._robust import (
    ScatterSample,
    evaluate_robust,
    parse_statistic,
    robust,
    robust_optimise,
)
from ridecore import ParameterError

MU, SIG, A, K = 1.0, 0.5, 0.5, 2.0


def sobol_normal(n: int, seed: int, mean: float = MU, std: float = SIG) -> np.ndarray:
    """n normal values from one scrambled Sobol' column (clipped as studies' U_CLIP)."""
    u = qmc.Sobol(1, scramble=True, seed=seed).random_base2(int(math.log2(n)))[:, 0]
    return mean + std * norm.ppf(np.clip(u, 1e-9, 1 - 1e-9))


def quad(z):
    x, xi = z
    return (x - xi) ** 2 + A * x * x


def exact_J(x):
    d = x - MU
    return d * d + SIG**2 + A * x * x + K * np.sqrt(4 * d * d * SIG**2 + 2 * SIG**4)


def quad_problem():
    return Problem("robust-quadratic", (Variable("x", -2.0, 3.0),), func=quad)


def quad_sample(n=1024, seed=3):
    return ScatterSample(("xi",), sobol_normal(n, seed)[:, None], (MU,), label="xi ~ N(1, 0.5)")


def sample_J(x, xi):
    """mean + K std (ddof 1) of f over the sample, for x (m,): numpy, not the engine."""
    Y = (np.asarray(x)[:, None] - xi[None, :]) ** 2 + A * np.asarray(x)[:, None] ** 2
    return Y.mean(axis=1) + K * Y.std(axis=1, ddof=1)


# ---------------------------------------------------------------------------
# the statistic and the analytic robust optimum
# ---------------------------------------------------------------------------


def test_the_optimiser_finds_the_known_robust_optimum():
    s = quad_sample()
    rp, r = robust_optimise(quad_problem(), s, "local", statistic="mean+2std", budget=200, seed=0)
    x_exact = minimize_scalar(exact_J, bounds=(-2, 3), method="bounded", options={"xatol": 1e-12}).x
    grid = np.linspace(0.5, 1.2, 70001)
    # the sample's statistic on the grid in 14 slices of 5000 points (each row is its own
    # x: the same numbers as one call, without its 70001 x 1024 temporaries, 1.2 GB)
    J = np.concatenate([sample_J(g, s.values[:, 0]) for g in np.array_split(grid, 14)])
    x_sample = grid[np.argmin(J)]
    # the optimiser minimises the sample's statistic: to SLSQP's tolerance on a
    # function with curvature ~4 (1e-4 in x is 2e-8 in J), and the grid step 1e-5
    assert r.feasible and abs(r.optimum.x[0] - x_sample) < 1e-4
    # the sample's minimiser is the exact one within its sampling error: over 20
    # scrambles of 1024 rows it scatters by 0.0022 (std, measured): 0.01 is 4.5 of them
    assert abs(r.optimum.x[0] - x_exact) < 0.01
    # and its statistic is the closed form's to the sampling error of the std term
    # (0.5 % of J measured at 1024 rows; 2 % leaves room)
    assert r.objective == pytest.approx(exact_J(x_exact), rel=0.02)
    assert rp.describe()["statistic"] == "mean+2std"


def test_percentile_statistic_is_the_sample_percentile():
    s = quad_sample(256, 5)
    rp = robust(quad_problem(), s, statistic="p90")
    Y, F, _, _ = evaluate_robust(rp, [[0.4], [1.7]])
    f = (np.array([0.4, 1.7])[:, None] - s.values[:, 0]) ** 2 + A * np.array([0.4, 1.7])[:, None] ** 2
    # the same numbers through the same numpy reduction: round-off only
    np.testing.assert_allclose(F, np.quantile(f, 0.9, axis=1), rtol=1e-14)
    np.testing.assert_allclose(Y[:, rp.outputs.index("objective.mean")], f.mean(axis=1), rtol=1e-14)


def test_common_random_numbers_make_the_objective_deterministic_and_smooth():
    s = quad_sample(256, 11)
    rp = robust(quad_problem(), s)
    X = np.linspace(0.0, 2.0, 201)[:, None]
    F1 = evaluate_robust(rp, X)[1]
    F2 = evaluate_robust(rp, X[::-1])[1][::-1]  # another order, other chunks
    assert np.array_equal(F1, F2)  # the same candidate, the same value, bit for bit
    # smooth: second differences are h^2 J''.  The mean gives J'' = 2 (1 + A); the
    # std of f, whose centred rows are linear in x, has std'' <= Var(2 xi) / min_x std(f)
    # = 4 SIG^2 / (sqrt(2) SIG^2) for the distribution: J'' <= 2 (1 + A) + 2 sqrt(2) K;
    # 5 % more for the 256-row sample's moments.  A fresh sample per candidate (no
    # common numbers) gives second differences of the sampling noise, far larger
    h = 0.01
    crn = np.abs(np.diff(F1, 2)).max()
    rng = np.random.default_rng(0)
    fresh = np.array([sample_J([x], rng.normal(MU, SIG, 256))[0] for x in X[:, 0]])
    assert crn <= 1.05 * (2 * (1 + A) + 2 * math.sqrt(2) * K) * h * h
    assert np.abs(np.diff(fresh, 2)).max() > 30 * crn


def test_a_scattered_design_variable_scatters_multiplicatively_around_the_candidate():
    factors = 1.0 + 0.1 * sobol_normal(64, 2, 0.0, 1.0)
    s = ScatterSample(("x",), 2.0 * factors[:, None], (2.0,))
    rp = robust(Problem("lin", (Variable("x", 0.5, 5.0),), func=lambda z: z[0]), s, statistic="mean")
    _, F, _, _ = evaluate_robust(rp, [[1.0], [4.0]])
    # x_row = x * s / s_nominal: the mean is x * mean(factor) (round-off only)
    np.testing.assert_allclose(F, np.array([1.0, 4.0]) * factors.mean(), rtol=1e-14)


# ---------------------------------------------------------------------------
# the probabilistic constraint
# ---------------------------------------------------------------------------


def cap(z):
    """Objective (x - 2)^2 pulls x up; ratio x xi must stay <= 1 (xi ~ N(1, 0.1))."""
    x, xi = z
    return (x - 2.0) ** 2, x * xi


def test_the_probabilistic_constraint_holds_at_the_optimum_on_a_fresh_sample():
    p, n = 0.1, 64
    xi = sobol_normal(n, 4, 1.0, 0.1)
    s = ScatterSample(("xi",), xi[:, None], (1.0,))
    rp, r = robust_optimise(Problem("cap", (Variable("x", 0.1, 3.0),), func=cap), s, "local",
                            statistic="mean", max_exceedance=p, ratios=("load",), budget=150, seed=0)
    k = math.floor(p * n)
    assert rp.allowed == k
    # the constraint is active: x at 1 / the (n - k)-th smallest xi, to SLSQP's
    # feasibility tolerance on a margin of slope ~1
    x_opt = r.optimum.x[0]
    assert r.feasible and x_opt == pytest.approx(1.0 / np.sort(xi)[n - 1 - k], rel=1e-6)
    exc = dict(zip(rp.outputs, r.optimum.outputs))["exceedance.ratio.load"]
    assert exc <= p
    # a fresh, larger sample (another seed, 2^16 rows): P(x xi > 1) is p within the
    # sampling error of the 64-row sample's quantile (binomial std sqrt(p(1-p)/n) = 0.0375,
    # 3 of them) and of the fresh sample's (0.0012)
    fresh = sobol_normal(2**16, 99, 1.0, 0.1)
    p_fresh = np.mean(x_opt * fresh > 1.0)
    exact = 1.0 - norm.cdf((1.0 / x_opt - 1.0) / 0.1)
    assert p_fresh == pytest.approx(exact, abs=4 * math.sqrt(p * (1 - p) / 2**16))
    assert p_fresh <= p + 3 * math.sqrt(p * (1 - p) / n)


# ---------------------------------------------------------------------------
# store, resume, workers
# ---------------------------------------------------------------------------


def test_same_seed_same_result_for_1_and_2_workers_and_a_bit_identical_resume(tmp_path):
    s = quad_sample(128, 8)
    first = tmp_path / "first.jsonl"
    robust_optimise(quad_problem(), s, "surrogate", budget=12, store=first)
    _, full = robust_optimise(quad_problem(), s, "surrogate", budget=30, n_jobs=1)
    _, two = robust_optimise(quad_problem(), s, "surrogate", budget=30, n_jobs=2)
    _, resumed = robust_optimise(quad_problem(), s, "surrogate", budget=30, resume_from=first,
                                 store=tmp_path / "second.jsonl")
    assert [e.outputs for e in two.history] == [e.outputs for e in full.history]
    assert resumed.n_computed == resumed.evaluations - 12  # the first 12 came from the file
    assert resumed.x == full.x and resumed.objective == full.objective
    # another sample (or statistic) is another problem: its store is refused
    other = ScatterSample(("xi",), sobol_normal(128, 9)[:, None], (MU,))
    with pytest.raises(ParameterError, match="problem hash"):
        optimise.Evaluator(robust(quad_problem(), other), 10, resume_from=first)
    with pytest.raises(ParameterError, match="problem hash"):
        optimise.Evaluator(robust(quad_problem(), s, statistic="p95"), 10, resume_from=first)


# ---------------------------------------------------------------------------
# refusals
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("text,match", [
    ("median", "expected mean, mean\\+Kstd"), ("p100", "0 < Q < 100"), ("mean-2std", "mean\\+Kstd"),
])
def test_bad_statistics_are_one_line_errors(text, match):
    with pytest.raises(ParameterError, match=match):
        parse_statistic(text)


def test_bad_samples_and_settings_are_refused():
    with pytest.raises(ParameterError, match="at least 2 rows"):
        ScatterSample(("xi",), [[1.0]], (1.0,))
    with pytest.raises(ParameterError, match="finite"):
        ScatterSample(("xi",), [[1.0], [np.nan]], (1.0,))
    with pytest.raises(ParameterError, match=r"shape \(n, 2\)"):
        ScatterSample(("a", "b"), np.ones((4, 3)), (1.0, 1.0))
    with pytest.raises(ParameterError, match="0 <= p < 1"):
        robust(quad_problem(), quad_sample(16), max_exceedance=1.0)
    paper = optimise.load_problem("seat")
    with pytest.raises(ParameterError, match="scatter parameter.*k_23z"):
        robust(paper, ScatterSample(("k_23z",), np.ones((4, 1)), (1.0,)))
    with pytest.raises(ParameterError, match="unknown.*fra9|fra9"):
        robust(paper, ScatterSample(("m_a",), np.full((2, 1), 10.0), (10.0,), tracks=("fra5", "fra9")))


# ---------------------------------------------------------------------------
# a small real run: the suspension preset
# ---------------------------------------------------------------------------

VERTICAL = ("k_56_z", "c_56_z", "k_45_z", "c_45_z")


def suspension_sample(problem, n=16, seed=7):
    """Spring rates normal CoV 5 %, dampers lognormal CoV 15 % (ridecore/scatter/paper.toml's
    tolerances), one scrambled Sobol' sample about the base design's values."""
    U = qmc.Sobol(len(VERTICAL), scramble=True, seed=seed).random_base2(int(math.log2(n)))
    Z = norm.ppf(np.clip(U, 1e-9, 1 - 1e-9))
    nom = [float(problem.base[v]) for v in VERTICAL]
    s2 = math.log1p(0.15**2)
    cols = [m * (1 + 0.05 * Z[:, j]) if v.startswith("k_") else m * np.exp(-s2 / 2 + math.sqrt(s2) * Z[:, j])
            for j, (v, m) in enumerate(zip(VERTICAL, nom))]
    return ScatterSample(VERTICAL, np.column_stack(cols), tuple(nom), label="spring 5 %, damper 15 %")


def test_suspension_robust_optimum_keeps_a_working_space_margin():
    p0 = optimise.load_problem("suspension")
    # the vertical suspension only, and a working-space limit that binds at the nominal
    # optimum (measured there: primary_z 0.15 of the clearance on the design's track)
    p = dataclasses.replace(p0, variables=tuple(v for v in p0.variables if v.name in VERTICAL),
                            working_space=WorkingSpaceConstraint(("primary_z", "bolster_z"), 0.12))
    s = suspension_sample(p)
    nominal = optimise.optimise(p, "surrogate", budget=40, seed=0)
    rp, rob = robust_optimise(p, s, "surrogate", statistic="mean+2std", max_exceedance=0.05,
                              budget=40, seed=0)
    assert nominal.feasible and rob.feasible
    Y, F, G, errors = evaluate_robust(rp, np.array([nominal.optimum.x, rob.optimum.x]))
    out = [dict(zip(rp.outputs, y)) for y in Y]
    # the check: under the same scatter and the same numbers, the robust
    # optimum's statistic is no worse than the nominal optimum's (or the nominal one
    # violates the probabilistic constraint the robust one honours)
    nominal_ok = bool(np.all(G[0] >= -optimise.FEAS_TOL))
    assert (not nominal_ok) or F[1] <= F[0]
    assert np.all(G[1] >= -optimise.FEAS_TOL)
    # the expected direction: the nominal optimum sits on the working-space limit
    # (its active constraint), the robust one keeps margin at the nominal point, so that
    # at most floor(0.05 * 16) = 0 of its scatter rows exceed
    ws_nominal = {c.name: c.value for c in nominal.constraints}
    nominal_point = optimise.Evaluator(p, 2)
    nominal_point.evaluate_x(np.array([rob.optimum.x]))
    ws_robust = dict(zip(p.outputs, nominal_point.record(0).outputs))
    stage = max(("primary_z", "bolster_z"), key=lambda st: ws_nominal[f"working_space.{st}"])
    assert ws_robust[f"working_space.{stage}"] < ws_nominal[f"working_space.{stage}"]
    assert out[1][f"exceedance.working_space.{stage}"] == 0.0
    assert not errors[1]


def test_speed_and_track_columns_reach_the_model():
    """A robust row under a sample of speeds and spectra is the mean of the plain
    problem's rows at those speeds on those tracks (each row evaluated on its own)."""
    from ridecore import evaluate, load_design

    p = optimise.load_problem("seat")
    speeds = np.array([80.0, 95.0, 110.0, 125.0])
    tracks = ("fra5", "fra6", "fra5", "fra6")
    s = ScatterSample(("speed_kmh",), speeds[:, None], (100.0,), tracks=tracks)
    rp = robust(p, s, statistic="mean")
    Y, F, _, errors = evaluate_robust(rp, p.x_base[None, :])
    d = load_design("paper")
    a_v = [evaluate(d, speed_kmh=v, track=t).a_v for v, t in zip(speeds, tracks)]
    # the batched kernel against row-by-row evaluate: round-off (tests/test_evaluate.py)
    assert errors[0] is None and F[0] == pytest.approx(np.mean(a_v), rel=1e-9)
    with pytest.raises(ParameterError, match="speed_kmh scatter, got both"):
        robust(dataclasses.replace(p, objective=optimise.Objective(speeds_kmh=(80.0, 120.0))), s)


def test_ride_optimise_robust_runs_under_a_scatter_file_and_refuses_stray_flags(tmp_path, capsys):
    """ride optimise ... --robust SCATTER: the summary states the statistic, the
    scatter and p; the JSON carries the robust block; --statistic without --robust
    is one line and no run folder."""
    import json

    from ridecore.cli import main

    assert main(["optimise", "suspension", "--robust", "paper", "--n-scatter", "8", "--budget", "12",
                 "--jobs", "1", "--no-figures", "--json", "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert "robust" in doc and "mean+2std" in json.dumps(doc["robust"])
    out = tmp_path / "none"
    assert main(["optimise", "suspension", "--statistic", "p95", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--robust" in err and not out.exists()
