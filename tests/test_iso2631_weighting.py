"""Frequency weightings against the printed ISO tables and their asymptotic physics."""

import numpy as np
import pytest

from ridecore import ParameterError
from ridecore.iso2631 import WEIGHTINGS, weighting

# ISO 2631-1:1997 Table 3 (Wk, Wd, Wf) and Table 4 (Wc, We, Wj), factors × 1000 at
# the NOMINAL band frequencies, 3 significant figures (values >= 1000 as integers),
# as transcribed in the public ISO2631Analyzer code, cross-checked against the
# analytic filter. Two transcription typos are corrected here: Wd at 10 Hz is
# printed 212 (analytic 201.7, ISO 8041-1 Annex B 0.2017 -> 202) and Wj at 4 Hz is
# printed 528 (analytic 628.1; ISO 8041-1 Annex B 0.6251 at 3.98 Hz).
TABLE_2631 = {
    "Wk": {
        0.1: 31.2, 0.125: 48.6, 0.16: 79.0, 0.2: 121, 0.25: 182, 0.315: 263, 0.4: 352,
        0.5: 418, 0.63: 459, 0.8: 477, 1.0: 482, 1.25: 484, 1.6: 494, 2.0: 531,
        2.5: 631, 3.15: 804, 4.0: 967, 5.0: 1039, 6.3: 1054, 8.0: 1036, 10.0: 988,
        12.5: 902, 16.0: 768, 20.0: 636, 25.0: 513, 31.5: 405, 40.0: 314, 50.0: 246,
        63.0: 186, 80.0: 132,
    },
    "Wd": {
        0.1: 62.4, 0.125: 97.3, 0.16: 158, 0.2: 243, 0.25: 365, 0.315: 530, 0.4: 713,
        0.5: 853, 0.63: 944, 0.8: 992, 1.0: 1011, 1.25: 1008, 1.6: 968, 2.0: 890,
        2.5: 776, 3.15: 642, 4.0: 512, 5.0: 409, 6.3: 323, 8.0: 253,
        10.0: 202,  # printed 212: typo, see above
        12.5: 161, 16.0: 125, 20.0: 100, 25.0: 80.0, 31.5: 63.2, 40.0: 49.4,
        50.0: 38.8, 63.0: 29.5, 80.0: 21.1,
    },
    "Wc": {0.5: 843, 1.0: 991, 2.0: 1012, 4.0: 1024, 8.0: 891, 16.0: 512, 31.5: 256, 80.0: 84.4},
    "We": {0.5: 862, 1.0: 880, 2.0: 512, 4.0: 253, 8.0: 125, 16.0: 62.5, 31.5: 31.6, 80.0: 10.5},
    "Wj": {
        0.5: 417, 1.0: 484, 2.0: 482, 3.15: 524,
        4.0: 628,  # printed 528: typo, see above
        5.0: 793, 8.0: 1017, 16.0: 1018, 31.5: 1001, 80.0: 843,
    },
    # Wf (motion sickness) is tabulated over 0.02-4 Hz; values above 2 Hz are printed
    # with fewer digits in the transcription, so only 3-figure entries are used.
    "Wf": {0.02: 24.2, 0.05: 157, 0.1: 695, 0.16: 1006, 0.2: 992, 0.315: 619, 0.5: 224, 1.0: 23.5},
}

# ISO 8041-1:2017 Annex B, Tables B.1-B.8: design-goal factors at the EXACT centres
# 10^(n/10) Hz, 4 significant figures (public transcription in the test data of
# jmrplens/phonometry). Wb is the ISO 2631-4 railway weighting.
ANNEX_B_8041 = {
    "Wk": {-8: 0.07756, -3: 0.4188, 0: 0.4825, 4: 0.6335, 7: 1.039, 8: 1.054, 11: 0.8989,
           15: 0.4031, 19: 0.1339},
    "Wd": {-8: 0.1553, -3: 0.854, 0: 1.011, 4: 0.7733, 8: 0.3226, 10: 0.2017, 15: 0.06299,
           19: 0.0213},
    "Wb": {-3: 0.3347, 0: 0.3853, 4: 0.496, 6: 0.885, 8: 1.054, 10: 0.9745, 12: 0.8144,
           15: 0.4906, 20: 0.1154},
    "Wc": {0: 0.991, 6: 1.024, 12: 0.5166},
    "We": {0: 0.8798, 9: 0.1263},
    "Wj": {6: 0.6251, 9: 1.016, 15: 1.0},
    "Wf": {-10: 0.6951, -8: 1.004, 0: 0.02352},
}


