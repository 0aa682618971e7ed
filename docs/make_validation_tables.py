"""Regenerate the tables of docs/VALIDATION.md: the paper design's metrics and how
each gap-filling assumption moves them.  Run:

    python docs/make_validation_tables.py           # print the tables
    python docs/make_validation_tables.py --write   # replace them in docs/VALIDATION.md
    python docs/make_validation_tables.py --check   # exit 1 if docs/VALIDATION.md differs

A table of the doc is the block of consecutive ``|`` lines that starts with the
generated table's header line; the text around the tables is not touched.
tests/test_validation_tables.py runs the check.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import ridecore
from ridecore.track import PaperPowerLaw

DOC = Path(__file__).with_name("VALIDATION.md")

KEYS = ("a_wz", "a_wy", "a_v", "vsth_peak_hz", "vbth_peak_hz", "sperling_z", "sperling_y")

#: the assumed parameters (not in the paper) of the one-at-a-time table
ASSUMED = ("lambda_e", "k_23_y", "c_23_y", "k_34_y", "k_34_x", "k_45_y", "c_45_y", "b_45", "Z_45",
           "k_56_y", "c_56_y", "k_56_x", "b_56", "k_H", "f_11", "f_22")


def row(label, m):
    return f"| {label} | " + " | ".join(f"{getattr(m, k):.3f}" for k in KEYS) + f" | {m.comfort} |"


def variant_table(d) -> str:
    """The variants table (VALIDATION.md §4): every assumption of the paper design
    switched one at a time."""
    lines = ["| variant | " + " | ".join(KEYS) + " | comfort |", "|---|" + "---|" * (len(KEYS) + 1)]
    lines.append(row("paper design on the paper's basis", ridecore.evaluate(d)))
    variants = [
        ("axis factors iso-comfort-seat (k_y = 1)", d, {"axis_factors": "iso-comfort-seat"}),
        ("frequency range 0.5-80 Hz, between band edges", d.with_settings(f_min_hz=0.5), {}),
        ("the standard's basis (iso2631-1-comfort, shipped default)", d.with_settings(basis="iso2631-1-comfort"), {}),
        ("ISO 2631-1 health basis (iso2631-1-health)", d.with_settings(basis="iso2631-1-health"), {}),
        ("lateral cross: swap Table 6 rows", d.with_settings(lateral_cross="swap"), {}),
        ("lateral cross: uncorrelated rails", d.with_settings(lateral_cross="uncorrelated"), {}),
        ("track elements: none (rigid track)", d.with_settings(track_elements="none"), {}),
        ("track elements: one per wheelset", d.with_settings(track_elements="per-wheelset"), {}),
        ("track FRA class 4", d, {"track": "fra4"}),
        ("track ORE B176 high", d, {"track": "ore-high"}),
    ]
    for label, dd, kw in variants:
        lines.append(row(label, ridecore.evaluate(dd, **kw)))
    # Table 6 read as cm^2/(cycle/m) instead of mm^2/(cycle/m): C x 100
    p = PaperPowerLaw()
    cm = PaperPowerLaw(
        vertical_C=p.vertical_C * 100, vertical_n=p.vertical_n,
        vertical_cross_C=p.vertical_cross_C * 100, vertical_cross_n=p.vertical_cross_n,
        lateral_C=p.lateral_C * 100, lateral_n=p.lateral_n,
        lateral_cross_C=p.lateral_cross_C * 100, lateral_cross_n=p.lateral_cross_n,
        name="paper-cm2",
    )
    lines.append(row("Table 6 C read as cm^2/(cycle/m)", ridecore.evaluate(d, track=cm)))
    return "\n".join(lines)


def sensitivity_table(d) -> str:
    """The one-at-a-time table (VALIDATION.md §4): each assumed parameter halved and doubled."""
    lines = ["| assumed parameter | value | x0.5: a_wz, a_wy, a_v | x2: a_wz, a_wy, a_v |", "|---|---|---|---|"]
    for name in ASSUMED:
        v = d[name]
        cells = []
        for f in (0.5, 2.0):
            try:
                m = ridecore.evaluate(d.with_overrides({name: v * f if v else 0.1 * f}))
                cells.append(f"{m.a_wz:.3f}, {m.a_wy:.3f}, {m.a_v:.3f}")
            except ridecore.RideCoreError as err:
                cells.append(f"({type(err).__name__})")
        lines.append(f"| {name} | {v:g} | {cells[0]} | {cells[1]} |")
    return "\n".join(lines)


def tables() -> list[str]:
    """The generated tables, in the doc's order, each as its lines joined by newlines
    (no trailing newline).  The runs' notes and warnings (clipped cross-PSD, a bump
    stop hit on FRA class 4) are silenced: the doc discusses them."""
    d = ridecore.load_design("paper").with_settings(basis="paper")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return [variant_table(d), sensitivity_table(d)]


def render(generated: list[str] | None = None) -> str:
    """The generated markdown (what the script prints): the tables separated by a blank line."""
    return "\n\n".join(tables() if generated is None else generated) + "\n"


def doc_table(text: str, table: str) -> tuple[int, int] | None:
    """(first, end) line indices of the table of ``text`` that starts with the header
    line of ``table``: the block of consecutive lines beginning with ``|``.  None if
    the header is not in the text; ValueError if it is there more than once."""
    header = table.split("\n", 1)[0]
    lines = text.split("\n")
    at = [i for i, line in enumerate(lines) if line == header]
    if not at:
        return None
    if len(at) > 1:
        raise ValueError(f"table header {header!r}: expected once in the doc, found {len(at)} times")
    end = at[0]
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return at[0], end


def stale(text: str, generated: list[str]) -> list[str]:
    """Header lines of the generated tables that the doc ``text`` lacks or holds
    with other lines (empty when the doc is up to date)."""
    lines = text.split("\n")
    out = []
    for table in generated:
        span = doc_table(text, table)
        if span is None or "\n".join(lines[span[0]:span[1]]) != table:
            out.append(table.split("\n", 1)[0])
    return out


def replace(text: str, generated: list[str]) -> str:
    """``text`` with each of its tables replaced by the generated one (by header line).
    Raises ValueError for a table whose header is not in the text."""
    for table in generated:
        span = doc_table(text, table)
        if span is None:
            raise ValueError(f"table header {table.split(chr(10), 1)[0]!r} not found in the doc")
        lines = text.split("\n")
        text = "\n".join(lines[: span[0]] + table.split("\n") + lines[span[1]:])
    return text


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help=f"exit 1 if the tables of {DOC.name} differ")
    mode.add_argument("--write", action="store_true", help=f"replace the tables in {DOC.name}")
    args = ap.parse_args(argv)
    generated = tables()
    if not (args.check or args.write):
        sys.stdout.write(render(generated))
        return 0
    text = DOC.read_text(encoding="utf-8")
    if args.write:
        new = replace(text, generated)
        if new != text:
            DOC.write_text(new, encoding="utf-8")
        print(f"{DOC}: {'updated' if new != text else 'up to date'}")
        return 0
    bad = stale(text, generated)
    for header in bad:
        print(f"{DOC}: table {header!r} differs from what {Path(__file__).name} writes; "
              f"run python docs/{Path(__file__).name} --write", file=sys.stderr)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
