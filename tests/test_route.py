"""Routes (issue 15): the route file's strict schema, the geometry of curves and
clothoid transitions, the quasi-static curving excitation, discrete events, the
section-by-section linear simulation (state carried over) against ``simulate``, and the
memory refusal; all through the public ``ridecore.track`` / ``ridecore.timedomain`` API."""

from __future__ import annotations

import numpy as np
import pytest

import ridecore
from ridecore import GRAVITY, ParameterError
from ridecore.timedomain import (
    realisation_for,
    roll_coefficient,
    route_inputs,
    simulate,
    simulate_route,
)
from ridecore.track import load_route, read_route, route_names, trc_sample_path

KMH = 100.0
V = KMH / 3.6


@pytest.fixture(scope="module")
def design():
    return ridecore.load_design("paper")


@pytest.fixture(scope="module")
def b0(design):
    return float(design.values()["b_0"])


def _write(tmp_path, text: str, name: str = "r.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def _curve_route(tmp_path, *, track="none", speed=KMH, R=1000.0, h=0.1, t_in=100.0, t_out=100.0,
                 L=600.0, side="left"):
    return read_route(_write(tmp_path, f"""
[route]
track = "{track}"
[[section]]
kind = "tangent"
length_m = 100.0
speed_kmh = {speed}
[[section]]
kind = "curve"
length_m = {L}
speed_kmh = {speed}
radius_m = {R}
cant_m = {h}
side = "{side}"
transition_in_m = {t_in}
transition_out_m = {t_out}
[[section]]
kind = "tangent"
length_m = 100.0
speed_kmh = {speed}
"""))


def test_tangent_route_is_simulate_of_the_same_realisation(tmp_path, design):
    """One tangent section with one spectrum is simulate() of realisation_for with the
    same seed: the same record and the same periodic start, sample for sample."""
    L = V * 10.0
    route = read_route(_write(tmp_path, f"""
[[section]]
kind = "tangent"
length_m = {L!r}
speed_kmh = {KMH}
track = "paper"
"""))
    res = simulate_route(design, route, seed=11)
    model = ridecore.build_model(design, speed_kmh=KMH)
    ref = simulate(model, realisation_for(model, L, seed=11), displacements=res.outputs[6:])
    # round-off: the two runs do the same arithmetic; 1e-12 of the signal's spread allows
    # a different summation order, nothing physical
    scale = np.std(ref.y, axis=0)
    assert np.all(np.abs(res.y - ref.y) <= 1e-12 * scale)
    assert res.chainage_m[0] == 0.0 and res.chainage_m[-1] == pytest.approx(L - V / 1000.0)
    assert np.all(res.a_y_qs_m_s2 == 0.0) and np.all(res.roll_velocity_qs_rad_s == 0.0)


def test_state_is_carried_across_a_section_boundary(tmp_path, design):
    """A smooth tangent with a dip and a switch, split into two sections at the same
    speed, gives the one-section response: the carried state and the last step's input
    are exact (linearity), with the events straddling and after the boundary."""
    events = """
[[event]]
kind = "dip"
chainage_m = 400.0
depth_m = 0.005
length_m = 3.0
[[event]]
kind = "switch"
chainage_m = 345.0
depth_m = 0.002
length_m = 2.0
lateral_m = 0.003
rail = "left"
"""
    one = read_route(_write(tmp_path, f"""
[route]
track = "none"
[[section]]
kind = "tangent"
length_m = 800.0
speed_kmh = {KMH}
""" + events, "one.toml"))
    two = read_route(_write(tmp_path, f"""
[route]
track = "none"
[[section]]
kind = "tangent"
length_m = 350.0
speed_kmh = {KMH}
[[section]]
kind = "tangent"
length_m = 450.0
speed_kmh = {KMH}
""" + events, "two.toml"))
    a, b = simulate_route(design, one), simulate_route(design, two)
    scale = np.max(np.abs(a.y), axis=0)
    assert np.all(scale > 0)
    # 1e-10 of the peak: the free response is a modal sum (cond(V) = 1.3e4 for the
    # paper design, docs/TIMEDOMAIN.md, leaves ~1e-12); a wrong carry is O(1)
    assert np.all(np.abs(a.y - b.y) <= 1e-10 * scale)


