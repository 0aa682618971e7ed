"""Uncertainty propagation (issue 16): scatter files, QMC and PCE, probabilities, the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

import ridecore
from ridecore import PASSENGER, TRACK, Marginal, Scatter, load_scatter, scatter_from_dict
from ridecore.engine import VectorFunction
from studies._cli_uncertainty import main
from studies._uncertainty import comfort_exceedance, describe, propagate


@pytest.fixture
def openturns():
    """method="pce" runs on OpenTURNS (the uq extra; the test extra installs it): asked
    for by the tests that use it, so the others neither need nor load it (0.12 GB)."""
    return pytest.importorskip("openturns")


# Ishigami (a = 7, b = 0.1, inputs uniform on [-pi, pi]): Ishigami & Homma (1990);
# mean a/2, variance and Sobol' indices from Sobol' & Levitan (1999)
A, B = 7.0, 0.1
ISH_VAR = A ** 2 / 8 + B * math.pi ** 4 / 5 + B ** 2 * math.pi ** 8 / 18 + 0.5
ISH_V1 = 0.5 * (1 + B * math.pi ** 4 / 5) ** 2
ISH_V2 = A ** 2 / 8
ISH_V13 = B ** 2 * math.pi ** 8 * (1 / 18 - 1 / 50)
ISH_S1 = {"x1": ISH_V1 / ISH_VAR, "x2": ISH_V2 / ISH_VAR, "x3": 0.0}
ISH_ST = {"x1": (ISH_V1 + ISH_V13) / ISH_VAR, "x2": ISH_V2 / ISH_VAR, "x3": ISH_V13 / ISH_VAR}


@pytest.fixture(scope="module")
def design():
    return ridecore.load_design("paper")


#: a scatter with every kind of input (test data, not the shipped example's values)
SCATTER_TOML = """
name = "testscatter"
outputs = ["a_v", "working_space.primary_z", "working_space.bolster_z"]
seed = 11
[parameters]
k_56_z = { dist = "normal", cov = 0.05 }
c_45_z = { dist = "lognormal", cov = 0.1 }
[passenger_mass]
dist = "uniform"
bounds = [50.0, 120.0]
[speed]
dist = "uniform"
bounds = [90.0, 110.0]
[track]
mix = { fra4 = 0.3, fra5 = 0.5, fra6 = 0.2 }
"""


@pytest.fixture(scope="module")
def scatter_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("scatter") / "testscatter.toml"
    p.write_text(SCATTER_TOML)
    return p


def _scatter(design, marginals, outputs=("y",)):
    return Scatter("analytic", "", design, tuple(marginals), (("paper", 1.0),), tuple(outputs),
                   None, None, 100.0)


def _ishigami(X):
    return np.sin(X[:, 0]) + A * np.sin(X[:, 1]) ** 2 + B * X[:, 2] ** 4 * np.sin(X[:, 0])


# -- analytic checks ------------------------------------------------------------


def test_linear_gaussian_mean_and_std(design, openturns):
    """y = 2 x1 - x2 + 0.5 x3 of independent normals: mean and std exact."""
    ms = (Marginal("x1", "normal", 1.0, 2.0), Marginal("x2", "normal", -3.0, 0.5),
          Marginal("x3", "normal", 0.0, 1.0))
    sc = _scatter(design, ms)
    f = VectorFunction(lambda X: 2 * X[:, 0] - X[:, 1] + 0.5 * X[:, 2], sc.names, ("y",), vectorized=True)
    mean, std = 2 * 1.0 + 3.0, math.sqrt(4 * 4.0 + 0.25 + 0.25)
    r = propagate(sc, n=1024, seed=7, method="pce", func=f, progress=False, n_jobs=1)
    # QMC: 4 Monte Carlo standard errors (std / sqrt(n)); scrambled Sobol' on a linear
    # function does far better, so this fails only on a wrong transform (a unit of std)
    assert abs(r.stats["y"].mean - mean) < 4 * std / math.sqrt(1024)
    # the sample std has relative MC error ~ 1/sqrt(2 n) = 2.2 %: 4 of those
    assert abs(r.stats["y"].std / std - 1) < 4 / math.sqrt(2 * 1024)
    # PCE: degree >= 1 in Hermite germs represents a linear function of normals
    # exactly; least squares leaves rounding only (1e-9 relative: 1e3 x double eps x terms)
    assert r.pce.mean["y"] == pytest.approx(mean, rel=1e-9)
    assert r.pce.std["y"] == pytest.approx(std, rel=1e-9)
    var = {"x1": 16.0, "x2": 0.25, "x3": 0.25}
    for k, v in var.items():
        assert r.pce.S1["y"][k] == pytest.approx(v / std ** 2, abs=1e-9)  # same rounding argument


def test_lognormal_cov_gives_the_named_mean_and_cov(design):
    """A lognormal { cov } keeps the given mean and CoV (mu, sigma of the log derived)."""
    raw = {"parameters": {"k_56_z": {"dist": "lognormal", "cov": 0.2}}}
    sc = scatter_from_dict(raw, design)
    m = sc.marginals[0]
    nominal = design.parameters["k_56_z"].value
    # closed-form moments of scipy's lognorm: only rounding (1e-12 relative)
    assert m.mean == pytest.approx(nominal, rel=1e-12)
    assert m.std / m.mean == pytest.approx(0.2, rel=1e-12)


def test_ishigami_pce_and_qmc_converge(design, openturns):
    """Ishigami: PCE mean, std and Sobol' indices near exact at n = 1024; QMC mean and std."""
    ms = tuple(Marginal(f"x{i}", "uniform", -math.pi, math.pi) for i in (1, 2, 3))
    sc = _scatter(design, ms)
    f = VectorFunction(_ishigami, sc.names, ("y",), vectorized=True)
    r = propagate(sc, n=1024, seed=1, method="pce", func=f, progress=False, n_jobs=1, salib_n=512)
    p = r.pce
    assert p.degree == 10
    # measured errors at n = 1024 (seeds 1-3): mean <= 1.0e-4, std <= 1.1e-4, indices
    # <= 2e-5; tolerances 10x that
    assert abs(p.mean["y"] - 3.5) < 1e-3
    assert abs(p.std["y"] - math.sqrt(ISH_VAR)) < 1e-3
    for k in ISH_S1:
        assert abs(p.S1["y"][k] - ISH_S1[k]) < 2e-4
        assert abs(p.ST["y"][k] - ISH_ST[k]) < 2e-4
    assert p.q2_loo["y"] > 0.9999  # measured 0.99999 (1 - 8e-6); a wrong basis gives < 0.99
    # QMC: measured |mean error| <= 1.5e-3, |std error| <= 2.9e-2 (x3^4 has heavy tails);
    # 4 MC standard errors of the mean (0.47) would be too loose, so ~3x the measured
    assert abs(r.stats["y"].mean - 3.5) < 5e-3
    assert abs(r.stats["y"].std - math.sqrt(ISH_VAR)) < 0.1
    # SALib's S1, ST beside: the PCE's (near exact) inside SALib's 95 % bootstrap CIs,
    # widened by 0.02 for the CI's own error at 512 base rows
    for k in ISH_ST:
        for idx in ("S1", "ST"):
            est = r.salib["y"].get(k)
            assert abs(est.value(idx) - getattr(p, idx)["y"][k]) < est.conf(idx) + 0.02


