"""ISO 2631-4 (rail): Wb vertical, Wd horizontal, floor and seat, k = 1, Annex C."""

import json

import numpy as np
import pytest

import ridecore
from ridecore import iso2631
from ridecore._evaluate import analyse, quadrature
from ridecore.cli import main


@pytest.fixture(scope="module")
def paper_analysis():
    return analyse(ridecore.load_design("paper"))


def _assess(a):
    sp, m = a.spectra, a.metrics
    q = quadrature((m.f_min_hz, m.f_max_hz, int(m.n_freq), m.basis["band_limiting"])).comfort
    psd = {k: sp.psd_acc(k) for k in ("floor_y", "floor_z", "seat_y", "seat_z")}
    return iso2631.iso2631_4(sp.f_hz, psd, weights=q), psd, q


def test_seat_lateral_is_evaluates_a_wy_and_vertical_uses_wb(paper_analysis):
    r, psd, q = _assess(paper_analysis)
    m = paper_analysis.metrics
    # the same PSD, weighting (Wd) and quadrature as evaluate's a_wy: round-off only
    assert float(r.a_w["seat"]["y"]) == pytest.approx(m.a_wy, rel=1e-12)
    # vertical: Wb (ISO form), not Wk -- the same integral with |Wb|^2 in place of |Wk|^2
    f = paper_analysis.spectra.f_hz
    wb = np.sqrt(psd["seat_z"] @ (q * np.abs(iso2631.weighting("Wb", f)) ** 2))
    assert float(r.a_w["seat"]["z"]) == pytest.approx(wb, rel=1e-12)
    assert float(r.a_w["seat"]["z"]) != pytest.approx(m.a_wz, rel=1e-3)  # Wb differs from Wk
    # a_v with k = 1 on every axis, x = 0 (no longitudinal DoF, stated)
    for pos in ("floor", "seat"):
        w = r.a_w[pos]
        assert float(r.a_v[pos]) == pytest.approx(np.sqrt(w["y"] ** 2 + w["z"] ** 2), rel=1e-12)
        assert r.comfort[pos] == iso2631.comfort_label(float(r.a_v[pos]))
    assert any("floor_x" in n for n in r.assumptions) and any("seat_x" in n for n in r.assumptions)


def test_narrow_band_is_weighted_by_wb_gain():
    # a flat PSD over a band of 0.2 % width at f0: a_w = |Wb(f0)| * r.m.s. to within the
    # change of |Wb| across the band (|d ln|Wb|/d ln f| < 2, so < 0.4 %); 1e-3 covers it
    f = np.linspace(3.0, 6.0, 30001)
    for f0 in (4.0, 5.0):
        g = np.where(np.abs(f - f0) <= 0.001 * f0, 1.0, 0.0)
        r = iso2631.iso2631_4(f, {"floor_z": g, "seat_z": g}, f_lo_hz=3.0, f_hi_hz=6.0)
        rms = np.sqrt(iso2631.integrate_psd(f, g, 3.0, 6.0))
        gain = abs(iso2631.weighting("Wb", f0))
        assert float(r.a_w["floor"]["z"]) == pytest.approx(gain * rms, rel=1e-3)


def test_batch_first_equals_row_by_row(paper_analysis):
    f = paper_analysis.spectra.f_hz
    g = paper_analysis.spectra.psd_acc("seat_z")
    scale = np.array([0.5, 1.0, 40.0])[:, None]
    r = iso2631.iso2631_4(f, {"seat_z": g * scale, "floor_y": g * scale}, f_lo_hz=1.0, f_hi_hz=80.0)
    assert r.a_v["seat"].shape == (3,) and r.comfort["seat"].shape == (3,)
    for i, s in enumerate(scale[:, 0]):
        one = iso2631.iso2631_4(f, {"seat_z": g * s, "floor_y": g * s}, f_lo_hz=1.0, f_hi_hz=80.0)
        assert float(r.a_v["seat"][i]) == pytest.approx(float(one.a_v["seat"]), rel=1e-12)
        assert r.comfort["seat"][i] == one.comfort["seat"]
    # the amplitudes span the scale (a_v grows with sqrt(scale))
    assert len(set(r.comfort["seat"])) > 1


def test_comfort_labels_follow_annex_c_break_points():
    a = np.array([0.0, 0.3149, 0.315, 0.63, 1.0, 1.6, 2.5, 9.0])
    got = iso2631.comfort_labels(a)
    assert list(got) == [iso2631.comfort_label(float(v)) for v in a]
    assert iso2631.comfort_labels(0.315) == "a little uncomfortable"


@pytest.mark.parametrize("psd, weights, match", [
    ({"roof_z": np.ones(5)}, None, "expected keys among"),
    ({"floor_z": np.ones(5)}, None, "position 'seat'"),
    ({"floor_z": np.ones(5), "seat_z": np.ones(5)}, np.ones(4), "one per frequency"),
    ({"floor_z": -np.ones(5), "seat_z": np.ones(5)}, np.ones(5), r"psd\[.floor_z.\].*non-negative"),
])
def test_bad_input_is_one_clear_error(psd, weights, match):
    with pytest.raises(ridecore.ParameterError, match=match):
        iso2631.iso2631_4(np.linspace(1, 5, 5), psd, weights=weights, f_lo_hz=1.0, f_hi_hz=5.0)


@pytest.mark.slow
def test_ride_run_standard_iso2631_4(tmp_path, capsys):
    assert main(["run", "paper", "--standard", "iso2631-4", "--json", "--no-figures",
                 "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    block = doc["iso2631_4"]
    assert block["weightings"] == {"x": "Wd", "y": "Wd", "z": "Wb"}
    assert block["a_w_m_s2"]["seat"]["y"] == pytest.approx(doc["a_wy"], rel=1e-12)
    assert set(block["comfort"]) == {"floor", "seat"}


def test_ride_run_refuses_an_unknown_standard(tmp_path, capsys):
    assert main(["run", "paper", "--standard", "iso2631-5", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--standard" in err and "iso2631-4" in err
    assert not any(tmp_path.iterdir())
