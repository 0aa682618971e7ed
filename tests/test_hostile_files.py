"""Hostile files (issue 18, classes 3, 5 and 10): design, study and problem files
are read strictly (unknown keys, wrong types, bools and numeric strings are one
line naming the file, the table, the key and the closest key), only regular files
of sane size are read, TOML the parser cannot hold is one line, and a shipped name
is looked up only among the shipped files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import ridecore
from optimise import load_problem
from ridecore import ParameterError, load_design
from ridecore._design import DESIGN_DIR, MAX_TOML_BYTES
from studies import load_study


def _design(tmp_path: Path, body: str, section: str = "[parameters]") -> Path:
    p = tmp_path / "hostile.toml"
    p.write_text(f'name = "hostile"\nbase = "paper"\n\n{section}\n{body}\n')
    return p


# ---------------------------------------------------------------------------
# class 3: strict schema of a design file
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "pattern"),
    [
        # the typo of "unit": refused, not read as N/m (it would be 1000x too soft)
        ('k_23_z = { value = 25.5, units = "kN/m", source = "x" }',
         r"hostile.toml: \[parameters\] k_23_z: unknown key 'units'; did you mean 'unit'"),
        ('k_23_z = { value = 25.5e3, unit = "N/m", sorce = "x", source = "x" }',
         r"\[parameters\] k_23_z: unknown key 'sorce'; did you mean 'source'"),
        # a bool is not a number (it would become a 1 kg carbody)
        ('m_3 = { value = true, unit = "kg", source = "x" }',
         r"m_3: expected a number in kg, got True \(a boolean\)"),
        # numeric strings are refused, not parsed
        ('m_3 = { value = "33740", unit = "kg", source = "x" }',
         r"m_3: expected a number in kg, got '33740' \(a string\)"),
        ('m_3 = { value = [1.0], unit = "kg", source = "x" }', r"m_3: expected a number in kg, got \[1.0\]"),
        # units: only the SI unit of the parameter's kind, the allowed list in the message
        ('k_23_z = { value = 25.5, unit = "kN/m", source = "x" }',
         r"k_23_z: expected SI unit 'N/m', got 'kN/m' \(units allowed: 'N/m'"),
        ('k_23_z = { value = 25.5e3, unit = 1, source = "x" }', r"k_23_z: unit: expected a string, got 1"),
        ('k_23_z = { value = 25.5e3, unit = "N/m", source = 3 }', r"k_23_z: source: expected a string"),
        # an integer past the float range (TOML holds it exactly): one line
        (f'm_3 = {{ value = 1{"0" * 400}, unit = "kg", source = "x" }}',
         r"m_3: expected a finite value in kg, got an integer of 401 digits"),
        ('m_3 = { value = inf, unit = "kg", source = "x" }', r"m_3: expected a finite value in kg, got inf"),
    ],
)
def test_design_parameter_entries_are_strict(tmp_path, body, pattern):
    with pytest.raises(ParameterError, match=pattern):
        load_design(_design(tmp_path, body))


@pytest.mark.parametrize(
    ("body", "pattern"),
    [
        ('speed_kmh = { value = "100", source = "x" }', r"speed_kmh: expected a number in km/h, got '100'"),
        ('speed_kmh = { value = true, source = "x" }', r"speed_kmh: expected a number in km/h, got True"),
        ('speed_kmh = { value = 100.0, source = "x", unit = "km/h" }',
         r"\[evaluation\] speed_kmh: unknown key 'unit'"),
        ('track = { value = 4, source = "x" }', r"evaluation setting track: value: expected a string, got 4"),
        ('track = { value = "paper", source = false }', r"evaluation setting track: source: expected a string"),
    ],
)
def test_design_evaluation_entries_are_strict(tmp_path, body, pattern):
    with pytest.raises(ParameterError, match=pattern):
        load_design(_design(tmp_path, body, "[evaluation]"))


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ('name = 5\nbase = "paper"\n', r"hostile.toml: name: expected a string, got 5"),
        ('base = 1\n', r"hostile.toml: base: expected a string, got 1"),
        ('base = "paper"\nparameters = 3\n', r"hostile.toml: \[parameters\]: expected a table, got 3"),
        ('base = "paper"\nevalution = {}\n', r"unknown key 'evalution'; did you mean 'evaluation'"),
    ],
)
def test_design_top_level_is_strict(tmp_path, text, pattern):
    p = tmp_path / "hostile.toml"
    p.write_text(text)
    with pytest.raises(ParameterError, match=pattern):
        load_design(p)


@pytest.mark.parametrize(
    ("payload", "pattern"),
    [
        # nesting thousands deep exhausts the parser's recursion
        (b"a = " + b"[" * 5000 + b"]" * 5000, r"invalid TOML \(nested deeper than the parser can hold\)"),
        (b"a = " + b"{b=" * 3000 + b"1" + b"}" * 3000, r"nested deeper than the parser can hold"),
        (b'name = "\xff\xfe"\n', r"expected UTF-8 text, got byte 0xff at offset 8"),
        (b'name = "x\n', r"invalid TOML"),
    ],
)
def test_toml_the_parser_cannot_hold_is_one_line(tmp_path, payload, pattern):
    p = tmp_path / "hostile.toml"
    p.write_bytes(payload)
    for load in (load_design, load_study, load_problem):
        with pytest.raises(ParameterError, match=pattern):
            load(p)


def test_every_shipped_file_loads_unchanged():
    paper = load_design("paper")
    assert paper["k_56_z"] == 529081.1775200714  # the file's digits, SI, unconverted
    for name in ridecore.design_names():
        load_design(name)
    from optimise import problem_names
    from studies import preset_names

    for name in preset_names():
        load_study(name)
    for name in problem_names():
        load_problem(name)


# ---------------------------------------------------------------------------
# class 3: study and problem files
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ('descripton = "x"\n[parameters]\nk_23_z = { pct = 30 }\n',
         r"study file s.toml: unknown study key 'descripton'; did you mean 'description'"),
        ('[method]\nnn = 8\n[parameters]\nk_23_z = { pct = 30 }\n',
         r"s.toml \[method\]: unknown method setting 'nn'; did you mean 'n'"),
        ('[method]\nname = "sobol"\nn = true\n[parameters]\nk_23_z = { pct = 30 }\n',
         r"s.toml: \[method\] n: expected an integer, got True"),
        ('[method]\nconf_level = "0.9"\n[parameters]\nk_23_z = { pct = 30 }\n',
         r"\[method\] conf_level: expected a number.*got '0.9' \(a string\)"),
        ('speed_kmh = "100"\n[parameters]\nk_23_z = { pct = 30 }\n', r"speed_kmh: expected a number in km/h"),
        ('speed_kmh = 1e4\n[parameters]\nk_23_z = { pct = 30 }\n',
         r"speed_kmh: expected a value in \[1, 600\] km/h \(from 1 km/h, .*above the wheel-rail speed record"),
        ('outputs = ["a_v", 3]\n[parameters]\nk_23_z = { pct = 30 }\n', r"outputs: expected a string, got 3"),
        ('design = 1\n[parameters]\nk_23_z = { pct = 30 }\n', r"s.toml: design: expected a string, got 1"),
        ('[parameters]\nk_23_z = { pct = true }\n', r"k_23_z pct: expected a number in %, got True"),
        ('[parameters]\nk_23_z = { bounds = ["1e4", 2e4] }\n', r"k_23_z lower bound: expected a number in N/m"),
        ('[parameters]\nk_23_z = { pct = 30, dsit = "unif" }\n',
         r"s.toml \[parameters\] k_23_z: unknown key 'dsit'; did you mean 'dist'"),
        ('[parameters]\nk_23_z = { pct = 30, note = 5 }\n', r"k_23_z note: expected a string, got 5"),
    ],
)
def test_study_files_are_strict(tmp_path, text, pattern):
    p = tmp_path / "s.toml"
    p.write_text(text)
    with pytest.raises(ParameterError, match=pattern):
        load_study(p)


_VARS = '[variables]\nk_23_z = { lower = 1.0e4, upper = 1.0e5 }\n'


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ('nmae = "x"\n' + _VARS, r"problem file p.toml: unknown key 'nmae'; did you mean 'name'"),
        ('[objective]\nmetrc = "a_v"\n' + _VARS,
         r"p.toml \[objective\]: unknown key 'metrc'; did you mean 'metric'"),
        ('[objective]\nspeeds_kmh = ["100"]\n' + _VARS, r"speeds_kmh: expected a number in km/h, got '100'"),
        ('[objective]\nspeeds_kmh = [1e4]\n' + _VARS, r"speed_kmh: expected a value in \[1, 600\] km/h"),
        ('[variables]\nk_23_z = { lower = 1.0e4, upper = 1.0e5, uper = 2 }\n',
         r"\[variables\] k_23_z: unknown key 'uper'; did you mean 'upper'"),
        ('[variables]\nk_23_z = { lower = true, upper = 1.0e5 }\n', r"k_23_z lower bound: expected a number in N/m"),
        ('[variables]\nk_23_z = { lower = "1e4", upper = 1.0e5 }\n', r"k_23_z lower bound: expected a number"),
        ('[variables]\nk_23_z = { lower = 1.0e4, upper = 1.0e5, unit = "kN/m" }\n',
         r"expected SI unit 'N/m', got 'kN/m' \(units allowed: 'N/m'"),
        ('[variables]\nx_23 = { lower = 0.0, upper = 1.0e104 }\n',
         r"variables at their upper bounds: x_23: expected a value in \[-13.5, 13.5\] m \(inside the vehicle"),
        (_VARS + '[constraints.static_deflection]\nlimit_m = 0.04\nstage = ["seat"]\n',
         r"\[constraints.static_deflection\]: unknown key 'stage'; did you mean 'stages'"),
        (_VARS + '[constraints.static_deflection]\nlimit_m = "0.04"\n', r"limit_m: expected a number in m"),
        (_VARS + '[constraints.working_space]\nstages = "primary_z"\n', r"stages: expected an array of strings"),
        (_VARS + '[constraints.hunting]\noperating_kmh = 130.0\ntol_kmh = 1.0\n',
         r"\[constraints.hunting\]: unknown key 'tol_kmh'"),
        (_VARS + '[constraints.hunting]\noperating_kmh = true\n', r"operating_kmh: expected a number in km/h"),
        (_VARS + '[constraints.hunting]\noperating_kmh = 600.0\n',
         r"hunting operating_kmh \+ margin_kmh \(\+ span_kmh\): expected inside ridecore's hunting search"),
        (_VARS + '[[constraints.linear]]\nlower = 1.0\ncoefficients = { k_23z = 1.0 }\n',
         r"coefficients: unknown key 'k_23z'; did you mean 'k_23_z'"),
        (_VARS + '[[constraints.linear]]\nlower = 1.0\ncoefficients = { k_23_z = true }\n',
         r"coefficients: k_23_z: expected a number"),
        (_VARS + '[[constraints.linear]]\nlowr = 1.0\n', r"unknown key 'lowr'; did you mean 'lower'"),
    ],
)
def test_problem_files_are_strict(tmp_path, text, pattern):
    p = tmp_path / "p.toml"
    p.write_text(text)
    with pytest.raises(ParameterError, match=pattern):
        load_problem(p)


# ---------------------------------------------------------------------------
# class 5 (files): only regular files of sane size, never read for ever
# ---------------------------------------------------------------------------

_BOUNDED_S = 60  # far above the ~3 s a refusal takes (an interpreter start and the imports)


def _load_in_subprocess(ref: str, tmp_path: Path) -> subprocess.CompletedProcess:
    code = ("import ridecore, sys\n"
            "try:\n    ridecore.load_design(sys.argv[1])\n"
            "except ridecore.ParameterError as e:\n    print(e); sys.exit(2)\n")
    return subprocess.run([sys.executable, "-c", code, ref], capture_output=True, text=True,
                          timeout=_BOUNDED_S, cwd=tmp_path)


@pytest.mark.parametrize(("ref", "what"), [("/dev/zero", "a character device"),
                                            ("/dev/urandom", "a character device")])
def test_devices_are_refused_in_bounded_time(tmp_path, ref, what):
    if not Path(ref).exists():
        pytest.skip(f"{ref} does not exist on this system")
    r = _load_in_subprocess(ref, tmp_path)
    assert r.returncode == 2, r.stderr
    assert r.stdout.strip() == f"design file {ref}: expected a regular file, got {what}"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes on this system")
def test_a_named_pipe_is_refused_without_waiting_for_a_writer(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    r = _load_in_subprocess(str(fifo), tmp_path)  # would block for ever on open() without O_NONBLOCK
    assert r.returncode == 2, r.stderr
    assert "expected a regular file, got a named pipe" in r.stdout


def test_folders_and_oversized_files_are_refused(tmp_path):
    with pytest.raises(ParameterError, match=r"expected a regular file, got a folder"):
        load_design(tmp_path / "")
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * (MAX_TOML_BYTES + 1))
    with pytest.raises(ParameterError, match=rf"expected at most {MAX_TOML_BYTES} bytes \(1 MiB\), got"):
        load_design(big)
    with pytest.raises(ParameterError, match=r"expected at most .* bytes"):
        load_study(big)


def test_cli_refuses_a_device_with_one_line(capsys):
    from ridecore.cli import main

    assert main(["run", "/dev/zero"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["ride: error: design file /dev/zero: expected a regular file, got a character device"]


# ---------------------------------------------------------------------------
# class 10: a shipped name is resolved only among the shipped designs
# ---------------------------------------------------------------------------


def test_a_name_never_escapes_the_shipped_folder(tmp_path, monkeypatch):
    evil = tmp_path / "any" / "dir" / "evil.toml"
    evil.parent.mkdir(parents=True)
    evil.write_text(load_design("paper").to_toml())
    # the path from the shipped folder to evil, without .toml: it used to load evil.toml
    rel = os.path.relpath(evil.with_suffix(""), DESIGN_DIR)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    with pytest.raises(ParameterError, match=r"design file '.*evil': expected an existing file, got none"):
        load_design(rel)
    # a bare name is a shipped name, even when a file of that name lies in the folder
    (elsewhere / "evil.toml").write_text(evil.read_text())
    with pytest.raises(ParameterError, match=r"unknown design 'evil'"):
        load_design("evil")
    with pytest.raises(ParameterError, match=r"unknown study preset 'evil'"):
        load_study("evil")
    with pytest.raises(ParameterError, match=r"unknown optimisation problem 'evil'"):
        load_problem("evil")
    (elsewhere / "paper").write_text("not toml")
    assert load_design("paper").path == str((DESIGN_DIR / "paper.toml").resolve())
    # a path that looks like one loads
    assert load_design("./evil.toml").name == "paper"
    assert load_design(str(evil)).name == "paper"
