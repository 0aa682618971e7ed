"""Run folders: every run writes into a new folder, never over an earlier one.

One place for what a run records about itself (:func:`run_metadata`: the ridecore
version, the command line, the design's content hash, the versions of numpy,
scipy and SALib), for strict JSON (no NaN or Infinity, which are not JSON) and
for writing files that never follow a symlink planted where a report goes.
"""

from __future__ import annotations

import contextlib
import contextvars
import csv
import errno
import json
import math
import os
import re
import shlex
import stat
import sys
import textwrap
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path

from ._validation import RideCoreError

__all__ = [
    "new_run_dir",
    "write_json",
    "write_csv",
    "write_text",
    "write_bytes",
    "json_text",
    "run_metadata",
    "design_hash",
    "recording_command",
    "DEFAULT_OUT",
    "METADATA_KEY",
    "METADATA_FILE",
    "TABLE_WIDTH",
    "wrap_text",
]

#: where runs write unless --out says otherwise (content git-ignored)
DEFAULT_OUT = Path("outputs")
#: the key under which write_json records run_metadata() in a JSON object
METADATA_KEY = "ridecore_run"
#: the file in every run folder that records run_metadata()
METADATA_FILE = "run.json"
#: columns of a terminal table (issue 17: it fits a 100-column terminal; CSV and JSON keep
#: full width)
TABLE_WIDTH = 100
#: the distributions whose versions decide the numbers (issue 17)
_VERSIONED = ("ridecore", "numpy", "scipy", "SALib")

# the command line of the run in progress: set by the CLI for the duration of one
# command (a context variable, so nothing global outlives the call)
_COMMAND: contextvars.ContextVar[tuple[str, ...] | None] = contextvars.ContextVar(
    "ridecore_command", default=None)


@contextlib.contextmanager
def recording_command(argv: Sequence[str]) -> Iterator[None]:
    """Record ``argv`` (e.g. ``["ride", "run", "paper"]``) as the command line of the
    files written inside the block (the CLI's ``main(argv)`` runs in-process, so
    ``sys.argv`` is not the command there)."""
    token = _COMMAND.set(tuple(str(a) for a in argv))
    made = _CREATED.set([])
    try:
        yield
    finally:
        _COMMAND.reset(token)
        _CREATED.reset(made)


#: the run folders new_run_dir made inside recording_command's block (ride --report)
_CREATED: contextvars.ContextVar[list | None] = contextvars.ContextVar("ridecore_created_runs", default=None)


def created_run_dirs() -> tuple[Path, ...]:
    """The run folders made so far inside the current recording_command block."""
    return tuple(_CREATED.get() or ())


def _version(dist: str) -> str | None:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return None


def design_hash(design) -> str:
    """Content hash (16 hex digits) of a design: of :meth:`Design.identity` (every
    value and evaluation setting), hashed as the studies and problems hash theirs."""
    from .engine._store import study_hash

    return study_hash(design.identity())


def run_metadata(design=None) -> dict:
    """What a run records about itself: ridecore version, command line, the design's
    name and content hash (None without a design), the versions of numpy, scipy and
    SALib (None where not installed), the Python version and the time (ISO 8601, UTC)."""
    argv = _COMMAND.get()
    command = shlex.join(argv) if argv is not None else shlex.join(
        [Path(sys.argv[0]).name or "python", *sys.argv[1:]])
    return {
        "ridecore_version": _version("ridecore"),
        "command": command,
        "design": None if design is None else getattr(design, "name", None),
        "design_hash": None if design is None else design_hash(design),
        "versions": {d: _version(d) for d in _VERSIONED[1:]},
        "python": sys.version.split()[0],
        "utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", str(text)).strip("-") or "run"


def new_run_dir(out: str | Path | None, kind: str, label: str = "", *, design=None) -> Path:
    """Create and return ``out/<kind>-<label>-<YYYYmmdd-HHMMSS>[-N]``, with its
    ``run.json`` (:func:`run_metadata` of ``design``).

    The folder is created exclusively (a suffix -2, -3, ... when the name exists),
    so an earlier run's files are never overwritten and nothing planted in it can
    predate the run.  Call it only after every argument is checked: a refused
    command leaves no folder.
    """
    base = Path(DEFAULT_OUT if out is None else out)
    try:
        base.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        raise RideCoreError(f"--out: expected a folder, got the file {base}") from None
    if not base.is_dir():
        raise RideCoreError(f"--out: expected a folder, got {base} (not a folder)")
    stamp = time.strftime("%Y%m%d-%H%M%S")
    name = "-".join(p for p in (_slug(kind), _slug(label) if label else "", stamp) if p)
    path = base / name
    k = 2
    while True:
        try:
            path.mkdir()  # exist_ok=False: the atomic test that the folder is new
            break
        except FileExistsError:
            path = base / f"{name}-{k}"
            k += 1
    write_json(path / METADATA_FILE, run_metadata(design), metadata=False)
    made = _CREATED.get()
    if made is not None:
        made.append(path)
    return path


