"""Track spectrum models: unit conventions, spot values, registry, temporal conversion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

from ridecore._validation import ParameterError
from ridecore.track import (
    CHANNELS,
    TRACK_SPECTRA,
    PaperPowerLaw,
    fra_class,
    get_spectrum,
    ore_b176,
    temporal_psd,
)

TWO_PI = 2.0 * math.pi
# quad on smooth closed-form integrands converges to ~1e-12; 1e-8 leaves room for
# the 1/Omega^2 shapes at the low end of the bands without hiding a factor 2π.
QUAD_RTOL = 1e-8


def test_paper_power_law_si_conversion_spot_value():
    # At Ω = 2π rad/m (1 cycle/m) P = C, so S = C·1e-6/(2π) exactly (floating point).
    p = PaperPowerLaw()
    S = p.vertical(np.array([TWO_PI]))
    assert S[0] == pytest.approx(0.0946e-6 / TWO_PI, rel=1e-14)
    # and at 0.1 cycle/m: P = C·0.1^n
    S = p.lateral_cross(np.array([0.1 * TWO_PI]))
    assert S[0] == pytest.approx(0.278 * 0.1**-2.2982 * 1e-6 / TWO_PI, rel=1e-14)


@pytest.mark.parametrize("channel", CHANNELS)
@pytest.mark.parametrize("band_cycles", [(0.01, 0.1), (0.05, 2.0), (0.2, 10.0)])
def test_cycles_to_rad_conversion_preserves_variance(channel, band_cycles):
    # ∫ S dΩ over [2πa, 2πb] rad/m must equal 1e-6·∫ P dΩ_c over [a, b] cycle/m.
    p = PaperPowerLaw()
    C, n = p.table()[channel]
    a, b = band_cycles
    var_mm2 = C * (b ** (n + 1) - a ** (n + 1)) / (n + 1)  # analytic ∫ C Ω_c^n dΩ_c
    fn = getattr(p, channel)
    var_m2, _ = integrate.quad(lambda w: float(fn(w)), TWO_PI * a, TWO_PI * b,
                               epsrel=1e-12, limit=200)
    assert var_m2 == pytest.approx(var_mm2 * 1e-6, rel=QUAD_RTOL)


@pytest.mark.parametrize("name", sorted(TRACK_SPECTRA))
def test_spatial_to_temporal_preserves_variance(name):
    # ∫_{f1}^{f2} G df must equal ∫_{Ω1}^{Ω2} S dΩ with Ω = 2πf/V, for every channel.
    spec = get_spectrum(name)
    V = 100.0 / 3.6
    f1, f2 = 0.5, 20.0
    for ch in CHANNELS:
        fn = getattr(spec, ch)
        spatial, _ = integrate.quad(lambda w, fn=fn: float(fn(w)), TWO_PI * f1 / V,
                                    TWO_PI * f2 / V, epsrel=1e-12, limit=200)
        temporal, _ = integrate.quad(
            lambda f, ch=ch: float(getattr(temporal_psd(spec, [f], V), ch)[0]), f1, f2,
            epsrel=1e-12, limit=200)
        assert temporal == pytest.approx(spatial, rel=QUAD_RTOL, abs=1e-30), ch


def test_temporal_psd_formula():
    # G(f) = S(2πf/V)·2π/V, checked pointwise (exact up to rounding).
    V = 30.0
    f = np.array([0.5, 1.0, 7.0])
    tp = temporal_psd("fra4", f, V)
    spec = fra_class(4)
    np.testing.assert_allclose(tp.lateral, spec.lateral(TWO_PI * f / V) * TWO_PI / V,
                               rtol=1e-14)
    assert tp.vertical.shape == (3,)


def test_fra_spot_values():
    # Hand-evaluated FRA class 5 at Ω = 1 rad/m from the closed forms (k = 0.25,
    # Ω_c = 0.8245, A in cm²·rad/m ×1e-4). Rounding only: rel 1e-12.
    s = fra_class(5)
    W = np.array([1.0])
    oc2 = 0.8245**2
    Sv = 0.25 * 0.2095e-4 * oc2 / (1.0 * (1.0 + oc2))
    Sd = 4 * 0.25 * 0.2095e-4 * oc2 / ((1.0 + oc2) * (1.0 + 0.8209**2))
    Sa = 0.25 * 0.0762e-4 * oc2 / (1.0 * (1.0 + oc2))
    assert s.profile(W)[0] == pytest.approx(Sv, rel=1e-12)
    assert s.profile(W)[0] == pytest.approx(2.11956e-6, rel=1e-5)  # printed to 6 digits
    assert s.cross_level(W)[0] == pytest.approx(Sd, rel=1e-12)
    assert s.vertical(W)[0] == pytest.approx(Sv + Sd / 4, rel=1e-12)
    assert s.vertical_cross(W)[0] == pytest.approx(Sv - Sd / 4, rel=1e-12)
    assert s.lateral(W)[0] == pytest.approx(Sa, rel=1e-12)
    assert s.lateral_cross(W)[0] == s.lateral(W)[0]  # alignment common to both rails
    # class 6 cross-level, as in public code: 4·0.25·0.0339·Ωc²/((Ω²+0.438²)(Ω²+Ωc²))
    W = np.array([0.3])
    ref = 4 * 0.25 * 0.0339 * oc2 / ((0.09 + 0.438**2) * (0.09 + oc2)) * 1e-4
    assert fra_class(6).cross_level(W)[0] == pytest.approx(ref, rel=1e-12)


def test_ore_spot_values_and_b_dependence():
    # Hand-evaluated ORE B176 low interference at Ω = 1 rad/m; rounding only.
    oc2, or2, os2 = 0.8246**2, 0.0206**2, 0.4380**2
    den = (1.0 + or2) * (1.0 + oc2)
    ore = ore_b176("low", b_m=0.75)
    W = np.array([1.0])
    assert ore.profile(W)[0] == pytest.approx(4.032e-7 * oc2 / den, rel=1e-12)
    assert ore.profile(W)[0] == pytest.approx(1.63126e-7, rel=1e-5)  # printed to 6 digits
    Sc = (4.032e-7 / 0.75**2) * oc2 / (den * (1.0 + os2))
    assert ore.cross_level_angle(W)[0] == pytest.approx(Sc, rel=1e-12)
    Sg = 5.32e-8 * oc2 / (den * (1.0 + os2))
    assert ore.lateral(W)[0] == pytest.approx(2.119e-7 * oc2 / den + Sg / 4, rel=1e-12)
    assert ore.lateral_cross(W)[0] == pytest.approx(2.119e-7 * oc2 / den - Sg / 4, rel=1e-12)
    # the rail height difference S_d = (2b)²·S_c = 4·A_v·… does not depend on b;
    # only the roll angle does (∝ 1/b²)
    bg = ore_b176("low")  # broad gauge default b = 0.875 m
    assert bg.b_m == 0.875
    W = np.geomspace(1e-3, 10, 7)
    np.testing.assert_allclose(bg.vertical(W), ore.vertical(W), rtol=1e-14)
    np.testing.assert_allclose(bg.cross_level_angle(W) * 0.875**2,
                               ore.cross_level_angle(W) * 0.75**2, rtol=1e-14)
    hi = ore_b176("high")
    assert hi.profile(W)[0] / ore.profile(W)[0] == pytest.approx(1.080e-6 / 4.032e-7)


@pytest.mark.parametrize("name", [n for n in TRACK_SPECTRA if not n.startswith("paper")])
def test_fra_ore_rails_have_valid_coherence(name):
    # L/R built from uncorrelated mean and difference processes: |S_LR| <= S_LL always.
    spec = get_spectrum(name)
    W = np.geomspace(1e-4, 50.0, 400)
    for d in ("vertical", "lateral"):
        assert np.all(spec.coherence(W, d) <= 1.0 + 1e-12)


def test_paper_coherence_violations_where_documented():
    p = get_spectrum("paper")
    Wc = np.geomspace(1e-4, 10.0, 500)  # cycle/m
    # lateral: cross/auto = (0.278/0.0546)·Ω_c^-0.0406 -> γ² ≈ 26 at 1 cycle/m, > 1 everywhere
    gl = p.coherence(TWO_PI * Wc, "lateral")
    assert np.all(gl > 1.0)
    assert p.coherence(np.array([TWO_PI]), "lateral")[0] == pytest.approx((0.278 / 0.0546) ** 2)
    # vertical: crossover at Ω_c* = (0.0946/0.0246)^(1/(−2.3726+2.1271)) ≈ 0.00414 cycle/m
    star = p.crossover("vertical")
    assert star == pytest.approx((0.0946 / 0.0246) ** (1 / (-2.3726 + 2.1271)), rel=1e-12)
    assert 0.0040 < star < 0.0042
    gv = p.coherence(TWO_PI * Wc, "vertical")
    np.testing.assert_array_equal(gv > 1.0, Wc < star)
    # the swapped reading is valid at all track wavelengths
    s = get_spectrum("paper-swapped-lateral")
    assert np.all(s.coherence(TWO_PI * Wc, "lateral") < 0.05)
    assert (s.lateral_C, s.lateral_n, s.lateral_cross_C, s.lateral_cross_n) == (
        0.278, -2.2982, 0.0546, -2.2576)


def test_registry_names_and_unknown_name():
    assert set(TRACK_SPECTRA) == {
        "paper", "paper-swapped-lateral", "fra1", "fra2", "fra3", "fra4", "fra5", "fra6",
        "ore-low", "ore-high"}
    for name, spec in TRACK_SPECTRA.items():
        assert spec.name == name and spec.source and spec.units
    with pytest.raises(ParameterError, match="did you mean 'ore-low'"):
        get_spectrum("ore-lo")
    with pytest.raises(TypeError):
        TRACK_SPECTRA["x"] = None  # read-only registry


def test_parameter_validation():
    with pytest.raises(ParameterError, match="vertical_C"):
        PaperPowerLaw(vertical_C=-1.0)
    PaperPowerLaw(lateral_cross_C=-0.01)  # an anti-correlated cross-PSD is allowed
    with pytest.raises(ParameterError, match="Omega"):
        PaperPowerLaw().vertical([0.0, 1.0])
    with pytest.raises(ParameterError, match="FRA class"):
        fra_class(7)
    with pytest.raises(ParameterError, match="'low', 'high'"):
        ore_b176("medium")
    with pytest.raises(ParameterError, match="b_m"):
        ore_b176("low", b_m=0.0)
    with pytest.raises(ParameterError, match="speed_m_s"):
        temporal_psd("paper", [1.0], 0.0)
    with pytest.raises(ParameterError, match="increasing"):
        temporal_psd("paper", [1.0, 1.0], 10.0)
    with pytest.raises(ParameterError, match="positive"):
        temporal_psd("paper", [0.0, 1.0], 10.0)
