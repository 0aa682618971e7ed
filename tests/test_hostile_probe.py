"""A hostile-input probe across the ten classes of issue 18: the check that the
classes are closed, not only the catalogued examples.

Every case is new (tests/test_hostile_*.py, test_stability_robust.py,
test_study_checks.py, test_engine_*.py, test_psd_cli.py and test_batch.py hold the
first examples): a ``ride`` command line run in-process through
``ridecore.cli.main(argv)``, or a Python API call, with its files written to a
temporary folder, and the outcome it must have:

* ``error``: exit code 2, exactly one stderr line ``ride: error: ...`` (the API: a
  RideCoreError subclass with a one-line message), no traceback, and the ``--out``
  folder exactly as it was (no run folder made, no file of a resumed run touched);
* ``usage``: argparse's own refusal (exit 2, its usage block and one
  ``ride CMD: error:`` line), for values argparse types refuse before ridecore sees them;
* ``ok``: exit code 0, every JSON printed or written strict (no NaN/Infinity) and
  every number finite, plus the case's own check of the physics or the store;
* ``failure``: an engine row refused as a typed Failure (its kind and reason).

Every case runs under a SIGALRM limit (CASE_LIMIT_S): a hang fails it as ``hang``.
``python tests/test_hostile_probe.py`` runs every case and prints the tally per
class: cases tried, clean errors, ok results, and anything else, which must be 0.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import signal
import socket
import sys
import tempfile
import threading
import traceback
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

import ridecore
from ridecore import RideCoreError, UnstableSystemError, load_design
from ridecore.cli import main as ride_main

#: per-case limit, s: the slowest case here (a small study run, then resumed) takes
#: ~10 s on a loaded 2-core machine; 60 s is far above that and far below a hang
CASE_LIMIT_S = 60
PAPER = load_design("paper")
UNITS = ridecore.parameter_units()
UNCERTAINTY_MODULE = "studies._cli_uncertainty"


# ---------------------------------------------------------------------------
# the case table
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    """One hostile input.  ``argv``: a ``ride`` command line (``{tmp}`` is the case's
    folder) or a callable tmp -> argv; ``api``: a callable tmp -> value that raises,
    returns a Failure (or a list of them) or returns after its own checks; ``files``:
    name -> text or bytes written under tmp first; ``check``: (tmp, stdout, json or
    None) -> None, the extra assertions of an ``ok`` CLI case; ``out``: append
    ``--out {tmp}/out``; ``xfail``: the bug the case reveals (a strict xfail)."""

    cls: int
    id: str
    expect: str
    match: str = ""
    argv: tuple | Callable | None = None
    api: Callable | None = None
    files: dict = field(default_factory=dict)
    check: Callable | None = None
    out: bool = True
    xfail: str = ""
    limit_s: int = 0  # a shorter SIGALRM limit, s, for a case known to hang (0: CASE_LIMIT_S)
    keep_out: bool = True  # a refusal leaves --out as it was


CASES: list[Case] = []


def cli(cls, id, expect, *argv, match="", files=None, check=None, out=True, xfail="", limit_s=0):
    CASES.append(Case(cls, id, expect, match, argv=tuple(argv), files=files or {}, check=check, out=out,
                      xfail=xfail, limit_s=limit_s))


def cli_fn(cls, id, expect, fn, match="", files=None, check=None, out=True, xfail="", keep_out=True):
    CASES.append(Case(cls, id, expect, match, argv=fn, files=files or {}, check=check, out=out, xfail=xfail,
                      keep_out=keep_out))


def api(cls, id, expect, fn, match="", files=None, xfail=""):
    CASES.append(Case(cls, id, expect, match, api=fn, files=files or {}, xfail=xfail))


def pline(name, value, unit=None):
    """One [parameters] entry of a design file."""
    u = UNITS[name] if unit is None else unit
    return f'{name} = {{ value = {value}, unit = "{u}", source = "probe" }}\n'


def design_text(*lines, section="[parameters]", head='name = "probe"\nbase = "paper"\n'):
    return f"{head}\n{section}\n" + "".join(lines)


SMALL_STUDY = """name = "probe-study"
design = "paper"
outputs = ["a_v"]
seed = 7
[method]
name = "sobol"
n = 8
[parameters]
k_23_z = { pct = 20 }
c_23_z = { pct = 20 }
"""

SCATTER = """name = "probe-scatter"
outputs = ["a_v"]
seed = 11
[parameters]
k_56_z = { dist = "normal", cov = 0.05 }
[speed]
dist = "uniform"
bounds = [90.0, 110.0]
"""

VARS = '[variables]\nk_23_z = { lower = 1.0e4, upper = 1.0e5 }\n'

ROUTE_HEAD = '[route]\nname = "probe"\ntrack = "paper"\n'
TANGENT = '[[section]]\nkind = "tangent"\nlength_m = 500.0\nspeed_kmh = 100.0\n'


def route_text(*extra, head=ROUTE_HEAD, tangent=TANGENT):
    return head + tangent + "".join(extra)


def _finite_tree(obj, where="$"):
    """Every number in a parsed JSON tree is finite (json.loads with parse_constant
    refusing NaN/Infinity already; a float past range such as 1e999 reads as inf)."""
    if isinstance(obj, dict):
        for k, v in obj.items():
            _finite_tree(v, f"{where}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _finite_tree(v, f"{where}[{i}]")
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise AssertionError(f"non-finite number at {where}")


def strict_json(text: str):
    def refuse(token):
        raise ValueError(f"non-standard JSON constant {token}")

    obj = json.loads(text, parse_constant=refuse)
    _finite_tree(obj)
    return obj


# ---- class 1: values that break the physics -------------------------------

cli(1, "sweep-x23-past-vehicle", "error", "sweep", "x_23", "--from", "0", "--to", "1e104", "--steps", "2",
    "--no-figures", "--jobs", "1", match=r"x_23.*expected a value in \[-13.5, 13.5\] m")
cli(1, "sweep-head-mass-vanishing", "error", "sweep", "m_a", "--from", "1e-300", "--to", "5", "--steps", "2",
    "--no-figures", "--jobs", "1", match=r"m_a.*expected a value in \[0.1, 200\] kg")
cli(1, "sweep-y23-negative-huge", "error", "sweep", "y_23", "--from=-1e300", "--to", "0", "--steps", "2",
    "--no-figures", "--jobs", "1", match=r"y_23.*expected a value in")
cli(1, "sweep-speed-past-record", "error", "sweep", "speed", "--from", "100", "--to", "1e4", "--steps", "2",
    "--no-figures", "--jobs", "1", match=r"speed.*600 km/h")
cli(1, "run-speed-huge", "error", "run", "--speed", "1e6", "--no-figures", match=r"speed.*600 km/h")
cli(1, "run-speed-negative", "error", "run", "--speed", "-50", "--no-figures", match=r"speed")
cli(1, "run-speed-nan", "error", "run", "--speed", "nan", "--no-figures", match=r"speed.*(finite|nan)")
cli(1, "run-speed-inf", "error", "run", "--speed", "inf", "--no-figures", match=r"speed.*(finite|inf)")
cli(1, "frf-speed-huge", "error", "frf", "--speed", "1e5", "--no-figures", match=r"speed")
cli(1, "frf-fmin-tiny", "error", "frf", "--f-min", "1e-300", "--no-figures",
    match=r"--f-min: expected a value in \[1e-06, 400\] Hz")
cli(1, "frf-fmax-huge", "error", "frf", "--f-max", "1e6", "--no-figures", match=r"f-max|f_max")
cli(1, "frf-fmin-above-fmax", "error", "frf", "--f-min", "50", "--f-max", "10", "--no-figures",
    match=r"expected --f-min < --f-max, got \[50, 10\] Hz")
cli(1, "compare-speed-huge", "error", "compare", "paper", "--speed", "1e300", "--no-figures",
    match=r"speed")
cli(1, "run-design-z23-huge", "error", "run", "{tmp}/d.toml", "--no-figures",
    files={"d.toml": design_text(pline("z_23", "-1e300"))}, match=r"d.toml.*z_23.*expected a value in")
cli(1, "run-design-seat-mass-negative-zero", "error", "run", "{tmp}/d.toml", "--no-figures",
    files={"d.toml": design_text(pline("m_2", "-0.0"))}, match=r"m_2")
api(1, "override-k-d-z-nan", "error", lambda t: PAPER.with_overrides({"k_d_z": float("nan")}),
    match=r"k_d_z.*finite")
api(1, "override-damping-negative-tiny", "error", lambda t: PAPER.with_overrides({"c_23_z": -1e-300}),
    match=r"c_23_z")
api(1, "override-inertia-inf", "error", lambda t: PAPER.with_overrides({"I_3_y": float("inf")}),
    match=r"I_3_y.*finite")
api(1, "override-unknown-name", "error", lambda t: PAPER.with_overrides({"k_23z": 1.0}),
    match=r"k_23z.*did you mean 'k_23_z'")
api(1, "evaluate-speed-negative", "error", lambda t: ridecore.evaluate(PAPER, speed_kmh=-1.0),
    match=r"speed")
api(1, "evaluate-speed-nan", "error", lambda t: ridecore.evaluate(PAPER, speed_kmh=float("nan")),
    match=r"speed")
api(1, "evaluate-n-freq-zero", "error", lambda t: ridecore.evaluate(PAPER, n_freq=0), match=r"n_freq")
cli(1, "study-bounds-z23-huge", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace("c_23_z = { pct = 20 }", "z_23 = { bounds = [-1.0e300, 0.0] }")},
    match=r"z_23.*expected a value in")
cli(1, "problem-bounds-r0-huge", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": '[variables]\nr_0 = { lower = 0.4, upper = 1.0e200 }\n'}, match=r"r_0.*expected a value in")
cli(1, "uncertainty-scatter-mean-past-domain", "error", "uncertainty", "paper", "{tmp}/sc.toml",
    "--no-figures", files={"sc.toml": SCATTER.replace('k_56_z = { dist = "normal", cov = 0.05 }',
                                                     'm_a = { dist = "normal", mean = 1.0e300, cov = 0.05 }')},
    match=r"m_a")


# ---- class 2: instability that hides ---------------------------------------


def _hunting_consistent(changes):
    """hunting_speed and evaluate never contradict: 1 km/h above the reported speed is
    refused as unstable, 1 km/h below the bracket (tol 0.5 km/h) evaluates finitely."""

    def fn(tmp):
        d = PAPER.with_overrides(changes)
        v = ridecore.hunting_speed(d).speed_kmh
        if v is None or v >= 499.0:  # stable to the end of the search: the top must evaluate
            m = ridecore.evaluate(d, speed_kmh=480.0)
            assert math.isfinite(m.a_v) and m.a_v > 0
            return None
        with pytest.raises(UnstableSystemError):
            ridecore.evaluate(d, speed_kmh=min(v + 1.0, 600.0))
        m = ridecore.evaluate(d, speed_kmh=v - 1.0)
        assert math.isfinite(m.a_v) and m.a_v > 0
        return None

    return fn


def _modes_damped(changes):
    """A design at an edge of its domains: either refused, or every mode damped."""

    def fn(tmp):
        d = PAPER.with_overrides(changes)
        m = ridecore.build_model(d)
        zetas = [mode.zeta for mode in ridecore.modes(m)]
        assert all(z > 0 for z in zetas), min(zetas)
        r = ridecore.evaluate(d)
        assert math.isfinite(r.a_v) and r.a_v > 0
        return None

    return fn


api(2, "hunting-conicity-lowest", "ok", _hunting_consistent({"lambda_e": 0.005}))
api(2, "hunting-conicity-highest", "ok", _hunting_consistent({"lambda_e": 1.0}))
api(2, "hunting-soft-axle-guides", "ok", _hunting_consistent({"k_56_y": 1.0e6}))
api(2, "hunting-no-yaw-damper", "ok", _hunting_consistent({"c_45_y": 0.0}))
api(2, "hunting-light-carbody", "ok", _hunting_consistent({"m_3": 1000.0}))
api(2, "modes-lightest-head", "ok", _modes_damped({"m_a": 0.1}))
api(2, "modes-softest-neck", "ok", _modes_damped({"k_ab_z": 1.0}))
api(2, "modes-heaviest-carbody", "error", _modes_damped({"m_3": 200000.0}), match=r"bump-stop")
api(2, "modes-no-seat-damping", "ok", _modes_damped({"c_23_z": 0.0, "c_13_z": 0.0}))
api(2, "hunting-tol-zero", "error", lambda t: ridecore.hunting_speed(PAPER, tol_kmh=0.0), match=r"tol")
api(2, "hunting-tol-tiny", "error", lambda t: ridecore.hunting_speed(PAPER, tol_kmh=1e-300), match=r"tol")
api(2, "hunting-tol-nan", "error", lambda t: ridecore.hunting_speed(PAPER, tol_kmh=float("nan")),
    match=r"tol")
api(2, "hunting-step-zero", "error", lambda t: ridecore.hunting_speed(PAPER, step_kmh=0.0), match=r"step")
api(2, "hunting-vmax-below-vmin", "error", lambda t: ridecore.hunting_speed(PAPER, v_min_kmh=300.0,
                                                                            v_max_kmh=100.0), match=r"v_m")
api(2, "hunting-vmax-huge", "error", lambda t: ridecore.hunting_speed(PAPER, v_max_kmh=1e300),
    match=r"at most 10000 scan speeds")


def _sweep_above_hunting(tmp):
    return ["sweep", "speed", "--from", "280", "--to", "320", "--steps", "5", "--no-figures", "--json",
            "--jobs", "1", "--backend", "sequential"]


def _check_sweep_hunting(tmp, out, js):
    v = ridecore.hunting_speed(PAPER).speed_kmh  # 292.19 km/h
    for row in js["rows"]:
        speed = row["value"]
        failed = row.get("error") or row.get("failure") or any(
            x is None for x in row["outputs"].values())
        assert bool(failed) == (speed >= v), (speed, row)


cli_fn(2, "sweep-speed-across-hunting", "ok", _sweep_above_hunting, check=_check_sweep_hunting)
cli(2, "run-above-hunting", "error", "run", "--speed", "350", "--no-figures", match=r"unstable|hunting")


def _check_run_modes(tmp, out, js):
    for m in js.get("modes", []):
        z = m.get("zeta", m.get("damping_ratio"))
        assert z is None or z > 0, m


cli(2, "run-lightest-head-json", "ok", "run", "{tmp}/d.toml", "--json", "--no-figures",
    files={"d.toml": design_text(pline("m_a", "0.1"))}, check=_check_run_modes)


# ---- class 3: files read loosely -------------------------------------------

D = "{tmp}/d.toml"
cli(3, "design-value-table", "error", "run", D, "--no-figures",
    files={"d.toml": design_text('m_3 = { value = { v = 1.0 }, unit = "kg", source = "x" }\n')}, match=r"m_3")
cli(3, "design-duplicate-key", "error", "run", D, "--no-figures",
    files={"d.toml": design_text(pline("m_3", "30000.0"), pline("m_3", "31000.0"))}, match=r"d.toml")
cli(3, "design-float-literal-overflow", "error", "run", D, "--no-figures",
    files={"d.toml": design_text(pline("m_3", "1e400"))}, match=r"m_3.*finite")
cli(3, "design-nan-literal", "error", "run", D, "--no-figures",
    files={"d.toml": design_text(pline("k_23_z", "nan"))}, match=r"k_23_z.*finite")
cli(3, "design-unknown-parameter", "error", "run", D, "--no-figures",
    files={"d.toml": design_text('k_23z = { value = 1.0, unit = "N/m", source = "x" }\n')},
    match=r"k_23z.*did you mean 'k_23_z'")
cli(3, "design-unknown-base", "error", "run", D, "--no-figures",
    files={"d.toml": 'name = "probe"\nbase = "papr"\n'}, match=r"papr.*did you mean 'paper'")
cli(3, "design-base-is-itself", "error", "run", D, "--no-figures",
    files={"d.toml": 'name = "probe"\nbase = "./d.toml"\n'}, match=r"d.toml")
cli(3, "design-base-cycle", "error", "run", D, "--no-figures",
    files={"d.toml": 'name = "a"\nbase = "./e.toml"\n', "e.toml": 'name = "e"\nbase = "./d.toml"\n'},
    match=r"toml")
cli(3, "design-date-value", "error", "run", D, "--no-figures",
    files={"d.toml": design_text('m_3 = { value = 1979-05-27, unit = "kg", source = "x" }\n')}, match=r"m_3")
cli(3, "design-empty-unit", "error", "run", D, "--no-figures",
    files={"d.toml": design_text(pline("m_3", "30000.0", unit=""))}, match=r"m_3")
cli(3, "design-empty-file", "error", "run", D, "--no-figures", files={"d.toml": ""}, match=r"d.toml")
cli(3, "design-parameter-not-table", "error", "run", D, "--no-figures",
    files={"d.toml": design_text("m_3 = 30000.0\n")}, match=r"m_3")
cli(3, "study-method-typo", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace('name = "sobol"', 'name = "sobl"')}, match=r"sobl.*did you mean 'sobol'")
cli(3, "study-n-float", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace("n = 8", "n = 8.5")}, match=r"n: expected an integer")
cli(3, "study-outputs-string", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace('outputs = ["a_v"]', 'outputs = "a_v"')}, match=r"outputs")
cli(3, "study-outputs-empty", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace('outputs = ["a_v"]', "outputs = []")}, match=r"outputs")
cli(3, "study-no-parameters", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.split("[parameters]")[0] + "[parameters]\n"}, match=r"parameters")
cli(3, "study-pct-negative", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace("k_23_z = { pct = 20 }", "k_23_z = { pct = -10 }")}, match=r"pct")
cli(3, "study-bounds-three", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace("k_23_z = { pct = 20 }", "k_23_z = { bounds = [1e4, 2e4, 3e4] }")},
    match=r"bounds")
cli(3, "study-pct-and-bounds", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace("k_23_z = { pct = 20 }", "k_23_z = { pct = 20, bounds = [1e4, 2e4] }")},
    match=r"k_23_z")
cli(3, "study-seed-string", "error", "sensitivity", "{tmp}/s.toml", "--no-figures",
    files={"s.toml": SMALL_STUDY.replace("seed = 7", 'seed = "7"')}, match=r"seed")
cli(3, "problem-metric-typo", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": '[objective]\nmetric = "a_vv"\n' + VARS}, match=r"a_vv.*did you mean 'a_v'")
cli(3, "problem-no-variables", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": "[variables]\n"}, match=r"variable")
cli(3, "problem-lower-above-upper", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": '[variables]\nk_23_z = { lower = 1.0e5, upper = 1.0e4 }\n'}, match=r"k_23_z.*lower")
cli(3, "problem-unknown-constraint", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": VARS + "[constraints.huntin]\noperating_kmh = 100.0\n"}, match=r"huntin.*did you mean")
cli(3, "problem-stage-typo", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": VARS + '[constraints.static_deflection]\nlimit_m = 0.04\nstages = ["set"]\n'},
    match=r"set")
cli(3, "problem-limit-negative", "error", "optimise", "{tmp}/p.toml", "--no-figures",
    files={"p.toml": VARS + '[constraints.static_deflection]\nlimit_m = -0.04\nstages = ["seat"]\n'},
    match=r"limit.*positive")
SC = "{tmp}/sc.toml"
cli(3, "scatter-seed-bool", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER.replace("seed = 11", "seed = true")}, match=r"seed")
cli(3, "scatter-outputs-string", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER.replace('outputs = ["a_v"]', 'outputs = "a_v"')}, match=r"outputs")
cli(3, "scatter-parameter-number", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER.replace('k_56_z = { dist = "normal", cov = 0.05 }', "k_56_z = 5")},
    match=r"k_56_z")
cli(3, "scatter-mix-negative", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER + "[track]\nmix = { fra4 = 1.5, fra5 = -0.5 }\n"}, match=r"mix|probab")
cli(3, "scatter-passenger-zero", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER + '[passenger_mass]\ndist = "uniform"\nbounds = [0.0, 120.0]\n'},
    match=r"passenger|mass")
cli(3, "scatter-speed-negative", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER.replace("bounds = [90.0, 110.0]", "bounds = [-10.0, 110.0]")}, match=r"speed")
cli(3, "scatter-unknown-key-in-speed", "error", "uncertainty", "paper", SC, "--no-figures",
    files={"sc.toml": SCATTER.replace("dist = \"uniform\"\nbounds", "dsit = \"uniform\"\nbounds")},
    match=r"dsit.*did you mean 'dist'")


def _route(text):
    def fn(tmp):
        p = tmp / "r.toml"
        p.write_text(text)
        return ridecore.track.read_route(p)

    return fn


api(3, "route-kind-typo", "error", _route(route_text(head=ROUTE_HEAD, tangent=TANGENT.replace(
    '"tangent"', '"tangnet"'))), match=r"tangnet.*did you mean 'tangent'")
api(3, "route-length-zero", "error", _route(route_text(tangent=TANGENT.replace("500.0", "0.0"))),
    match=r"length_m")
api(3, "route-speed-huge", "error", _route(route_text(tangent=TANGENT.replace("speed_kmh = 100.0",
                                                                                "speed_kmh = 1e4"))),
    match=r"speed_kmh: expected a value in \[1, 600\] km/h")
api(3, "route-key-typo", "error", _route(route_text(tangent=TANGENT.replace("length_m", "lenght_m"))),
    match=r"lenght_m.*did you mean 'length_m'")
api(3, "route-curve-radius-zero", "error", _route(route_text(
    '[[section]]\nkind = "curve"\nlength_m = 300.0\nspeed_kmh = 80.0\nradius_m = 0.0\ncant_m = 0.05\n'
    'side = "left"\ntransition_in_m = 50.0\ntransition_out_m = 50.0\n')), match=r"radius_m")
api(3, "route-transitions-too-long", "error", _route(route_text(
    '[[section]]\nkind = "curve"\nlength_m = 300.0\nspeed_kmh = 80.0\nradius_m = 800.0\ncant_m = 0.05\n'
    'side = "left"\ntransition_in_m = 200.0\ntransition_out_m = 200.0\n')), match=r"transition")
api(3, "route-side-up", "error", _route(route_text(
    '[[section]]\nkind = "curve"\nlength_m = 300.0\nspeed_kmh = 80.0\nradius_m = 800.0\ncant_m = 0.05\n'
    'side = "up"\ntransition_in_m = 50.0\ntransition_out_m = 50.0\n')), match=r"side")
api(3, "route-event-past-end", "error", _route(route_text(
    '[[event]]\nkind = "dip"\nchainage_m = 5000.0\ndepth_m = 0.01\nlength_m = 5.0\n')), match=r"chainage")
api(3, "route-event-kind-typo", "error", _route(route_text(
    '[[event]]\nkind = "bump"\nchainage_m = 100.0\ndepth_m = 0.01\nlength_m = 5.0\n')), match=r"bump")
api(3, "route-no-sections", "error", _route(ROUTE_HEAD), match=r"section")
api(3, "route-unknown-track", "error", _route(route_text(head=ROUTE_HEAD.replace('"paper"', '"fra9"'))),
    match=r"fra9")
api(3, "route-length-string", "error", _route(route_text(tangent=TANGENT.replace("500.0", '"500"'))),
    match=r"length_m")


# ---- class 4: statistics that claim to have settled -------------------------

def _convergence(name, n, **kw):
    """Ishigami through studies.convergence at a small n: unsettled, the minimum stated."""

    def fn(tmp):
        from SALib.test_functions import Ishigami

        import studies

        params = [studies.ParameterSpec(f"x{i}", -np.pi, np.pi) for i in (1, 2, 3)]
        ms = studies.MethodSettings(name=name, n=n, **kw)
        X = studies.generate_sample(ms, params, 5)
        c = studies.convergence(ms, params, X, Ishigami.evaluate(X)[:, None], ["y"], seed=5)
        assert not c.settled, (name, n)
        assert any("minimum n" in w for w in c.warnings), c.warnings
        return None

    return fn


def _settings(**kw):
    def fn(tmp):
        import studies

        return studies.MethodSettings(**kw)

    return fn


api(4, "sobol-n1", "error", _convergence("sobol", 1), match=r"n: expected an integer >= 2")
api(4, "sobol-second-order-n4", "ok", _convergence("sobol", 4, second_order=True))
api(4, "morris-n2", "ok", _convergence("morris", 2, num_resamples=10))
api(4, "rbd-fast-n10", "error", _convergence("rbd-fast", 10, num_resamples=10), match=r"RBD-FAST")
api(4, "delta-n10", "error", _convergence("delta", 10, num_resamples=10), match=r"delta")
api(4, "settings-n-zero", "error", _settings(name="sobol", n=0), match=r"n: expected an integer >= 2, got 0")
api(4, "settings-n-negative", "error", _settings(name="sobol", n=-8), match=r"n: expected an integer >= 2, got -8")
api(4, "settings-n-not-power", "error", _settings(name="sobol", n=12), match=r"power of 2")
api(4, "settings-conf-level-one", "error", _settings(conf_level=1.0), match=r"conf_level")
api(4, "settings-conf-level-nan", "error", _settings(conf_level=float("nan")), match=r"conf_level")
api(4, "settings-resamples-zero", "error", _settings(num_resamples=0), match=r"num_resamples")
api(4, "settings-morris-levels-one", "error", _settings(name="morris", n=10, num_levels=1),
    match=r"num_levels")
api(4, "settings-ci-tol-negative", "error", _settings(ci_tol=-0.1), match=r"ci_tol")
api(4, "settings-method-typo", "error", _settings(name="sobbol"), match=r"did you mean 'sobol'")


def _check_unsettled(tmp, out, js):
    conv = js["convergence"]
    assert conv["settled"] is False, conv
    assert "minimum n = 8" in conv.get("note", "") + " ".join(conv.get("warnings", [])), conv


cli(4, "cli-sobol-n2-unsettled", "ok", "sensitivity", "{tmp}/s.toml", "--n", "2", "--json", "--no-figures",
    "--jobs", "1", "--backend", "sequential", files={"s.toml": SMALL_STUDY}, check=_check_unsettled)
cli(4, "cli-morris-n2-unsettled", "ok", "sensitivity", "{tmp}/s.toml", "--method", "morris", "--n", "2",
    "--json", "--no-figures", "--jobs", "1", "--backend", "sequential", files={"s.toml": SMALL_STUDY},
    check=_check_unsettled)
cli(4, "cli-constant-output", "ok", "sensitivity", "{tmp}/s.toml", "--json", "--no-figures", "--jobs", "1",
    "--backend", "sequential",
    files={"s.toml": SMALL_STUDY.replace("k_23_z = { pct = 20 }\nc_23_z = { pct = 20 }",
                                         "d_56_z = { pct = 10 }\nd_45_z = { pct = 10 }")})
cli(4, "cli-efast-n-too-small", "error", "sensitivity", "{tmp}/s.toml", "--method", "efast", "--n", "8",
    "--no-figures", files={"s.toml": SMALL_STUDY}, match=r"efast|M\^2")
def _check_n_minimum(tmp, out, js):
    assert any("minimum" in w for w in js["warnings"]), js["warnings"]


cli(4, "cli-uncertainty-n2", "ok", "uncertainty", "paper", SC, "--n", "2", "--json", "--no-figures",
    "--jobs", "1", files={"sc.toml": SCATTER}, check=_check_n_minimum)
cli(4, "cli-uncertainty-pce-degree-huge", "error", "uncertainty", "paper", SC, "--n", "8", "--method", "pce",
    "--degree", "50", "--no-figures", files={"sc.toml": SCATTER}, match=r"degree")


# ---- class 5: unbounded resources ------------------------------------------

cli(5, "simulate-length-huge", "error", "simulate", "--length", "1e12", "--no-figures", match=r"length")
cli(5, "simulate-fs-huge", "error", "simulate", "--fs", "1e9", "--no-figures", match=r"fs")
cli(5, "simulate-fs-zero", "error", "simulate", "--fs", "0", "--no-figures", match=r"fs")
cli(5, "simulate-fs-nan", "error", "simulate", "--fs", "nan", "--no-figures", match=r"fs")
cli(5, "simulate-length-zero", "error", "simulate", "--length", "0", "--no-figures", match=r"length")
cli(5, "simulate-length-inf", "error", "simulate", "--length", "inf", "--no-figures", match=r"length")
cli(5, "simulate-csv-s-negative", "error", "simulate", "--csv-s", "-1", "--no-figures", match=r"csv")
cli(5, "frf-points-huge", "error", "frf", "--points", "1000000000", "--no-figures", match=r"points")
cli(5, "frf-points-one", "error", "frf", "--points", "1", "--no-figures", match=r"points")
cli(5, "sweep-steps-zero", "error", "sweep", "k_23_z", "--from", "1e4", "--to", "2e4", "--steps", "0",
    "--no-figures", match=r"steps")
cli(5, "sweep-steps-negative", "error", "sweep", "k_23_z", "--from", "1e4", "--to", "2e4", "--steps", "-5",
    "--no-figures", match=r"steps")
cli(5, "sensitivity-n-2-20", "error", "sensitivity", "{tmp}/s.toml", "--n", str(2 ** 20), "--no-figures",
    files={"s.toml": SMALL_STUDY}, match=r"max-evaluations")
cli(5, "sensitivity-max-evaluations-huge", "error", "sensitivity", "{tmp}/s.toml", "--n", str(2 ** 40),
    "--max-evaluations", str(10 ** 15), "--no-figures", files={"s.toml": SMALL_STUDY}, match=r"memory|fit")
# a budget is a cap: the surrogate method stops when it has converged (~3 s)
cli(5, "optimise-budget-huge", "ok", "optimise", "seat", "--budget", str(10 ** 12), "--no-figures", "--jobs", "1")
cli(5, "pareto-budget-huge", "error", "pareto", "seat", "--budget", str(10 ** 12), "--no-figures",
    "--jobs", "1", match=r"budget", limit_s=10)
cli(5, "uncertainty-n-2-40", "error", "uncertainty", "paper", SC, "--n", str(2 ** 40), "--no-figures",
    files={"sc.toml": SCATTER}, match=r"evaluations|memory")
cli(5, "run-design-dev-null", "error", "run", "/dev/null", "--no-figures", match=r"/dev/null")
cli(5, "study-dev-urandom", "error", "sensitivity", "/dev/urandom", "--no-figures", match=r"/dev/urandom")
cli(5, "problem-dev-zero", "error", "optimise", "/dev/zero", "--no-figures", match=r"/dev/zero")
cli(5, "psd-dev-urandom", "error", "psd", "/dev/urandom", "--no-figures", match=r"/dev/urandom")
cli(5, "scatter-dev-zero", "error", "uncertainty", "paper", "/dev/zero", "--no-figures", match=r"/dev/zero")


def _fifo_argv(*head):
    def fn(tmp):
        fifo = tmp / "pipe.toml"
        os.mkfifo(fifo)
        return [*head, str(fifo), "--no-figures"]

    return fn


cli_fn(5, "compare-fifo-design", "error", _fifo_argv("compare", "paper"), match=r"named pipe")
cli_fn(5, "sensitivity-fifo-study", "error", _fifo_argv("sensitivity"), match=r"named pipe")
cli(5, "run-dpi-huge", "error", "run", "--dpi", "100000", match=r"dpi")
cli(5, "compare-speeds-thousands", "error", "compare", "paper", "--speeds",
    ",".join(str(60 + i * 0.005) for i in range(100000)), "--no-figures", "--jobs", "1", match=r"speeds",
    limit_s=10)


def _check_capped(tmp, out, js):
    assert len(js["rows"]) == 2


cli(5, "sweep-jobs-1000-capped", "ok", "sweep", "k_45_z", "--from", "8e5", "--to", "1e6", "--steps", "2",
    "--jobs", "1000", "--backend", "sequential", "--no-figures", "--json", check=_check_capped)


# ---- class 6: the distributed scheduler ------------------------------------


class _Server:
    """A loopback TCP server: ``greet`` bytes on accept, then silence (or close)."""

    def __init__(self, greet: bytes = b"", close: bool = False):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.greet, self.close_after = greet, close
        self.conns: list[socket.socket] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            self.conns.append(conn)
            with contextlib.suppress(OSError):
                if self.greet:
                    conn.sendall(self.greet)
                if self.close_after:
                    conn.close()

    def shut(self):
        self.sock.close()
        for c in self.conns:
            with contextlib.suppress(OSError):
                c.close()


def _closed_port() -> int:
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]


def _check_sched(address):
    def fn(tmp):
        from ridecore.engine import check_scheduler

        return check_scheduler(address, timeout_s=1.0)

    return fn


def _check_server(greet=b"", close=False):
    def fn(tmp):
        from ridecore.engine import check_scheduler

        s = _Server(greet, close)
        try:
            return check_scheduler(f"tcp://127.0.0.1:{s.port}", timeout_s=1.0)
        finally:
            s.shut()

    return fn


api(6, "address-empty", "error", _check_sched(""), match=r"scheduler|address")
api(6, "address-scheme-only", "error", _check_sched("tcp://"), match=r"scheduler|address|host")
api(6, "address-no-host", "error", _check_sched("tcp://:8786"), match=r"host|address")
api(6, "address-port-negative", "error", _check_sched("tcp://127.0.0.1:-1"), match=r"port")
api(6, "address-port-float", "error", _check_sched("tcp://127.0.0.1:8786.5"), match=r"port")
api(6, "address-port-65536", "error", _check_sched("tcp://127.0.0.1:65536"), match=r"port")
api(6, "address-inproc", "error", _check_sched("inproc://x"), match=r"scheme|tcp")
api(6, "address-whitespace", "error", _check_sched(" tcp://127.0.0.1:1 "), match=r"scheduler")
api(6, "address-bad-ip", "error", _check_sched("tcp://256.1.1.1:8786"), match=r"host|resolve|listening")
api(6, "address-ipv6-closed", "error", lambda t: _check_sched(f"tcp://[::1]:{_closed_port()}")(t),
    match=r"scheduler")
api(6, "address-timeout-zero", "error",
    lambda t: ridecore.engine.check_scheduler("tcp://127.0.0.1:1", timeout_s=0.0), match=r"timeout")
api(6, "server-huge-frame-length", "error", _check_server(b"\xff" * 8), match=r"another kind of server")
api(6, "server-closes-at-once", "error", _check_server(close=True), match=r"closed the connection")
api(6, "server-three-bytes-then-silent", "error", _check_server(b"abc"), match=r"handshake")
api(6, "server-ssh-banner", "error", _check_server(b"SSH-2.0-OpenSSH_9.0\r\n"), match=r"another kind")


def _sched_cli(*cmd, server=None):
    def fn(tmp):
        port = _closed_port()
        if server is not None:
            port = server.port
        return [*(a.format(tmp=tmp) for a in cmd), "--scheduler", f"tcp://127.0.0.1:{port}", "--no-figures"]

    return fn


cli_fn(6, "sensitivity-closed-port", "error", _sched_cli("sensitivity", "{tmp}/s.toml"),
       files={"s.toml": SMALL_STUDY}, match=r"--scheduler.*listening")
cli_fn(6, "uncertainty-closed-port", "error", _sched_cli("uncertainty", "paper", SC),
       files={"sc.toml": SCATTER}, match=r"--scheduler.*listening")
cli(6, "sweep-scheduler-with-sequential", "error", "sweep", "k_45_z", "--from", "8e5", "--to", "1e6",
    "--steps", "2", "--backend", "sequential", "--scheduler", "tcp://127.0.0.1:1", "--no-figures",
    match=r"--scheduler: expected --backend dask")


def _sweep_fake_dask(tmp):
    # a server whose first 8 bytes frame like a dask handshake, then garbage: the
    # check passes; what dask makes of the rest must still be one line in bounded time
    s = _Server((58).to_bytes(8, "little") + b"\x00garbage" * 8)
    return ["sweep", "k_45_z", "--from", "8e5", "--to", "1e6", "--steps", "2", "--scheduler",
            f"tcp://127.0.0.1:{s.port}", "--no-figures"]


cli_fn(6, "sweep-fake-dask-handshake", "error", _sweep_fake_dask, match=r"scheduler")


# ---- class 7: degenerate but legal combinations ----------------------------


def _rows(names, X):
    def fn(tmp):
        from ridecore.engine import RideFunction

        res = RideFunction(PAPER, tuple(names), ("a_v",))(np.asarray(X, dtype=float))
        fails = [f for f in res.failures if f is not None]
        ok = [y for y, f in zip(res.Y, res.failures) if f is None]
        assert all(np.all(np.isfinite(y)) and np.all(y > 0) for y in ok), res.Y
        return fails or None

    return fn


def _single_vs_batch(changes):
    """One design and the batched path agree (the same limit, or the same refusal)."""

    def fn(tmp):
        from ridecore.engine import RideFunction

        names = tuple(changes)
        res = RideFunction(PAPER, names, ("a_v",))(np.array([list(changes.values())], dtype=float))
        try:
            one = ridecore.evaluate(PAPER.with_overrides(changes)).a_v
        except RideCoreError as err:
            assert res.failures[0] is not None, (err, res.Y)
            return res.failures[0]
        assert res.failures[0] is None, res.failures[0]
        # 1e-9: a batched pass may round differently from a single one (tests/test_batch.py)
        assert res.Y[0, 0] == pytest.approx(one, rel=1e-9)
        return None

    return fn


api(7, "series-stiffness-both-zero", "failure", _single_vs_batch({"k_p_y": 0.0, "k_s_y": 0.0}),
    match=r"invalid: k_p_y: expected a positive value")
api(7, "series-vertical-dampers-zero", "ok", _single_vs_batch({"c_p_z": 0.0, "c_s_z": 0.0}))
api(7, "every-suspension-damper-zero", "failure", _single_vs_batch({"c_56_z": 0.0, "c_45_z": 0.0, "c_56_y": 0.0,
                                                               "c_45_y": 0.0}),
    match=r"unstable: unstable system at 100.0 km/h")
api(7, "seat-and-backrest-undamped", "ok", _single_vs_batch({"c_23_z": 0.0, "c_13_z": 0.0, "c_23_y": 0.0}))
api(7, "wheelbase-just-below-bogie-distance", "ok", _single_vs_batch({"x_56": 2.0, "x_34": 2.0 + 1e-9}))
api(7, "batch-pair-zero-among-others", "ok", _rows(("c_p_y", "c_s_y"),
                                                   [[0.0, 0.0], [PAPER["c_p_y"], 0.0], [0.0, PAPER["c_s_y"]]]))
api(7, "batch-nan-row-among-good", "failure", _rows(("k_23_z",), [[25.5e3], [float("nan")], [30e3]]),
    match=r"invalid.*k_23_z")
api(7, "batch-relation-broken-row", "failure", _rows(("x_56", "x_34"), [[1.2, 9.0], [3.0, 2.0]]),
    match=r"invalid.*x_56")
api(7, "batch-empty", "ok", lambda t: ridecore.engine.RideFunction(PAPER, ("k_23_z",))(np.zeros((0, 1))) and None)
cli(7, "sweep-from-equals-to", "ok", "sweep", "k_23_z", "--from", "2e4", "--to", "2e4", "--steps", "3",
    "--no-figures", "--json", "--jobs", "1", "--backend", "sequential")
cli(7, "sweep-log-from-zero", "error", "sweep", "c_23_z", "--from", "0", "--to", "1000", "--steps", "3",
    "--log", "--no-figures", match=r"log")
cli(7, "sweep-log-negative", "error", "sweep", "k_23_z", "--from", "-1", "--to", "1000", "--steps", "3",
    "--log", "--no-figures", match=r"log|positive")
cli(7, "sweep-one-step", "ok", "sweep", "k_23_z", "--from", "2e4", "--to", "3e4", "--steps", "1",
    "--no-figures", "--json", "--jobs", "1", "--backend", "sequential")
cli(7, "run-speed-zero", "error", "run", "--speed", "0", "--no-figures", match=r"speed")
# "none" is a route section's "no irregularity", not a spectrum of a ride evaluation
cli(7, "compare-track-none", "error", "compare", "paper", "paper", "--track", "none", "--no-figures",
    "--jobs", "1", match=r"unknown track spectrum 'none'")
cli(7, "run-track-none", "error", "run", "--track", "none", "--no-figures", match=r"unknown track spectrum")
cli(7, "sweep-series-pair-cli", "ok", "sweep", "c_p_y", "--from", "0", "--to", "0", "--steps", "1",
    "--design", "{tmp}/d.toml", "--no-figures", "--json", "--jobs", "1", "--backend", "sequential",
    files={"d.toml": design_text(pline("c_s_y", "0.0"))})


# ---- class 8: a study store that trusts its contents -----------------------


def _store_case(tamper, expect_rejected=True):
    """An 8-row Ishigami batch stored in chunks of 4, the store tampered, the batch run
    again: the result is bit-identical to the untampered one."""

    def fn(tmp):
        from SALib.test_functions import Ishigami

        from ridecore.engine import EvaluationStore, VectorFunction, evaluate_batch

        names = ("x1", "x2", "x3")
        fn_ = VectorFunction(lambda x: Ishigami.evaluate(np.asarray(x, dtype=float)[None, :]), names)
        X = np.linspace(-1, 1, 24).reshape(8, 3)
        path = tmp / "ev.jsonl"
        ref = evaluate_batch(fn_, X, store=EvaluationStore(path, "k", ["y"], names), backend="sequential",
                             progress=False, chunk_size=4)
        tamper(path)
        store = EvaluationStore(path, "k", ["y"], names)
        again = evaluate_batch(fn_, X, store=store, backend="sequential", progress=False, chunk_size=4)
        assert np.array_equal(again.Y, ref.Y, equal_nan=True), (again.Y, ref.Y)
        assert again.ok.tolist() == ref.ok.tolist()
        if expect_rejected:
            assert again.n_computed >= 4 or again.n_rejected >= 1, again.summary()
        return None

    return fn


def _edit_line(i, edit):
    def tamper(path):
        lines = path.read_text().splitlines()
        rec = json.loads(lines[i])
        lines[i] = edit(rec)
        path.write_text("\n".join(lines) + "\n")

    return tamper


def _raw(text_fn):
    def tamper(path):
        path.write_bytes(text_fn(path.read_bytes()))

    return tamper


api(8, "store-y-nan-token", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, y=[float("nan")])))))
api(8, "store-y-string", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, y=["1.0"])))))
api(8, "store-y-overflow", "ok", _store_case(_edit_line(2, lambda r: json.dumps(r).replace(
    json.dumps(r["y"][0]), "1e999"))))
api(8, "store-row-negative", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, row=-1)))))
api(8, "store-row-huge", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, row=10 ** 30)))))
api(8, "store-row-bool", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, row=True)))))
api(8, "store-row-float", "ok", _store_case(_edit_line(2, lambda r: json.dumps(dict(r, row=1.0)))))
api(8, "store-x-too-long", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, x=r["x"] + [0.0])))))
api(8, "store-forged-failure", "ok", _store_case(_edit_line(1, lambda r: json.dumps(
    dict(r, y=[None], error="bogus: forged")))))
api(8, "store-conflicting-duplicate", "ok", _store_case(lambda p: p.write_text(
    p.read_text() + json.dumps(dict(json.loads(p.read_text().splitlines()[1]), y=[123.0])) + "\n")))
# an extra key in an otherwise valid row changes nothing: the row is the same
api(8, "store-extra-key", "ok", _store_case(_edit_line(1, lambda r: json.dumps(dict(r, evil=1))),
                                            expect_rejected=False))
api(8, "store-megabyte-garbage-line", "ok", _store_case(_raw(lambda b: b + b"x" * (1 << 20) + b"\n")))
api(8, "store-invalid-utf8-line", "ok", _store_case(_raw(lambda b: b + b"\xff\xfe{\n")))
api(8, "store-cut-in-the-middle", "ok", _store_case(_raw(lambda b: b[: len(b) // 2] + b"\n" + b[len(b) // 2:]
                                                         .split(b"\n", 1)[1])))
api(8, "store-emptied", "ok", _store_case(_raw(lambda b: b"")))
api(8, "store-header-garbage", "error", _store_case(_edit_line(0, lambda r: '{"hash": 5}')), match=r"store|hash")
api(8, "store-header-names-changed", "error", _store_case(_edit_line(0, lambda r: json.dumps(
    dict(r, names=["a", "b", "c"])))), match=r"store|names")


def _stale_lock(path):
    # a lock file left by a killed run: nobody holds its flock, so the store opens
    path.with_name(path.name + ".lock").write_text("")


api(8, "store-stale-lock-file", "ok", _store_case(_stale_lock, expect_rejected=False))


def _store_is_folder(tmp):
    from ridecore.engine import EvaluationStore

    (tmp / "ev.jsonl").mkdir()
    return EvaluationStore(tmp / "ev.jsonl", "k", ["y"], ("x1",)).load()


api(8, "store-is-a-folder", "error", _store_is_folder, match=r"ev.jsonl")


def _resume_tampered(tamper):
    """A small Sobol' study, its store tampered, resumed: the indices are the
    untampered run's, bit for bit."""
    base = ["sensitivity", "{tmp}/s.toml", "--json", "--no-figures", "--jobs", "1", "--backend",
            "sequential", "--out", "{tmp}/out"]

    def argv(tmp):
        args = [a.format(tmp=tmp) for a in base]
        with contextlib.redirect_stdout(io.StringIO()) as buf, contextlib.redirect_stderr(io.StringIO()):
            assert ride_main(args) == 0
        first = strict_json(buf.getvalue())
        (tmp / "first.json").write_text(json.dumps(first["indices"]))
        store = Path(first["output_dir"]) / "evaluations.jsonl"
        tamper(store)
        return args + ["--resume"]

    return argv


