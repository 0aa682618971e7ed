"""One-third-octave bands and exact PSD integration."""

import numpy as np
import pytest

from ridecore import ParameterError
from ridecore.iso2631 import (
    band_mean_square,
    band_weights,
    integrate_psd,
    third_octave_bands,
    weighted_mean_square,
    weighting,
)

NOMINAL_0P5_80 = [0.5, 0.63, 0.8, 1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16,
                  20, 25, 31.5, 40, 50, 63, 80]  # ISO 266 preferred frequencies


@pytest.fixture(scope="module")
def bands():
    return third_octave_bands(0.5, 80.0)


def test_band_selection_by_nominal_frequency(bands):
    assert len(bands) == 23 and len(third_octave_bands(1, 80)) == 20
    np.testing.assert_array_equal(bands.nominal_hz, NOMINAL_0P5_80)
    # a range given in floats that do not round-trip (0.1*5) still selects 0.5 Hz
    assert third_octave_bands(0.1 * 5, 0.1 * 8).nominal_hz.tolist() == [0.5, 0.63, 0.8]


def test_exact_centres_and_edges(bands):
    n = np.arange(-3, 20)
    np.testing.assert_array_equal(bands.index, n)
    # exact by construction: the same expression 10**(n/10) -> bitwise equal
    np.testing.assert_array_equal(bands.centre_hz, 10.0 ** (n / 10))
    # geometric centre and 1/3-octave (base-10) width, to a few ulp of rounding
    np.testing.assert_allclose(bands.lower_hz * bands.upper_hz, bands.centre_hz**2, rtol=1e-15)
    np.testing.assert_allclose(bands.upper_hz / bands.lower_hz, 10**0.1, rtol=1e-15)
    # contiguous: each upper edge is the same double as the next lower edge
    np.testing.assert_array_equal(bands.upper_hz[:-1], bands.lower_hz[1:])
    # ISO 266 nominal values lie within 1 % of the exact centres (1.6 vs 1.585: 0.95 %)
    np.testing.assert_allclose(bands.nominal_hz, bands.centre_hz, rtol=0.01)
    with pytest.raises(ValueError):  # frozen arrays: a band set cannot be edited in place
        bands.centre_hz[0] = 1.0


def test_flat_psd_gives_g_times_bandwidth(bands):
    f = np.linspace(0.2, 100.0, 337)  # edges fall between samples on purpose
    g = 0.02
    ms = band_mean_square(f, np.full(f.size, g), bands)
    # linear interpolation is exact for a constant: only rounding (~1e-15) remains
    np.testing.assert_allclose(ms, g * (bands.upper_hz - bands.lower_hz), rtol=1e-13)


def test_linear_psd_is_integrated_exactly_between_samples(bands):
    f = np.geomspace(0.3, 95.0, 211)
    a, b = 0.01, 3e-4
    ms = band_mean_square(f, a + b * f, bands)
    lo, hi = bands.lower_hz, bands.upper_hz
    exact = a * (hi - lo) + 0.5 * b * (hi**2 - lo**2)
    # piecewise-linear interpolation reproduces a linear PSD, so the partial
    # segments at the edges are exact too; rounding only
    np.testing.assert_allclose(ms, exact, rtol=1e-12)


def test_bands_tile_the_integral(bands):
    rng = np.random.default_rng(7)
    f = np.sort(np.concatenate([[0.2, 100.0], rng.uniform(0.2, 100.0, 398)]))  # irregular grid
    psd = rng.uniform(0.0, 1.0, (2, 3, f.size))
    ms = band_mean_square(f, psd, bands)
    assert ms.shape == (2, 3, 23)
    total = integrate_psd(f, psd, bands.lower_hz[0], bands.upper_hz[-1])
    # Parseval-type check: the bands share their edges, so their sum telescopes to
    # the direct integral up to summation rounding
    np.testing.assert_allclose(ms.sum(axis=-1), total, rtol=1e-12)
    # batch axes are independent: each slice equals its own 1-D computation, exactly
    np.testing.assert_array_equal(ms[1, 2], band_mean_square(f, psd[1, 2], bands))


def test_narrow_psd_at_a_band_centre_lands_in_that_band_only(bands):
    k = 11  # 6.3 Hz band
    fc, width = bands.centre_hz[k], 0.01  # half-width 0.01 Hz, far inside the 1.5 Hz band
    f = np.linspace(0.3, 95.0, 200001)
    amp = 0.5  # m/s² peak of a sinusoid -> mean square amp²/2
    tri = np.clip(1 - np.abs(f - fc) / width, 0, None) * (amp**2 / 2) / width
    ms = band_mean_square(f, tri, bands)
    assert np.count_nonzero(ms) == 1 and np.argmax(ms) == k
    # the peak falls between grid points; linear interpolation cuts it off, losing
    # at most (step/2)²/width² = 5.6e-4 of the area (3e-5 here)
    assert ms[k] == pytest.approx(amp**2 / 2, rel=6e-4)
    # weighted: |W(fc)|² times the mean square; |W|² is smooth on the ±0.01 Hz
    # support, so the error is O((width/fc)²·curvature) ~ 1e-7
    a_w2 = weighted_mean_square(f, tri, "Wk", outside="zero")
    assert a_w2 == pytest.approx(abs(weighting("Wk", fc)) ** 2 * ms[k], rel=1e-5)


