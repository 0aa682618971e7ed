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
