"""Issue 25: an optimiser candidate's hunting search stops once it knows whether the
design is stable up to the constraint speed (plus the search's tolerance).

The stopped search runs the whole search's grid and bisection speeds, cut short, so
its column is min(whole search, stop) bit for bit: the tests compare with ``==``
(no tolerance is needed and none is granted), and the margin v / required - 1 then
has the whole search's sign on every design."""

from __future__ import annotations

import numpy as np
import pytest

import optimise
from ridecore import ParameterError, hunting_speeds
from ridecore.engine import HuntingSearch, RideFunction


@pytest.fixture(scope="module")
def suspension():
    return optimise.load_problem("suspension")


@pytest.fixture(scope="module")
def designs(suspension):
    """40 random designs of the preset's box, plus soft axle guides (hunting near
    165 km/h, below the 170 km/h requirement) so both verdicts occur."""
    p = suspension
    X = p.to_x(np.random.default_rng(25).random((40, p.dim)))
    X[:6] = p.x_base  # the paper coach with soft axle guides: hunting either side of 170 km/h
    X[:6, p.names.index("k_56_y")] = np.linspace(0.8e6, 1.2e6, 6)
    return X


def _search(p, X, **kw):
    h = p.hunting.search
    ov = {n: X[:, j] for j, n in enumerate(p.names)}
    return hunting_speeds(p.base, ov, v_min_kmh=h.v_min_kmh, v_max_kmh=h.v_max_kmh, step_kmh=h.step_kmh,
                          tol_kmh=h.tol_kmh, **kw)


@pytest.mark.parametrize("stop", [170.5, 180.0, 201.3, 240.0])
def test_the_stopped_search_is_the_whole_search_clamped_at_the_stop(suspension, designs, stop):
    full = _search(suspension, designs)
    cut = _search(suspension, designs, stop_kmh=stop)
    v_full = np.where(np.isnan(full.speed_kmh), full.v_max_kmh, full.speed_kmh)
    v_cut = np.where(np.isnan(cut.speed_kmh), cut.v_max_kmh, cut.speed_kmh)
    assert cut.v_max_kmh == stop
    np.testing.assert_array_equal(v_cut, np.minimum(v_full, stop))
    below = v_full < stop  # there the crossing's frequency is the whole search's too
    np.testing.assert_array_equal(cut.f_hz[below], full.f_hz[below])
    assert np.isnan(cut.f_hz[~below]).all()


def test_candidates_margin_has_the_whole_searchs_sign_and_value_where_violated(suspension, designs):
    """The preset's candidates (model_function, stop = required + tol) against the
    whole search of the constraint's window: the same feasibility verdict on every
    design, the same margin wherever it is below tol / required."""
    p = suspension
    fn = p.model_function()
    assert fn.hunting.stop_kmh == p.hunting.required_kmh + p.hunting.tol_kmh
    only = RideFunction(p.base, p.names, ("hunting_speed_kmh",), hunting=fn.hunting)
    whole = RideFunction(p.base, p.names, ("hunting_speed_kmh",), hunting=p.hunting.search)
    v_cut, v_full = only(designs).Y[:, 0], whole(designs).Y[:, 0]
    req = p.hunting.required_kmh
    g_cut, g_full = v_cut / req - 1.0, v_full / req - 1.0
    assert (g_full < 0).sum() >= 2 and (g_full >= 0).sum() >= 20  # both verdicts are tested
    np.testing.assert_array_equal(g_cut >= 0, g_full >= 0)
    np.testing.assert_array_equal(np.sign(g_cut), np.sign(g_full))
    low = v_full < fn.hunting.stop_kmh
    np.testing.assert_array_equal(g_cut[low], g_full[low])
    assert np.all(v_cut[~low] == fn.hunting.stop_kmh)


def test_a_stop_outside_the_window_is_refused():
    with pytest.raises(ParameterError, match="stop_kmh"):
        HuntingSearch(20.0, 240.0, 20.0, 0.5, stop_kmh=250.0)
    with pytest.raises(ParameterError, match="stop_kmh"):
        HuntingSearch(20.0, 240.0, 20.0, 0.5, stop_kmh=20.0)


def test_front_and_robust_rows_keep_the_whole_search(suspension):
    """A Pareto front and a robust table report every row's hunting speed: their
    candidates keep the constraint's whole search (no stop)."""
    from optimise._pareto import _multi, resolve_objectives
    from optimise._robust import ScatterSample, robust

    assert suspension.candidate_hunting().stop_kmh is not None
    front = _multi(suspension, resolve_objectives(suspension, ["a_v", "primary_z"]))
    assert front.model_function().hunting == suspension.hunting.search
    sample = ScatterSample(("k_56_y",), np.array([[5.0e6], [6.0e6]]), (suspension.base["k_56_y"],))
    assert robust(suspension, sample).candidate_hunting() == suspension.hunting.search