def test_steady_curve_gives_the_cant_deficiency_formula(tmp_path, design, b0):
    """In the circular part a_nc = V²/R − g h/s exactly (s = 2 b_0), a_y,qs = (1 + s_roll)
    a_nc, the roll angle is −h/s + s_roll a_nc/g and the roll velocity is zero."""
    R, h = 1000.0, 0.1
    route = _curve_route(tmp_path, R=R, h=h)
    inp = route_inputs(route, design, fs_hz=200.0, seed=0)
    s = 2.0 * b0
    x = inp.chainage_m
    steady = (x > 100.0 + 100.0 + 20.0) & (x < 700.0 - 100.0 - 20.0)  # bogies inside the arc
    a_nc = V**2 / R - GRAVITY * h / s
    # 1e-12 relative: the same formula evaluated in another order
    assert np.allclose(inp.a_nc_m_s2[steady], a_nc, rtol=1e-12, atol=0)
    assert np.allclose(inp.a_y_qs_m_s2[steady], (1 + inp.roll_coefficient) * a_nc, rtol=1e-12)
    assert np.allclose(inp.roll_qs_rad[steady], -h / s + inp.roll_coefficient * a_nc / GRAVITY,
                       rtol=1e-12)
    assert np.all(inp.roll_velocity_qs_rad_s[steady] == 0.0)
    # a left-hand curve pulls the body towards +y (left) above the balancing speed
    assert a_nc > 0 and np.all(inp.a_y_qs_m_s2[steady] > 0)


def test_a_right_hand_curve_mirrors_the_left(tmp_path, design):
    left = route_inputs(_curve_route(tmp_path, side="left"), design, fs_hz=200.0)
    right = route_inputs(_curve_route(tmp_path, side="right"), design, fs_hz=200.0)
    assert np.array_equal(left.a_y_qs_m_s2, -right.a_y_qs_m_s2)
    assert np.array_equal(left.roll_velocity_qs_rad_s, -right.roll_velocity_qs_rad_s)


def test_balancing_speed_gives_no_quasi_static_lateral_acceleration(tmp_path, design, b0):
    R, h = 1000.0, 0.1
    v_bal = np.sqrt(GRAVITY * h / (2 * b0) * R) * 3.6  # km/h: V²/R = g h/s
    inp = route_inputs(_curve_route(tmp_path, R=R, h=h, speed=v_bal), design, fs_hz=200.0)
    # 1e-12 m/s²: V²/R and g h/s are each ~0.56 m/s², their difference is round-off
    assert np.max(np.abs(inp.a_y_qs_m_s2)) < 1e-12
    # the body still rolls into the curve by the cant angle, on the ramps only
    assert np.min(inp.roll_qs_rad) == pytest.approx(-h / (2 * b0), rel=1e-12)


def test_clothoid_ramps_linearly(tmp_path, design, b0):
    """Over the entry transition curvature and cant, hence a_nc, rise linearly with the
    chainage, and the roll velocity is constant (V times the ramp's slope)."""
    R, h, t_in = 800.0, 0.12, 150.0
    route = _curve_route(tmp_path, R=R, h=h, t_in=t_in)
    inp = route_inputs(route, design, fs_hz=200.0)
    s = 2.0 * b0
    x = inp.chainage_m
    # the wheelsets span ±8.84 m around the carbody centre: all of them on the ramp
    ramp = (x > 100.0 + 9.0) & (x < 100.0 + t_in - 9.0)
    a_end = V**2 / R - GRAVITY * h / s
    expected = a_end * (x[ramp] - 100.0) / t_in
    assert np.allclose(inp.a_nc_m_s2[ramp], expected, rtol=0, atol=1e-12 * abs(a_end))
    slope = (-h / s + inp.roll_coefficient * a_end / GRAVITY) / t_in
    assert np.allclose(inp.roll_velocity_qs_rad_s[ramp], V * slope, rtol=1e-12)
    assert route.transitions()[0].start_m == 100.0 and route.transitions()[0].end_m == 250.0


def test_roll_coefficient_is_the_suspension_roll_flexibility(design):
    """Positive (the body rolls outward), 0.18 for the paper coach (passenger coaches:
    0.1-0.4, EN 15273-1's reference s = 0.4 is an upper value), and smaller with stiffer
    bolster springs (the roll stiffness grows with k_45_z b_45²)."""
    s0 = roll_coefficient(ridecore.build_model(design, speed_kmh=KMH))
    assert 0.1 < s0 < 0.4
    stiff = design.with_overrides({"k_45_z": 4 * design.values()["k_45_z"]})
    assert roll_coefficient(ridecore.build_model(stiff, speed_kmh=KMH)) < s0
    # speed-independent: the wheelsets are held, creep does not enter
    assert roll_coefficient(ridecore.build_model(design, speed_kmh=60.0)) == pytest.approx(
        s0, rel=1e-12)