def _same_indices(tmp, out, js):
    assert js["indices"] == json.loads((tmp / "first.json").read_text())


for _id, _tamper in [
    ("resume-store-row-wrong-length", _edit_line(3, lambda r: json.dumps(dict(r, y=r["y"] * 3)))),
    ("resume-store-forged-y", _edit_line(5, lambda r: json.dumps(dict(r, x=[v * 1.5 for v in r["x"]])))),
    ("resume-store-cut-last-line", _raw(lambda b: b[:-7])),
    ("resume-store-garbage-lines", _raw(lambda b: b + b"[]\n{}\nnull\n42\n")),
]:
    CASES.append(Case(8, _id, "ok", argv=_resume_tampered(_tamper), files={"s.toml": SMALL_STUDY},
                      check=_same_indices, out=False))


# ---- class 9: output that is not what it says ------------------------------

TRC_HEADER = "UNL×4\tUNR×4\tXL×4\tALL×4\tALR×4\tG×4\tCAV\tCAL\tTW×4\tV\tGF"


def _trc(rows_fn, header=TRC_HEADER):
    """The shipped TRC sample with its data rows replaced by rows_fn(rows)."""
    sample = ridecore.track.trc_sample_path()
    lines = sample.read_text(encoding="utf-8").splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("UNL"))
    return "\n".join(lines[:at] + [header] + rows_fn(lines[at + 1:])) + "\n"


