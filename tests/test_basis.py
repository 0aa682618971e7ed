"""Evaluation bases (ridecore._basis, issue 23): each basis's constants against the
standards' values, the default, the variants, what a file without a basis gets, and
compare's own-settings rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

import ridecore
from ridecore import iso2631
from ridecore._evaluate import grid_key, quadrature


def test_each_basis_holds_the_standards_constants():
    """ISO 2631-1:1997 8.2.2 (comfort: 0.5-80 Hz), 8.2.3 (k = 1 at the seat surface),
    7.2.3 (health: k_x = k_y = 1.4, k_z = 1), Table 1 (Wk vertical, Wd horizontal at the
    seat), Annex A (the band-limiting filters); the paper's eq. (19) and 1-80 Hz."""
    b = ridecore.BASES
    assert ridecore.DEFAULT_BASIS == "iso2631-1-comfort"
    c, h, p = b["iso2631-1-comfort"], b["iso2631-1-health"], b["paper"]
    assert (c.f_min_hz, c.f_max_hz, c.band_limiting) == (0.5, 80.0, "filters")
    assert dict(c.factors()) == {"x": 1.0, "y": 1.0, "z": 1.0}
    assert (h.f_min_hz, h.f_max_hz, h.band_limiting) == (0.5, 80.0, "filters")
    assert dict(h.factors()) == {"x": 1.4, "y": 1.4, "z": 1.0}
    assert (p.f_min_hz, p.f_max_hz, p.band_limiting) == (1.0, 80.0, "band-edges")
    assert dict(p.factors()) == {"y": 1.4, "z": 1.0}
    assert all((x.weighting_z, x.weighting_y) == ("Wk", "Wd") for x in b.values())
    assert (c.nmv_method, p.nmv_method) == ("percentile", "rms")


def test_the_band_edges_and_the_filters_on_the_grid():
    """The band of 0.5-80 Hz runs from the lower edge of the 0.5 Hz band, 0.5/2^(1/6) =
    0.4454 Hz (base-10 edges: 0.4467), to the upper edge of the 80 Hz band (89.1 Hz);
    a filters basis integrates the whole grid from 0.04 Hz, a decade below the 0.4 Hz
    corner of the second-order high-pass, whose |H|^2 is (f/f1)^4 / (1 + (f/f1)^4) for a
    Butterworth: 1e-4 there, to 1e-6."""
    key = grid_key(ridecore.load_design("paper").settings, 300)
    Q = quadrature(key)
    assert Q.band_limiting == "filters" and Q.f[0] == pytest.approx(0.04, rel=1e-12)
    assert Q.bands.lower_hz[0] == pytest.approx(0.4467, rel=1e-3)
    assert Q.bands.upper_hz[-1] == pytest.approx(89.13, rel=1e-3)
    # comfort weights over the whole grid, the band weights only from the band's edge
    assert np.all(Q.comfort > 0) and np.all(Q.band[: Q.n_low] == 0)
    # the weightings' own band limiting at the grid's lowest frequency
    x = (Q.f[0] / 0.4) ** 4
    assert Q.w2["Wd"][0] == pytest.approx(x / (1 + x), rel=1e-3)  # Wd's transition is flat there
    paper = quadrature(grid_key(ridecore.load_design("paper").with_settings(basis="paper").settings, 300))
    assert paper.band_limiting == "band-edges" and paper.f[0] == pytest.approx(0.1, rel=1e-12)
    np.testing.assert_array_equal(paper.comfort, paper.band)


def test_the_default_is_the_standards_and_the_paper_is_one_setting_away():
    d = ridecore.load_design("paper")
    s, p = ridecore.evaluate(d), ridecore.evaluate(d.with_settings(basis="paper"))
    assert (s.basis_name, p.basis_name) == ("iso2631-1-comfort", "paper")
    # k = 1 against 1.4 and the sway's band: a_v 0.315 against 0.338, a_wy 0.277 against 0.216
    assert s.a_v == pytest.approx(math.hypot(s.a_wy, s.a_wz), rel=1e-14)
    assert p.a_v == pytest.approx(math.hypot(1.4 * p.a_wy, p.a_wz), rel=1e-14)
    assert s.a_wy > 1.2 * p.a_wy  # the sway at 0.56 Hz is inside the standard's band