def test_percentile_intervals_cover_at_their_nominal_rate():
    """Order-statistic 95 % CIs of the 5/50/95 % points of a standard normal, 400
    independent samples of 128 rows: coverage at least the nominal rate."""
    rng = np.random.default_rng(20240616)
    reps, n = 400, 128
    true = stats.norm.ppf([0.05, 0.5, 0.95])
    hits = np.zeros(3)
    for _ in range(reps):
        s = describe(rng.standard_normal(n))
        for j, p in enumerate(s.percentiles):
            lo = -math.inf if p.lower is None else p.lower
            hi = math.inf if p.upper is None else p.upper
            hits[j] += lo <= true[j] <= hi
    cover = hits / reps
    # the exact interval's coverage is >= 0.95 (binomial ranks); 3 binomial standard
    # errors of a 400-run estimate (0.011 each) below it
    assert np.all(cover >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / reps)), cover
    # and not vacuous: the intervals are bounded on both sides for the median
    assert describe(rng.standard_normal(n)).percentiles[1].lower is not None


def test_comfort_exceedance_of_each_annex_c_boundary():
    """Annex C's ranges overlap (0.315-0.63 and 0.5-1 share 0.5-0.63), so the study reports
    P(a_v > each range's lower end), not class shares: counts over the finite rows, one
    per boundary, non-increasing with the boundary, each with its basis named."""
    a = np.array([0.2, 0.5, 0.7, 1.2, 1.2, 3.0, np.nan])
    p = comfort_exceedance(a, "iso2631-1-comfort")
    assert list(p) == ["a_v > 0.315 m/s²", "a_v > 0.5 m/s²", "a_v > 0.8 m/s²", "a_v > 1.25 m/s²",
                       "a_v > 2 m/s²"]
    probs = [e["probability"] for e in p.values()]
    # 0.5 is not above 0.5 (strict): 5, 4, 3, 1, 1 of the 6 finite rows
    assert probs == pytest.approx([5 / 6, 4 / 6, 3 / 6, 1 / 6, 1 / 6], abs=1e-15)
    assert all(e["basis"] == "iso2631-1-comfort" for e in p.values())
    assert all(e["lower"] <= e["probability"] <= e["upper"] for e in p.values())