def _zero_column(rows, col=0):
    out = []
    for r in rows:
        v = r.split()
        v[col] = "0"
        out.append("\t".join(v))
    return out


def _cell(rows, i, value):
    v = rows[i].split()
    v[1] = value
    return rows[:i] + ["\t".join(v)] + rows[i + 1:]


T = "{tmp}/t.txt"
cli(9, "psd-header-only", "error", "psd", T, "--no-figures", files={"t.txt": _trc(lambda r: [])},
    match=r"t.txt")
cli(9, "psd-three-rows", "error", "psd", T, "--no-figures", files={"t.txt": _trc(lambda r: r[:3])},
    match=r"t.txt|nperseg")
cli(9, "psd-constant-column", "error", "psd", T, "--no-figures", "--json",
    files={"t.txt": _trc(lambda r: _zero_column(r, 0))}, match=r"UNL|vertical|t.txt")
cli(9, "psd-nan-cell", "error", "psd", T, "--no-figures", files={"t.txt": _trc(lambda r: _cell(r, 5, "nan"))},
    match=r"t.txt.*line")
cli(9, "psd-inf-cell", "error", "psd", T, "--no-figures", files={"t.txt": _trc(lambda r: _cell(r, 5, "inf"))},
    match=r"t.txt.*line")
cli(9, "psd-text-cell", "error", "psd", T, "--no-figures", files={"t.txt": _trc(lambda r: _cell(r, 5, "abc"))},
    match=r"t.txt.*row 5, column 2")
