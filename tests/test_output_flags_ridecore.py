"""Report-ready output (issue 17): --figure-format, --dpi, --axis-factors, --json and
--no-figures on ride's own commands, through the one figure helper; `ride run paper`
opens with one plain explanation of the gap to the paper, notes behind --verbose."""

from __future__ import annotations

import json
import pathlib

import pytest

from ridecore import iso2631, load_design
from ridecore._figures import DPI_RANGE, FIGURE_FORMATS, FigureOptions, new_figure, save_figure
from ridecore.cli import main

TRC = str(pathlib.Path(__file__).resolve().parents[1] / "ridecore/track/data/trc_sample.txt")

#: the file signature of each format (what a viewer checks first)
MAGIC = {"png": b"\x89PNG", "svg": b"<?xml", "pdf": b"%PDF"}


@pytest.mark.parametrize("fmt", FIGURE_FORMATS)
def test_save_figure_writes_the_format_asked(fmt, tmp_path):
    fig = new_figure((2, 2))
    fig.subplots().plot([0, 1], [0, 1])
    path = save_figure(fig, tmp_path / "x.png", FigureOptions(fmt, 60))
    assert path.suffix == f".{fmt}" and path.read_bytes().startswith(MAGIC[fmt])


def test_dpi_sets_the_raster_size(tmp_path):
    from matplotlib.image import imread

    fig = new_figure((2, 1), layout=None)
    small = imread(save_figure(fig, tmp_path / "a.png", FigureOptions("png", 50)))
    large = imread(save_figure(fig, tmp_path / "b.png", FigureOptions("png", 200)))
    # pixels = inches x dpi: 2 x 50 = 100 and 2 x 200 = 400 wide
    assert small.shape[:2] == (50, 100) and large.shape[:2] == (200, 400)


@pytest.mark.parametrize("dpi", [DPI_RANGE[0] - 1, DPI_RANGE[1] + 1, 0, -300])
def test_dpi_outside_the_range_is_refused(dpi):
    with pytest.raises(ValueError, match=f"--dpi: expected an integer from 50 to 1200.*got {dpi}"):
        FigureOptions("png", dpi)