def _slope(name, f, h=1e-4):
    """d ln|W| / d ln f by a central difference (error O(h²) ~ 1e-8)."""
    up, dn = np.abs(weighting(name, f * np.exp(h))), np.abs(weighting(name, f * np.exp(-h)))
    return (np.log(up) - np.log(dn)) / (2 * h)


@pytest.mark.parametrize("name", list(TABLE_2631))
def test_iso2631_table_values_at_nominal_frequencies(name):
    f = np.array(list(TABLE_2631[name]))
    printed = np.array(list(TABLE_2631[name].values()))
    got = 1000 * np.abs(weighting(name, f))
    # One unit in the last printed digit: the table is 3 significant figures, and two
    # Wk entries (1.25 Hz: 484.55 -> 484; 16 Hz: 768.70 -> 768) are truncated rather
    # than rounded, so half a unit is too tight; a wrong Q or corner moves values by
    # several units.
    unit = 10.0 ** (np.minimum(np.floor(np.log10(printed)), 2) - 2)
    np.testing.assert_array_less(np.abs(got - printed), unit)


def test_enough_table_points_for_wk_and_wd():
    # the brief asks for >= 10 tabulated frequencies across 0.5-80 Hz for Wk and Wd
    for name in ("Wk", "Wd"):
        f = np.array(list(TABLE_2631[name]))
        assert np.count_nonzero((f >= 0.5) & (f <= 80)) >= 10


def test_known_typos_are_not_the_analytic_values():
    # the printed 212 / 528 differ from the analytic filter by 5 % / 16 %, far more
    # than table rounding, which is why the tests above use the corrected values
    assert abs(1000 * abs(weighting("Wd", 10.0)) - 212) > 10
    assert abs(1000 * abs(weighting("Wj", 4.0)) - 528) > 90


@pytest.mark.parametrize("name", list(ANNEX_B_8041))
def test_iso8041_annex_b_at_exact_centres(name):
    n = np.array(list(ANNEX_B_8041[name]))
    printed = np.array(list(ANNEX_B_8041[name].values()))
    got = np.abs(weighting(name, 10.0 ** (n / 10)))
    # half a unit in the 4th significant figure: Annex B is the same formula rounded
    # to 4 figures, so anything beyond rounding is an error in the filter
    half_unit = 0.5 * 10.0 ** (np.floor(np.log10(printed)) - 3)
    np.testing.assert_array_less(np.abs(got - printed), half_unit * (1 + 1e-9))


def test_nominal_vs_exact_convention_example():
    # ISO 2631-1 prints Wk(0.16 Hz) = 0.0790, ISO 8041-1 prints Wk(0.1585 Hz) = 0.07756:
    # the 1.8 % gap is the evaluation frequency, not a different filter
    assert abs(abs(weighting("Wk", 0.16)) - 0.0790) < 5e-5  # 3 s.f. rounding
    assert abs(abs(weighting("Wk", 10**-0.8)) - 0.07756) < 5e-6  # 4 s.f. rounding


def test_wk_is_near_unity_in_the_most_sensitive_range():
    # Wk is designed for ~unit gain where people are most sensitive to vertical
    # vibration; Table 3 spans 0.967-1.054 over 4-8 Hz, so ±6 % brackets it
    f = np.geomspace(4, 8, 25)
    w = np.abs(weighting("Wk", f))
    assert np.all((w > 0.94) & (w < 1.06))


def test_low_frequency_rolloff_is_second_order():
    # below the 0.4 Hz band limit the Butterworth high-pass gives |W| ∝ f²; at
    # 0.004 Hz the other stages bend the slope by O((f/f_corner)²) ≲ 1e-5
    for name in ("Wk", "Wd", "Wc", "We", "Wj", "Wb", "Wb_en12299"):
        assert _slope(name, 0.004) == pytest.approx(2.0, abs=1e-4)