cli(9, "psd-ragged-row", "error", "psd", T, "--no-figures",
    files={"t.txt": _trc(lambda r: r[:5] + ["1\t2\t3"] + r[5:])}, match=r"t.txt.*line")
cli(9, "psd-missing-column", "error", "psd", T, "--no-figures",
    files={"t.txt": _trc(lambda r: r, header=TRC_HEADER.replace("UNR", "UNX"))}, match=r"UNR")
cli(9, "psd-binary-file", "error", "psd", T, "--no-figures", files={"t.txt": bytes(range(256)) * 8},
    match=r"t.txt")
cli(9, "psd-nperseg-one-below-length", "ok", "psd", T, "--nperseg", "16", "--json", "--no-figures",
    files={"t.txt": _trc(lambda r: r[:64])})
cli(9, "psd-band-ends-at-nyquist", "ok", "psd", str(ridecore.track.trc_sample_path()), "--band", "0.01",
    "1.2376", "--json", "--no-figures")
# a repeated output is listed once (frf.csv has one seat_z column)
cli(9, "frf-duplicate-outputs", "ok", "frf", "--output", "seat_z,seat_z", "--no-figures",
    check=lambda tmp, out, js: _one_column_each(tmp, "frf.csv"))
cli(9, "frf-unknown-output", "error", "frf", "--output", "seat_zz", "--no-figures", match=r"did you mean")
cli(9, "frf-json-lowest-band", "ok", "frf", "--f-min", "0.1", "--f-max", "0.2", "--points", "3", "--json",
    "--no-figures")
