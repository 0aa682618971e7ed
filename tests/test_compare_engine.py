"""``ride compare`` on the one engine: the designs as rows of one RideFunction, the
engine's failure policy, strict JSON and a table that fits a 100-column terminal."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from test_regression import PAPER, PAPER_HUNTING, PAPER_MODES, PAPER_WORKING_SPACE, REL

import ridecore
from ridecore import compare_designs
from ridecore._compare import COLUMNS, TERMINAL_WIDTH
from ridecore.cli import main

#: batched kernel (one BLAS thread) against one-design evaluate: round-off only
#: (batched vs single measured 8e-13 in tests/test_regression.py); physics > 1e-5
REL_ROUNDOFF = 1e-9

#: primary stiffness factors of the 8-design compare: all keep the static deflection
#: (92.4 mm / factor) inside the 112.1 mm to the primary stop (0.83 is the limit)
FACTORS = (0.85, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)


@pytest.fixture(scope="module")
def paper():
    # the regression pins (tests/test_regression.py) are on the paper's basis
    return ridecore.load_design("paper").with_settings(basis="paper")


@pytest.fixture(scope="module")
def eight(paper):
    return [paper.with_overrides({"k_56_z": f * paper["k_56_z"]}, name=f"primary-stiffness-x{f:g}")
            for f in FACTORS]


@pytest.fixture(scope="module")
def eight_table(eight):
    return compare_designs(eight)


def _strict(text: str):
    """json.loads that refuses NaN and Infinity (Python's json accepts them)."""
    def bad(name):
        raise ValueError(f"non-strict JSON constant {name}")
    return json.loads(text, parse_constant=bad)


def test_paper_compare_gives_the_regression_values(paper):
    (row,) = compare_designs([paper]).rows
    assert row.ok
    for key in ("a_wz", "a_wy", "a_v", "vsth_peak_hz", "vsth_peak", "vbth_peak_hz", "vbth_peak",
                "sperling_z", "sperling_y", "n_mv", "longest_exposure_h"):
        assert row.value(key) == pytest.approx(PAPER[key], rel=REL), key
    for stage, frac in PAPER_WORKING_SPACE.items():
        key = f"working_space_{ridecore.WORKING_SPACE_STAGES[stage].name}_pct"
        assert row.value(key) == pytest.approx(100 * frac, rel=REL), key
    assert row.hunting_speed_kmh == pytest.approx(PAPER_HUNTING[0], rel=REL)
    for key, dof in (("bounce_hz", "carbody.z"), ("pitch_hz", "carbody.pitch"), ("roll_hz", "carbody.roll")):
        assert row.value(key) == pytest.approx(next(f for f, _, d in PAPER_MODES if d == dof), rel=REL), key
    assert row.comfort == ridecore.iso2631.comfort_label(PAPER["a_v"])


def test_eight_designs_are_one_batch_with_the_values_of_each_design_alone(eight, eight_table):
    # the designs differ in k_56_z only: one varied parameter, one row each
    assert eight_table.varied == ("k_56_z",)
    assert [r.design for r in eight_table.rows] == [d.name for d in eight]
    assert all(r.ok for r in eight_table.rows)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ridecore.WorkingSpaceWarning)
        alone = [ridecore.evaluate(d) for d in eight]
    for r, m in zip(eight_table.rows, alone):
        for key in ("a_wz", "a_wy", "a_v", "n_mv"):
            assert r.value(key) == pytest.approx(m.value(key), rel=REL_ROUNDOFF), (r.design, key)
    hunt = ridecore.hunting_speeds(eight[0], {"k_56_z": np.array([d["k_56_z"] for d in eight])}).speed_kmh
    assert [r.hunting_speed_kmh for r in eight_table.rows] == pytest.approx(hunt, rel=REL)
    # Rayleigh: a stiffer primary spring (in series with the bolster) raises the carbody bounce
    bounce = [r.bounce_hz for r in eight_table.rows]
    assert all(np.diff(bounce) > 0)


def test_eight_designs_fit_a_100_column_terminal_and_the_files_keep_full_width(eight_table):
    text = eight_table.to_text()
    widest = max(len(line) for line in text.splitlines())
    assert widest <= TERMINAL_WIDTH == 100
    for r in eight_table.rows:  # every design's every value is shown
        assert f"{r.a_wz:.4f}" in text, r.design
    header = eight_table.to_csv().splitlines()[0].split(",")
    assert len(header) > 2 * len(COLUMNS)  # every column and its change, one line per design
    assert len(eight_table.to_csv().splitlines()) == 1 + len(FACTORS)


