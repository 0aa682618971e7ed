"""``ride compare``: the compare-designs table (ridecore._compare, ridecore.cli._compare)."""

from __future__ import annotations

import csv
import io
import json
import math
import warnings

import numpy as np
import pytest

from ridecore import (
    WORKING_SPACE_STAGES,
    CompareTable,
    ParameterError,
    WorkingSpaceWarning,
    compare_designs,
    evaluate,
    load_design,
    modes,
)
from ridecore._compare import COLUMNS
from ridecore.cli import main

#: the compare rows come from the batched kernel with one BLAS thread, the reference
#: calls below from one-design evaluate with the default pool: summation order
#: differs, so values agree to round-off (batched vs single measured 8e-13, see
#: tests/test_regression.py), not bits; far below any physics change (> 1e-5)
REL_ROUNDOFF = 1e-9


@pytest.fixture(scope="module")
def soft():
    # shipped demo variant: paper with k_56_z 30 % lower (base = "paper"), on the paper
    # fixture's basis (compare evaluates each design with its own settings)
    return load_design("paper-soft-primary").with_settings(basis="paper")


@pytest.fixture(scope="module")
def table(paper, soft):
    """paper, paper again, softer primary (one engine chunk: evaluated in process)."""
    return compare_designs([paper, paper, soft], n_jobs=2)


def _numeric_keys(table: CompareTable):
    return [c.key for c in table.columns() if not c.text]


def test_paper_against_itself_shows_zero_change(table):
    ref, again = table.rows[0], table.rows[1]
    assert again.ok and ref.ok
    assert set(again.change_pct) == set(_numeric_keys(table))
    for key in _numeric_keys(table):
        assert again.change_pct[key] == 0.0, key
        assert ref.change_pct[key] == 0.0, key  # the reference against itself


def test_rows_hold_the_metrics_of_evaluate_modes_and_hunting(table, paper, paper_model):
    row = table.rows[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WorkingSpaceWarning)
        m = evaluate(paper)
    for key in ("a_wz", "a_wy", "a_v", "vsth_peak", "vbth_peak_hz", "sperling_z", "n_mv"):
        assert row.value(key) == pytest.approx(m.value(key), rel=REL_ROUNDOFF), key
    assert row.comfort == m.comfort
    for stage, frac in m.working_space.items():
        key = f"working_space_{WORKING_SPACE_STAGES[stage].name}_pct"
        assert row.value(key) == pytest.approx(100 * frac, rel=REL_ROUNDOFF), key
    bounce = min(md.f_hz for md in modes(paper_model) if md.dof == "carbody.z")
    assert row.bounce_hz == pytest.approx(bounce, rel=REL_ROUNDOFF)
    # hunting: the paper coach is stable at its own speed, so its critical speed lies above it
    assert row.hunting_speed_kmh is not None and row.hunting_speed_kmh > table.speed_kmh


def test_softer_primary_changes_in_the_expected_direction(table, soft):
    row = table.rows[2]
    assert row.design == soft.name and row.ok
    ch = row.change_pct
    # Rayleigh: lowering a stiffness cannot raise an undamped natural frequency, and
    # the carbody bounce/pitch modes deflect the primary springs in series with the
    # bolster springs, so they must drop (light damping keeps |lam| close to omega_n)
    assert ch["bounce_hz"] < 0
    assert ch["pitch_hz"] < 0
    # a softer spring deflects more under the same rail input: more working space used
    assert ch["working_space_primary_pct"] > 0
    # verified numerically with the model (-13.5 % at 100 km/h on the paper track):
    # the softer primary isolates the carbody better above the bogie bounce
    # resonance, where Wk weights the seat acceleration most (4-8 Hz)
    assert ch["a_wz"] < 0
    # verified numerically: the head/seat ratio is set by the passenger model, the
    # suspension only scales the seat input, so the VSTH peak stays on the same grid
    # frequency (the change is ~1e-10 %, round-off)
    assert abs(ch["vsth_peak_hz"]) < 1e-6


def test_best_value_is_marked_once_per_ranked_column(table):
    # softer primary has the lowest a_wz, the paper rows the lowest primary working space
    assert table.best_rows("a_wz") == {2}
    assert table.best_rows("working_space_primary_pct") == {0, 1}
    # frequencies have no better direction; equal values everywhere mark nothing
    assert table.best_rows("bounce_hz") == set()
    assert table.best_rows("vsth_peak_hz") == set()
    text = table.to_text()
    # designs are columns, metrics rows: the a_wz line ends with the soft primary's value
    a_wz_line = next(line for line in text.splitlines() if line.startswith("a_wz "))
    assert a_wz_line.endswith(f"{table.rows[2].a_wz:.4f}*")
    assert "change % against paper" in text


def test_csv_parses_back(table):
    rows = list(csv.DictReader(io.StringIO(table.to_csv())))
    assert [r["design"] for r in rows] == ["paper", "paper", "paper-soft-primary"]
    for parsed, row in zip(rows, table.rows):
        for key in ("a_wz", "a_v", "bounce_hz", "hunting_speed_kmh"):
            assert float(parsed[key]) == row.value(key)  # repr() round-trips floats exactly
        assert parsed["comfort"] == row.comfort
        assert float(parsed["a_wz_change_pct"]) == row.change_pct["a_wz"]
        assert parsed["error"] == ""