cli(9, "sweep-duplicate-outputs", "error", "sweep", "k_23_z", "--from", "2e4", "--to", "3e4", "--steps", "2",
    "--output", "a_v", "a_v", "--no-figures", "--jobs", "1", match=r"a_v")
cli(9, "sweep-unknown-output", "error", "sweep", "k_23_z", "--from", "2e4", "--to", "3e4", "--steps", "2",
    "--output", "a_vv", "--no-figures", match=r"did you mean 'a_v'")
cli(9, "run-json-strict-heavy-carbody", "ok", "run", "{tmp}/d.toml", "--json", "--no-figures",
    files={"d.toml": design_text(pline("k_23_z", "1.0e8"))})
cli(9, "compare-json-strict", "ok", "compare", "paper", "paper-soft-primary", "--json", "--no-figures",
    "--jobs", "1")
cli(9, "list-parameters-no-match", "error", "list", "parameters", "zzzz-nothing", out=False,
    match=r"PATTERN.*'zzzz-nothing'")
api(9, "write-json-nan-nested-list", "error",
    lambda t: ridecore.write_json(t / "x.json", {"a": [[1.0, float("nan")]]}), match=r"x.json.*finite")
api(9, "write-json-numpy-inf", "error",
    lambda t: ridecore.write_json(t / "x.json", {"a": np.array([1.0, np.inf])}), match=r"x.json.*finite")