def test_band_weights_conventions(bands):
    nominal = band_weights("Wk", bands)
    exact = band_weights("Wk", bands, convention="exact")
    np.testing.assert_array_equal(nominal, np.abs(weighting("Wk", bands.nominal_hz)))
    np.testing.assert_array_equal(exact, np.abs(weighting("Wk", bands.centre_hz)))
    # within 0.5-80 Hz the two conventions differ per band by at most 1.1 % (80 Hz:
    # nominal 80 vs exact 79.43 Hz on the 1/f slope); 1.5 % leaves rounding slack
    assert np.max(np.abs(nominal / exact - 1)) < 0.015
    # below 0.5 Hz the gap grows: 1.9 % at 0.16 Hz, the documented worst case
    low = third_octave_bands(0.125, 0.2)
    gap = band_weights("Wk", low) / band_weights("Wk", low, convention="exact") - 1
    assert 0.015 < np.max(np.abs(gap)) < 0.02


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb"])
@pytest.mark.parametrize("convention", ["nominal", "exact"])
def test_band_sum_matches_continuous_weighting_for_broadband(bands, name, convention):
    f = np.geomspace(0.3, 120.0, 4000)
    psd = np.full(f.size, 0.01)
    continuous = weighted_mean_square(f, psd, name)
    banded = np.sum(band_weights(name, bands, convention) ** 2 * band_mean_square(f, psd, bands))
    # ISO 2631-1 band summation approximates ∫|W|²G df by W at one frequency per band;
    # for a flat spectrum the two agree to < 1 % (here 0.2-0.3 %)
    assert banded == pytest.approx(continuous, rel=0.01)


def test_weighted_mean_square_against_quadrature():
    from scipy.integrate import quad

    f = np.geomspace(0.4, 90.0, 20000)
    psd = 0.05 / (1 + (f / 3.0) ** 2)
    got = weighted_mean_square(f, psd, "Wd", 0.5, 80.0)
    ref, _ = quad(lambda x: abs(weighting("Wd", x)) ** 2 * 0.05 / (1 + (x / 3.0) ** 2),
                  0.5, 80.0, limit=200)
    # trapezoid on 20000 log-spaced points: error O(Δ²) ~ (ln(225)/2e4)² ~ 1e-7
    assert got == pytest.approx(ref, rel=1e-6)


def test_outside_grid_raises_or_counts_zero(bands):
    f = np.linspace(0.5, 80.0, 100)  # grid starts at the 0.5 Hz centre, not its edge
    psd = np.ones(f.size)
    with pytest.raises(ParameterError, match=r"expected a grid covering .*outside='zero'"):
        band_mean_square(f, psd, bands)
    ms = band_mean_square(f, psd, bands, outside="zero")
    # zero outside the grid: the first band only keeps its part above 0.5 Hz
    assert ms[0] == pytest.approx(bands.upper_hz[0] - 0.5, rel=1e-12)


def test_bad_spectra_are_rejected(bands):
    f = np.array([1.0, 2.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"f_hz: expected strictly increasing.*f_hz\[1\] = 2"):
        integrate_psd(f, np.ones(4), 1.0, 3.0)
    with pytest.raises(ParameterError, match=r"psd: expected a non-negative one-sided PSD"):
        integrate_psd([1.0, 2.0, 3.0], [1.0, -0.1, 1.0], 1.0, 3.0)
    with pytest.raises(ParameterError, match=r"psd: expected shape \(\.\.\., 3\)"):
        integrate_psd([1.0, 2.0, 3.0], np.ones(4), 1.0, 3.0)
    with pytest.raises(ParameterError, match=r"f_lo_hz, f_hi_hz: expected f_lo_hz < f_hi_hz"):
        integrate_psd([1.0, 2.0, 3.0], np.ones(3), 2.5, 1.5)
    with pytest.raises(ParameterError, match=r"outside: expected one of 'raise', 'zero'"):
        integrate_psd([1.0, 2.0, 3.0], np.ones(3), 1.0, 2.0, outside="clip")
    with pytest.raises(ParameterError, match=r"f_min_hz: expected a positive value in Hz"):
        third_octave_bands(0.0, 80.0)
    with pytest.raises(ParameterError, match=r"expected a range containing a nominal"):
        third_octave_bands(0.51, 0.6)
    with pytest.raises(ParameterError, match=r"convention: expected one of 'nominal', 'exact'"):
        band_weights("Wk", bands, convention="centre")
    with pytest.raises(ParameterError, match=r"bands: expected a ThirdOctaveBands"):
        band_mean_square([1.0, 2.0], [1.0, 1.0], [1.0, 2.0])
