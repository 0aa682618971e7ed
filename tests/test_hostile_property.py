"""Property test (issue 18): random values of every parameter kind through load
(a TOML file), override and the batched path end in a clear ridecore error or in
finite results of a stable system, never anything else, and the three paths
agree on which values are acceptable."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ridecore
from ridecore import ParameterError, RideCoreError, load_design
from ridecore._components import parameter_domains, parameter_kinds
from ridecore.engine import FAILURE_KINDS, RideFunction

PAPER = load_design("paper")
KINDS = parameter_kinds()
DOMAINS = parameter_domains()
#: one parameter of every kind, each one that enters the model's matrices
BY_KIND = [("mass", "m_a"), ("inertia", "I_3_x"), ("stiffness", "k_56_z"), ("damping", "c_56_z"),
           ("creep", "f_22"), ("ratio", "lambda_e"), ("length", "b_56"), ("coordinate", "x_23"),
           ("height", "z_56"), ("clearance", "d_56_z"), ("load", "m_load")]
assert {k for k, _ in BY_KIND} == set(KINDS.values())  # every kind is drawn
#: geometry changes the assembly basis: its rows are evaluated one by one (~1.5 s), so one row
GEOMETRY = {"b_56", "x_23", "z_56"}


def _values(name: str):
    """Values around and far past the domain: inside it, near its edges, any
    double (tiny, huge, negative, zero), and the non-finite ones."""
    dom = DOMAINS[name]
    inside = st.floats(dom.lower, dom.upper, allow_nan=False)
    edges = st.sampled_from([dom.lower, dom.upper, dom.lower * (1 - 1e-12), dom.upper * (1 + 1e-12),
                             -dom.upper, 0.0])
    return st.one_of(inside, edges, st.floats(allow_nan=True, allow_infinity=True))


def _toml_float(v: float) -> str:
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def _accepted(call):
    """(True, result) or (False, the ParameterError); anything else propagates (fails the test)."""
    try:
        return True, call()
    except ParameterError as err:
        assert str(err) and "\n" not in str(err)  # one line
        return False, err


@pytest.mark.parametrize(("kind", "name"), BY_KIND, ids=[k for k, _ in BY_KIND])
# 3 examples of 1-2 rows per kind keep the test near 30 s on a shared 2-core machine
@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_values_end_in_an_error_or_a_stable_result(tmp_path, kind, name, data):
    # two rows per example where the batched path evaluates them together
    n_rows = 1 if name in GEOMETRY else 2
    vals = [data.draw(_values(name), label=f"{name}[{i}]") for i in range(n_rows)]
    unit = PAPER.parameters[name].unit

    # override and load agree
    verdicts = []
    for i, v in enumerate(vals):
        ok_o, _ = _accepted(lambda v=v: PAPER.with_overrides({name: v}))
        p = tmp_path / f"h{i}.toml"
        p.write_text(f'base = "paper"\n[parameters]\n{name} = {{ value = {_toml_float(v)}, unit = "{unit}", '
                     f'source = "hypothesis" }}\n')
        ok_l, loaded = _accepted(lambda p=p: load_design(p))
        assert ok_o == ok_l, (v, loaded)
        if ok_l:
            assert loaded[name] == v
        verdicts.append(ok_o)

    # the batched path: a refused value is a failed row of kind "invalid"; an
    # accepted one is finite metrics of a stable system or a typed failure
    res = RideFunction(PAPER, (name,), ("a_v", "a_wz", "a_wy"))(np.array(vals)[:, None])
    for v, ok, y, f in zip(vals, verdicts, res.Y, res.failures):
        if not ok:
            assert f is not None and f.kind == "invalid" and name in f.reason
            assert np.isnan(y).all()
            continue
        if f is not None:
            assert f.kind in FAILURE_KINDS and f.reason
            assert np.isnan(y).all()
            continue
        assert np.all(np.isfinite(y)) and np.all(y >= 0), y
        # a stable system: every mode at the evaluation speed damped (zeta > 0)
        m = ridecore.build_model(PAPER.with_overrides({name: v}))
        assert all(mode.zeta > 0 for mode in ridecore.modes(m)), v


def test_batch_of_matrix_free_parameters():
    """A batch varying only a parameter outside M, C, K (found by the property test:
    it raised IndexError in the kernel) evaluates each row."""
    rows = ridecore.evaluate_rows(PAPER, ["d_56_z"], np.array([[0.10], [0.12]]))
    assert all(isinstance(r, ridecore.RideMetrics) for r in rows)


def test_a_result_row_is_a_stable_system():
    """The finite rows of the batched path are designs the modes call stable
    (every damping ratio > 0) at the evaluation speed."""
    X = np.array([[0.01], [0.15], [0.9]])  # conicity inside its domain, from low to high
    res = RideFunction(PAPER, ("lambda_e",), ("a_v",))(X)
    for x, y, f in zip(X[:, 0], res.Y[:, 0], res.failures):
        if f is not None:
            assert f.kind in FAILURE_KINDS
            continue
        assert math.isfinite(y)
        m = ridecore.build_model(PAPER.with_overrides({"lambda_e": float(x)}))
        assert all(mode.zeta > 0 for mode in ridecore.modes(m))


def test_non_numbers_never_pass():
    for bad in (True, "1.0", None, [1.0], {"v": 1.0}):
        for name in ("m_3", "x_23", "c_56_z"):
            with pytest.raises(RideCoreError):
                PAPER.with_overrides({name: bad})


# -- issue 27: the library entry points take any Python object ---------------------

#: objects of every kind a caller may pass by mistake: numbers of every type, bools,
#: strings (numeric ones too), None, containers, arrays of the wrong shape or dtype
_ANY = st.one_of(
    st.integers(-10**20, 10**20), st.floats(allow_nan=True, allow_infinity=True), st.booleans(),
    st.text(max_size=6), st.sampled_from(["300", "100", "m_3", "k_56_z", ""]), st.none(),
    st.lists(st.floats(-1e6, 1e6), max_size=3), st.dictionaries(st.text(max_size=4), st.floats(), max_size=2),
    st.sampled_from([np.ones((2, 1, 1)), np.array([["a"]]), np.array([[True]]), np.zeros((0, 1)),
                     np.int64(300), np.float64(300.5), np.bool_(True), (("m_3", 1.0),), {3: 1.0}]),
)


def _clean(call):
    """The call's result, or None after a RideCoreError of one line naming what it
    refused; anything else (TypeError, AttributeError, ...) fails the test."""
    try:
        return call()
    except RideCoreError as err:
        assert str(err) and "\n" not in str(err), err
        return None


@settings(max_examples=40, deadline=None)
@given(obj=_ANY)
def test_any_object_into_the_api_is_a_ridecore_error_or_a_result(obj):
    from ridecore.engine import VectorFunction, evaluate_batch

    d = _clean(lambda: PAPER.with_overrides(obj))
    assert d is None or isinstance(d, ridecore.Design)
    _clean(lambda: PAPER.with_overrides({"k_56_z": obj}))
    rf = RideFunction(PAPER, ("d_56_z",), ("a_v",))  # a parameter outside M, C, K: cheap rows
    res = _clean(lambda: rf(obj))
    if res is not None:
        assert res.Y.shape[1] == 1 and len(res.failures) == res.Y.shape[0]
        for y, f in zip(res.Y[:, 0], res.failures):
            assert (f is not None and np.isnan(y)) or (f is None and np.isfinite(y))
    vf = VectorFunction(lambda x: float(np.sum(x)), ("a",), ("y",))
    b = _clean(lambda: evaluate_batch(vf, [[1.0]], n_jobs=obj, backend="sequential", progress=False))
    assert b is None or b.ok.all()
    _clean(lambda: evaluate_batch(obj, [[1.0]], progress=False))
    # the refusals of speed_kmh and n_freq come before any evaluation; an accepted
    # value is evaluated only at the default grid (a result must be finite)
    for kw in ({"speed_kmh": obj}, {"n_freq": obj}):
        if isinstance(obj, int | np.integer) and not isinstance(obj, bool | np.bool_) and 50 <= obj <= 600:
            continue  # a valid value: evaluating it is test_random_values_...'s work, not this one's
        m = _clean(lambda kw=kw: ridecore.evaluate(PAPER, **kw))
        assert m is None or math.isfinite(m.a_v)
