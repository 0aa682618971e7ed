"""`ride` in-process: main(argv) -> int, JSON keys, one-line errors."""

from __future__ import annotations

import importlib
import json

import pytest

from ridecore.cli import main, subcommand_modules

REQUIRED_KEYS = {
    "a_wz", "a_wy", "a_v", "axis_factors", "comfort", "vsth_peak_hz", "vsth_peak",
    "vbth_peak_hz", "vbth_peak", "dof_counts", "speed_kmh",
}


def test_every_subcommand_module_exists():
    import pathlib
    import tomllib

    from ridecore.cli import OWN_MODULES

    names = subcommand_modules()
    # ridecore's own, then exactly the ones studies and optimise register as entry points
    pyproject = tomllib.loads((pathlib.Path(__file__).parents[1] / "pyproject.toml").read_text())
    registered = set(pyproject["project"]["entry-points"]["ridecore.commands"].values())
    assert {"studies._cli_sensitivity", "studies._cli_sweep", "optimise._cli"} <= registered
    assert {"ridecore.cli._list", "ridecore.cli._frf"} <= set(OWN_MODULES)
    assert names[: len(OWN_MODULES)] == OWN_MODULES and set(names[len(OWN_MODULES):]) == registered
    assert len(set(names)) == len(names)
    for name in names:
        mod = importlib.import_module(name)
        assert mod.NAME and callable(mod.run) and callable(mod.add_arguments)


def test_run_json_has_the_required_keys_and_writes_files(tmp_path, capsys):
    assert main(["run", "paper", "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert REQUIRED_KEYS <= set(data)
    assert data["dof_counts"] == {"track": 4, "vehicle": 40, "human": 10}
    # the standard's comfort basis by default: k = 1 on the seat surface (ISO 2631-1 8.2.3)
    assert data["axis_factors"] == {"x": 1.0, "y": 1.0, "z": 1.0}
    assert data["basis"]["name"] == "iso2631-1-comfort" and data["basis"]["band_limiting"] == "filters"
    (run_dir,) = list(tmp_path.iterdir())
    for name in ("metrics.json", "bands.csv", "psd.csv", "seat_psd.png", "weighted_bands.png",
                 "transmissibility.png"):
        assert (run_dir / name).is_file(), name


def test_runs_never_overwrite(tmp_path, capsys):
    for _ in range(2):
        assert main(["run", "paper", "--json", "--no-figures", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert len(list(tmp_path.iterdir())) == 2


def test_run_table_shows_paper_values(tmp_path, capsys):
    # the paper's column only beside numbers on the paper's basis, one flag away
    assert main(["run", "paper", "--no-figures", "--basis", "paper", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "DoF: 54 = track 4 + vehicle 40 + human 10" in out
    assert "hunting critical speed" in out and "carbody bounce" in out
    assert "1.240" in out and "uncomfortable" in out  # the paper's column
    assert "basis paper" in out


def test_run_leads_with_the_standard_basis_and_no_paper_column(tmp_path, capsys):
    assert main(["run", "paper", "--no-figures", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "basis iso2631-1-comfort" in out and "1.240" not in out
    assert "EN 12299 N_MV (floor, P95 of 5 s)" in out and "--basis paper" in out


@pytest.mark.parametrize(
    "argv, words",
    [
        (["run", "papr"], "did you mean 'paper'"),
        (["run", "paper", "--speed", "-10"], "speed_kmh"),
        (["run", "paper", "--track", "fra9"], "fra"),
        (["run", "paper", "--speed", "400"], "hunting"),
        (["run", "missing.toml"], "missing.toml"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(argv, words, tmp_path, capsys):
    assert main(argv + ["--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ride: error:") and "\n" not in err and "Traceback" not in err
    assert words in err


def test_unknown_subcommand_exits_2(capsys):
    assert main(["fly"]) == 2


def test_help_lists_every_subcommand(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for name in ("run", "psd", "sensitivity", "sweep", "optimise", "compare", "simulate", "list"):
        assert name in out


def test_a_closed_pipe_ends_quietly_and_os_errors_are_one_line(tmp_path):
    """``ride run paper | head -1`` closes stdout early: no 'Broken pipe' traceback,
    exit 141 as Unix tools give; an OSError names the file in one line."""
    import os
    import subprocess
    import sys as _sys

    ride = os.path.join(os.path.dirname(_sys.executable), "ride")
    proc = subprocess.run(f"'{ride}' run paper --out '{tmp_path}' | head -1", shell=True, capture_output=True,
                          text=True, timeout=300, executable="/bin/bash")
    assert proc.stdout.startswith("design paper:")
    assert proc.stderr == ""  # nothing raw, nothing at all
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    r = subprocess.run([ride, "run", "paper", "--out", str(blocker)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and r.stderr.startswith("ride: error:") and len(r.stderr.strip().splitlines()) == 1


def test_ride_run_reports_the_en12299_positions(tmp_path, capsys):
    """Every run says where in the car comfort is worst: the car centre and above
    each bogie centre (EN 12299's measuring positions), in the table and the JSON,
    equal to ridecore.position_metrics; mid-car is smoother than over a bogie on the
    paper coach (the pitch of the body adds to its bounce at the ends)."""
    import json as _json

    import ridecore

    assert main(["run", "paper", "--no-figures", "--json", "--out", str(tmp_path)]) == 0
    doc = _json.loads(capsys.readouterr().out)
    pos = {p["name"]: p for p in doc["positions"]["positions"]}
    assert list(pos) == ["centre", "bogie_1", "bogie_2"]
    ref = ridecore.position_metrics(ridecore.load_design("paper"))
    assert pos["centre"]["a_v"] == pytest.approx(float(ref.a_v[0]), rel=1e-12)
    assert pos["centre"]["a_v"] < pos["bogie_1"]["a_v"] and pos["centre"]["a_v"] < pos["bogie_2"]["a_v"]


def test_run_json_records_the_designs_name_and_hash(tmp_path, capsys):
    """run.json of ride run (and simulate) names the design and its content hash, as the
    README promises, equal to metrics.json's (issue 26: both were null)."""
    from ridecore import design_hash, load_design

    assert main(["run", "paper", "--no-figures", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    (folder,) = tmp_path.iterdir()
    meta = json.loads((folder / "run.json").read_text())
    assert meta["design"] == "paper" and meta["design_hash"] == design_hash(load_design("paper"))
