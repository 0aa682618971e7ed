"""Report-ready output (issue 17) of the studies and optimise commands: `ride sensitivity`,
`ride sweep`, `ride optimise` and `ride pareto` take --figure-format, --dpi and
--axis-factors (checked in one line before any run folder exists), write their figures
in the format asked, apply the axis-factor set to a_v and state it in the JSON and the
table, and label their tables with ridecore's parameter and output titles within 100
columns.  Every command runs in-process through `ride`'s own main."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

import ridecore
from ridecore import iso2631, output_title, parameter_title
from ridecore.cli import _build_parser, main

#: the file signature of each format (what a viewer checks first)
MAGIC = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}
#: the paper design's own set, and another one that changes a_v (k_y 1.4 -> 1)
DEFAULT_SET = ridecore.load_design("paper").settings.axis_factors
OTHER_SET = "paper"  # not the default basis's set (iso-comfort-seat)
#: the width the tables keep to (issue 17: a 100-column terminal)
WIDTH = 100

SMALL_STUDY = """
name = "flags"
design = "paper"
outputs = ["a_v", "a_wz", "a_wy"]
seed = 7
[method]
name = "sobol"
n = 8
[parameters]
k_23_z = { pct = 20 }
c_23_y = { bounds = [800.0, 1300.0], dist = "logunif" }
"""

SWEEP = ["sweep", "c_23_z", "--from", "500", "--to", "2000", "--steps", "2", "--jobs", "1"]
OPTIMISE = ["optimise", "seat", "--method", "surrogate", "--budget", "12", "--jobs", "1", "--seed", "2"]
PARETO = ["pareto", "suspension", "--objectives", "a_v,primary_z", "--budget", "24", "--jobs", "1"]


@pytest.fixture()
def study(tmp_path) -> str:
    p = tmp_path / "flags.toml"
    p.write_text(SMALL_STUDY)
    return str(p)


def _sensitivity(study: str) -> list[str]:
    return ["sensitivity", study, "--jobs", "1", "--backend", "sequential"]


def _a_v(a_wy: float, a_wz: float, factor_set: str) -> float:
    return iso2631.vibration_total_value({"y": a_wy, "z": a_wz}, factor_set)


def _only(parent: Path) -> Path:
    (folder,) = [p for p in parent.iterdir() if p.is_dir()]
    return folder


def _figures(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.rglob("*") if p.suffix in (".png", ".svg", ".pdf")}


def _table_lines(text: str, tmp_path: Path) -> list[str]:
    # the lines naming the run folder carry the (test machine's) path, not a table
    return [ln for ln in text.splitlines() if str(tmp_path) not in ln]


COMMANDS = ("sensitivity", "sweep", "optimise", "pareto")


def test_every_flag_on_every_command():
    sub = next(a for a in _build_parser()._actions if a.dest == "command")
    for name in COMMANDS:
        opts = {o for a in sub.choices[name]._actions for o in a.option_strings}
        assert {"--json", "--no-figures", "--figure-format", "--dpi", "--axis-factors"} <= opts, name


@pytest.mark.parametrize("command", COMMANDS)
@pytest.mark.parametrize(("flags", "words"), [
    (["--dpi", "20"], "--dpi: expected an integer from 50 to 1200"),
    (["--dpi", "5000", "--no-figures"], "--dpi"),  # checked even when no figure is drawn
    (["--figure-format", "jpeg"], "--figure-format"),
    (["--axis-factors", "isoo"], "--axis-factors"),
])
def test_bad_output_options_are_one_line_before_any_folder(command, flags, words, study, tmp_path, capsys):
    argv = {"sensitivity": _sensitivity(study), "sweep": SWEEP, "optimise": OPTIMISE, "pareto": PARETO}[command]
    out = tmp_path / "runs"
    assert main(argv + flags + ["--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ride: error:") and words in err and "\n" not in err
    assert not out.exists() or list(out.iterdir()) == []  # refused before a run folder exists


def test_sensitivity_svg_figures_axis_factors_and_labels(study, tmp_path, capsys):
    assert main(_sensitivity(study) + ["--figure-format", "svg", "--dpi", "60", "--axis-factors", OTHER_SET,
                                      "--out", str(tmp_path / "a")]) == 0
    text = capsys.readouterr().out
    folder = _only(tmp_path / "a")
    figs = _figures(folder)
    assert set(figs) == {"indices.svg", "convergence.svg"}
    assert all(b.startswith(MAGIC["svg"]) for b in figs.values())
    # every evaluated row's a_v with the set asked (1e-12: round-off of a sum of two squares)
    with (folder / "results.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert rows
    for r in rows:
        a_wy, a_wz, a_v = (float(r[k]) for k in ("a_wy", "a_wz", "a_v"))
        assert a_v == pytest.approx(_a_v(a_wy, a_wz, OTHER_SET), rel=1e-12)
        assert abs(a_v - _a_v(a_wy, a_wz, DEFAULT_SET)) > 1e-3 * a_v  # the set changed it
    doc = json.loads((folder / "indices.json").read_text())
    assert doc["axis_factor_set"] == OTHER_SET
    assert doc["labels"]["parameters"]["k_23_z"] == parameter_title("k_23_z")
    assert doc["labels"]["outputs"]["a_wz"] == output_title("a_wz")
    # the table: the titles, the set, within 100 columns
    for name in ("k_23_z", "c_23_y"):
        assert parameter_title(name) in text
    assert output_title("a_wy") in text
    assert f"axis factors {OTHER_SET}" in text
    # the tables, from the parameter list on (the study's one-line heading above them is
    # the line docs/TUTORIAL.md shows)
    tables = text[text.index("parameters:"):]
    assert max(len(ln) for ln in _table_lines(tables, tmp_path)) <= WIDTH
    # the indices CSV carries the full labels
    with (folder / "indices.csv").open() as fh:
        first = next(csv.DictReader(fh))
    assert first["parameter_label"] == parameter_title(first["parameter"])
    assert first["output_label"] == output_title(first["output"])
    # --json: strict, with the set and the labels
    assert main(_sensitivity(study) + ["--json", "--no-figures", "--out", str(tmp_path / "b")]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=_no_constant)
    assert doc["axis_factor_set"] == DEFAULT_SET and "labels" in doc
    assert _figures(_only(tmp_path / "b")) == {}


def _no_constant(name):
    raise AssertionError(f"non-strict JSON constant {name}")


def test_sweep_png_dpi_pdf_axis_factors_and_labels(tmp_path, capsys):
    from matplotlib.image import imread

    assert main(SWEEP + ["--output", "a_v", "--dpi", "50", "--out", str(tmp_path / "png")]) == 0
    capsys.readouterr()
    png = _only(tmp_path / "png") / "sweep.png"
    # pixels = inches x dpi: one output panel is 6.5 x (2.2 + 0.6) in, at 50 dpi 325 x 140
    assert imread(png).shape[:2] == (140, 325)

    assert main(SWEEP + ["--figure-format", "pdf", "--axis-factors", OTHER_SET, "--json",
                         "--out", str(tmp_path / "pdf")]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=_no_constant)
    folder = _only(tmp_path / "pdf")
    assert set(_figures(folder)) == {"sweep.pdf"}
    assert (folder / "sweep.pdf").read_bytes().startswith(MAGIC["pdf"])
    assert doc["axis_factor_set"] == OTHER_SET
    for r in doc["rows"]:
        o = r["outputs"]
        # 1e-12: round-off of a sum of two squares
        assert o["a_v"] == pytest.approx(_a_v(o["a_wy"], o["a_wz"], OTHER_SET), rel=1e-12)
        assert abs(o["a_v"] - _a_v(o["a_wy"], o["a_wz"], DEFAULT_SET)) > 1e-3 * o["a_v"]
    assert doc["labels"]["parameter"] == parameter_title("c_23_z")

    assert main(SWEEP + ["--no-figures", "--output", "a_v", "a_wz", "a_wy", "n_mv", "sperling_z",
                         "sperling_y", "vsth_peak", "--out", str(tmp_path / "table")]) == 0
    text = capsys.readouterr().out
    assert parameter_title("c_23_z") in text and output_title("sperling_y") in text
    assert f"axis factors {DEFAULT_SET}" in text
    assert max(len(ln) for ln in _table_lines(text, tmp_path)) <= WIDTH  # 7 outputs: two blocks
    assert _figures(_only(tmp_path / "table")) == {}


def test_optimise_svg_axis_factors_and_labels(tmp_path, capsys):
    assert main(OPTIMISE + ["--figure-format", "svg", "--dpi", "72", "--axis-factors", OTHER_SET, "--json",
                            "--out", str(tmp_path / "j")]) == 0
    doc = json.loads(capsys.readouterr().out, parse_constant=_no_constant)
    folder = _only(tmp_path / "j")
    assert set(_figures(folder)) == {"convergence.svg"}
    assert (folder / "convergence.svg").read_bytes().startswith(MAGIC["svg"])
    assert doc["axis_factor_set"] == OTHER_SET
    assert doc["axis_factors"] == dict(iso2631.AXIS_FACTORS[OTHER_SET])
    for which in ("baseline", "optimum"):
        m = doc[which]
        # 1e-12: round-off of a sum of two squares
        assert m["a_v"] == pytest.approx(_a_v(m["a_wy"], m["a_wz"], OTHER_SET), rel=1e-12)
    # the optimised design keeps the set: `ride run` of it reports the same a_v basis
    assert ridecore.load_design(folder).settings.axis_factors == OTHER_SET
    assert doc["labels"]["variables"]["k_23_z"] == parameter_title("k_23_z")

    assert main(OPTIMISE + ["--no-figures", "--out", str(tmp_path / "t")]) == 0
    text = capsys.readouterr().out
    for name in doc["optimum"]["variables"]:
        assert parameter_title(name) in text
    assert output_title("a_wz") in text and "static deflections of seat cushion" in text
    assert f"axis factors {DEFAULT_SET}" in text
    assert max(len(ln) for ln in _table_lines(text, tmp_path)) <= WIDTH
    assert _figures(_only(tmp_path / "t")) == {}


def test_pareto_pdf_and_axis_factors(tmp_path, capsys):
    from threadpoolctl import threadpool_limits

    assert main(PARETO + ["--figure-format", "pdf", "--dpi", "60", "--axis-factors", OTHER_SET,
                          "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert f"axis factors {OTHER_SET}" in text
    folder = _only(tmp_path)
    assert set(_figures(folder)) == {"front.pdf"}
    assert (folder / "front.pdf").read_bytes().startswith(MAGIC["pdf"])
    doc = json.loads((folder / "front.json").read_text(), parse_constant=_no_constant)
    assert doc["axis_factor_set"] == OTHER_SET
    point, path = doc["front"][0], doc["design_files"][0]
    d = ridecore.load_design(path)
    assert d.settings.axis_factors == OTHER_SET
    with threadpool_limits(1):
        m = ridecore.evaluate(d)
    # the batched kernel and a single evaluation agree to round-off (stacked solves)
    assert point["objectives"]["a_v"] == pytest.approx(m.a_v, rel=1e-9)
    assert m.a_v == pytest.approx(_a_v(m.a_wy, m.a_wz, OTHER_SET), rel=1e-12)