api(9, "json-text-nan", "error", lambda t: ridecore.json_text({"a": float("nan")}), match=r"finite")
api(9, "fit-power-law-zeros", "error",
    lambda t: ridecore.track.fit_power_law(np.linspace(0.1, 0.5, 5), np.zeros(5)), match=r"PSD bins")


def _one_column_each(tmp, name):
    (path,) = (tmp / "out").rglob(name)
    header = path.read_text().splitlines()[0].split(",")
    assert len(header) == len(set(header)), header


# ---- class 10: files and folders -------------------------------------------

cli(10, "run-parent-path-missing", "error", "run", "../paper", "--no-figures", match=r"\.\./paper")
cli(10, "run-bare-name-with-suffix", "error", "run", "paper.toml", "--no-figures", match=r"paper.toml")
cli(10, "run-not-toml", "error", "run", "/etc/passwd", "--no-figures", match=r"/etc/passwd")
cli(10, "run-empty-name", "error", "run", "", "--no-figures", match=r"design")
cli(10, "run-space-name", "error", "run", " ", "--no-figures", match=r"design")
cli(10, "run-nul-byte", "error", "run", "pa\x00per", "--no-figures", match=r"design|null")
cli(10, "run-traversal-name", "error", "run", "designs/../../../../etc/passwd", "--no-figures",
    match=r"passwd")
