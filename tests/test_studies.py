"""Sensitivity studies: study files and their errors, the SALib methods on analytic
functions, failed-row handling, convergence checks, a real Sobol' run on the seat
preset, and a study killed part-way that resumes to the same indices."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from SALib.test_functions import Ishigami

from ridecore import ParameterError
from ridecore.cli import main
from ridecore.engine import VectorFunction, evaluate_batch
from studies import (
    MethodSettings,
    ParameterSpec,
    analyse,
    convergence,
    generate_sample,
    load_study,
    preset_names,
    run_study,
)

ISHIGAMI_S1 = (0.3139, 0.4424, 0.0)  # a = 7, b = 0.1; Saltelli et al. (2008) ch. 4
ISHIGAMI_ST = (0.5576, 0.4424, 0.2437)
X3 = [ParameterSpec(f"x{i}", -np.pi, np.pi) for i in (1, 2, 3)]


def _ishigami_Y(ms, seed=5, params=X3):
    X = generate_sample(ms, params, seed)
    return X, Ishigami.evaluate(X)[:, None]


def _write(tmp_path: Path, body: str, name="study.toml") -> Path:
    p = tmp_path / name
    p.write_text(body)
    return p


SMALL = """
name = "small"
design = "paper"
outputs = ["a_v"]
seed = 7
[method]
name = "sobol"
n = 16
[parameters]
k_23_z = { pct = 20 }
c_23_z = { bounds = [800.0, 1300.0], dist = "logunif" }
"""


# ---------------------------------------------------------------------------
# study files
# ---------------------------------------------------------------------------


def test_presets_load_and_sample():
    assert set(preset_names()) >= {"seat", "suspension", "human", "carbody", "all"}
    for name in preset_names():
        s = load_study(name)
        X = s.sample()
        lo = np.array([p.lower for p in s.parameters])
        hi = np.array([p.upper for p in s.parameters])
        assert X.shape[1] == len(s.parameters)
        assert np.all(X >= lo) and np.all(X <= hi)  # every sample inside its bounds
    assert 18 <= len(load_study("all").parameters) <= 24  # the "twenty-odd" of the issue
    sus = {p.name for p in load_study("suspension").parameters}
    assert {"k_56_z", "c_56_z", "k_56_y", "k_45_z", "c_45_z", "k_45_y", "c_45_y"} <= sus


def test_pct_bounds_and_logunif():
    s = load_study("seat")
    k = next(p for p in s.parameters if p.name == "k_23_z")
    assert (k.lower, k.upper) == pytest.approx((25.5e3 * 0.7, 25.5e3 * 1.3), rel=1e-12)
    X = s.sample()
    j = s.names.index("k_23_y")  # log-uniform on [10, 60] kN/m
    # the log-uniform median is the geometric mean sqrt(10*60) = 24.5 kN/m (the
    # uniform one would be 35); 2560 draws put the sample median within ~3 %
    assert np.median(X[:, j]) == pytest.approx(np.sqrt(10e3 * 60e3), rel=0.05)


def test_same_seed_same_sample_and_hash_changes_with_bounds(tmp_path):
    a = load_study(_write(tmp_path, SMALL))
    b = load_study(_write(tmp_path, SMALL, "b.toml"))
    assert np.array_equal(a.sample(), b.sample())
    assert not np.array_equal(a.sample(), a.with_changes(seed=8).sample())
    c = load_study(_write(tmp_path, SMALL.replace("pct = 20", "pct = 25"), "c.toml"))
    from ridecore.engine import study_hash

    assert study_hash(a.hash_payload(a.sample())) == study_hash(b.hash_payload(b.sample()))
    assert study_hash(a.hash_payload(a.sample())) != study_hash(c.hash_payload(c.sample()))
    # the resolved study a run folder records reloads to the same study
    d = load_study(_write(tmp_path, a.to_toml(), "recorded.toml"))
    assert study_hash(d.hash_payload(d.sample())) == study_hash(a.hash_payload(a.sample()))


BAD = [
    ("k_23_zz = { pct = 20 }", "unknown parameter 'k_23_zz'; did you mean 'k_23_z'"),
    ("k_23_z = { bounds = [3.0e4, 2.0e4] }", "k_23_z: expected lower bound < upper bound"),
    ("k_23_z = { bounds = [2.0e4, 2.0e4] }", "expected lower bound < upper bound"),
    ("k_23_z = { bounds = [-1.0e3, 3.0e4] }", "k_23_z: expected bounds > 0 for a stiffness"),
    ("m_3 = { pct = 120 }", "m_3: expected bounds > 0 for a mass"),
    ("c_23_z = { bounds = [-5.0, 10.0] }", "c_23_z: expected bounds >= 0 for a damping"),
    ("y_23 = { pct = 10 }", "y_23: expected a non-zero nominal"),
    ("y_23 = { bounds = [-1.0, 1.0], dist = \"logunif\" }", "log-uniform"),
    ("k_23_z = { bounds = [1.0, 2.0], dist = \"lognormal\" }", "k_23_z dist: expected one of"),
    ("k_23_z = { pct = 20, bounds = [1.0, 2.0] }", "exactly one of pct or bounds, got both"),
    ("k_23_z = { pcnt = 20 }", "did you mean 'pct'"),
    ("k_23_z = 20", "expected { pct = ... } or { bounds = [lo, hi] }"),
]


@pytest.mark.parametrize("line,message", BAD)
def test_invalid_parameters_fail_before_running(tmp_path, capsys, line, message):
    body = SMALL.split("[parameters]")[0] + "[parameters]\n" + line + "\n"
    path = _write(tmp_path, body)
    with pytest.raises(ParameterError, match=_re(message)):
        load_study(path)
    out = tmp_path / "runs"
    assert main(["sensitivity", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ride: error: ") and message in err and "Traceback" not in err
    assert not out.exists()  # nothing ran, no run folder


@pytest.mark.parametrize("old,new,message", [
    ('outputs = ["a_v"]', 'outputs = ["a_vv"]', "unknown output 'a_vv'"),
    ('n = 16', 'n = 20', "power of 2"),
    ('n = 16', 'n = 16\nsecond_ordr = true', "did you mean 'second_order'"),
    ('name = "sobol"', 'name = "sobel"', "method: expected one of"),
    ('name = "sobol"\nn = 16', 'name = "efast"\nn = 40', "more than 4 M^2 = 64"),
    ('seed = 7', 'seed = -1', "seed: expected a non-negative integer"),
    ('design = "paper"', 'design = "papr"', "did you mean 'paper'"),
    ('outputs', 'paramters = 1\noutputs', "did you mean 'parameters'"),
    ('[method]', '[method', "invalid TOML"),
])
def test_invalid_study_files(tmp_path, old, new, message):
    path = _write(tmp_path, SMALL.replace(old, new, 1))
    with pytest.raises(ParameterError, match=_re(message)):
        load_study(path)


def test_unknown_preset_suggests(capsys):
    assert main(["sensitivity", "suspensoin"]) == 2
    assert "did you mean 'suspension'" in capsys.readouterr().err


def _re(s: str) -> str:
    import re

    return re.escape(s)


# ---------------------------------------------------------------------------
# methods on analytic functions (no model)
# ---------------------------------------------------------------------------


def test_morris_ranks_ishigami():
    ms = MethodSettings(name="morris", n=40)
    X, Y = _ishigami_Y(ms)
    r = analyse(ms, X3, X, Y, ["y"], seed=5)["y"]
    mu = {p.parameter: p.value("mu_star") for p in r.parameters}
    sig = {p.parameter: p.value("sigma") for p in r.parameters}
    # x3 acts only through its interaction with x1 (b x3^4 sin x1): mu ~ 0, sigma large
    assert abs(r.get("x3").value("mu")) < 0.5 * mu["x3"]
    assert sig["x3"] > mu["x3"]
    # x2 (7 sin^2 x2) and x1 dominate; x3's mu* is the smallest
    assert min(mu, key=mu.get) == "x3"


def test_efast_and_rbd_fast_recover_ishigami():
    ms = MethodSettings(name="efast", n=513)
    X, Y = _ishigami_Y(ms)
    r = analyse(ms, X3, X, Y, ["y"], seed=5)["y"]
    for j, p in enumerate(X3):
        # eFAST's bias at N=513 is ~0.03 (spectral leakage into the omega/2 band)
        assert r.get(p.name).value("S1") == pytest.approx(ISHIGAMI_S1[j], abs=0.05)
        assert r.get(p.name).value("ST") == pytest.approx(ISHIGAMI_ST[j], abs=0.05)
    ms = MethodSettings(name="rbd-fast", n=2000)
    X, Y = _ishigami_Y(ms)
    r = analyse(ms, X3, X, Y, ["y"], seed=5)["y"]
    for j, p in enumerate(X3):
        v, c = r.get(p.name).value("S1"), r.get(p.name).conf("S1")
        assert abs(v - ISHIGAMI_S1[j]) <= c + 0.02  # 95 % CI, +0.02 for the 1-in-20 miss


def test_delta_given_data_bounds_and_order():
    ms = MethodSettings(name="delta", n=200, num_resamples=10)  # delta is slow: keep it small
    X, Y = _ishigami_Y(ms)
    # a dummy input that the function ignores has delta ~ the estimator's bias only
    dummy = np.random.default_rng(1).uniform(-np.pi, np.pi, len(X))
    params = X3 + [ParameterSpec("dummy", -np.pi, np.pi)]
    r = analyse(ms, params, np.column_stack([X, dummy]), Y, ["y"], seed=5)["y"]
    d = {p.parameter: p.value("delta") for p in r.parameters}
    assert all(0.0 <= v <= 1.0 for v in d.values())  # delta is half an L1 distance of pdfs
    assert r.ranked()[-1].parameter == "dummy"


def test_failed_rows_dropped_by_blocks_and_filled_for_efast():
    def f(x):
        if x[0] > 2.8:  # a region where the "model" fails, like an unstable design
            raise ParameterError("x1: expected <= 2.8, got more")
        return ishigami_row(x)

    ms = MethodSettings(name="sobol", n=256)
    X = generate_sample(ms, X3, 3)
    b = evaluate_batch(VectorFunction(f, ("x1", "x2", "x3")), X, backend="sequential",
                       progress=False)
    assert 0 < b.n_failed < X.shape[0] // 4
    r = analyse(ms, X3, X, b.Y, ["y"], seed=3)["y"]
    blocks = b.Y[:, 0].reshape(-1, 5)
    n_bad_blocks = int((~np.isfinite(blocks)).any(axis=1).sum())
    assert r.n_dropped == 5 * n_bad_blocks and r.n_rows == X.shape[0] - r.n_dropped
    assert "base block" in r.note
    assert np.all(np.isfinite([p.value("ST") for p in r.parameters]))

    for name, n, unit in (("morris", 40, 4), ("rbd-fast", 400, 1)):
        ms = MethodSettings(name=name, n=n)
        X = generate_sample(ms, X3, 3)
        b = evaluate_batch(VectorFunction(f, ("x1", "x2", "x3")), X, backend="sequential",
                           progress=False)
        r = analyse(ms, X3, X, b.Y, ["y"], seed=3)["y"]
        units = b.Y[:, 0].reshape(-1, unit)  # Morris: whole trajectories of D + 1 rows go
        assert r.n_dropped == unit * int((~np.isfinite(units)).any(axis=1).sum()) > 0
        assert np.all(np.isfinite([p.value(r.info.rank_by) for p in r.parameters]))

    ms = MethodSettings(name="efast", n=129)
    X = generate_sample(ms, X3, 3)
    b = evaluate_batch(VectorFunction(f, ("x1", "x2", "x3")), X, backend="sequential",
                       progress=False)
    r = analyse(ms, X3, X, b.Y, ["y"], seed=3)["y"]
    assert r.n_dropped == b.n_failed > 0 and "interpolation" in r.note
    assert np.all(np.isfinite([p.value("S1") for p in r.parameters]))


def ishigami_row(x):
    return Ishigami.evaluate(np.asarray(x, dtype=float)[None, :])


def test_convergence_warns_when_unsettled_and_not_when_settled():
    ms = MethodSettings(name="sobol", n=16)
    X, Y = _ishigami_Y(ms)
    c = convergence(ms, X3, X, Y, ["y"], seed=5)
    assert c.available and c.outputs[0].n == (4, 8, 16)
    assert not c.outputs[0].ci_settled and c.warnings  # N=16: CIs of ~0.3

    lin = [ParameterSpec("a", 0.0, 1.0), ParameterSpec("b", 0.0, 1.0)]
    ms = MethodSettings(name="sobol", n=4096)
    X = generate_sample(ms, lin, 5)
    Y = (3.0 * X[:, 0] + X[:, 1])[:, None]  # ST = 0.9, 0.1 exactly, additive
    c = convergence(ms, lin, X, Y, ["y"], seed=5)
    assert c.settled and not c.warnings
    assert c.outputs[0].values["a"][-1] == pytest.approx(0.9, abs=0.05)  # within ci_tol


# ---------------------------------------------------------------------------
# the real model
# ---------------------------------------------------------------------------


@pytest.mark.slow
def test_seat_preset_small_sobol_run(tmp_path):
    study = load_study("seat").with_changes(n=16)
    res = run_study(study, run_dir=tmp_path, n_jobs=2, progress=False)
    assert res.n_evaluations == 16 * (len(study.parameters) + 2)
    assert res.n_failed == 0
    for out, r in res.indices.items():
        for p in r.parameters:
            s1, c1 = p.value("S1"), p.conf("S1")
            st, ct = p.value("ST"), p.conf("ST")
            # variance fractions: in [0, 1] up to their bootstrap CI, and S1 <= ST;
            # plus 0.01 (1 % of the variance) because a 95 % CI misses an index near
            # 0 about once in 20 and there are 64 estimates here
            tol = 0.01
            assert -c1 - tol <= s1 <= 1 + c1 + tol, (out, p.parameter, s1, c1)
            assert -ct - tol <= st <= 1 + ct + tol, (out, p.parameter, st, ct)
            assert s1 <= st + c1 + ct + tol, (out, p.parameter, s1, st)
    # the seat sits on the centre line (y_23 = 0) of a symmetric coach, so vertical
    # and lateral motions decouple: lateral seat values cannot change a_wz, vertical
    # ones cannot change a_wy (the rows are bit-identical, so ST is exactly 0)
    assert res.indices["a_wz"].get("k_23_y").value("ST") == 0.0
    assert res.indices["a_wy"].get("k_23_z").value("ST") == 0.0
    assert res.indices["a_wy"].ranked()[0].parameter in {"k_23_y", "c_23_y"}
    assert (tmp_path / "evaluations.jsonl").exists()


def _store_rows(path: Path) -> list[int]:
    rows = []
    for line in path.read_text().splitlines()[1:]:
        try:
            rows.append(json.loads(line)["row"])
        except json.JSONDecodeError:
            pass
    return rows


@pytest.mark.slow
def test_killed_study_resumes_to_same_indices(tmp_path, capsys):
    # 128 rows in 8 sequential chunks of 16: long enough to kill after the first chunk
    study = _write(tmp_path, SMALL.replace("n = 16", "n = 32"))
    out = tmp_path / "runs"
    n_rows = 32 * 4
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(
        [sys.executable, "-m", "ridecore", "sensitivity", str(study), "--out", str(out),
         "--jobs", "1", "--backend", "sequential", "--no-figures"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        deadline = time.monotonic() + 120
        store = None
        while time.monotonic() < deadline:
            found = list(out.glob("*/evaluations.jsonl"))
            if found and len(_store_rows(found[0])) >= 2:
                store = found[0]
                break
            assert proc.poll() is None, "the study finished before it could be killed"
            time.sleep(0.01)
        assert store is not None
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    done = len(_store_rows(store))
    assert 2 <= done < n_rows

    assert main(["sensitivity", str(study), "--resume", "--out", str(out), "--json",
                 "--no-figures"]) == 0
    resumed = json.loads(capsys.readouterr().out)
    rows = _store_rows(store)
    assert sorted(rows) == list(range(n_rows))  # every row exactly once
    assert resumed["evaluations"] == n_rows and resumed["failed"] == 0
    assert f"{n_rows - done} computed" in resumed["summary"]

    assert main(["sensitivity", str(study), "--out", str(tmp_path / "fresh"), "--json",
                 "--no-figures"]) == 0
    fresh = json.loads(capsys.readouterr().out)
    assert fresh["indices"] == resumed["indices"]  # bit-identical Y -> identical indices
    assert fresh["hash"] == resumed["hash"]
    assert set(fresh["indices"]["a_v"]) == {"k_23_z", "c_23_z"}
    assert set(fresh["indices"]["a_v"]["k_23_z"]) == {"S1", "S1_conf", "ST", "ST_conf"}
    assert {"convergence", "summary", "failed", "evaluations"} <= set(fresh)

    folder = Path(resumed["output_dir"])
    for f in ("indices.csv", "indices.json", "sample.csv", "results.csv", "study.toml"):
        assert (folder / f).exists(), f
    # a given-data method reuses these evaluations without running the model
    assert main(["sensitivity", str(study), "--method", "rbd-fast", "--given", str(folder),
                 "--out", str(tmp_path / "given"), "--json", "--no-figures"]) == 0
    given = json.loads(capsys.readouterr().out)
    assert given["evaluations"] == n_rows and "no evaluation" in given["summary"]
    assert set(given["indices"]["a_v"]["c_23_z"]) == {"S1", "S1_conf"}


def test_resume_without_matching_folder_fails(tmp_path, capsys):
    study = _write(tmp_path, SMALL)
    assert main(["sensitivity", str(study), "--resume", "--out", str(tmp_path)]) == 2
    assert "--resume: expected a run folder of study small-sobol" in capsys.readouterr().err


def test_the_indices_figure_names_bars_short_and_describes_them_once(tmp_path):
    """indices.png (issue 26): ticks are the parameters' short names, ranked (largest
    total index on top); each description is in the figure's key once, not in every
    panel; the figure stays within a page's width."""
    import matplotlib.text

    from studies._report import indices_figure

    study = load_study("seat").with_changes(n=8)  # 56 evaluations: the figure's layout, not the indices
    res = run_study(study, n_jobs=1, progress=False)
    fig = indices_figure(None, res)
    texts = [t.get_text() for t in fig.findobj(matplotlib.text.Text)]
    for ax, r in zip(fig.axes, res.indices.values()):
        ticks = [t.get_text() for t in ax.get_yticklabels()]
        assert ticks == [p.parameter for p in r.ranked()[::-1]]
    for name in study.names:
        assert sum(t.count(f"{name}: ") for t in texts) == 1
    assert fig.get_figwidth() <= 13.0  # 4 panels: 1400 px at the default 110 dpi, against 1892 before