def test_a_changed_band_or_factor_set_is_a_variant_named_after_it():
    d = ridecore.load_design("paper")
    v = d.with_settings(f_min_hz=1.0).settings.evaluation_basis
    assert v.name == "iso2631-1-comfort+f_min_hz=1" and v.band_limiting == "filters"
    w = d.with_settings(axis_factors="iso-health").settings.evaluation_basis
    assert w.name == "iso2631-1-comfort+axis_factors=iso-health"
    # a basis given brings its own band and factors
    assert d.with_settings(basis="paper").settings.evaluation_basis.name == "paper"
    with pytest.raises(ridecore.ParameterError, match="basis"):
        d.with_settings(basis="iso2631")


def _write(tmp_path, evaluation: str):
    p = tmp_path / "d.toml"
    p.write_text('name = "d"\nbase = "paper"\n\n[evaluation]\n' + evaluation)
    return ridecore.load_design(p)


def test_a_file_without_a_basis_keeps_what_it_was_written_for(tmp_path):
    """A file that states f_min_hz, f_max_hz or axis_factors and no basis was written
    before bases existed: its band is integrated between band edges as then (the paper's
    basis, a variant where its values differ), and its source says so; a file stating
    none of them gets the standard's basis.  A base's basis-derived values are re-derived
    when a file names another basis."""
    text = ridecore.load_design("paper").with_settings(basis="paper").to_toml()  # complete, as before
    lines = [ln for ln in text.splitlines() if not ln.startswith("basis = ")]
    path = tmp_path / "old.toml"
    path.write_text("\n".join(lines) + "\n")
    old = ridecore.load_design(path)
    assert old.settings.evaluation_basis.name == "paper"
    assert old.settings.sources["basis"].startswith("inferred")
    # a child of a base that names a basis inherits it: its own f_min_hz makes a variant
    child = _write(tmp_path, 'f_min_hz = { value = 1.0, source = "t" }\n')
    assert child.settings.evaluation_basis.name == "iso2631-1-comfort+f_min_hz=1"
    assert _write(tmp_path, 'speed_kmh = { value = 90.0, source = "t" }\n').settings.basis == "iso2631-1-comfort"
    health = _write(tmp_path, 'basis = { value = "iso2631-1-health", source = "t" }\n')
    assert health.settings.evaluation_basis.name == "iso2631-1-health"
    with pytest.raises(ridecore.ParameterError, match="basis"):
        _write(tmp_path, 'basis = { value = "comfort", source = "t" }\n')


def test_compare_evaluates_each_design_with_its_own_settings():
    """Two designs that differ only in their evaluation settings get each its own numbers
    (not the first design's), and the table's header names the difference."""
    d = ridecore.load_design("paper")
    p = d.with_settings(basis="paper")
    table = ridecore.compare_designs([d, p], n_jobs=1, hunting=False)
    own = [ridecore.evaluate(x) for x in (d, p)]
    for row, m in zip(table.rows, own):
        assert row.a_v == pytest.approx(m.a_v, rel=1e-9) and row.a_wy == pytest.approx(m.a_wy, rel=1e-9)
    assert table.rows[0].a_v != pytest.approx(table.rows[1].a_v, rel=1e-3)
    assert "basis 'paper' (where paper has 'iso2631-1-comfort')" in table.settings_text()
    assert "basis 'paper'" in table.to_text()


def test_every_result_names_its_basis(tmp_path):
    d = ridecore.load_design("paper")
    m = ridecore.evaluate(d)
    assert m.to_dict()["basis"]["name"] == "iso2631-1-comfort"
    pm = ridecore.position_metrics(d)
    assert pm.to_dict()["basis"]["name"] == "iso2631-1-comfort"
    assert iso2631.comfort_label(m.a_v) == m.comfort
