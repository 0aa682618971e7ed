"""Regression values of the paper design: the headline numbers of docs/VALIDATION.md
and docs/MODEL.md, pinned.

These are REGRESSION values -- what the code gives today (ridecore at commit 5b45620,
the paper design `ridecore.load_design("paper")` at its default 100 km/h on the paper
Table 6 track) -- not physics truth: where they differ from the paper,
docs/VALIDATION.md says why.  They freeze the answers while the evaluation is moved
onto one engine: a refactoring must leave every one of them in place.  A deliberate
change of the physics (a parameter, a model term, the frequency grid, the quadrature)
moves them: then update the pin *and* the sentence of the docs that quotes it (the
``DOC_QUOTES`` test below names where), and say so in the commit.

Only the public API is used (``import ridecore``), so these tests survive a move of
the internals.

Tolerance (``REL``, relative, on every float): measured on the paper design,

* floating-point reordering moves the metrics by ~1e-12: one design through the
  batched evaluation path vs alone, 8e-13; the head/seat transmissibility peaks
  (which no suspension parameter reaches) move by 1e-12..1e-11 when a suspension
  parameter changes, which is round-off of the eigen-decomposition; the hunting
  mode's frequency between two runs, 5e-15;
* a physics change moves them by far more: 0.1 % on one parameter moves the
  metrics it reaches by typically 1e-5..5e-3 (k_56_z: a_wz 4.5e-4, primary working
  space 5e-3; k_45_y: a_wy 3e-3; m_a: VSTH peak 1e-3), 0.1 km/h of speed moves a_wz
  by 1.2e-3, and doubling the frequency grid (n_freq 300 -> 600) moves every
  integral metric by 2e-5..7e-4.

rel = 1e-6 sits six decades above the round-off and one to three below those
changes.  The hunting speed is the upper end of a bisection bracket: it moves in
steps of 20/2**6 = 0.3125 km/h, so it is pinned to the same REL (i.e. exactly) but
does not see a change smaller than a step; the frequency of its mode does.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import ridecore

#: relative tolerance of every pinned float: round-off moves them ~1e-12 (batched
#: vs single evaluation 8e-13), any physics, grid or quadrature change > 1e-5 (see
#: the module docstring for the measurements)
REL = 1e-6

#: the paper design at 100 km/h, paper track: RideMetrics fields
PAPER = {
    "a_wz": 0.15015802773824627,
    "a_wy": 0.21648095688936553,
    "a_v": 0.33823199508308077,
    "a_wz_bands": 0.1505125692384498,
    "a_wy_bands": 0.2168269092379176,
    "vsth_peak_hz": 9.798586790507,
    "vsth_peak": 2.699187070367553,
    "vbth_peak_hz": 3.5353370388359657,
    "vbth_peak": 2.492961370747075,
    "vsth_rigid_peak_hz": 4.43194914839423,
    "vsth_rigid_peak": 2.237660518830753,
    "vbth_rigid_peak_hz": 4.401345151455359,
    "vbth_rigid_peak": 0.3817674775786885,
    "rms_seat_z": 0.2690081721173572,
    "rms_seat_y": 0.21727450666428919,
    "sperling_z": 2.4136764879911223,
    "sperling_y": 2.5531709919377668,
    "n_mv": 1.638578141320485,  # EN 12299 Wb (was 1.6019 with the ISO 2631-4 Wb)
    "longest_exposure_h": 8.0,
}
PAPER_WORKING_SPACE = {"primary_z": 0.37461475169141084, "bolster_z": 0.056293074322554475}
PAPER_EXACT = {
    "comfort": "a little uncomfortable",
    "axis_factor_set": "paper",
    "axis_factors": {"y": 1.4, "z": 1.0},
    "exposure_boundary": "fdp",
    "exposure_z_hz": {"1h": [], "2.5h": [], "4h": [], "8h": []},
    "exposure_y_hz": {"1h": [], "2.5h": [], "4h": [], "8h": []},
    "dof_counts": {"track": 4, "vehicle": 40, "human": 10},
    "f_min_hz": 1.0,
    "f_max_hz": 80.0,
    "n_freq": 300,
    "warnings": (),
}
#: the local (biodynamic) VSTH peak in the vehicle, 4-7 Hz: the largest |VSTH| on the
#: grid of analyse().spectra.f_hz (VALIDATION.md §1, §5: "local peak 5.2 Hz (2.29)")
PAPER_VSTH_LOCAL = (5.2311243196432935, 2.2907876391681383)

#: lowest modes of ridecore.modes(build_model(paper)): (f_hz, zeta, dominant DoF).
#: thigh.x and torso.x belong to the longitudinal human chain that no input reaches
PAPER_MODES = [
    (0.5632044072572117, 0.07560796796900587, "carbody.y"),
    (0.8778072873423228, 0.11415780573215518, "thigh.x"),
    (0.8977252150761081, 0.06543683574125853, "carbody.yaw"),
    (1.292611246625189, 0.2915205404760899, "torso.x"),
    (1.3809951423450726, 0.26076748883029627, "carbody.z"),
    (1.4715436548314251, 0.16468214652205515, "carbody.roll"),
    (1.6251959839508763, 0.3072822927639069, "carbody.pitch"),
]
PAPER_HEAD_MODE_HZ = 5.116962479827862  # the lowest mode dominated by head.z

#: ridecore.hunting_speed(paper): (km/h, Hz of the unstable mode, its dominant DoF)
PAPER_HUNTING = (292.19, 5.055105818571952, "bogie_1.y")
#: hunting speed (km/h) with one assumed parameter changed (MODEL.md, Modes and hunting)
HUNTING_VARIANTS = {
    ("lambda_e", 0.10): 325.62,
    ("lambda_e", 0.25): 246.25,
    ("k_56_x", 5e6): 241.88,
    ("k_56_x", 20e6): 298.75,
}

#: second case: the paper design on FRA class 4 track at 100 km/h (VALIDATION.md §4, §6:
#: the primary stops are exceeded, 3 sigma / travel = 1.05, and evaluate warns)
FRA4 = {
    "a_wz": 0.5778684914868168,
    "a_wy": 0.6328589002567611,
    "a_v": 1.0577959884667154,
}
FRA4_WORKING_SPACE = {"primary_z": 1.056418728250039, "bolster_z": 0.16533327985473437}
FRA4_COMFORT = "uncomfortable"


@pytest.fixture(scope="module")
def paper():
    # the pins are the paper's basis (k_y = 1.4, 1-80 Hz between band edges, N_MV as
    # 6 x r.m.s.): the numbers the paper forms; the shipped default is the standard's
    # basis, pinned in STANDARD below
    return ridecore.load_design("paper").with_settings(basis="paper")


@pytest.fixture(scope="module")
def metrics(paper):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the paper design at 100 km/h warns of nothing
        return ridecore.evaluate(paper)


@pytest.fixture(scope="module")
def analysis(paper):
    return ridecore.analyse(paper)


@pytest.fixture(scope="module")
def paper_modes(paper):
    return ridecore.modes(ridecore.build_model(paper))


@pytest.fixture(scope="module")
def hunting(paper):
    return ridecore.hunting_speed(paper)


@pytest.fixture(scope="module")
def fra4(paper):
    with pytest.warns(UserWarning, match="primary_z spring: 3-sigma deflection"):
        return ridecore.evaluate(paper, track="fra4")


def test_the_evaluation_is_of_the_paper_design_at_100_kmh(metrics):
    assert (metrics.design, metrics.speed_kmh, metrics.track) == ("paper", 100.0, "paper")


#: the paper's basis reproduces the pins to round-off: it names what the code did before
#: bases existed (at a51fbd8 it gave commit 3d822b1's pins to 3e-15; the pins moved since
#: only with the side bearers' pitch lever, a physics change)
REL_BASIS = 1e-12


@pytest.mark.parametrize("name", sorted(PAPER))
def test_the_paper_basis_is_pinned_to_round_off(metrics, name):
    assert metrics.basis_name == "paper"
    assert getattr(metrics, name) == pytest.approx(PAPER[name], rel=REL_BASIS)


#: the shipped default: the standard's comfort basis (ISO 2631-1:1997 8.2: 0.5-80 Hz with
#: the band-limiting filters, k = 1), and EN 12299's N_MV by its percentiles
STANDARD = {
    "a_wz": 0.15149992886484293,
    "a_wy": 0.27671550258232375,
    "a_v": 0.3154737672381659,
    "n_mv": 2.7060612482933126,  # EN 12299 6.7.2: the population P95s of the 5 s r.m.s.
}


def test_the_standard_basis_is_the_default_and_pinned():
    m = ridecore.evaluate(ridecore.load_design("paper"))
    assert m.basis_name == "iso2631-1-comfort" and m.axis_factors == {"x": 1.0, "y": 1.0, "z": 1.0}
    for k, v in STANDARD.items():
        assert getattr(m, k) == pytest.approx(v, rel=REL), k
    # a_v = sqrt(a_wy^2 + a_wz^2) with k = 1, and the Annex C label of it
    assert m.a_v == pytest.approx(np.hypot(m.a_wy, m.a_wz), rel=1e-14)
    assert m.comfort == ridecore.iso2631.comfort_label(m.a_v)


@pytest.mark.parametrize("name", sorted(PAPER))
def test_paper_metric(metrics, name):
    assert getattr(metrics, name) == pytest.approx(PAPER[name], rel=REL)


@pytest.mark.parametrize("name", sorted(PAPER_EXACT))
def test_paper_label_and_setting(metrics, name):
    got = getattr(metrics, name)
    want = PAPER_EXACT[name]
    assert (dict(got) if isinstance(want, dict) else got) == want


def test_paper_working_space(metrics):
    assert dict(metrics.working_space) == pytest.approx(PAPER_WORKING_SPACE, rel=REL)


def test_analyse_gives_the_metrics_of_evaluate(metrics, analysis):
    """One evaluation contract: analyse() and evaluate() agree on every number."""
    for name in ridecore.RideMetrics.NUMERIC:
        assert getattr(analysis.metrics, name) == pytest.approx(getattr(metrics, name), rel=REL), name
    assert dict(analysis.metrics.working_space) == pytest.approx(dict(metrics.working_space), rel=REL)
    assert analysis.metrics.comfort == metrics.comfort


def test_paper_vsth_local_peak(analysis):
    f = np.asarray(analysis.spectra.f_hz)
    mag = np.abs(np.asarray(analysis.vsth))
    i = int(np.argmax(np.where((f >= 4.0) & (f <= 7.0), mag, -np.inf)))
    assert (f[i], mag[i]) == pytest.approx(PAPER_VSTH_LOCAL, rel=REL)
    assert 0 < i < f.size - 1 and mag[i] > mag[i - 1] and mag[i] > mag[i + 1]  # a true local peak


def test_paper_lowest_modes(paper_modes):
    got = [(m.f_hz, m.zeta, m.dof) for m in paper_modes[: len(PAPER_MODES)]]
    assert [g[2] for g in got] == [w[2] for w in PAPER_MODES]
    assert [g[:2] for g in got] == [pytest.approx(w[:2], rel=REL) for w in PAPER_MODES]


def test_paper_head_vertical_mode(paper_modes):
    head = next(m for m in paper_modes if m.dof == "head.z")
    assert head.f_hz == pytest.approx(PAPER_HEAD_MODE_HZ, rel=REL)


def test_paper_hunting_speed(hunting):
    assert hunting.speed_kmh == pytest.approx(PAPER_HUNTING[0], rel=REL)
    assert hunting.f_hz == pytest.approx(PAPER_HUNTING[1], rel=REL)
    assert hunting.mode == PAPER_HUNTING[2]


@pytest.mark.parametrize(("change", "speed_kmh"), sorted(HUNTING_VARIANTS.items()))
def test_hunting_speed_with_one_assumed_parameter_changed(paper, change, speed_kmh):
    name, value = change
    assert ridecore.hunting_speed(paper.with_overrides({name: value})).speed_kmh == pytest.approx(speed_kmh, rel=REL)


def test_fra4_metrics(fra4):
    assert {k: getattr(fra4, k) for k in FRA4} == pytest.approx(FRA4, rel=REL)
    assert dict(fra4.working_space) == pytest.approx(FRA4_WORKING_SPACE, rel=REL)
    assert fra4.comfort == FRA4_COMFORT
    assert len(fra4.warnings) == 1 and "primary_z" in fra4.warnings[0]


#: the numbers as the docs print them: (where, what, format, text).  A failure here
#: means the doc sentence no longer matches the code (or the pin above changed).
DOC_QUOTES = [
    ("VALIDATION §1", lambda m, **_: m.a_wz, "{:.3f}", "0.150"),
    ("VALIDATION §1", lambda m, **_: m.a_wy, "{:.3f}", "0.216"),
    ("VALIDATION §1", lambda m, **_: m.a_v, "{:.3f}", "0.338"),
    ("VALIDATION §1, §3: 8.3 times lower than the paper's 1.24", lambda m, **_: 1.24 / m.a_wz, "{:.1f}", "8.3"),
    ("VALIDATION §1, §3: ~69 times the input PSD", lambda m, **_: (1.24 / m.a_wz) ** 2, "{:.0f}", "68"),
    ("VALIDATION §1: band sum vs integral, 0.2 %", lambda m, **_: 100 * (m.a_wz_bands / m.a_wz - 1), "{:.1f}", "0.2"),
    ("VALIDATION §1", lambda m, **_: m.comfort, "{}", "a little uncomfortable"),
    ("VALIDATION §1, §5", lambda m, **_: m.vsth_peak_hz, "{:.1f}", "9.8"),
    ("VALIDATION §1, §5", lambda m, **_: m.vsth_peak, "{:.2f}", "2.70"),
    ("VALIDATION §1, §5", lambda m, a, **_: PAPER_VSTH_LOCAL[0], "{:.1f}", "5.2"),
    ("VALIDATION §1, §5", lambda m, a, **_: PAPER_VSTH_LOCAL[1], "{:.2f}", "2.29"),
    ("VALIDATION §1", lambda m, **_: m.vbth_peak_hz, "{:.1f}", "3.5"),
    ("VALIDATION §1", lambda m, **_: m.vbth_peak, "{:.2f}", "2.49"),
    ("VALIDATION §1, §5", lambda m, **_: m.vsth_rigid_peak_hz, "{:.2f}", "4.43"),
    ("VALIDATION §1, §5", lambda m, **_: m.vsth_rigid_peak, "{:.2f}", "2.24"),
    ("VALIDATION §1, §3", lambda m, **_: m.sperling_z, "{:.2f}", "2.41"),
    ("VALIDATION §1", lambda m, **_: m.sperling_y, "{:.2f}", "2.55"),
    ("VALIDATION §1", lambda m, **_: m.working_space["primary_z"], "{:.2f}", "0.37"),
    ("VALIDATION §6: FRA class 4, 3 sigma / travel", lambda m, fra4, **_: fra4.working_space["primary_z"], "{:.2f}",
     "1.06"),
    ("OPTIMISATION: N_MV at the floor", lambda m, **_: m.n_mv, "{:.2f}", "1.64"),
    ("MODEL: carbody sway", lambda m, modes, **_: modes[0].f_hz, "{:.2f}", "0.56"),
    ("MODEL: carbody yaw", lambda m, modes, **_: modes[2].f_hz, "{:.2f}", "0.90"),
    ("MODEL: carbody bounce", lambda m, modes, **_: modes[4].f_hz, "{:.2f}", "1.38"),
    ("MODEL: carbody roll", lambda m, modes, **_: modes[5].f_hz, "{:.2f}", "1.47"),
    ("MODEL: carbody pitch", lambda m, modes, **_: modes[6].f_hz, "{:.2f}", "1.63"),
    ("MODEL: head vertical", lambda m, **_: PAPER_HEAD_MODE_HZ, "{:.1f}", "5.1"),
    ("MODEL: hunting speed", lambda m, hunting, **_: hunting.speed_kmh, "{:.0f}", "292"),
    ("MODEL: hunting mode frequency", lambda m, hunting, **_: hunting.f_hz, "{:.1f}", "5.1"),
]


@pytest.mark.parametrize(("where", "value", "fmt", "text"), DOC_QUOTES,
                         ids=[f"{q[0]}: {q[3]}" for q in DOC_QUOTES])
def test_the_docs_quote_the_code(metrics, analysis, paper_modes, hunting, fra4, where, value, fmt, text):
    got = value(metrics, a=analysis, modes=paper_modes, hunting=hunting, fra4=fra4)
    assert fmt.format(got) == text, f"{where}: the docs print {text}, the code gives {got}"
