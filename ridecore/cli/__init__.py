"""The ``ride`` command line: ``main(argv=None) -> int``.

Each subcommand lives in its own module exposing ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``run(args) -> int``.  ridecore's own are listed
here; the packages above it (``studies``, ``optimise``) contribute theirs through
the ``ridecore.commands`` entry points of their distribution (pyproject.toml), so
ridecore never names or imports them (the layer rule, tests/test_layers.py).

``main`` imports a subcommand's module only when that command is parsed: the others
are listed by the ``NAME`` and ``HELP`` their source declares (string constants, read
without running the module, :func:`declared_name_help`), so ``ride --version``,
``ride --help`` and ``ride list`` do not import every command and the model behind it
(issue 25: start-up; tests/test_startup.py).
"""

from __future__ import annotations

import argparse
import ast
import difflib
import importlib
import os
import re
import sys

from .._outputs import recording_command
from .._validation import RideCoreError

__all__ = ["main", "OWN_MODULES", "ENTRY_POINT_GROUP", "subcommand_modules", "declared_name_help"]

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
    "ridecore.cli._report",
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


#: a module-level ``NAME = ...`` or ``HELP = ...`` at the start of a line
_DECLARATION = re.compile(r"^(NAME|HELP)\s*=", re.MULTILINE)


def _module_source(modname: str) -> str | None:
    """The source text of module ``modname``, found without importing it (its parent
    package is imported if it is not yet); None where it has no source file."""
    import importlib.machinery
    import importlib.util

    parent, _, child = modname.rpartition(".")
    try:
        if parent in sys.modules:
            locations = sys.modules[parent].__path__
        else:
            spec = importlib.util.find_spec(parent)
            locations = spec.submodule_search_locations if spec else None
        spec = importlib.machinery.PathFinder.find_spec(child, locations) if locations else None
        if spec is None or not isinstance(spec.loader, importlib.machinery.SourceFileLoader):
            return None
        with open(spec.origin, encoding="utf-8") as f:
            return f.read()
    except (ImportError, AttributeError, OSError, UnicodeDecodeError, ValueError):
        return None


def declared_name_help(modname: str) -> tuple[str, str] | None:
    """``(NAME, HELP)`` of subcommand module ``modname`` read from its source without
    running it: the first module-level assignment of each, where its value is a string
    literal (implicitly concatenated and parenthesised allowed).  None where either is
    missing or computed; the module is then imported to learn them."""
    text = _module_source(modname)
    if text is None:
        return None
    found: dict[str, str] = {}
    for m in _DECLARATION.finditer(text):
        if m.group(1) in found:
            continue
        lines = text[m.start():].splitlines()
        for n in range(1, min(len(lines), 12) + 1):  # the statement: the fewest lines that parse
            try:
                body = ast.parse("\n".join(lines[:n])).body
            except SyntaxError:
                continue
            node = body[0] if len(body) == 1 else None
            if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant) \
                    and isinstance(node.value.value, str):
                found[m.group(1)] = node.value.value
            break
        if m.group(1) not in found:
            return None
    return (found["NAME"], found["HELP"]) if len(found) == 2 else None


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


def _attach(p: argparse.ArgumentParser, mod) -> None:
    """Give subcommand parser ``p`` module ``mod``'s arguments and ``run``."""
    mod.add_arguments(p)
    p.set_defaults(_run=mod.run)


class _Subcommands(argparse._SubParsersAction):
    """Subparsers whose modules are imported when their command is parsed (``pending``:
    NAME -> module, listed from its declared NAME and HELP but not yet imported)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.pending: dict[str, str] = {}

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        modname = self.pending.pop(values[0], None) if values else None
        if modname is not None:
            _attach(self.choices[values[0]], importlib.import_module(modname))
        super().__call__(parser, namespace, values, option_string)


def _build_parser(*, lazy: bool = False) -> argparse.ArgumentParser:
    """The ``ride`` parser.  Every subcommand module is imported and adds its arguments,
    unless ``lazy`` (``main``'s): then a module whose NAME and HELP its source declares
    is imported only when its command is parsed."""
    parser = _Parser(
        prog="ride",
        description="Railway ride comfort: track-vehicle-human model, ISO 2631-1 metrics, "
        "sensitivity analysis and optimisation.",
    )
    parser.add_argument("--version", action="version", version=f"ride (ridecore) {_version()}")
    parser.register("action", "parsers", _Subcommands)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    subs: dict[str, argparse.ArgumentParser] = {}
    parser.subcommands = subs
    for modname in subcommand_modules():
        declared = declared_name_help(modname) if lazy else None
        if declared is not None:
            name, help_ = declared
            subs[name] = sub.add_parser(name, help=help_, description=help_)
            sub.pending[name] = modname
            continue
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as err:
            if err.name != modname:
                raise
            continue  # registered but not importable here; tests/test_cli.py checks all are present
        subs[mod.NAME] = p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        _attach(p, mod)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run ``ride`` with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    argv = sys.argv[1:] if argv is None else [str(a) for a in argv]
    parser = _build_parser(lazy=True)
    parser._argv = tuple(argv)  # the command given, for the suggestion of a misspelt option
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse has printed its one-line usage error
        return int(exc.code or 0)
    try:
        with recording_command(["ride", *argv]):  # the command line every file written records
            code = int(args._run(args) or 0)
            if code == 0 and getattr(args, "report", False):  # --report: each folder the run made
                from .._outputs import created_run_dirs
                from .._report import write_report

                for folder in created_run_dirs():
                    print(f"report: {write_report(folder)}", file=sys.stderr)
            return code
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