def _open_new(path: Path, newline: str | None = None, binary: bool = False):
    """``path`` opened for writing (created or truncated), refusing a symlink there:
    O_NOFOLLOW makes the open itself fail on a link, so no link planted between a
    check and the write can redirect a report."""
    path = Path(path)
    # O_NONBLOCK: a named pipe planted at path fails the open (no reader) or the
    # fstat below (a reader) instead of blocking for ever; a regular file ignores it.
    # Nothing is truncated before the fstat: O_TRUNC waits for it.
    flags = os.O_WRONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags, 0o644)
    except OSError as err:
        if path.is_symlink():
            raise RideCoreError(
                f"{path}: expected a regular file to write, got a symbolic link "
                f"(to {os.readlink(path)}); refusing to write through it") from None
        if err.errno == errno.ENXIO:
            raise RideCoreError(f"{path}: expected a regular file to write, got a named pipe") from None
        raise RideCoreError(f"{path}: cannot write ({err.strerror})") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        kind = "a named pipe" if stat.S_ISFIFO(st.st_mode) else "a folder" if stat.S_ISDIR(st.st_mode) else (
            "a device or socket")
        raise RideCoreError(f"{path}: expected a regular file to write, got {kind}")
    os.set_blocking(fd, True)
    os.ftruncate(fd, 0)
    if binary:
        return open(fd, "wb")
    return open(fd, "w", encoding="utf-8", newline=newline)


def _non_finite_at(o, where: str = "") -> str | None:
    """The key path of the first NaN or infinite number in ``o`` (JSON-like), or None."""
    if isinstance(o, float):
        return None if math.isfinite(o) else (where or "<top>")
    if isinstance(o, Mapping):
        for k, v in o.items():
            hit = _non_finite_at(v, f"{where}.{k}" if where else str(k))
            if hit:
                return hit
    elif isinstance(o, list | tuple):
        for i, v in enumerate(o):
            hit = _non_finite_at(v, f"{where}[{i}]")
            if hit:
                return hit
    return None


def json_text(data, what: str = "JSON output") -> str:
    """``data`` as strict, indented JSON text (numpy arrays and scalars as lists and
    numbers).  NaN and Infinity are not JSON: they raise RideCoreError naming ``what``
    and the key that holds one, instead of writing a file no strict parser reads."""
    try:
        return json.dumps(data, indent=2, default=_jsonable, allow_nan=False) + "\n"
    except ValueError:
        plain = json.loads(json.dumps(data, default=_jsonable))  # NaN allowed: to find it
        at = _non_finite_at(plain)
        raise RideCoreError(
            f"{what}: expected finite numbers (JSON has no NaN or Infinity), "
            f"got a non-finite value at {at}") from None


def write_json(path: Path, data, *, design=None, metadata: bool = True) -> Path:
    """Write ``data`` as strict JSON (:func:`json_text`) to ``path`` (never through a
    symlink).  A JSON object gets ``"ridecore_run"``: :func:`run_metadata` of
    ``design`` (unless ``metadata`` is False or the object has that key)."""
    path = Path(path)
    if metadata and isinstance(data, Mapping) and METADATA_KEY not in data:
        data = {**data, METADATA_KEY: run_metadata(design)}
    text = json_text(data, str(path))
    with _open_new(path) as fh:
        fh.write(text)
    return path


def write_text(path: Path, text: str) -> Path:
    """Write ``text`` to ``path``, never through a symlink."""
    path = Path(path)
    with _open_new(path) as fh:
        fh.write(text)
    return path


def write_bytes(path: Path, data: bytes) -> Path:
    """Write ``data`` (e.g. a figure saved to a BytesIO) to ``path``, never through a
    symlink."""
    path = Path(path)
    with _open_new(path, binary=True) as fh:
        fh.write(data)
    return path


def _jsonable(o):
    try:
        import numpy as np

        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, np.generic):
            return o.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(o, Mapping):
        return dict(o)
    if isinstance(o, tuple | set):
        return list(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def write_csv(path: Path, header: Sequence[str], rows: Iterable[Sequence]) -> Path:
    """Write a CSV table to ``path``, never through a symlink."""
    with _open_new(Path(path), newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow(r)
    return path


def wrap_text(text: str, indent: str = "  ", *, width: int = TABLE_WIDTH, break_long_words: bool = True) -> str:
    """``text`` wrapped to ``width`` columns for a terminal table: the first line
    indented by ``indent``, continuation lines by four more; words are never split
    at hyphens (parameter names such as ``k_45_z`` and ranges such as ``1-80 Hz``
    stay whole), and long words only with ``break_long_words``."""
    return textwrap.fill(text, width, initial_indent=indent, subsequent_indent=indent + "    ",
                         break_on_hyphens=False, break_long_words=break_long_words)