cli(10, "compare-missing-second", "error", "compare", "paper", "{tmp}/nowhere.toml", "--no-figures",
    match=r"nowhere.toml")
cli(10, "sensitivity-traversal", "error", "sensitivity", "../../studies/presets/seat", "--no-figures",
    match=r"seat")
cli(10, "optimise-traversal", "error", "optimise", "../optimise/presets/seat", "--no-figures", match=r"seat")
cli(10, "uncertainty-traversal-scatter", "error", "uncertainty", "paper", "../x/scatter", "--no-figures",
    match=r"scatter")
cli(10, "out-is-a-file", "error", "run", "--no-figures", "--out", "{tmp}/file", out=False,
    files={"file": "x"}, match=r"--out.*folder")
cli(10, "out-under-a-file", "error", "run", "--no-figures", "--out", "{tmp}/file/sub", out=False,
    files={"file": "x"}, match=r"file")
cli(10, "out-unwritable", "error", "run", "--no-figures", "--out", "/proc/probe", out=False, match=r"/proc")
cli(10, "sweep-bad-dpi", "error", "sweep", "k_23_z", "--from", "1e4", "--to", "2e4", "--steps", "2", "--dpi",
    "5", match=r"dpi")
cli(10, "sweep-bad-figure-format", "error", "sweep", "k_23_z", "--from", "1e4", "--to", "2e4", "--steps", "2",
    "--figure-format", "gif", match=r"figure-format|gif")
cli(10, "run-bad-axis-factors", "error", "run", "--axis-factors", "iso", match=r"axis")
cli(10, "compare-jobs-zero", "error", "compare", "paper", "paper", "--jobs", "0", "--no-figures",
    match=r"jobs")
cli(10, "simulate-seed-negative", "error", "simulate", "--seed", "-1", "--no-figures",
    match=r"--seed: expected a non-negative integer, got -1$")
cli(10, "pareto-one-objective", "error", "pareto", "seat", "--objectives", "a_v", "--no-figures",
    match=r"objectives")
cli(10, "pareto-repeated-objective", "error", "pareto", "seat", "--objectives", "a_v,a_v", "--no-figures",
    match=r"objectives|a_v")
cli(10, "pareto-budget-zero", "error", "pareto", "seat", "--budget", "0", "--no-figures", match=r"budget")
cli(10, "uncertainty-seed-negative", "error", "uncertainty", "paper", SC, "--seed", "-1", "--no-figures",
    files={"sc.toml": SCATTER}, match=r"seed")
cli(10, "uncertainty-degree-zero", "error", "uncertainty", "paper", SC, "--method", "pce", "--degree", "0",
    "--no-figures", files={"sc.toml": SCATTER}, match=r"degree")
cli(10, "sensitivity-resume-nothing", "error", "sensitivity", "{tmp}/s.toml", "--resume", "--no-figures",
    files={"s.toml": SMALL_STUDY}, match=r"resume|run")
cli(10, "optimise-resume-file", "error", "optimise", "seat", "--resume", "{tmp}/file", "--no-figures",
    files={"file": "x"}, match=r"resume")


def _planted_symlink(tmp):
    """A resumed study must not write its report through a symlink planted in its folder."""
    args = ["sensitivity", str(tmp / "s.toml"), "--json", "--no-figures", "--jobs", "1", "--backend",
            "sequential", "--out", str(tmp / "out")]
    with contextlib.redirect_stdout(io.StringIO()) as buf, contextlib.redirect_stderr(io.StringIO()):
        assert ride_main(args) == 0
    folder = Path(strict_json(buf.getvalue())["output_dir"])
    victim = tmp / "victim.txt"
    victim.write_text("precious\n")
    for name in ("indices.json", "results.csv"):
        target = folder / name
        if target.exists():
            target.unlink()
            target.symlink_to(victim)
    return args + ["--resume"]


def _victim_untouched(tmp, out, js):
    assert (tmp / "victim.txt").read_text() == "precious\n"


# the refusal comes after the resumed rows are read, so the folder may change; the victim must not
cli_fn(10, "resume-through-planted-symlink", "error", _planted_symlink, files={"s.toml": SMALL_STUDY},
       out=False, match=r"symbolic link", check=_victim_untouched, keep_out=False)


# ---------------------------------------------------------------------------
# running a case
# ---------------------------------------------------------------------------


class Hang(BaseException):
    """Raised by SIGALRM: a case ran past CASE_LIMIT_S (BaseException, so that no
    ``except Exception`` in the code under test swallows it)."""