def test_json_parses_back(table):
    data = json.loads(table.to_json())
    assert [r["design"] for r in data["rows"]] == ["paper", "paper", "paper-soft-primary"]
    first = data["rows"][0]
    for key in ("a_wz", "a_wy", "a_v", "comfort") + tuple(c.key for c in COLUMNS):
        assert key in first
    assert first["a_v"] == table.rows[0].a_v
    assert data["axis_factors"] == dict(table.axis_factors)
    assert data["rows"][1]["change_pct"]["a_v"] == 0.0


def test_markdown_is_a_table_with_one_row_per_design(table):
    lines = [line for line in table.to_markdown().splitlines() if line.startswith("|")]
    head, rule, *body = lines
    n = head.count(" | ")
    assert len(body) == 3 and all(line.count(" | ") == n for line in body)
    assert set(rule.replace("|", "").replace(":", "").replace("-", "")) == set()
    assert "**" in body[2]  # the softer primary holds best values


def test_cli_json_paper_against_itself(tmp_path, capsys):
    rc = main(["compare", "paper", "paper", "--format", "json", "--out", str(tmp_path),
               "--jobs", "1"])
    out = capsys.readouterr().out
    assert rc == 0
    data = json.loads(out)  # stdout holds the JSON only
    assert [r["design"] for r in data["rows"]] == ["paper", "paper"]
    assert all(v == 0.0 for v in data["rows"][1]["change_pct"].values())
    run_dir = tmp_path / next(p.name for p in tmp_path.iterdir())
    assert str(run_dir) == data["output_dir"]
    for name in ("compare.csv", "compare.md", "compare.json", "compare.png"):
        assert (run_dir / name).stat().st_size > 0, name
    with (run_dir / "compare.csv").open(newline="") as fh:
        assert len(list(csv.DictReader(fh))) == 2


