"""Hostile input, third round (issue 27), class 3: surrogates that do not fit.

A degree the sample cannot support is refused before anything is evaluated or any
run folder made (naming the degree, the terms and the rows; per track spectrum for a
mix); every chaos states its leave-one-out Q2 and is flagged below 0.5 and refused
(moments and indices None, the sample's own beside) below 0; the shipped scatter
file, a track mix, runs with --method pce as one chaos per track spectrum.
"""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import ridecore
from ridecore import Marginal, ParameterError, Scatter, load_scatter
from studies._cli_uncertainty import main
from studies._uncertainty import PCE_Q2_FLAG, PCE_Q2_REFUSE, check_pce_plan, fit_pce

pytest.importorskip("openturns")
PAPER = ridecore.load_design("paper")
MS = tuple(Marginal(f"x{i}", "uniform", -1.0, 1.0) for i in (1, 2, 3))


def _fit(kind: str, n: int = 128, degree=None):
    rng = np.random.default_rng(5)
    U = rng.random((n, 3))
    Z = 2.0 * U - 1.0
    y = {"fits": Z[:, 0] + 0.5 * Z[:, 1] ** 2,
         "poor": Z[:, 0] + 0.6 * rng.standard_normal(n),
         "refused": rng.standard_normal(n)}[kind]
    return fit_pce(MS, U, y[:, None], ("y",), degree)


@pytest.mark.parametrize("kind", ["fits", "poor", "refused"])
def test_class3_every_fit_states_whether_it_represents_its_rows(kind):
    p = _fit(kind, degree=2 if kind == "fits" else 3)
    assert p.verdict["y"] == kind, p.q2_loo
    q2 = p.q2_loo["y"]
    assert (q2 >= PCE_Q2_FLAG) if kind == "fits" else (q2 < PCE_Q2_FLAG)
    if kind == "refused":
        assert q2 < PCE_Q2_REFUSE
        assert p.mean["y"] is None and p.std["y"] is None and set(p.ST["y"].values()) == {None}
    else:
        assert math.isfinite(p.mean["y"]) and math.isfinite(p.std["y"])
    warns = p.warnings()
    assert bool(warns) == (kind != "fits")
    for w in warns:
        assert "\n" not in w and re.search(r"degree \d+, \d+ terms, 128 rows\): leave-one-out Q2 -?\d", w), w
        assert f"the sample's mean {p.sample_mean['y']:.4g}, std {p.sample_std['y']:.4g}" in w
    doc = p.to_dict()
    json.dumps(doc, allow_nan=False)  # strict JSON: None where refused, never NaN
    assert doc["verdict"] == {"y": kind} and doc["q2_thresholds"] == {"flag": 0.5, "refuse": 0.0}


def _one_track():
    return Scatter("analytic", "", PAPER, MS, (("paper", 1.0),), ("y",), None, None, 100.0)


@pytest.mark.parametrize("n, degree, pattern", [
    (64, 20, r"^--degree: a total degree 20 in 3 inputs has 1771 terms, which needs at least 3542 rows .*got 64 rows"),
    (64, 30, r"^--degree: a total degree 30 in 3 inputs has 5456 terms"),
    (16, 3, r"^--degree: a total degree 3 in 3 inputs has 20 terms, .*got 16 rows"),
    (4, None, r"^--method pce: expected at least 8 evaluated rows for a degree-1 chaos in 3 inputs, got 4"),
    (64, 0, r"^--degree: expected an integer >= 1, got 0"),
    (64, True, r"^--degree: expected an integer >= 1, got True"),
])
def test_class3_a_degree_the_sample_cannot_support_is_refused_before_fitting(n, degree, pattern):
    with pytest.raises(ParameterError, match=pattern):
        check_pce_plan(_one_track(), n, 1, degree)


def test_class3_a_mix_names_the_track_whose_rows_are_too_few():
    sc = load_scatter("paper", PAPER)
    rows = check_pce_plan(sc, 128, sc.seed, None)
    assert set(rows) == {"fra4", "fra5", "fra6"} and sum(rows.values()) == 128
    with pytest.raises(ParameterError, match=r"got 12 \(raise --n\) \(track fra6: 12 of the 64 rows, one chaos "
                                             r"per track spectrum\)$"):
        check_pce_plan(sc, 64, sc.seed, None)


@pytest.mark.parametrize("argv", [["--degree", "30"], ["--degree", "20", "--n", "64"], ["--n", "64"]])
def test_class3_refused_before_the_run_folder(tmp_path, capsys, argv):
    out = tmp_path / "out"
    assert main(["paper", "paper", "--method", "pce", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ride: error: ") and "Traceback" not in err[0], err
    assert not out.exists()


def test_class3_the_shipped_scatter_runs_with_pce_one_chaos_per_track(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["paper", "paper", "--method", "pce", "--n", "128", "--out", str(out), "--no-figures"]) == 0
    text = capsys.readouterr()
    folder = next(out.iterdir())
    doc = json.loads((folder / "uncertainty.json").read_text())
    assert doc["pce"] is None and set(doc["pce_by_track"]) == {"fra4", "fra5", "fra6"}
    for track, p in doc["pce_by_track"].items():
        assert p["rows"] >= 16 and set(p["verdict"]) == set(doc["scatter"]["outputs"])
        for o, v in p["verdict"].items():
            assert (p["q2_loo"][o] is not None and p["q2_loo"][o] >= 0.5) == (v == "fits")
            if v != "fits":  # every flagged fit is in the warnings, with the sample beside it
                assert any(f"on track {track} of {o}" in w and "the sample's mean" in w for w in doc["warnings"])
    assert "polynomial chaos on track fra5" in text.out
    assert (folder / "indices_by_track.csv").is_file()


def _half_fails(x):
    if x[0] > 0.0:
        raise ParameterError("x1: expected at most 0, got a positive value (a test's failing row)")
    return float(x[0] + x[1])


def test_class3_failed_rows_that_leave_too_few_give_a_warning_not_a_late_refusal():
    """The plan passes on n rows; the failed rows leave fewer than the degree needs: no
    chaos, one warning naming why, the sample's statistics reported (a refusal here
    would come after the run folder and every evaluation)."""
    from ridecore.engine import VectorFunction
    from studies._uncertainty import propagate

    f = VectorFunction(_half_fails, ("x1", "x2", "x3"), ("y",))
    r = propagate(_one_track(), n=32, seed=1, method="pce", func=f, progress=False, n_jobs=1, degree=2)
    assert r.pce is None and r.n_failed == 16
    assert any(w.startswith("polynomial chaos not fitted (16 failed rows left too few): --degree: a total degree 2 "
                            "in 3 inputs has 10 terms") for w in r.warnings), r.warnings
    assert math.isfinite(r.stats["y"].mean)
