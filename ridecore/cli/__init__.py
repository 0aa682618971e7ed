"""The ``ride`` command line: ``main(argv=None) -> int``.

Each subcommand lives in its own module exposing ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``.  Subcommands from
``studies`` and ``optimise`` are imported here lazily (inside ``main``) so that
``ridecore`` never imports those packages at module level.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from .._validation import RideCoreError

__all__ = ["main", "SUBCOMMAND_MODULES"]

#: modules providing a subcommand, in the order ``ride --help`` lists them
SUBCOMMAND_MODULES = (
    "ridecore.cli._run",
    "ridecore.cli._psd",
    "studies._cli_sensitivity",
    "studies._cli_sweep",
    "optimise._cli",
    "ridecore.cli._compare",
    "ridecore.cli._simulate",
)


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ride",
        description="Railway ride comfort: track-vehicle-human model, ISO 2631-1 metrics, "
        "sensitivity analysis and optimisation.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for modname in SUBCOMMAND_MODULES:
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as err:
            if err.name != modname:
                raise
            continue  # not installed in this checkout; tests/test_cli.py checks all are present
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``ride`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    parser = _build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its one-line usage error
        return int(exc.code or 0)
    try:
        return int(args._run(args) or 0)
    except RideCoreError as err:
        print(f"ride: error: {err}", file=sys.stderr)
        return 2
    except (OSError, ValueError) as err:  # unreadable files, malformed TOML, ...
        print(f"ride: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ride: interrupted", file=sys.stderr)
        return 130
