"""Hostile input, third round (issue 27): the library entry points, unbounded work,
the stores a resumed command writes, events the time step cannot see, messages.

Each class is a parametrised table of calls with the error they must end in (a
RideCoreError whose one-line message matches the pattern: the parameter's name,
the value or its type, and what was expected) or the result they must give.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

import ridecore
from ridecore import ParameterError, RideCoreError, load_design
from ridecore._scatter import scatter_from_dict
from ridecore.engine import RideFunction, VectorFunction, evaluate_batch

PAPER = load_design("paper")
RF = RideFunction(PAPER, ("k_56_z",), ("a_v",))


def _refused(call, pattern: str, kind: type = ParameterError) -> str:
    with pytest.raises(RideCoreError) as info:
        call()
    text = str(info.value)
    assert isinstance(info.value, kind), (type(info.value), text)
    assert text and "\n" not in text
    assert re.search(pattern, text), text
    return text


# ---------------------------------------------------------------------------
# class 6: the library API misused
# ---------------------------------------------------------------------------

CLASS6 = {
    "rf-X-3d": (lambda: RF(np.full((2, 1, 1), 6e5)), r"^X: expected a 2-d array .*shape \(2, 1, 1\)"),
    "rf-X-strings": (lambda: RF([["a"], ["b"]]), r"^X: expected .*real numbers.*got strings"),
    "rf-X-numeric-strings": (lambda: RF([["6e5"]]), r"^X: .*got strings"),
    "rf-X-objects": (lambda: RF([[None]]), r"^X: .*got objects"),
    "rf-X-bools": (lambda: RF([[True]]), r"^X: .*got booleans"),
    "rf-X-ragged": (lambda: RF([[1.0], [1.0, 2.0]]), r"^X: expected a 2-d array"),
    "rf-X-columns": (lambda: RF(np.ones((2, 3))), r"^X: expected 1 columns .*shape \(2, 3\)"),
    "rf-names-string": (lambda: RideFunction(PAPER, "k_56_z"), r"^names: expected a sequence of names.*'k_56_z'"),
    "rf-names-ints": (lambda: RideFunction(PAPER, (3,)), r"^names: expected names \(strings\), got 3"),
    "rf-outputs-string": (lambda: RideFunction(PAPER, ("k_56_z",), "a_v"), r"^outputs: expected a sequence"),
    "rf-base-name": (lambda: RideFunction("paper", ("k_56_z",)), r"^base: expected a Design.*'paper'"),
    "rf-n-freq-string": (lambda: RideFunction(PAPER, ("k_56_z",), n_freq="x"), r"^n_freq: expected an integer"),
    "rf-n-freq-float": (lambda: RideFunction(PAPER, ("k_56_z",), n_freq=300.5), r"^n_freq: .*got 300\.5"),
    "rf-speeds-string": (lambda: RideFunction(PAPER, ("k_56_z",), speeds_kmh="100"), r"^speeds_kmh: expected"),
    "rf-speeds-bool": (lambda: RideFunction(PAPER, ("k_56_z",), speeds_kmh=(True,)), r"^speeds_kmh: .*boolean"),
    "rf-track-int": (lambda: RideFunction(PAPER, ("k_56_z",), track=3), r"^track: expected"),
    "vf-X-3d": (lambda: VectorFunction(lambda x: x[0], ("a",))(np.ones((2, 1, 1))), r"^X: expected a 2-d"),
    "batch-n-jobs-string": (lambda: evaluate_batch(RF, [[6e5]], n_jobs="two", progress=False),
                            r"^n_jobs: expected an integer number of workers, got 'two'"),
    "batch-n-jobs-float": (lambda: evaluate_batch(RF, [[6e5]], n_jobs=1.5, progress=False), r"^n_jobs: .*1\.5"),
    "batch-n-jobs-bool": (lambda: evaluate_batch(RF, [[6e5]], n_jobs=True, progress=False), r"^n_jobs: .*True"),
    "batch-n-jobs-zero": (lambda: evaluate_batch(RF, [[6e5]], n_jobs=0, progress=False), r"^n_jobs: .*at least 1"),
    "batch-chunk-string": (lambda: evaluate_batch(RF, [[6e5]], chunk_size="8", progress=False), r"^chunk_size:"),
    "batch-fn-int": (lambda: evaluate_batch(42, [[6e5]]), r"^fn: expected a model callable .*got 42"),
    "batch-fn-function": (lambda: evaluate_batch(len, [[6e5]]), r"^fn: expected a model callable"),
    "batch-X-strings": (lambda: evaluate_batch(RF, [["x"]], progress=False), r"^X: .*strings"),
    "batch-store-path": (lambda: evaluate_batch(RF, [[6e5]], store="s.jsonl", progress=False), r"^store: expected"),
    "scatter-design-name": (lambda: scatter_from_dict({"parameters": {}}, "paper"),
                            r"^design: expected a Design.*'paper'"),
    "scatter-data-list": (lambda: scatter_from_dict([1], PAPER), r"^data: expected .*mapping"),
    "overrides-string": (lambda: PAPER.with_overrides("m_3"), r"^overrides: expected a mapping.*'m_3' \(a string\)"),
    "overrides-pairs": (lambda: PAPER.with_overrides([("m_3", 1.0)]), r"^overrides: expected a mapping.*an array"),
    "overrides-int-key": (lambda: PAPER.with_overrides({3: 1.0}), r"^overrides: expected string keys.*3"),
    "overrides-bool-value": (lambda: PAPER.with_overrides({"m_3": True}), r"^m_3: .*boolean"),
    "evaluate-speed-bool": (lambda: ridecore.evaluate(PAPER, speed_kmh=True), r"^speed_kmh: .*True \(a boolean\)"),
    "evaluate-speed-string": (lambda: ridecore.evaluate(PAPER, speed_kmh="100"), r"^speed_kmh: .*'100' \(a string\)"),
    "evaluate-speed-numpy-bool": (lambda: ridecore.evaluate(PAPER, speed_kmh=np.bool_(True)), r"^speed_kmh: .*bool"),
    "evaluate-n-freq-float": (lambda: ridecore.evaluate(PAPER, n_freq=300.5), r"^n_freq: .*300\.5 \(a float\)"),
    "evaluate-n-freq-integral-float": (lambda: ridecore.evaluate(PAPER, n_freq=300.0), r"^n_freq: .*300\.0"),
    "evaluate-n-freq-bool": (lambda: ridecore.evaluate(PAPER, n_freq=True), r"^n_freq: .*True \(a boolean\)"),
    "evaluate-n-freq-string": (lambda: ridecore.evaluate(PAPER, n_freq="300"), r"^n_freq: .*'300'"),
    "evaluate-n-freq-small": (lambda: ridecore.evaluate(PAPER, n_freq=10), r"^n_freq: .*at least 50, got 10"),
    "evaluate-rows-names-string": (lambda: ridecore.evaluate_rows(PAPER, "k_56_z", [[6e5]]), r"^names: expected"),
    "evaluate-rows-X-strings": (lambda: ridecore.evaluate_rows(PAPER, ["k_56_z"], [["x"]]), r"^X: .*strings"),
    "build-model-speed-bool": (lambda: ridecore.build_model(PAPER, True), r"^speed_kmh: .*boolean"),
    "with-settings-speed-bool": (lambda: PAPER.with_settings(speed_kmh=True), r"^speed_kmh: .*boolean"),
    "positions-int": (lambda: ridecore.position_metrics(PAPER, positions=5), r"^positions: expected .*got 5"),
    "modes-name": (lambda: ridecore.modes("paper"), r"^model: expected a Model.*'paper'"),
}


@pytest.mark.parametrize("case", list(CLASS6), ids=list(CLASS6))
def test_class6_misuse_is_a_named_error(case):
    call, pattern = CLASS6[case]
    _refused(call, pattern)


def test_class6_the_accepted_forms_still_work():
    """What the checks must not refuse: numpy integers and floats, a 1-d row, an empty
    sample, a tuple or list of names, a mapping of numpy strings."""
    rf = RideFunction(PAPER, ["k_56_z"], ["a_v"], n_freq=np.int64(300))
    res = rf(np.array([6e5]))  # one row
    assert res.Y.shape == (1, 1) and np.isfinite(res.Y).all()
    assert rf(np.zeros((0, 1))).Y.shape == (0, 1)
    assert PAPER.with_overrides({np.str_("m_3"): np.float64(PAPER["m_3"])})["m_3"] == PAPER["m_3"]
    b = evaluate_batch(rf, [[6e5]], n_jobs=np.int64(1), progress=False)
    assert b.ok.all()


# ---------------------------------------------------------------------------
# class 4: unbounded work and blocking files, refused before they start
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(("n_freq", "pattern"), [
    (10**9, r"^n_freq: expected a grid whose evaluation fits in .* GB .*got 1000000000 frequencies: an estimated"),
    (10**6, r"^n_freq: .*got 1000000 frequencies: an estimated"),
    (2**63, r"^n_freq: .*an estimated"),
], ids=["1e9", "1e6", "2^63"])
def test_class4_a_grid_that_cannot_fit_is_refused_with_its_estimate(n_freq, pattern):
    import resource

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    _refused(lambda: ridecore.evaluate(PAPER, n_freq=n_freq), pattern)
    # refused before allocating: the peak grew by less than 50 MB (the 1e9 grid alone is 8 GB)
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 50 * 1024


def test_class4_the_estimate_covers_the_measured_peak():
    """n_freq_cost at the measured points (engine._limits: +100 MB at 2000, +1533 MB
    at 8000): within 10 % of the measurement, and the default grid is cheap."""
    from ridecore.engine._limits import n_freq_cost

    assert n_freq_cost(2000)[0] == pytest.approx(100e6, rel=0.1)
    assert n_freq_cost(8000)[0] == pytest.approx(1533e6 * 1.0486, rel=0.1)  # MB of 2^20 bytes
    assert n_freq_cost(300)[0] < 10e6


@pytest.mark.parametrize(("argv", "pattern"), [
    (["--n-scatter", "1048576"], r"--n-scatter: expected at most 100000 model evaluations .*= 157286400 model "
                                 r"evaluations \(about .* h on"),
    (["--n-scatter", "1024"], r"--n-scatter: expected at most 100000 .*--n-scatter 1024"),
    (["--n-scatter", "3"], r"--n-scatter: expected a power of 2"),
], ids=["2^20", "1024", "not-power"])
def test_class4_robust_work_is_estimated_before_the_sample(tmp_path, capsys, argv, pattern):
    from ridecore.cli import main

    assert main(["optimise", "seat", "--robust", "paper", *argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and re.search(pattern, err[0]), err
    assert not (tmp_path / "out").exists()  # refused before the run folder


@pytest.mark.parametrize("planted", ["fifo", "folder"])
def test_class4_a_report_path_that_is_no_regular_file_never_blocks(tmp_path, planted):
    import os

    p = tmp_path / "statistics.csv"
    os.mkfifo(p) if planted == "fifo" else p.mkdir()
    with pytest.raises(RideCoreError, match=r"statistics\.csv: (expected a regular file to write|cannot write)"):
        ridecore.write_csv(p, ["a"], [[1.0]])


# ---------------------------------------------------------------------------
# class 5: stores a resumed command writes (links, pipes, damaged rows, records)
# ---------------------------------------------------------------------------

SUM_FN = VectorFunction(lambda x: x.sum(), ("a", "b"), ("y",))
X32 = np.arange(64.0).reshape(32, 2)


def _store(tmp_path, name="s.jsonl"):
    from ridecore.engine import EvaluationStore

    return EvaluationStore(tmp_path / name, "k", ("y",), ("a", "b"))


def _batch(store):
    return evaluate_batch(SUM_FN, X32, store=store, backend="sequential", progress=False)


@pytest.mark.parametrize("what", ["store-link", "lock-link", "store-fifo", "lock-fifo", "store-folder"])
def test_class5_a_planted_file_is_refused_and_never_written_through(tmp_path, what):
    import os

    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    target = tmp_path / ("s.jsonl.lock" if what.startswith("lock") else "s.jsonl")
    if what.endswith("link"):
        os.symlink(victim, target)
    elif what.endswith("fifo"):
        os.mkfifo(target)
    else:
        target.mkdir()
    with pytest.raises(ParameterError, match=r"expected a regular file, got (a symbolic link|a named pipe|a folder)"
                       r"|expected a readable, writable regular file"):
        _batch(_store(tmp_path))
    assert victim.read_text() == "precious\n"


def test_class5_a_row_changed_on_disk_is_recomputed(tmp_path):
    import json

    st = _store(tmp_path)
    assert _batch(st).n_computed == 32
    assert not (tmp_path / "s.jsonl.lock").exists()  # no lock left in a finished folder
    lines = (tmp_path / "s.jsonl").read_text().splitlines()
    rec = json.loads(lines[3])
    rec["y"] = [999.0]  # a valid row in form, a wrong value
    lines[3] = json.dumps(rec)
    (tmp_path / "s.jsonl").write_text("\n".join(lines) + "\n")
    again = _batch(st)
    assert again.n_rejected == 1 and again.n_computed == 16  # its chunk, recomputed
    assert again.Y[2, 0] == X32[2].sum()  # exact: a sum of two small integers


def test_class5_an_old_store_without_checksums_is_recomputed_once(tmp_path):
    import json

    head = json.dumps({"hash": "k", "names": ["a", "b"], "outputs": ["y"]})
    rows = "".join(json.dumps({"row": i, "x": list(X32[i]), "y": [999.0], "error": None}) + "\n" for i in range(32))
    (tmp_path / "s.jsonl").write_text(head + "\n" + rows)
    first = _batch(_store(tmp_path))
    assert first.n_computed == 32 and first.n_rejected == 32
    assert np.array_equal(first.Y[:, 0], X32.sum(axis=1))  # no stored (wrong) value taken
    assert _batch(_store(tmp_path)).n_computed == 0  # the rows appended with sums are reused


@pytest.mark.parametrize(("text", "pattern"), [
    ("{not json", r"run record .*study\.json: expected JSON, got damage at line 1 column 2"),
    ("[1, 2]", r"run record .*study\.json: expected a JSON object, got list"),
    ('{"hash": 7}', r"run record .*study\.json: hash: expected str, got 7"),
    (b"\xff\xfe", r"run record .*study\.json: expected UTF-8 JSON, got byte 0xff at offset 0"),
    ('{"hash": NaN}', r"run record .*study\.json: expected JSON, got damage"),
], ids=["garbage", "list", "hash-int", "binary", "nan"])
def test_class5_a_damaged_record_is_named_with_its_damage(tmp_path, text, pattern):
    from studies._run import check_record

    p = tmp_path / "study.json"
    (p.write_bytes if isinstance(text, bytes) else p.write_text)(text)
    _refused(lambda: check_record(tmp_path, "0123456789abcdef"), pattern)


def test_class5_a_record_link_is_refused(tmp_path):
    import os

    from studies._run import check_record

    victim = tmp_path / "victim.json"
    victim.write_text('{"hash": "0123456789abcdef"}')
    os.symlink(victim, tmp_path / "study.json")
    _refused(lambda: check_record(tmp_path, "0123456789abcdef"), r"run record .*: expected a regular file, got a "
                                                                  r"symbolic link")


def test_class5_design_save_never_writes_through_a_link(tmp_path):
    import os

    victim = tmp_path / "victim.toml"
    victim.write_text("precious\n")
    os.symlink(victim, tmp_path / "d.toml")
    with pytest.raises(RideCoreError):
        PAPER.save(tmp_path / "d.toml", overwrite=True)
    assert victim.read_text() == "precious\n"


# ---------------------------------------------------------------------------
# class 2: events the time step cannot see
# ---------------------------------------------------------------------------

DIP_ROUTE = """[route]
name = "dip"
track = "paper"
[[section]]
kind = "tangent"
length_m = 300.0
speed_kmh = {v}
[[event]]
kind = "{kind}"
chainage_m = 150.0
depth_m = 0.01
length_m = {ell}
"""


@pytest.mark.parametrize(("kind", "ell", "v", "fs", "need"), [
    ("dip", 0.05, 100.0, 250.0, 3333.3),   # the example: 0.45 samples
    ("joint", 0.3, 100.0, 500.0, 555.6),
    ("dip", 1.0, 200.0, 250.0, 333.3),
], ids=["dip-0.05m-250Hz", "joint-0.3m-500Hz", "dip-1m-200kmh"])
def test_class2_an_event_between_samples_is_refused_with_the_rate_it_needs(tmp_path, kind, ell, v, fs, need):
    from ridecore.timedomain import route_inputs
    from ridecore.track import load_route

    p = tmp_path / "r.toml"
    p.write_text(DIP_ROUTE.format(v=v, kind=kind, ell=ell))
    route = load_route(p)
    text = _refused(lambda: route_inputs(route, PAPER, fs_hz=fs, seed=1), r"^fs_hz: expected a sampling rate of at "
                                                                          r"least [0-9.]+ Hz to resolve event 1")
    # the rate named is 6 samples over the event: 6 V / length
    assert float(re.search(r"at least ([0-9.]+) Hz", text).group(1)) == pytest.approx(need, rel=1e-3)


def test_class2_the_cli_names_the_option(tmp_path, capsys):
    from ridecore.cli import main

    p = tmp_path / "r.toml"
    p.write_text(DIP_ROUTE.format(v=100.0, kind="dip", ell=0.05))
    assert main(["simulate", "--route", str(p), "--fs", "250", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ride: error: --fs: expected a sampling rate of at least 3333 Hz")
    assert not (tmp_path / "out").exists()


def test_class2_a_resolved_event_is_in_the_inputs(tmp_path):
    """At the rate named, the samples see the dip: its full 10 mm depth within the
    6.9 % interpolation bound of 6 samples (track/_route.py EVENT_MIN_SAMPLES)."""
    from ridecore.timedomain import route_inputs
    from ridecore.track import load_route

    p = tmp_path / "r.toml"
    p.write_text(DIP_ROUTE.format(v=100.0, kind="dip", ell=0.4).replace('track = "paper"', 'track = "none"'))
    route = load_route(p)
    fs = 6 * (100 / 3.6) / 0.4
    u = route_inputs(route, PAPER, fs_hz=fs + 1.0, seed=1).u
    assert -u.min() == pytest.approx(0.01, rel=0.07)


# ---------------------------------------------------------------------------
# class 7: messages that name the right thing
# ---------------------------------------------------------------------------

@pytest.mark.parametrize(("speed", "pattern", "kind"), [
    (1e-9, r"^speed_kmh: expected a value in \[1, 600\] km/h \(from 1 km/h, below which the creep", ParameterError),
    (0.5, r"^speed_kmh: expected a value in \[1, 600\]", ParameterError),
    (2.0, r"at 2 km/h the creep damping .* is the likely cause: expected speed_kmh >= 5\.[0-9] km/h",
     ridecore.IllConditionedError),
], ids=["1e-9", "0.5", "2"])
def test_class7_a_crawling_speed_is_blamed_on_the_speed(speed, pattern, kind):
    _refused(lambda: ridecore.evaluate(PAPER, speed_kmh=speed), pattern, kind)


@pytest.mark.parametrize(("argv", "hint"), [
    (["run", "paper", "--sped", "120"], "--sped: did you mean --speed?"),
    (["simulate", "--lenght", "100"], "--lenght: did you mean --length?"),
    (["map", "--pionts", "9"], "--pionts: did you mean --points?"),
], ids=["run-sped", "simulate-lenght", "map-pionts"])
def test_class7_a_misspelt_option_gets_a_suggestion(capsys, argv, hint):
    from ridecore.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("ride: error: unrecognized arguments") and hint in err[-1], err


def test_class7_the_readme_sensitivity_resume_example_parses():
    """The README's synopsis of ride sensitivity names --resume as the flag it is."""
    from pathlib import Path

    text = (Path(__file__).parents[1] / "README.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| `ride sensitivity"))
    assert "--resume DIR" not in row and "--resume [--out DIR]" in row
