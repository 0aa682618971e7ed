"""The ``ride`` command line: ``main(argv=None) -> int``.

Each subcommand lives in its own module exposing ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``.  ridecore's own are listed
here; the packages above it (``studies``, ``optimise``) contribute theirs through
the ``ridecore.commands`` entry points of their distribution (pyproject.toml), so
ridecore never names or imports them (the layer rule, tests/test_layers.py).
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import os
import re
import sys

from .._outputs import recording_command
from .._validation import RideCoreError

__all__ = ["main", "OWN_MODULES", "ENTRY_POINT_GROUP", "subcommand_modules"]

#: ridecore's own subcommand modules
OWN_MODULES = (
    "ridecore.cli._run",
    "ridecore.cli._psd",
    "ridecore.cli._compare",
    "ridecore.cli._simulate",
    "ridecore.cli._list",
    "ridecore.cli._frf",
    "ridecore.cli._map",
    "ridecore.cli._modes",
)
#: the entry-point group through which other packages add subcommands
ENTRY_POINT_GROUP = "ridecore.commands"


def subcommand_modules() -> tuple[str, ...]:
    """Every subcommand module: ridecore's own, then the registered ones."""
    from importlib.metadata import entry_points

    extra = tuple(ep.value for ep in entry_points(group=ENTRY_POINT_GROUP))
    return OWN_MODULES + tuple(m for m in extra if m not in OWN_MODULES)


def _version() -> str:
    """The installed distribution's version (importlib.metadata)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ridecore")
    except PackageNotFoundError:  # run from a source tree that was never installed
        return "unknown (not installed)"


class _Parser(argparse.ArgumentParser):
    """argparse's parser, whose refusal of an unknown option names the closest known
    ones (``--sped``: did you mean ``--speed``?) of the command given."""

    subcommands: dict[str, argparse.ArgumentParser] = {}

    def error(self, message: str):
        m = re.match(r"unrecognized arguments: (.*)", message)
        if m:
            known = list(self._option_string_actions)
            argv = getattr(self, "_argv", ())
            for name, p in self.subcommands.items():
                if name in argv:
                    known += list(p._option_string_actions)
                    break
            hints = []
            for tok in m.group(1).split():
                if tok.startswith("-"):
                    close = difflib.get_close_matches(tok.split("=", 1)[0], known, n=3, cutoff=0.8)
                    if close:
                        hints.append(f"{tok}: did you mean {' or '.join(close)}?")
            if hints:
                message = f"{message} ({'; '.join(hints)})"
        super().error(message)


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="ride",
        description="Railway ride comfort: track-vehicle-human model, ISO 2631-1 metrics, "
        "sensitivity analysis and optimisation.",
    )
    parser.add_argument("--version", action="version", version=f"ride (ridecore) {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    subs: dict[str, argparse.ArgumentParser] = {}
    parser.subcommands = subs
    for modname in subcommand_modules():
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as err:
            if err.name != modname:
                raise
            continue  # registered but not importable here; tests/test_cli.py checks all are present
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        subs[mod.NAME] = p
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``ride`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    parser = _build_parser()
    parser._argv = tuple(argv)  # the command given, for the suggestion of a misspelt option
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its one-line usage error
        return int(exc.code or 0)
    try:
        with recording_command(["ride", *argv]):  # the command line every file written records
            return int(args._run(args) or 0)
    except RideCoreError as err:
        print(f"ride: error: {err}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # stdout closed early (``ride ... | head``): quiet, as Unix tools are
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):  # stdout without a file descriptor (captured in-process)
            pass
        return 141
    except OSError as err:  # unreadable files, folders given as files, a full disk, ...
        where = f"{err.filename}: " if err.filename else ""
        print(f"ride: error: {where}{err.strerror or err}", file=sys.stderr)
        return 2
    except ValueError as err:  # malformed input a parser refused
        print(f"ride: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ride: interrupted", file=sys.stderr)
        return 130
