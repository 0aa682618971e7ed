"""The numbers a newcomer sees agree wherever they are printed (issue 17).

Every place that prints a working-space ratio (3 sigma deflection over the travel to
the bump stop) -- `ride run`'s table and JSON, `ride simulate`'s table, JSON and
warning -- prints the one number of ridecore.evaluate.
"""

from __future__ import annotations

import json
import re

import pytest

from ridecore.cli import main

#: a short simulation: the working-space ratio is the frequency domain's, so the record
#: length does not matter for it (300 m at 500 Hz runs in about a second)
SIM = ["--length", "300", "--seed", "1", "--fs", "500", "--no-figures"]
STAGES = ("primary_z", "bolster_z")


def _run(capsys, argv):
    assert main(argv) == 0
    return capsys.readouterr()


def _run_table_ratios(text: str) -> dict[str, str]:
    return dict(re.findall(r"(\w+_z) 3-sigma / travel to bump stop\s+([\d.]+)", text))


def _simulate_table_ratios(text: str) -> dict[str, str]:
    return dict(re.findall(r"(\w+_z) +clearance.*3 sigma / travel to bump stop = ([\d.]+)", text))


@pytest.mark.parametrize("track", ["paper", "fra4"])
def test_every_working_space_ratio_is_ride_runs(track, tmp_path, capsys):
    out = ["--track", track, "--out", str(tmp_path)]
    run_text = _run(capsys, ["run", "paper", "--no-figures"] + out).out
    run_json = json.loads(_run(capsys, ["run", "paper", "--no-figures", "--json"] + out).out)
    sim = _run(capsys, ["simulate", "paper"] + SIM + out)
    sim_json = json.loads(_run(capsys, ["simulate", "paper", "--json"] + SIM + out).out)

    want = run_json["working_space"]
    run_ratios, sim_ratios = _run_table_ratios(run_text), _simulate_table_ratios(sim.out)
    assert set(run_ratios) == set(sim_ratios) == set(STAGES)
    for stage in STAGES:
        # both tables print the same 3-decimal figure of the same number
        assert run_ratios[stage] == sim_ratios[stage] == f"{want[stage]:.3f}", stage
        # the simulate JSON carries it unrounded: the same float, bit for bit
        assert sim_json["working_space_3sigma"][stage] == want[stage], stage
    if track == "paper":
        # the paper design uses about a third of the primary travel (docs/VALIDATION.md)
        assert run_ratios["primary_z"] == "0.375"
        assert "3-sigma deflection" not in sim.err
        return
    # FRA class 4: the primary stops are exceeded; the warning's two lengths give the
    # printed ratio.  Each is printed to 0.1 mm, so their quotient carries a relative
    # rounding error of at most 0.05/a + 0.05/b.
    m = re.search(r"primary_z spring: 3-sigma deflection ([\d.]+) mm exceeds the ([\d.]+) mm "
                  r"travel", sim.err)
    assert m, sim.err
    a, b = float(m.group(1)), float(m.group(2))
    assert a / b == pytest.approx(want["primary_z"], rel=0.05 / a + 0.05 / b)
    assert want["primary_z"] > 1.0 and float(sim_ratios["primary_z"]) > 1.0