@dataclass
class Outcome:
    kind: str  # error, usage, ok, failure, or: traceback, hang, bad-error, leftover, nonfinite, check
    detail: str = ""


def _snapshot(root: Path) -> dict:
    if not root.exists():
        return {}
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns)
            for p in sorted(root.rglob("*")) if not p.is_symlink()}


@contextlib.contextmanager
def _uncertainty_registered():
    """``ride uncertainty`` through ridecore.cli.main even where the installed entry
    points (pyproject.toml) do not list it yet."""
    from ridecore import cli as cli_mod

    orig = cli_mod.subcommand_modules
    mods = orig()
    if UNCERTAINTY_MODULE in mods:
        yield
        return
    cli_mod.subcommand_modules = lambda: (*mods, UNCERTAINTY_MODULE)
    try:
        yield
    finally:
        cli_mod.subcommand_modules = orig


def _check_written(root: Path) -> str:
    """'' when every JSON under root is strict and finite and no CSV or text report
    holds nan/inf; else what is wrong."""
    bad = re.compile(r"(?i)(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])")
    for p in sorted(root.rglob("*")):
        if not p.is_file() or p.is_symlink():
            continue
        if p.suffix == ".json":
            try:
                strict_json(p.read_text())
            except (ValueError, AssertionError) as err:
                return f"{p.name}: {err}"
        elif p.suffix in (".csv", ".md", ".txt") and bad.search(p.read_text(errors="replace")):
            return f"{p.name}: non-finite value {bad.search(p.read_text(errors='replace')).group(0)!r}"
    return ""


def _run_cli(case: Case, tmp: Path) -> Outcome:
    argv = case.argv(tmp) if callable(case.argv) else [a.format(tmp=tmp) for a in case.argv]
    out = tmp / "out"
    if case.out and "--out" not in argv and argv[0] != "list":
        argv = [*argv, "--out", str(out)]
    before = _snapshot(out)
    stdout, stderr = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            rc = ride_main(argv)
    except Hang:
        raise
    except BaseException as exc:  # noqa: BLE001 - anything escaping main() is the finding
        return Outcome("traceback", f"{type(exc).__name__}: {exc}"[:300])
    err = stderr.getvalue()
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    if "Traceback" in err:
        return Outcome("traceback", err[-300:])
    if rc == 2:
        if case.check is not None:
            try:
                case.check(tmp, "", None)
            except Hang:
                raise
            except BaseException as exc:  # noqa: BLE001
                return Outcome("check", f"{type(exc).__name__}: {exc}"[:300])
        if case.keep_out and _snapshot(out) != before:
            return Outcome("leftover", f"{out} changed by a refused command: {err.strip()[:200]}")
        errors = [ln for ln in lines if ln.startswith("ride: error: ")]
        # progress bars and notes ("ride: resuming ...") may come first; the error is one line, the last
        if len(errors) == 1 and errors == lines[-1:]:
            return Outcome("error", errors[0])
        if lines and re.match(r"ride \S+: error: ", lines[-1]) and lines[0].startswith("usage:"):
            return Outcome("usage", lines[-1])
        return Outcome("bad-error", err.strip()[:300])
    if rc != 0:
        return Outcome("bad-error", f"exit code {rc}: {err.strip()[:300]}")
    text = stdout.getvalue()
    js = None
    if "--json" in argv or "json" in argv:
        try:
            js = strict_json(text)
        except (ValueError, AssertionError) as exc:
            return Outcome("nonfinite", f"stdout: {exc}"[:300])
    elif re.search(r"(?i)(?<![\w.])[-+]?(nan|inf|infinity)(?![\w])", text):
        return Outcome("nonfinite", f"stdout: {text[:300]}")
    for root in {out, *(p.parent for p in tmp.rglob("run.json"))}:
        if root.exists() and (msg := _check_written(root)):
            return Outcome("nonfinite", msg)
    if case.check is not None:
        try:
            case.check(tmp, text, js)
        except Hang:
            raise
        except BaseException as exc:  # noqa: BLE001
            return Outcome("check", f"{type(exc).__name__}: {exc}"[:300])
    return Outcome("ok", "")


def _run_api(case: Case, tmp: Path) -> Outcome:
    from ridecore.engine import Failure

    try:
        value = case.api(tmp)
    except Hang:
        raise
    except RideCoreError as err:
        text = str(err)
        if not text or "\n" in text:
            return Outcome("bad-error", f"{type(err).__name__}: {text!r}"[:300])
        return Outcome("error", f"{type(err).__name__}: {text}")
    except AssertionError as exc:
        return Outcome("check", f"{exc}"[:300] or traceback.format_exc(limit=-2)[-300:])
    except BaseException as exc:  # noqa: BLE001 - anything else is the finding
        return Outcome("traceback", f"{type(exc).__name__}: {exc}"[:300])
    fails = value if isinstance(value, list) else [value] if isinstance(value, Failure) else []
    if fails:
        assert all(isinstance(f, Failure) for f in fails)
        return Outcome("failure", "; ".join(f"{f.kind}: {f.reason}" for f in fails))
    return Outcome("ok", "")


def probe(case: Case, tmp: Path) -> Outcome:
    """Run one case in tmp under the SIGALRM limit, in tmp as the working folder."""
    for name, content in case.files.items():
        p = tmp / name
        p.parent.mkdir(parents=True, exist_ok=True)
        (p.write_bytes if isinstance(content, bytes) else p.write_text)(content)

    def on_alarm(signum, frame):
        raise Hang()

    old = signal.signal(signal.SIGALRM, on_alarm)
    limit = case.limit_s or CASE_LIMIT_S
    signal.alarm(limit)
    try:
        with contextlib.chdir(tmp), _uncertainty_registered(), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # warnings are the evaluation's notes, not the verdict
            return _run_cli(case, tmp) if case.argv is not None else _run_api(case, tmp)
    except Hang:
        return Outcome("hang", f"no result within {limit} s")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def verdict(case: Case, outcome: Outcome) -> str:
    """'' when the outcome is the expected one, else why not."""
    if outcome.kind != case.expect:
        return f"expected {case.expect}, got {outcome.kind}: {outcome.detail}"
    if case.match and not re.search(case.match, outcome.detail):
        return f"{outcome.kind} without {case.match!r}: {outcome.detail}"
    return ""


def _params():
    seen = set()
    for c in CASES:
        assert (c.cls, c.id) not in seen, c.id
        seen.add((c.cls, c.id))
        marks = [pytest.mark.xfail(strict=True, reason=c.xfail)] if c.xfail else []
        yield pytest.param(c, id=f"class{c.cls}-{c.id}", marks=marks)


@pytest.mark.parametrize("case", list(_params()))
def test_hostile_case(case, tmp_path):
    outcome = probe(case, tmp_path)
    why = verdict(case, outcome)
    assert not why, why


def main() -> int:
    """Run every case and print the tally per class; 1 if anything is neither a clean
    error nor an ok result as expected."""
    tally: dict[int, dict[str, int]] = {}
    others = []
    for case in CASES:
        with tempfile.TemporaryDirectory() as d:
            outcome = probe(case, Path(d))
        why = verdict(case, outcome)
        t = tally.setdefault(case.cls, {"tried": 0, "error": 0, "ok": 0, "other": 0})
        t["tried"] += 1
        if why:
            t["other"] += 1
            others.append(f"class {case.cls} {case.id}{' (known: ' + case.xfail + ')' if case.xfail else ''}: "
                          f"{why}")
        else:
            t["error" if outcome.kind in ("error", "usage", "failure") else "ok"] += 1
        print(f"class {case.cls:2d} {case.id:40s} {outcome.kind:10s} {'' if not why else 'UNEXPECTED'}",
              flush=True)
    print("\nclass  tried  clean errors  ok  other")
    for cls in sorted(tally):
        t = tally[cls]
        print(f"{cls:5d}  {t['tried']:5d}  {t['error']:12d}  {t['ok']:2d}  {t['other']:5d}")
    total = {k: sum(t[k] for t in tally.values()) for k in ("tried", "error", "ok", "other")}
    print(f"  all  {total['tried']:5d}  {total['error']:12d}  {total['ok']:2d}  {total['other']:5d}")
    for line in others:
        print(line)
    return 1 if others else 0


if __name__ == "__main__":
    sys.exit(main())