def test_cli_csv_with_a_v_per_speed(tmp_path, capsys):
    rc = main(["compare", "paper", "--speeds", "80,100", "--format", "csv",
               "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    (row,) = list(csv.DictReader(io.StringIO(out)))
    # the main columns are at the design's 100 km/h: the same evaluation
    assert float(row["a_v_100kmh"]) == float(row["a_v"])
    # a_v grows with speed on the paper track (the temporal track PSD scales with V)
    assert float(row["a_v_80kmh"]) < float(row["a_v_100kmh"])


@pytest.mark.parametrize(
    "argv, words",
    [
        (["compare", "paper", "no-such-design"], "unknown design 'no-such-design'"),
        (["compare", "paper", "papr"], "did you mean 'paper'"),
        (["compare", "paper", "--speeds", "60,fast"], "--speeds"),
        (["compare", "paper", "--speed", "-10"], "--speed"),
        (["compare", "paper", "--track", "nowhere"], "track spectrum"),
    ],
)
def test_cli_bad_input_is_one_line_error(argv, words, tmp_path, capsys):
    rc = main(argv + ["--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ride: error:"), err
    assert words in lines[0]
    assert not any(tmp_path.iterdir())  # nothing evaluated, no run folder


def test_unstable_row_says_why_and_does_not_stop_the_table(tmp_path, capsys):
    # soft longitudinal axle guidance (5 % of paper) lowers the linear hunting
    # speed to ~90 km/h (checked with hunting_speed); the paper coach is stable to ~290
    loose = tmp_path / "loose.toml"
    loose.write_text(
        'name = "loose-guidance"\ndescription = "test"\nbase = "paper"\n[parameters]\n'
        'k_56_x = { value = 5.0e5, unit = "N/m", source = "assumption: test variant" }\n'
    )
    out_dir = tmp_path / "out"
    rc = main(["compare", "paper", str(loose), "--speed", "120", "--format", "json",
               "--out", str(out_dir)])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    paper_row, loose_row = data["rows"]
    assert paper_row["error"] is None and paper_row["a_v"] > 0
    assert loose_row["failure_kind"] == "unstable"
    assert loose_row["error"].startswith("unstable: ") and "hunting" in loose_row["error"]
    assert loose_row["a_v"] is None
    # what can still be computed stays in the row and explains the failure
    assert loose_row["hunting_speed_kmh"] < 120 < paper_row["hunting_speed_kmh"]
    assert loose_row["bounce_hz"] > 0
    md = next(out_dir.iterdir()) / "compare.md"
    assert "unstable: unstable system at 120" in md.read_text()


def test_library_checks_its_inputs(paper):
    with pytest.raises(ParameterError, match="at least one design"):
        compare_designs([])
    with pytest.raises(ParameterError, match="speeds_kmh"):
        compare_designs([paper], speeds_kmh=[0.0])


def test_shipped_soft_primary_differs_from_paper_only_in_k_56_z(paper, soft):
    assert soft.base == "paper"
    assert math.isclose(soft["k_56_z"], 0.7 * paper["k_56_z"], rel_tol=1e-12)  # -30 %, to round-off
    # the stop moves with the larger static deflection (free-length clearance reading)
    changed = {"k_56_z", "d_56_z"}
    others = {k: v for k, v in soft.values().items() if k not in changed}
    assert others == {k: v for k, v in paper.values().items() if k not in changed}
    assert soft.parameters["k_56_z"].source.startswith("assumption: demo variant")


# -- at a position (issue 14) ---------------------------------------------------------

#: compare's rows come from the batched engine, position_metrics evaluates one
#: design: round-off of the stacked eigen-decomposition (measured 1.6e-12 relative,
#: tests/test_positions_engine.py), far below any physics change
REL_POSITION = 1e-10


def test_compare_at_bogie_1_holds_the_position_metrics_there(tmp_path, paper, soft, capsys):
    """ride compare --position bogie_1: the seat and floor columns are those of
    position_metrics at bogie_1 of each design, in the table, the CSV and the JSON;
    the reference seat's own columns (VSTH) stay."""
    from ridecore._positions import position_metrics

    rc = main(["compare", "paper", "paper-soft-primary", "--position", "bogie_1", "--speeds", "80,100",
               "--format", "json", "--out", str(tmp_path), "--no-figures"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["position"] == "bogie_1"
    shipped = (load_design("paper"), load_design("paper-soft-primary"))  # as the command loads them
    own = compare_designs(list(shipped), hunting=False)
    for k, d in enumerate(shipped):
        row, at = doc["rows"][k], position_metrics(d)["bogie_1"]
        for key in ("a_wz", "a_wy", "a_v", "sperling_z", "sperling_y", "n_mv"):
            assert row[key] == pytest.approx(at[key], rel=REL_POSITION), key
        assert row["comfort"] == at["comfort"]
        assert row["a_v_80kmh"] == pytest.approx(position_metrics(d, speed_kmh=80)["bogie_1"]["a_v"],
                                                 rel=REL_POSITION)
        assert row["vsth_peak"] == pytest.approx(own.rows[k].vsth_peak, rel=REL_POSITION)
    assert "worst_x_m" not in doc["rows"][0]
    desc = {c["key"]: c["description"] for c in doc["columns"]}
    assert "leading bogie" in desc["a_v"]
    with open(next(tmp_path.glob("compare-*/compare.csv")), newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[1]["a_v"]) == pytest.approx(doc["rows"][1]["a_v"], rel=1e-15)  # repr: exact


def test_compare_by_the_worst_position_names_where_per_design(paper, soft):
    """--position worst: every metric's largest value along the car, never below a
    named position, and where each design's a_v is worst (a place: no change %)."""
    from ridecore._positions import position_metrics, worst_positions

    t = compare_designs([paper, soft], hunting=False, position="worst")
    assert t.position == "worst"
    for row, d in zip(t.rows, (paper, soft)):
        pos = worst_positions(d)
        pm = position_metrics(d, pos)
        assert row.a_v == pytest.approx(pm.a_v.max(), rel=REL_POSITION)
        assert row.n_mv == pytest.approx(pm.n_mv.max(), rel=REL_POSITION)
        assert row.worst_x_m == pos[int(pm.a_v.argmax())].x_m
        assert row.a_v >= max(position_metrics(d).a_v)
    assert "worst_x_m" not in t.rows[1].change_pct
    text = t.to_text()
    assert "worst position along the car" in " ".join(text.split()) and "x worst" in text  # words wrapped
    assert max(len(line) for line in text.splitlines()) <= 100
    assert "x worst" in t.to_markdown()


def test_compare_refuses_an_unknown_position_in_one_line(capsys):
    rc = main(["compare", "paper", "--position", "bogie_3", "--no-figures"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "--position: expected one of 'centre', 'bogie_1', 'bogie_2', 'worst', got 'bogie_3'" in err
    assert err.count("\n") == 1


def test_the_chart_shows_each_change_as_a_bar_centred_on_zero(table):
    """compare.png (issue 26): one horizontal bar per metric and design against the
    reference, its length the change in % (the table's change_pct), centred on zero; the
    reference itself draws none; the pitch, roll, secondary travel and VBTH are there."""
    from ridecore._compare import CHART_KEYS, bar_chart

    fig = bar_chart(table, None)
    ax = fig.axes[0]
    labels = [t.get_text() for t in ax.get_yticklabels()]
    assert {"pitch", "roll", "VBTH", "ws secondary"} <= set(labels)
    bars = [p for p in ax.patches]
    assert len(bars) == 2 * len(CHART_KEYS)  # two designs beside the reference
    soft = bars[len(CHART_KEYS):]  # the second container: the softer primary, in key order
    for key, bar in zip(CHART_KEYS, soft):
        want = table.rows[2].change_pct.get(key)
        if want is None:
            assert not np.isfinite(bar.get_width())
        else:
            assert bar.get_width() == pytest.approx(want, rel=1e-9, abs=1e-12), key
            assert bar.get_x() == 0.0  # every bar starts at zero: a diverging chart
    assert "(%)" in ax.get_xlabel() and "basis" in ax.get_title()