def test_velocity_and_high_frequency_slopes():
    # Wd between the 2 Hz transition and the 100 Hz band limit is velocity-like,
    # |W| ∝ 1/f; at 20 Hz the two corners still bend the slope by ~0.8 %
    assert _slope("Wd", 20.0) == pytest.approx(-1.0, abs=0.02)
    # Wk between its 12.5 Hz transition and 100 Hz is also ∝ 1/f, but the corners
    # are only ~1.5 octaves away on each side and bend the slope by ~5.5 %
    assert _slope("Wk", 35.0) == pytest.approx(-1.0, abs=0.1)
    # far above 100 Hz: low-pass f^-2 times transition f^-1 -> f^-3; at 1e4 Hz the
    # corners contribute O((100/f)²) = 1e-4
    assert _slope("Wk", 1e4) == pytest.approx(-3.0, abs=1e-3)
    # Wf: 0.63 Hz low-pass f^-2 times 0.25 Hz transition f^-2 -> f^-4; at 50 Hz
    # the corner corrections are O((0.63/50)²) ~ 2e-4
    assert _slope("Wf", 50.0) == pytest.approx(-4.0, abs=1e-3)


def test_en12299_wb_matches_its_printed_low_frequency_normalised_form():
    # EN 12299 writes the upward step as K·[s²/ω5² + s/(Qω5) + 1]/[s²/ω6² + s/(Qω6) + 1]
    # with K = 0.4; rebuilding it independently must equal the ISO-normalised form
    # with K = 1.024 to rounding (1e-12: a few operations on O(1) numbers)
    f = np.geomspace(0.1, 200, 50)
    s = 2j * np.pi * f
    w = lambda x: 2 * np.pi * x  # noqa: E731
    q = 1 / np.sqrt(2)
    hh = 1 / (1 + w(0.4) / (q * s) + (w(0.4) / s) ** 2)
    hl = 1 / (1 + s / (q * w(100)) + (s / w(100)) ** 2)
    ht = (1 + s / w(16)) / (1 + s / (0.63 * w(16)) + (s / w(16)) ** 2)
    step = (1 + s / (0.8 * w(2.5)) + (s / w(2.5)) ** 2) / (1 + s / (0.8 * w(4)) + (s / w(4)) ** 2)
    hs = 0.4 * step
    np.testing.assert_allclose(weighting("Wb_en12299", f), hh * hl * ht * hs, rtol=1e-12)


def test_en12299_and_iso_wb_differ_only_through_q():
    # same corners and mid-band gain: equal far below the transitions (0.014 % at
    # 0.1 Hz, the Q terms scale as f/f5), but -8 % near 4.3 Hz and +13 % near 17 Hz
    # (Q4 0.63 vs 0.55 at 16 Hz); ±0.005 is the 3rd decimal the values are quoted to
    ratio = lambda f: abs(weighting("Wb_en12299", f)) / abs(weighting("Wb", f))  # noqa: E731
    assert ratio(0.1) == pytest.approx(1.0, abs=1e-3)
    assert ratio(4.3) == pytest.approx(0.92, abs=0.005)
    assert ratio(16.9) == pytest.approx(1.134, abs=0.005)


def test_shape_hermitian_symmetry_and_dc():
    f = np.linspace(0.1, 50, 12).reshape(3, 4)
    h = weighting("Wk", f)
    assert h.shape == (3, 4) and np.iscomplexobj(h)
    # a real filter: H(-f) = conj H(f), exactly (same arithmetic with s -> -s)
    np.testing.assert_allclose(weighting("Wk", -f), np.conj(h), rtol=1e-14)
    # the high-pass zero at DC is evaluated exactly, not as 0/0
    assert weighting("Wd", 0.0) == 0


def test_all_names_listed():
    assert set(WEIGHTINGS) == {"Wk", "Wd", "Wc", "We", "Wf", "Wj", "Wb", "Wb_en12299"}


def test_unknown_weighting_lists_valid_names_and_suggests_closest():
    with pytest.raises(ParameterError, match=r"expected one of 'Wk'.*got 'wk'; did you mean 'Wk'"):
        weighting("wk", 1.0)


def test_non_finite_frequency_rejected():
    with pytest.raises(ParameterError, match="f_hz: expected finite values in Hz"):
        weighting("Wk", [1.0, np.nan])
