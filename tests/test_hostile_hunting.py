"""Issue 17: one hunting routine and one tolerance: the optimiser's hunting
constraint reports, for a design whose hunting speed lies inside its search, the
speed ``ride run`` reports (ridecore.hunting_speed), bit for bit."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import ridecore
from optimise import HuntingConstraint, load_problem
from ridecore.engine import HuntingSearch


def test_optimiser_hunting_speed_is_ride_runs():
    """The constraint's whole search is ride run's, bit for bit; a candidate's search
    (issue 25: stopped at required + tol) is that speed below the stop, and the stop
    above it (it is then only known to be stable there)."""
    p = load_problem("suspension")  # hunting required 170 km/h, searched to 240 km/h
    X = np.tile(p.x_base, (2, 1))
    # soft axle guides: hunting near 164 and 197 km/h, both inside the search
    X[:, p.names.index("k_56_y")] = [1.0e6, 1.5e6]
    fn = p.model_function()
    whole = replace(fn, hunting=p.hunting.search)(X).Y[:, p.outputs.index("hunting_speed_kmh")]
    rows = fn(X).Y[:, p.outputs.index("hunting_speed_kmh")]
    stop = p.hunting.stop_kmh
    for x, w, v in zip(X, whole, rows):
        d = p.base.with_overrides(dict(zip(p.names, map(float, x))))
        full = ridecore.hunting_speed(d)  # what ride run prints
        assert full.speed_kmh < p.hunting.v_max_kmh  # in range: a speed, not a bound
        assert w == full.speed_kmh  # the same search: exactly equal, no tolerance
        assert v == min(full.speed_kmh, stop)  # the same search cut short at the stop
    assert rows[0] < stop < rows[1] or rows[1] == stop  # one design each side of the stop


def test_one_tolerance_and_grid():
    h = HuntingConstraint(130.0, 40.0)
    full = HuntingSearch()
    assert (h.search.v_min_kmh, h.search.step_kmh, h.tol_kmh) == (full.v_min_kmh, full.step_kmh, full.tol_kmh)
    assert h.v_max_kmh == 240.0  # the first grid speed >= 170 + 60 km/h
    assert h.stop_kmh == 170.5  # a candidate's search stops at required + tol
    # a design stable to the end of the search reports the end (a lower bound); a
    # candidate stable past the stop reports the stop
    p = load_problem("suspension")
    fn = p.model_function()
    col = p.outputs.index("hunting_speed_kmh")
    assert ridecore.hunting_speed(p.base).speed_kmh > h.v_max_kmh
    assert replace(fn, hunting=h.search)(p.x_base[None, :]).Y[0, col] == h.v_max_kmh
    assert fn(p.x_base[None, :]).Y[0, col] == h.stop_kmh


def test_requirement_outside_the_search_is_refused():
    with pytest.raises(ridecore.ParameterError, match=r"expected inside ridecore's hunting search \(20, 500\]"):
        HuntingConstraint(480.0, 0.0)