# -- scatter files --------------------------------------------------------------


@pytest.mark.parametrize("raw, message", [
    ({"parameter": {}}, "scatter file s.toml: unknown scatter key 'parameter'; did you mean 'parameters'"),
    ({"parameters": {"k_56_z": {"dist": "normal", "covv": 0.1}}},
     "scatter file s.toml [parameters] k_56_z: unknown key 'covv'; did you mean 'cov'"),
    ({"parameters": {"k_56_z": {"dist": "gauss", "cov": 0.1}}},
     "dist: expected one of 'normal', 'uniform', 'lognormal', got 'gauss'"),
    ({"parameters": {"k_56_zz": {"dist": "normal", "cov": 0.1}}}, "did you mean 'k_56_z'"),
    ({"parameters": {"k_56_z": {"dist": "normal", "cov": True}}}, "cov: expected a number in 1, got True"),
    ({"parameters": {"k_56_z": {"dist": "normal", "cov": 0.3}}}, "lower bounds"),
    ({"parameters": {"k_56_z": {"dist": "uniform", "bounds": [2.0, 1.0]}}}, "expected lower < upper"),
    ({"parameters": {"k_56_z": {"dist": "uniform", "cov": 0.1}}}, "expected only bounds, pct with dist = 'uniform'"),
    ({"parameters": {"k_56_z": {"dist": "lognormal", "mu": 13.0}}}, "expected mu and sigma"),
    ({"track": {"mix": {"fra4": 0.5, "fra5": 0.4}}}, "expected probabilities summing to 1, got 0.9"),
    ({"track": {"mix": {"fra9": 1.0}}}, "unknown track spectrum 'fra9'"),
    ({"speed": {"dist": "normal", "mean": 100.0, "cov": 0.5}}, "[speed]"),
    ({"passenger_mass": {"dist": "normal", "mean": 80.0, "std": 40.0}}, "expected masses > 0 kg"),
    ({"n": 100, "speed": {"dist": "uniform", "bounds": [90.0, 110.0]}}, "n: expected a power of 2"),
    ({"outputs": ["a_vv"], "speed": {"dist": "uniform", "bounds": [90.0, 110.0]}}, "did you mean 'a_v'"),
    ({}, "expected at least one uncertain input"),
])
def test_scatter_file_errors_are_one_line(tmp_path, design, raw, message):
    from pathlib import Path

    with pytest.raises(ridecore.ParameterError) as err:
        scatter_from_dict(raw, design, path=Path(tmp_path / "s.toml"))
    text = str(err.value)
    assert message in text and "\n" not in text


def test_scatter_loads_with_every_kind_of_input(design, scatter_file):
    sc = load_scatter(scatter_file, design)
    assert PASSENGER in sc.names and ridecore.engine.SPEED in sc.names and TRACK in sc.names
    assert sum(p for _, p in sc.tracks) == pytest.approx(1.0, abs=1e-12)  # 3 decimals: rounding
    X = sc.inputs(np.full((1, sc.dimension), 0.5))
    assert X[0, sc.names.index(PASSENGER)] == pytest.approx(85.0, rel=1e-12)  # mid of 50-120 kg
    assert X[0, sc.names.index(TRACK)] == 1  # u = 0.5 falls in fra5's (0.3, 0.8]


