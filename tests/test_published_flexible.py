"""The second coach against the published flexible-carbody studies (issue 14;
docs/VALIDATION.md section 7).

No stored copy of a flexible-carbody paper reaches its parameter table or its result
figures (VALIDATION.md 7.1), so these tests pin ridecore's own numbers on the cases the
studies run (EN 12299 positions, ORE B176 track, bending frequency 6-12 Hz, 120-200
km/h) and the published *trends* that ridecore does or does not reproduce:

* the rigid carbody is worse over the bogies than at the centre ("the critical points
  of ordinary vehicles are located at the ends of the carbody");
* a lower bending frequency worsens the centre, and raising it improves comfort;
* the centre becomes the critical point only at the lowest frequency and highest
  speed here (the published "critical point ... in the middle of the carbody" holds
  in ridecore only for f_b = 6 Hz at 200 km/h, by Sperling's W_z).

Run ``python tests/test_published_flexible.py`` to print the table of section 7.3.

Tolerances: the default frequency grid (300 points) reproduces a 20 001-point
reference within 3.4e-3 (N_MV) and 2.5e-3 (a_wz) at the sharpest case, f_b = 6 Hz at
200 km/h (a 2 % damped mode has ~2 grid points in its half-power band), and within
2.3e-4 elsewhere; the physical differences the trends rest on are >= 3 %.  So a
relative 1e-2 separates numerics from physics.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

import ridecore

DOC = Path(__file__).resolve().parents[1] / "docs" / "VALIDATION.md"

TRACK = "ore-low"
SPEEDS_KMH = (120.0, 160.0, 200.0)
#: first vertical bending frequencies, Hz: the 6-12 Hz range of the studies and the
#: rigid twin, 400 Hz (the domain's top; within 1.4e-4 of the rigid limit, FLEXIBLE.md)
BENDING_HZ = (6.0, 8.0, 10.0, 12.0, 400.0)
POSITIONS = ridecore.EN12299_POSITIONS
#: default grid error at the sharpest case against a 20 001-point reference is
#: 3.4e-3 (module docstring); trend differences are >= 3 %
REL = 1e-2

HEADER = ("| f_b, Hz | speed, km/h | a_wz centre | a_wz bogie_1 | a_wz bogie_2 "
          "| W_z centre | W_z bogie_1 | W_z bogie_2 | N_MV centre | N_MV bogie_1 | N_MV bogie_2 | worst (W_z) |")


@functools.cache
def case(f_hz: float, speed_kmh: float) -> ridecore.PositionMetrics:
    """intercity-flex at the EN 12299 positions, bending frequency ``f_hz`` (Hz), on ORE B176 low."""
    d = ridecore.load_design("intercity-flex").with_overrides({"f_3_b_hz": f_hz})
    return ridecore.position_metrics(d, POSITIONS, speed_kmh=speed_kmh, track=TRACK)


def _label(f_hz: float) -> str:
    return "rigid (400)" if f_hz == 400.0 else f"{f_hz:g}"


def table() -> str:
    """The comparison table of VALIDATION.md section 7.3 (markdown, no trailing newline)."""
    lines = [HEADER, "|" + "---|" * (HEADER.count("|") - 1)]
    for f_hz in BENDING_HZ:
        for v in SPEEDS_KMH:
            m = case(f_hz, v)
            cells = [_label(f_hz), f"{v:g}"]
            cells += [f"{x:.3f}" for x in m.a_wz] + [f"{x:.2f}" for x in m.sperling_z] + [f"{x:.2f}" for x in m.n_mv]
            cells.append(m.names[int(np.argmax(m.sperling_z))])
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _doc_table(text: str) -> str | None:
    lines = text.split("\n")
    if HEADER not in lines:
        return None
    i = end = lines.index(HEADER)
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return "\n".join(lines[i:end])


def test_validation_md_holds_the_comparison_table_as_computed():
    # the doc's numbers are these runs' numbers at the printed precision (one owner:
    # this module computes them, the doc quotes them)
    assert _doc_table(DOC.read_text(encoding="utf-8")) == table()


# --- regression pins (rel 1e-2: numerics, see the module docstring) ------------------

PINS = {  # (f_b Hz, speed km/h): centre, bogie_1, bogie_2 a_wz (m/s^2, seat, Wk) and W_z (floor)
    (400.0, 160.0): ((0.0435, 0.1077, 0.1167), (1.629, 2.183, 2.237)),
    (10.0, 160.0): ((0.0457, 0.1072, 0.1163), (1.675, 2.179, 2.235)),
    (6.0, 160.0): ((0.0547, 0.1065, 0.1161), (1.872, 2.182, 2.243)),
    (6.0, 200.0): ((0.1160, 0.1254, 0.1501), (2.549, 2.410, 2.511)),
}


@pytest.mark.parametrize("key", sorted(PINS))
def test_pinned_values(key):
    m = case(*key)
    a_wz, w_z = PINS[key]
    assert m.a_wz == pytest.approx(a_wz, rel=REL)
    assert m.sperling_z == pytest.approx(w_z, rel=REL)


# --- the published trends -----------------------------------------------------------

@pytest.mark.parametrize("v", SPEEDS_KMH)
def test_a_rigid_carbody_is_worst_over_the_bogies(v):
    """Published: "the critical points of ordinary vehicles are located at the ends of
    the carbody".  ridecore: over each bogie the seat a_wz is 1.9-2.8x the centre's (the
    carbody pitch at 1.13 Hz times the 9.5 m lever; VALIDATION.md 7.4); 1.5x keeps the
    trend's margin above the grid's 3.4e-3 and below the measured 1.88 (200 km/h)."""
    m = case(400.0, v)
    c, b1, b2 = m.a_wz
    assert min(b1, b2) > 1.5 * c
    # Sperling: the rigid twin's bogie positions are 0.41-0.61 above the centre; 0.3
    # is three comfort half-steps (W_z grades run in steps of 0.5)
    assert min(m.sperling_z[1:]) > m.sperling_z[0] + 0.3


@pytest.mark.parametrize("v", SPEEDS_KMH)
def test_a_lower_bending_frequency_worsens_the_centre_not_the_bogies(v):
    """Published: raising the bending frequency "beyond the sensitive limit" improves
    the ride.  ridecore: centre a_wz falls monotonically from 6 Hz to the rigid twin at
    every speed (W_z too, but for +0.006 from 8 to 10 Hz at 120 km/h, where the
    bogie-spacing and wheelbase filter passes 10 Hz: 0.44 against 0.07).  Over the
    bogies a_wz moves by < 2 % from 8 Hz up: the mode shape there is 0.71 against -1.22
    at the centre, but the level is the carbody pitch's, which bending does not change
    (6 Hz at 200 km/h, the mode passed by the filter, adds 5-8 %)."""
    centre_a = np.array([case(f, v).a_wz[0] for f in BENDING_HZ])
    centre_w = np.array([case(f, v).sperling_z[0] for f in BENDING_HZ])
    assert np.all(np.diff(centre_a) < 0)
    assert np.all(np.diff(centre_w) < 0.01)  # the one rise is 0.006 (docstring)
    assert centre_a[0] > 1.15 * centre_a[-1]  # 6 Hz against rigid: +18 % at 120 km/h, more above
    for i in (1, 2):
        bogie = np.array([case(f, v).a_wz[i] for f in BENDING_HZ[1:]])
        assert np.ptp(bogie) < 0.02 * bogie.max()  # measured <= 1.4 %


def test_the_centre_becomes_critical_only_at_6_hz_and_200_kmh():
    """Published: in long light carbodies (bending 6-12 Hz) "the critical point ... is in
    the middle of the carbody".  ridecore reproduces it only at f_b = 6 Hz and 200 km/h
    (floor W_z); at 8 Hz and above, and at lower speeds, a bogie position stays worst."""
    worst = {(f, v): case(f, v).names[int(np.argmax(case(f, v).sperling_z))]
             for f in BENDING_HZ for v in SPEEDS_KMH}
    assert worst.pop((6.0, 200.0)) == "centre"
    assert set(worst.values()) <= {"bogie_1", "bogie_2"}


if __name__ == "__main__":
    print(table())