def test_long_names_still_fit(paper):
    long = [paper.with_overrides({"k_45_z": f * paper["k_45_z"]}, name=f"a-rather-long-design-name-{i}-" * 2)
            for i, f in enumerate((1.0, 1.2, 1.4))]
    table = compare_designs(long, hunting=False)
    assert max(len(line) for line in table.to_text().splitlines()) <= TERMINAL_WIDTH
    assert max(len(line) for line in table.to_text(width=60).splitlines()) <= 60


def test_a_failing_design_is_one_failed_row_with_its_reason(paper):
    # soft axle guidance (5 % of paper) hunts at ~90 km/h (hunting_speed); a 50 mm
    # clearance is below the 92.4 mm static deflection of the primary spring
    loose = paper.with_overrides({"k_56_x": 5.0e5}, name="loose-guidance")
    on_stop = paper.with_overrides({"d_56_z": 0.05}, name="on-the-stop")
    stiffer = paper.with_overrides({"k_45_z": 1.2 * paper["k_45_z"]}, name="stiffer-bolster")
    table = compare_designs([paper, loose, on_stop, stiffer], speed_kmh=120)
    ref, lo, st, ok = table.rows
    assert ref.ok and ok.ok
    assert lo.failure_kind == "unstable" and "120" in lo.error
    assert st.failure_kind == "bump_stop" and "d_56_z" in st.error and "50.0 mm" in st.error
    for r in (lo, st):
        assert math.isnan(r.a_v) and r.comfort is None
        assert r.bounce_hz > 0  # the modes still explain the row
    # the hunting speed of the unstable row says why
    assert lo.hunting_speed_kmh < 120 < ref.hunting_speed_kmh
    # the others are what they would be alone (round-off: batched kernel)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ridecore.WorkingSpaceWarning)
        for r, d in ((ref, paper), (ok, stiffer)):
            assert r.a_v == pytest.approx(ridecore.evaluate(d, speed_kmh=120).a_v, rel=REL_ROUNDOFF)
    data = _strict(table.to_json())
    assert [r["failure_kind"] for r in data["rows"]] == [None, "unstable", "bump_stop", None]
    assert "2 failed" in data["evaluation"]["metrics"]


def test_cli_json_is_strict_and_no_figures_skips_the_chart(tmp_path, capsys):
    # a primary spring 38 % of paper sags 244 mm, past the 112.1 mm to its stop
    on_stop = tmp_path / "on-stop.toml"
    on_stop.write_text(
        'name = "on-stop"\ndescription = "test"\nbase = "paper"\n[parameters]\n'
        'k_56_z = { value = 2.0e5, unit = "N/m", source = "assumption: test variant on its stop" }\n'
    )
    rc = main(["compare", "paper", str(on_stop), "--json", "--no-figures", "--out", str(tmp_path / "o")])
    out = capsys.readouterr().out
    assert rc == 0
    data = _strict(out)  # stdout holds strict JSON only (the NaNs of the failed row are null)
    assert data["rows"][1]["a_v"] is None and data["rows"][1]["failure_kind"] == "bump_stop"
    run_dir = next((tmp_path / "o").iterdir())
    written = {p.name for p in run_dir.iterdir()}
    assert {"compare.csv", "compare.json", "compare.md"} <= written and "compare.png" not in written
    assert _strict((run_dir / "compare.json").read_text())["rows"][1]["error"].startswith("bump_stop: ")


def test_cli_json_and_another_format_is_one_line_error(tmp_path, capsys):
    rc = main(["compare", "paper", "--json", "--format", "md", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith("ride: error: --json")
    assert not any(tmp_path.iterdir())


def test_cli_table_fits_100_columns(tmp_path, capsys):
    rc = main(["compare", "paper", "paper-soft-primary", "--no-figures", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    # the last line names the run folder: a path is printed whole, to be copied
    *table, written = out.splitlines()
    assert written.startswith("written: ")
    assert max(len(line) for line in table) <= 100
    assert "paper-soft-" in out


def test_designs_differing_only_in_a_clearance(paper):
    wider = paper.with_overrides({"d_56_z": 0.12}, name="wider-primary-stop")
    table = compare_designs([paper, wider], hunting=False)
    # the clearance changes the travel to the stop, not the dynamics
    assert table.rows[1].a_v == pytest.approx(table.rows[0].a_v, rel=REL_ROUNDOFF)
    assert table.rows[1].value("working_space_primary_pct") < table.rows[0].value("working_space_primary_pct")
