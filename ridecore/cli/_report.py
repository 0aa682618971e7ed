"""``ride report RUN_DIR``: one self-contained HTML file of a run folder (ridecore._report).

Writes ``report.html`` into the folder (``report-2.html``, ... beside an earlier one:
never overwritten): provenance, the evaluation basis, warnings and flags, every table
and figure of the folder, interactive figures (a Pareto front's points with their
parameters and design files on hover, a map, a sweep, sensitivity indices, spectra),
and the design's sourced values.  Every command that writes figures also takes
``--report`` to write it right after the run.
"""

from __future__ import annotations

__all__ = ["NAME", "HELP", "add_arguments", "run"]

NAME = "report"
HELP = "one self-contained HTML report of a run folder (tables, figures, interactive plots, provenance)"


def add_arguments(p) -> None:
    p.add_argument("run_dir", metavar="RUN_DIR", help="a folder a ride command wrote (under outputs/)")


def run(args) -> int:
    from .._report import write_report

    path = write_report(args.run_dir)
    print(f"written: {path}")
    return 0
