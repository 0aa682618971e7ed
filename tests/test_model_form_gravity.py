"""Model-form check (issue 14): the gravitational stiffness of the preloaded vertical
springs (ridecore._gravity), its derivation against exact rotations, and what it
changes on the paper coach (docs/MODEL.md, "Model-form checks")."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import ridecore
from ridecore import GRAVITY, HUMAN_MASSES, ParameterError
from ridecore._gravity import gravity_stiffness, support_loads


@pytest.fixture(scope="module")
def paper_model():
    return ridecore.build_model(ridecore.load_design("paper"))


def _on_carbody(p) -> float:
    """Mass carried by the side bearers (kg): carbody, seat, backrest, passenger."""
    return p["m_3"] + p["m_1"] + p["m_2"] + sum(p[m] for m in HUMAN_MASSES)


def _total(loads, prefix):
    return sum(v for k, v in loads.items() if k.startswith(prefix))


def test_support_loads_carry_the_weight(paper_model):
    p = paper_model.design.values()
    loads = support_loads(paper_model)
    assert all(w > 0 for w in loads.values())  # every support in compression
    # each stage carries everything above it; the static solve is exact to round-off
    above = _on_carbody(p)
    assert _total(loads, "side_bearer_z") == pytest.approx(GRAVITY * above, rel=1e-9)
    assert _total(loads, "bolster_z") == pytest.approx(GRAVITY * (above + 2 * p["m_4"]), rel=1e-9)
    assert _total(loads, "primary_z") == pytest.approx(
        GRAVITY * (above + 2 * p["m_4"] + 2 * p["m_5"]), rel=1e-9)
    # the passenger, seat and backrest rest on the cushion and the backrest support
    seat = _total(loads, "cushion_z") + _total(loads, "backrest_support_z")
    assert seat == pytest.approx(GRAVITY * (above - p["m_3"]), rel=1e-9)


def test_the_term_is_minus_load_times_depth(paper_model):
    p = paper_model.design.values()
    Kg = gravity_stiffness(paper_model)
    i = {d: k for k, d in enumerate(paper_model.dofs)}
    assert np.count_nonzero(Kg - np.diag(np.diag(Kg))) == 0  # yaw terms vanish in equilibrium
    loads = support_loads(paper_model)
    # carbody: the side bearers push up z_34 below its centre, the seat and passenger
    # push down z_23 above it (closed form; round-off only)
    seat = _total(loads, "cushion_z") + _total(loads, "backrest_support_z")
    expect = -_total(loads, "side_bearer_z") * p["z_34"] - seat * p["z_23"]
    for rot in ("roll", "pitch"):
        assert Kg[i[f"carbody.{rot}"], i[f"carbody.{rot}"]] == pytest.approx(expect, rel=1e-12)
    # bogie frames on the axle boxes z_56 below; bolsters on their springs Z_45 below
    # (bolsters have no pitch DoF); summed over the two bogies
    frames = sum(Kg[i[f"bogie_{j}.{r}"], i[f"bogie_{j}.{r}"]] for j in (1, 2) for r in ("roll", "pitch"))
    assert frames == pytest.approx(-2 * _total(loads, "primary_z") * p["z_56"], rel=1e-12)
    bolsters = sum(Kg[i[f"bolster_{j}.roll"], i[f"bolster_{j}.roll"]] for j in (1, 2))
    assert bolsters == pytest.approx(-_total(loads, "bolster_z") * p["Z_45"], rel=1e-12)
    # the wheelsets carry the frames at their own axle height: no term
    assert not any(Kg[i[f"wheelset_{k}.roll"], i[f"wheelset_{k}.roll"]] for k in range(1, 5))


def test_the_term_is_the_curvature_of_the_exact_preload_potential(paper_model):
    """Independent of the derivation: the potential of the constant preloads
    V(theta) = -sum F_k u_z(P_k) with exact finite rotations (scipy Rotation), its
    second derivatives at theta = 0 by central differences, for the carbody."""
    p = paper_model.design.values()
    loads = support_loads(paper_model)
    pts, forces = [], []
    for j, xb in ((1, p["x_34"]), (2, -p["x_34"])):
        for side, s in (("L", 1.0), ("R", -1.0)):
            pts.append((xb, s * p["b_34"], -p["z_34"]))
            forces.append(loads[f"side_bearer_z_b{j}_{side}"])  # pushes the carbody up
    seat = _total(loads, "cushion_z") + _total(loads, "backrest_support_z")
    pts.append((p["x_23"], p["y_23"], p["z_23"]))
    forces.append(-seat)  # the passenger pushes down
    pts, forces = np.array(pts), np.array(forces)

    def V(theta):
        return -np.sum(forces * Rotation.from_rotvec(theta).apply(pts)[:, 2])

    h = 1e-4  # rad: central-difference error (h^2/12) V'''' ~ 1e-9 relative
    H = np.empty((3, 3))
    e = np.eye(3)
    for a in range(3):
        for b in range(3):
            H[a, b] = (V(h * (e[a] + e[b])) - V(h * (e[a] - e[b])) - V(h * (e[b] - e[a]))
                       + V(-h * (e[a] + e[b]))) / (4 * h * h)
    Kg = gravity_stiffness(paper_model)
    i = {d: k for k, d in enumerate(paper_model.dofs)}
    rot = [i["carbody.roll"], i["carbody.pitch"], i["carbody.yaw"]]
    scale = abs(Kg[rot[0], rot[0]])
    # differences of O(1e5 N m) potentials at h = 1e-4: round-off 1e-16 V / h^2 ~ 1e-6 of
    # it; the roll-yaw entry, ½ sum F_k x_k, is not exactly 0 (measured 3e-5 of the
    # diagonal): the static solve balances the carbody's pitch with the vertical loads
    # and, a little, with the side bearers' longitudinal springs under its tiny static
    # pitch, which the term (vertical preloads only) leaves out; 1e-4 bounds that
    np.testing.assert_allclose(H, Kg[np.ix_(rot, rot)], atol=1e-4 * scale)


def _with_gravity(model):
    return dataclasses.replace(model, K=model.K + gravity_stiffness(model))


def _mode(analysis, label):
    return next(m for m in analysis.modes if m.label == label)


def test_it_softens_sway_and_roll_as_the_independent_estimate_says(paper_model):
    a0 = ridecore.modal_analysis(paper_model)
    a1 = ridecore.modal_analysis(_with_gravity(paper_model))
    sway = _mode(a1, "carbody sway").f_hz / _mode(a0, "carbody sway").f_hz - 1
    roll = _mode(a1, "carbody roll").f_hz / _mode(a0, "carbody roll").f_hz - 1
    # the independent reimplementation estimated -5 % and -4 %; measured
    # -5.16 % and -4.12 %: within 0.5 percentage points of the estimate (its stated digits)
    assert sway == pytest.approx(-0.05, abs=0.005)
    assert roll == pytest.approx(-0.04, abs=0.005)
    # bounce has no rotation of its own: it moves only through its slight coupling
    # with pitch (the passenger sits 7.3 m off centre; measured 4.5e-7)
    bounce = _mode(a1, "carbody bounce").f_hz / _mode(a0, "carbody bounce").f_hz - 1
    assert abs(bounce) < 1e-5


def test_a_batch_gives_each_row_its_own_term(paper_model):
    design = paper_model.design
    for ov in ({"m_3": np.array([3.0e4, 3.4e4]), "k_45_z": np.array([8.0e5, 9.4e5])},
               {"x_23": np.array([0.0, 7.2915]), "z_23": np.array([0.4, 0.5])}):  # seat rows batched
        values = {**design.values(), **ov}
        Kb = gravity_stiffness(ridecore.build_model(design, overrides=ov), values)
        for r in range(2):
            row = design.with_overrides({k: float(v[r]) for k, v in ov.items()})
            K1 = gravity_stiffness(ridecore.build_model(row))
            # the same static solve batched or alone: round-off (measured 1e-14)
            np.testing.assert_allclose(Kb[r], K1, rtol=0, atol=1e-12 * np.abs(K1).max())


def test_gravity_stiffness_refuses_what_it_cannot_do(paper_model):
    batch = ridecore.build_model(paper_model.design, overrides={"m_3": np.array([3.0e4, 3.4e4])})
    with pytest.raises(ParameterError, match="expected the batch's parameter values"):
        gravity_stiffness(batch)  # the design's own values would give every row its loads
    with pytest.raises(ParameterError, match="built from a design"):
        gravity_stiffness(dataclasses.replace(paper_model, design=None))


def test_the_design_setting_adds_the_term_to_every_build(tmp_path):
    """[evaluation] gravity_stiffness = "included" adds K_g to the model every consumer
    builds (build_model), and a file that leaves the setting out means the paper's model."""
    import ridecore

    paper = ridecore.load_design("paper")
    assert paper.settings.gravity_stiffness == "omitted"
    on = paper.with_settings(gravity_stiffness="included")
    m0, m1 = ridecore.build_model(paper), ridecore.build_model(on)
    # exactly the term, nothing else moved: equal to round-off of the sum (1e-9 of ~1e6 N/m)
    np.testing.assert_allclose(m1.K, m0.K + gravity_stiffness(m0), rtol=0, atol=1e-6)
    np.testing.assert_array_equal(m1.M, m0.M)
    # the paper-coach effect docs/MODEL.md states on the paper's basis: a_wy -0.50 %, a_v -0.41 %
    # (0.02 % of rounding)
    a0, a1 = (ridecore.evaluate(d.with_settings(basis="paper")) for d in (paper, on))
    assert a1.a_wy / a0.a_wy - 1 == pytest.approx(-0.0050, abs=2e-4)
    assert a1.a_v / a0.a_v - 1 == pytest.approx(-0.0041, abs=2e-4)
    # a complete file without the key loads with the paper's model (its source says why)
    text = paper.to_toml().replace("\ngravity_stiffness = ", "\n# gravity_stiffness = ")
    path = tmp_path / "old.toml"
    path.write_text(text)
    old = ridecore.load_design(path)
    assert old.settings.gravity_stiffness == "omitted" and "default" in old.settings.sources["gravity_stiffness"]
    with pytest.raises(ridecore.ParameterError, match="gravity_stiffness"):
        paper.with_settings(gravity_stiffness="yes")