def test_cli_refuses_bad_options_without_a_run_folder(tmp_path, capsys, scatter_file):
    out = tmp_path / "out"
    assert main(["paper", str(scatter_file), "--n", "30", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ride: error: --n: expected a power of 2") and "\n" not in err
    # a track mix gets one chaos per spectrum (issue 27); a degree its rows cannot hold is refused
    assert main(["paper", str(scatter_file), "--method", "pce", "--degree", "30", "--out", str(out)]) == 2
    assert "one chaos per track spectrum" in capsys.readouterr().err
    assert main(["paper", "nosuch", "--out", str(out)]) == 2
    assert "scatter" in capsys.readouterr().err
    assert not out.exists()


# -- the paper design through the engine -----------------------------------------


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory, scatter_file):
    """``ride uncertainty paper SCATTER --n 32`` with 2 workers (store in its folder)."""
    out = tmp_path_factory.mktemp("unc")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["paper", str(scatter_file), "--n", "32", "--jobs", "2", "--out", str(out), "--json"])
    assert rc == 0
    return out, json.loads(buf.getvalue())


def test_paper_run_files_and_probabilities(paper_run):
    out, doc = paper_run
    folder = out / next(p.name for p in out.iterdir())
    for f in ("uncertainty.json", "statistics.csv", "probabilities.csv", "samples.csv",
              "distribution.png", "evaluations.jsonl", "study.json"):
        assert (folder / f).is_file(), f
    json.loads((folder / "uncertainty.json").read_text(), parse_constant=pytest.fail)  # strict JSON
    assert doc["n"] == 32 and doc["failed"] == 0
    # the exceedance of the Annex C boundaries can only fall as the boundary rises
    ex = [e["probability"] for e in doc["comfort_exceedance"].values()]
    assert ex == sorted(ex, reverse=True) and doc["basis"]["name"] == doc["comfort_exceedance"][
        "a_v > 0.315 m/s²"]["basis"]
    for o in ("working_space.primary_z", "working_space.bolster_z"):
        e = doc["working_space_exceeded"][o]
        assert 0.0 <= e["lower"] <= e["probability"] <= e["upper"] <= 1.0
    s = doc["statistics"]["a_v"]
    p5, p50, p95 = s["percentiles"]
    assert s["min"] <= p5["value"] <= p50["value"] <= p95["value"] <= s["max"]
    assert p50["lower"] <= p50["value"] <= p50["upper"]


def test_same_seed_same_result_with_one_worker_and_on_resume(paper_run, design, scatter_file):
    out, doc = paper_run
    sc = load_scatter(scatter_file, design)
    one = propagate(sc, n=32, seed=doc["seed"], n_jobs=1, progress=False)
    folder = out / next(p.name for p in out.iterdir())
    Y2 = np.array([[math.nan if v == "" else float(v) for v in line.split(",")[1 + sc.dimension:-1]]
                   for line in (folder / "samples.csv").read_text().splitlines()[1:]])
    assert Y2.tobytes() == one.Y.tobytes()  # bit-identical: the engine's fixed chunks
    again = propagate(sc, n=32, seed=doc["seed"], n_jobs=2, progress=False, run_dir=folder)
    assert again.batch.n_computed == 0  # every row from the store, validated bit for bit
    assert again.Y.tobytes() == one.Y.tobytes()


def test_cli_takes_the_shared_figure_and_axis_factor_flags(tmp_path, capsys):
    """--axis-factors changes the a_v it propagates and the JSON says which set;
    --figure-format writes that format; a bad --dpi is one line before any folder."""
    import json

    from studies._cli_uncertainty import main

    for fs in ("paper", "iso-comfort-seat"):
        assert main(["paper", "paper", "--n", "8", "--jobs", "1", "--axis-factors", fs, "--figure-format", "svg",
                     "--out", str(tmp_path / fs)]) == 0
    capsys.readouterr()
    docs = {fs: json.loads(next((tmp_path / fs).glob("*/uncertainty.json")).read_text())
            for fs in ("paper", "iso-comfort-seat")}
    assert {fs: d["axis_factor_set"] for fs, d in docs.items()} == {"paper": "paper",
                                                                  "iso-comfort-seat": "iso-comfort-seat"}
    assert next((tmp_path / "paper").glob("*/distribution.svg")).read_bytes().lstrip().startswith(b"<?xml")
    bad = tmp_path / "bad"
    assert main(["paper", "paper", "--n", "8", "--dpi", "5", "--out", str(bad)]) == 2
    assert "--dpi" in capsys.readouterr().err and not bad.exists()