def test_roll_coefficient_is_under_gravity_whatever_the_dynamics(design):
    """EN 15273-1 defines s on the vehicle under gravity: the coefficient is the same
    whether the design's dynamics include the preload stiffness or omit it (to round-off
    of one more static solve), and larger than the springs alone give (the preloads of
    the side bearers 1.286 m below the carbody centre soften its roll): 0.221 against
    0.182 on the paper coach."""
    omitted = design.with_settings(gravity_stiffness="omitted")
    included = design.with_settings(gravity_stiffness="included")
    s_o = roll_coefficient(ridecore.build_model(omitted, speed_kmh=KMH))
    s_i = roll_coefficient(ridecore.build_model(included, speed_kmh=KMH))
    assert s_o == pytest.approx(s_i, rel=1e-12)
    assert s_o == pytest.approx(0.2206, abs=5e-4)  # the pinned value, 3 digits


def test_dip_response_peaks_near_its_chainage(tmp_path, design):
    x_e = 300.0
    route = read_route(_write(tmp_path, f"""
[route]
track = "none"
[[section]]
kind = "tangent"
length_m = 600.0
speed_kmh = {KMH}
[[event]]
kind = "dip"
chainage_m = {x_e}
depth_m = 0.005
length_m = 4.0
"""))
    res = simulate_route(design, route, fs_hz=500.0)
    z = np.abs(res.signal("floor_z"))
    x_peak = res.chainage_m[np.argmax(z)]
    model = ridecore.build_model(design, speed_kmh=KMH)
    reach = np.max(np.abs(model.wheelset_x_m))
    # the floor responds while a wheelset is on the dip: the carbody centre is then within
    # the wheelset spread (8.84 m) of it; 5 m more covers the ~0.2 s the response lags
    assert abs(x_peak - x_e) < reach + 5.0
    # and is quiet far from it (smooth rails elsewhere): the free decay after 200 m is
    # below 1e-3 of the peak (carbody modes decay at 0.27 1/s, 7 s = 200 m at 100 km/h)
    far = np.abs(res.chainage_m - x_e) > 200.0
    assert np.max(z[far]) < 1e-3 * z.max()
    # the dip's shape: depth at its centre on both rails
    inp = res.inputs
    lead = inp.chainage_m + model.wheelset_x_m[0]
    at = np.argmin(np.abs(lead - x_e))
    assert inp.u[at, 0] == pytest.approx(-0.005, abs=0.005 * 1e-3)  # one sample off centre


def test_random_profile_is_continuous_across_boundaries(tmp_path, design):
    """Two sections of different spectra and speeds: the rail seen by each wheel has no
    step at the boundary (the cross-fade), only the ordinary sample-to-sample change."""
    route = read_route(_write(tmp_path, """
[[section]]
kind = "tangent"
length_m = 300.0
speed_kmh = 100.0
track = "paper"
[[section]]
kind = "tangent"
length_m = 300.0
speed_kmh = 80.0
track = "fra5"
"""))
    inp = route_inputs(route, design, fs_hz=500.0, seed=3)
    du = np.abs(np.diff(inp.u, axis=0))
    typical = np.percentile(du, 99.9, axis=0)
    assert np.all(du.max(axis=0) <= 3.0 * typical)  # a step would stand out by orders
    assert np.all(np.isfinite(inp.ud))


def test_shipped_example_route_runs(design):
    assert "example" in route_names()
    route = load_route("example")
    assert len(route.transitions()) == 4 and {e.kind for e in route.events} == {"joint", "switch"}
    res = simulate_route(design, route, fs_hz=200.0, seed=1)
    assert np.all(np.diff(res.chainage_m) > 0) and res.chainage_m[-1] < route.length_m
    assert np.all(np.isfinite(res.y)) and np.all(np.isfinite(res.roll_velocity_rad_s))
    sec = res.section
    assert np.all(res.a_y_qs_m_s2[sec == 1].max() > 0) and res.a_y_qs_m_s2[sec == 3].min() < 0
    assert res.floor_lateral_m_s2 is not None and len(res.methods) == len(route.sections)


def test_trc_section_replays_a_record(tmp_path, design):
    path = trc_sample_path()
    route = read_route(_write(tmp_path, f"""
[[section]]
kind = "tangent"
length_m = 500.0
speed_kmh = 100.0
trc = "{path}"
"""))
    inp = route_inputs(route, design, fs_hz=200.0)
    prof = ridecore.track.read_trc(path)
    # the replayed profile's r.m.s. matches the record's first 500 m within 20 %: a
    # band-limited interpolation of the same samples, read over ~1200 of its ~1250 points
    n = int(500.0 / prof.dx_m)
    assert np.std(inp.u[:, 0]) == pytest.approx(np.std(prof.unl_m[:n]), rel=0.2)
    too_long = _write(tmp_path, f"""
[[section]]
kind = "tangent"
length_m = 5000.0
speed_kmh = 100.0
trc = "{path}"
""", "long.toml")
    with pytest.raises(ParameterError, match="TRC record"):
        read_route(too_long)