@pytest.mark.parametrize(("argv", "words"), [
    (["run", "paper", "--dpi", "20"], "--dpi"),
    (["run", "paper", "--dpi", "5000", "--no-figures"], "--dpi"),  # checked even when unused
    (["run", "paper", "--figure-format", "jpeg"], "--figure-format"),
    (["run", "paper", "--axis-factors", "isoo"], "--axis-factors"),
    (["compare", "paper", "--figure-format", "gif"], "--figure-format"),
    (["compare", "paper", "--axis-factors", "nope"], "--axis-factors"),
    (["simulate", "paper", "--dpi", "49"], "--dpi"),
    (["simulate", "paper", "--axis-factors", "x"], "--axis-factors"),
    (["psd", TRC, "--dpi", "1201"], "--dpi"),
])
def test_bad_output_options_are_one_line_before_any_folder(argv, words, tmp_path, capsys):
    assert main(argv + ["--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ride: error:") and words in err and "\n" not in err
    assert list(tmp_path.iterdir()) == []  # refused before a run folder exists


def test_every_output_flag_on_every_command_that_writes_figures(capsys):
    from ridecore.cli import _build_parser

    sub = next(a for a in _build_parser()._actions if a.dest == "command")
    for name in ("run", "compare", "simulate", "psd"):
        opts = {o for a in sub.choices[name]._actions for o in a.option_strings}
        assert {"--json", "--no-figures", "--figure-format", "--dpi"} <= opts, name
        if name != "psd":  # psd reports no a_v
            assert "--axis-factors" in opts, name


def test_run_states_the_axis_factor_set_it_used(tmp_path, capsys):
    other = next(k for k in iso2631.AXIS_FACTORS if k != load_design("paper").settings.axis_factors)
    assert main(["run", "paper", "--json", "--no-figures", "--axis-factors", other,
                 "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)  # strict JSON: json.loads would take NaN, so
    assert "NaN" not in json.dumps(doc)        # check none was written either
    assert doc["axis_factor_set"] == other and doc["axis_factors"] == dict(iso2631.AXIS_FACTORS[other])
    # a_v is recomputed with that set: a_v^2 = sum k_i^2 a_wi^2 (1e-12: round-off of a sum of squares)
    k = iso2631.AXIS_FACTORS[other]
    want = (k.get("y", 0.0) ** 2 * doc["a_wy"] ** 2 + k.get("z", 0.0) ** 2 * doc["a_wz"] ** 2) ** 0.5
    assert doc["a_v"] == pytest.approx(want, rel=1e-12)
    assert main(["run", "paper", "--no-figures", "--axis-factors", other, "--out", str(tmp_path)]) == 0
    assert f"a_v ({other}:" in capsys.readouterr().out


def test_run_writes_figures_in_the_format_asked(tmp_path, capsys):
    assert main(["run", "paper", "--figure-format", "svg", "--dpi", "60", "--out", str(tmp_path)]) == 0
    (folder,) = tmp_path.iterdir()
    figs = sorted(p.name for p in folder.iterdir() if p.suffix in (".png", ".svg", ".pdf"))
    assert figs == ["seat_psd.svg", "transmissibility.svg", "weighted_bands.svg"]
    assert main(["run", "paper", "--no-figures", "--out", str(tmp_path)]) == 0
    newest = max(tmp_path.iterdir(), key=lambda p: p.stat().st_mtime_ns)
    assert not [p for p in newest.iterdir() if p.suffix in (".png", ".svg", ".pdf")]


def test_run_paper_opens_with_the_plain_explanation(tmp_path, capsys):
    # the paper's numbers beside ours only on the paper's basis (the one they are formed on)
    assert main(["run", "paper", "--no-figures", "--basis", "paper", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    first = out.split("\n\n", 1)[0]
    assert first.startswith("Why these numbers differ from the paper's")
    assert "0.15" in first and "1.24" in first and "docs/VALIDATION.md" in first
    # the raw coherence-clipping notes are not printed without --verbose ...
    assert "clipped to coherence" not in out
    assert main(["run", "paper", "--no-figures", "--verbose", "--out", str(tmp_path)]) == 0
    assert "note: lateral_cross clipped to coherence" in capsys.readouterr().out
    # ... and always in the JSON, with the explanation
    assert main(["run", "paper", "--no-figures", "--json", "--basis", "paper", "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert any("clipped to coherence" in a for a in doc["adjustments"])
    assert doc["paper_comparison"].startswith("Why these numbers differ")
    # on the standard's basis the paper's numbers (formed otherwise) are not set beside ours
    assert main(["run", "paper", "--no-figures", "--json", "--out", str(tmp_path)]) == 0
    assert "paper_comparison" not in json.loads(capsys.readouterr().out)


def test_other_designs_get_no_paper_explanation(tmp_path, capsys):
    assert main(["run", "paper-soft-primary", "--no-figures", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out.startswith("design paper-soft-primary")


def test_compare_json_and_figure_options(tmp_path, capsys):
    assert main(["compare", "paper", "--json", "--figure-format", "pdf", "--axis-factors",
                 "iso-comfort-seat", "--jobs", "1", "--out", str(tmp_path)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["axis_factor_set"] == "iso-comfort-seat"
    (folder,) = tmp_path.iterdir()
    assert (folder / "compare.pdf").read_bytes().startswith(MAGIC["pdf"])
    # the table's columns carry the outputs' labels (ridecore._evaluate._results)
    cols = {c["key"]: c for c in doc["columns"]}
    assert cols["a_wz"]["description"].startswith("Wk-weighted") and cols["a_wz"]["unit"]
    assert "Columns:" in (folder / "compare.md").read_text()


def test_psd_figure_options(tmp_path, capsys):
    assert main(["psd", TRC, "--figure-format", "svg", "--dpi", "50",
                 "--out", str(tmp_path)]) == 0
    (folder,) = tmp_path.iterdir()
    assert (folder / "psd_fit.svg").read_bytes().startswith(MAGIC["svg"])
