"""Design checks (ridecore.design_checks, issue 23): curving under the cant deficiency,
the carbody's rigid-body modes against the band, their flags, and the optimiser that
can no longer win where the metric does not look."""

from __future__ import annotations

import numpy as np
import pytest

import optimise
import ridecore
from ridecore.timedomain import roll_coefficient


@pytest.fixture(scope="module")
def paper():
    return ridecore.load_design("paper")


@pytest.fixture(scope="module")
def checks(paper):
    return ridecore.design_checks(paper)


def test_the_checks_agree_with_their_independent_owners(paper, checks):
    """The flexibility coefficient is the route module's roll coefficient (one static
    solve each, 1e-12); the lowest carbody mode and its least damping are those of
    ridecore.modes for the modes dominated by a carbody rigid-body DoF (1e-9: two
    eigen-decompositions of one matrix)."""
    v = checks.values
    assert v["check.roll_coefficient"] == pytest.approx(roll_coefficient(ridecore.build_model(paper)), rel=1e-12)
    car = [m for m in ridecore.modes(ridecore.build_model(paper)) if m.dof in ridecore.CARBODY_RIGID_DOFS]
    assert v["check.lowest_carbody_hz"] == pytest.approx(min(m.f_hz for m in car), rel=1e-9)
    assert v["check.min_carbody_zeta"] == pytest.approx(min(m.zeta for m in car), rel=1e-9)
    assert car[0].dof == "carbody.y" and checks.flags == ()  # the sway, 0.563 Hz, inside 0.5-80 Hz


def test_curving_is_linear_in_the_cant_deficiency(paper, checks):
    """A static solve of a linear model: the displacement doubles with the cant deficiency
    (a_nc = g D / 2 b_0), the flexibility coefficient does not move (1e-12: round-off)."""
    twice = ridecore.design_checks(paper, cant_deficiency_m=2 * checks.cant_deficiency_m)
    assert twice.a_nc_m_s2 == pytest.approx(2 * checks.a_nc_m_s2, rel=1e-15)
    assert twice.values["check.carbody_lateral_qs_m"] == pytest.approx(
        2 * checks.values["check.carbody_lateral_qs_m"], rel=1e-12)
    assert twice.values["check.roll_coefficient"] == pytest.approx(checks.values["check.roll_coefficient"], rel=1e-12)
    # the carbody lateral displacement against its closed form for the sway alone: the
    # suspension's lateral stiffness in series, m a_nc / k_y, with k_y from the sway mode,
    # k = m (2 pi f)^2 (the roll coupling moves the mass centre by a few per cent more)
    m3 = paper["m_3"] + paper["m_2"] + sum(paper[k] for k in ("m_a", "m_b", "m_c", "m_d", "m_e"))
    k_sway = m3 * (2 * np.pi * checks.values["check.lowest_carbody_hz"]) ** 2
    assert checks.values["check.carbody_lateral_qs_m"] == pytest.approx(m3 * checks.a_nc_m_s2 / k_sway, rel=0.15)


def test_a_design_whose_sway_sits_below_the_band_is_flagged(paper):
    """Soft bolster hangers (k_45_y at the preset's lower bound, half the paper's) and no
    lateral secondary damping put the sway at 0.46 Hz, below the 0.5 Hz band of the
    standard's comfort basis: the check flags it, naming the basis; on the health basis
    (the same band) too."""
    soft = paper.with_overrides({"k_45_y": 52.0e3, "c_45_y": 2.0e3})
    c = ridecore.design_checks(soft)
    assert c.values["check.lowest_carbody_hz"] < 0.5
    assert any("below the assessment band" in f and "iso2631-1-comfort" in f for f in c.flags)
    limits = ridecore.CheckLimits(carbody_lateral_qs_m=0.08, min_carbody_zeta=0.05)
    c2 = ridecore.design_checks(soft, limits=limits)
    assert any("quasi-static carbody lateral displacement" in f for f in c2.flags)
    assert any("damped at zeta" in f for f in c2.flags)
    with pytest.raises(ridecore.ParameterError, match="cant_deficiency_m"):
        ridecore.design_checks(paper, cant_deficiency_m=-0.1)


def _problem(curving: bool):
    p = optimise.load_problem("suspension")
    keep = {"k_45_y", "c_45_y"}
    import dataclasses

    return dataclasses.replace(
        p, name="gauge", variables=tuple(v for v in p.variables if v.name in keep), working_space=None,
        static_deflection=None, hunting=None, modes=None,
        curving=optimise.CurvingConstraint(0.150, carbody_lateral_m=0.075, flexibility=None) if curving else None)


def test_the_constrained_optimum_holds_the_gauge_limit_the_unconstrained_breaks():
    """Lateral secondary stiffness and damping for the lowest a_v: unconstrained, the
    hangers go to their softest and the carbody sits 99.7 mm off the track centre at
    150 mm cant deficiency; with a 75 mm limit the optimum holds it (to the feasibility
    tolerance) and pays in a_v."""
    free = optimise.optimise(_problem(False), "surrogate", budget=24, seed=0, n_jobs=1)
    held = optimise.optimise(_problem(True), "surrogate", budget=24, seed=0, n_jobs=1)
    lateral = [ridecore.design_checks(optimise.optimum_design(p, r)).values["check.carbody_lateral_qs_m"]
               for p, r in ((_problem(False), free), (_problem(True), held))]
    assert lateral[0] > 0.075 and lateral[1] <= 0.075 * (1 + 1e-6)
    assert held.feasible and held.objective > free.objective