@pytest.mark.parametrize("body, match", [
    ('[[section]]\nkind = "tangent"\nlenght_m = 10.0\nspeed_kmh = 100.0\ntrack = "paper"',
     r"\[\[section\]\] 1: unknown key 'lenght_m'; did you mean 'length_m'"),
    ('[[section]]\nkind = "tangnet"\nlength_m = 10.0\nspeed_kmh = 100.0\ntrack = "paper"',
     r"kind: expected one of 'tangent', 'curve', got 'tangnet'; did you mean 'tangent'"),
    ('[[section]]\nkind = "tangent"\nlength_m = "10"\nspeed_kmh = 100.0\ntrack = "paper"',
     r"length_m: expected a number in m"),
    ('[[section]]\nkind = "tangent"\nlength_m = -10.0\nspeed_kmh = 100.0\ntrack = "paper"',
     r"length_m: expected a positive value in m, got -10 m"),
    ('[[section]]\nkind = "tangent"\nlength_m = 10.0\nspeed_kmh = 100.0\ntrack = "papr"',
     r"track: expected one of .*did you mean 'paper'"),
    ('[[section]]\nkind = "tangent"\nlength_m = 10.0\nspeed_kmh = 100.0',
     r"expected 'track' .* or 'trc'"),
    ('[[section]]\nkind = "curve"\nlength_m = 100.0\nspeed_kmh = 100.0\ntrack = "none"\n'
     'radius_m = 500.0\ncant_m = 0.1\nside = "left"\ntransition_in_m = 60.0\ntransition_out_m = 60.0',
     r"transition_in_m \+ transition_out_m: expected at most length_m = 100 m, got 120 m"),
    ('[[section]]\nkind = "curve"\nlength_m = 100.0\nspeed_kmh = 100.0\ntrack = "none"\n'
     'radius_m = 500.0\ncant_m = 0.1\nside = "up"\ntransition_in_m = 0.0\ntransition_out_m = 0.0',
     r"side: expected one of 'left', 'right', got 'up'"),
    ('[route]\ntrak = "paper"\n[[section]]\nkind = "tangent"\nlength_m = 10.0\nspeed_kmh = 1.0',
     r"\[route\]: unknown key 'trak'; did you mean 'track'"),
    ('[[section]]\nkind = "tangent"\nlength_m = 10.0\nspeed_kmh = 100.0\ntrack = "none"\n'
     '[[event]]\nkind = "dip"\nchainage_m = 50.0\ndepth_m = 0.01\nlength_m = 1.0',
     r"\[\[event\]\] 1: chainage_m: expected a chainage on the route, \[0, 10\] m, got 50 m"),
    ('[[section]]\nkind = "tangent"\nlength_m = 10.0\nspeed_kmh = 100.0\ntrack = "none"\n'
     '[[event]]\nkind = "joint"\nchainage_m = 5.0\ndepht_m = 0.01\nlength_m = 1.0',
     r"unknown key 'depht_m'; did you mean 'depth_m'"),
    ('[rout]\nname = "x"', r"unknown key 'rout'; did you mean 'route'"),
    ('[route]\nname = "x"', r"expected at least one \[\[section\]\] table"),
])
def test_strict_schema(tmp_path, body, match):
    p = _write(tmp_path, body, "bad.toml")
    with pytest.raises(ParameterError, match=match) as err:
        read_route(p)
    assert "route file bad.toml" in str(err.value) and "\n" not in str(err.value)


def test_physically_impossible_or_unfit_routes_are_refused(tmp_path, design):
    big_cant = _curve_route(tmp_path, h=0.3)
    # the line's cant limit first (EN 13803's 0.18 m scaled to the 1.75 m spacing), the
    # small-angle limit of the curving model where a file allows more (issue 27)
    with pytest.raises(ParameterError, match=r"cant_m: expected at most 0.21 m \(cant_max_m .* got 0.3 m"):
        route_inputs(big_cant, design, fs_hz=200.0)
    import dataclasses
    lax = dataclasses.replace(big_cant, limits=(("cant_max_m", 0.5), ("cant_deficiency_max_m", 1.0)))
    with pytest.raises(ParameterError, match=r"cant_m: expected at most 0.245 m .*small-angle.* got 0.3 m"):
        route_inputs(lax, design, fs_hz=200.0)
    short = read_route(_write(tmp_path, """
[[section]]
kind = "tangent"
length_m = 1.0
speed_kmh = 100.0
track = "none"
""", "short.toml"))
    with pytest.raises(ParameterError, match=r"at least 64 samples"):
        route_inputs(short, design, fs_hz=200.0)
    with pytest.raises(ParameterError, match=r"route .* fs_hz: expected a record that fits in memory"):
        simulate_route(design, "example", limit_bytes=1e6)
    with pytest.raises(ParameterError, match=r"route file 'nowhere.toml': expected an existing"):
        load_route("nowhere.toml")
