"""Regenerate the tables of docs/VALIDATION.md: the paper design's metrics and how
each gap-filling assumption moves them.  Run:  python docs/make_validation_tables.py
"""

from __future__ import annotations

import warnings

import ridecore
from ridecore.track import PaperPowerLaw

warnings.simplefilter("ignore")

KEYS = ("a_wz", "a_wy", "a_v", "vsth_peak_hz", "vbth_peak_hz", "sperling_z", "sperling_y")


def row(label, m):
    return f"| {label} | " + " | ".join(f"{getattr(m, k):.3f}" for k in KEYS) + f" | {m.comfort} |"


def main():
    d = ridecore.load_design("paper")
    base = ridecore.evaluate(d)
    print("| variant | " + " | ".join(KEYS) + " | comfort |")
    print("|---|" + "---|" * (len(KEYS) + 1))
    print(row("paper design as shipped", base))
    variants = [
        ("axis factors iso-comfort-seat (k_y = 1)", d, {"axis_factors": "iso-comfort-seat"}),
        ("frequency range 0.5-80 Hz", d.with_settings(f_min_hz=0.5), {}),
        ("lateral cross: swap Table 6 rows", d.with_settings(lateral_cross="swap"), {}),
        ("lateral cross: uncorrelated rails", d.with_settings(lateral_cross="uncorrelated"), {}),
        ("track elements: none (rigid track)", d.with_settings(track_elements="none"), {}),
        ("track elements: one per wheelset", d.with_settings(track_elements="per-wheelset"), {}),
        ("track FRA class 4", d, {"track": "fra4"}),
        ("track ORE B176 high", d, {"track": "ore-high"}),
    ]
    for label, dd, kw in variants:
        print(row(label, ridecore.evaluate(dd, **kw)))
    # Table 6 read as cm^2/(cycle/m) instead of mm^2/(cycle/m): C x 100
    p = PaperPowerLaw()
    cm = PaperPowerLaw(
        vertical_C=p.vertical_C * 100, vertical_n=p.vertical_n,
        vertical_cross_C=p.vertical_cross_C * 100, vertical_cross_n=p.vertical_cross_n,
        lateral_C=p.lateral_C * 100, lateral_n=p.lateral_n,
        lateral_cross_C=p.lateral_cross_C * 100, lateral_cross_n=p.lateral_cross_n,
        name="paper-cm2",
    )
    print(row("Table 6 C read as cm^2/(cycle/m)", ridecore.evaluate(d, track=cm)))
    print()
    print("| assumed parameter | value | x0.5: a_wz, a_wy, a_v | x2: a_wz, a_wy, a_v |")
    print("|---|---|---|---|")
    for name in ("lambda_e", "k_23_y", "c_23_y", "k_34_y", "k_34_x", "k_45_y", "c_45_y", "b_45", "Z_45",
                 "k_56_y", "c_56_y", "k_56_x", "b_56", "k_H", "f_11", "f_22"):
        v = d[name]
        cells = []
        for f in (0.5, 2.0):
            try:
                m = ridecore.evaluate(d.with_overrides({name: v * f if v else 0.1 * f}))
                cells.append(f"{m.a_wz:.3f}, {m.a_wy:.3f}, {m.a_v:.3f}")
            except ridecore.RideCoreError as err:
                cells.append(f"({type(err).__name__})")
        print(f"| {name} | {v:g} | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()
