"""The one resumable store of evaluated rows: append-only JSON lines, validated on read.

Line 1 is a header ``{"hash": ..., "names": [...], "outputs": [...]}``; each
further line ``{"row": i, "x": [...], "y": [...], "error": null|"kind: reason"}``
(floats round-trip exactly through JSON; a non-finite x or y is stored as null,
so the file is strict JSON).
Every chunk is flushed and fsync'ed as it arrives, so a run killed part-way
loses at most the chunks in flight; a cut last line is ignored and trimmed.
On resume the header must name the caller's hash, parameters and outputs, and
a row is reused only if it is well formed (strict JSON, finite numbers, a y of
one value per output, finite unless the row failed, an error whose kind is one
of FAILURE_KINDS) and its x equals, bit for bit, the row the caller asks for;
anything else is dropped, counted in ``n_rejected`` and recomputed.  The engine
reuses whole chunks only, so a resumed batch is bit-identical to an
uninterrupted one.  A lock file keeps a
second writer out of the same store, and is removed when the store is closed.

Format 2 (issue 27): the header carries ``"format": 2`` and every row a ``"sum"``,
the first 16 hex digits of the SHA-256 of its canonical JSON ``[row, x, y,
error]``; a row whose sum is missing or does not match (a value edited by hand, a
bit flipped on disk) is dropped, counted in ``n_rejected`` and recomputed.  A
store written before (no sums) is still read: its header and lines stay, but
every one of its rows lacks a sum and is recomputed (new rows are appended with
sums), so an old store costs a recomputation, never a wrong value.  The checksum
guards against damage, not against someone who recomputes it.

Every open of the store and its lock refuses a symbolic link (O_NOFOLLOW: a link
planted in the run folder is never written through) and anything but a regular
file (O_NONBLOCK, then fstat: a named pipe planted there never blocks).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import os
import stat
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validation import ParameterError
from ._failure import FAILURE_KINDS

__all__ = ["EvaluationStore", "StoredRow", "study_hash", "row_sum", "open_regular", "STORE_FORMAT"]

#: the store's format: 2 adds the per-row checksum ``sum`` (row_sum)
STORE_FORMAT = 2


def row_sum(i: int, x, y, e) -> str:
    """The checksum of one stored row (16 hex digits of SHA-256 of ``[i, x, y, e]`` as
    compact JSON, x and y with None for a non-finite value, as they are stored)."""
    text = json.dumps([int(i), x, y, e], separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _file_word(mode: int) -> str:
    for test, word in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a named pipe"), (stat.S_ISSOCK, "a socket"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device")):
        if test(mode):
            return word
    return "not a regular file"


def open_regular(path: Path, flags: int, what: str, mode: int = 0o644) -> int:
    """A file descriptor of ``path`` opened with ``flags`` plus O_NOFOLLOW and
    O_NONBLOCK, if it is a regular file; else ParameterError naming ``what`` and the
    path: a symbolic link is refused by the open itself (nothing is written through
    it, whatever was planted between a check and the open), a named pipe, a device
    or a folder after the open, without waiting for a writer."""
    path = Path(path)
    try:
        fd = os.open(path, flags | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0), mode)
    except OSError as err:
        if path.is_symlink():
            raise ParameterError(f"{what} {path}: expected a regular file, got a symbolic link (to "
                                 f"{os.readlink(path)}); refusing to follow it") from None
        raise ParameterError(f"{what} {path}: expected a readable, writable regular file, got "
                             f"{err.strerror}") from None
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):
        os.close(fd)
        raise ParameterError(f"{what} {path}: expected a regular file, got {_file_word(st.st_mode)}")
    if flags & (os.O_WRONLY | os.O_RDWR):
        os.set_blocking(fd, True)  # a regular file: ordinary writes from here
    return fd


def study_hash(payload: Mapping) -> str:
    """Stable short hash (16 hex digits) of a JSON-serialisable description of a batch."""
    text = json.dumps(payload, sort_keys=True, default=_json_default)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o).__name__)


@dataclass(frozen=True)
class StoredRow:
    """One stored row: x (D,) SI, y (n_out,) NaN where not finite, error or None."""

    x: np.ndarray
    y: np.ndarray
    error: str | None


def _finite_or_none(v):
    v = float(v)
    return v if math.isfinite(v) else None


def _refuse_constant(token: str):
    # json.loads reads the non-JSON tokens NaN, Infinity and -Infinity as floats;
    # this store never writes them, so a line holding one was not written by it
    raise ValueError(f"non-JSON token {token}")


def _is_number(v) -> bool:
    """A finite JSON number (a bool is not one; 1e999 reads as inf and is refused)."""
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_failure(e) -> bool:
    """A "kind: reason" string whose kind is one of the engine's FAILURE_KINDS."""
    kind, sep, _ = e.partition(": ")
    return bool(sep) and kind in FAILURE_KINDS


class EvaluationStore:
    """Append-only JSON-lines store of the rows of one batch (keyed by ``key``).

    names, outputs: the parameter and output names (every row must match them).
    ``n_rejected`` counts the malformed or duplicated lines of the last load.
    """

    def __init__(self, path: str | Path, key: str, outputs: Sequence[str], names: Sequence[str] = ()):
        self.path = Path(path)
        self.key = key
        self.outputs = tuple(outputs)
        self.names = tuple(names)
        self.n_rejected = 0
        self._lock = None

    # -- reading -------------------------------------------------------------------
    def load(self) -> dict[int, StoredRow]:
        """{row: StoredRow} of every well-formed line; raises ParameterError when the
        store belongs to another batch (its hash differs)."""
        self.n_rejected = 0
        if not self.path.exists() and not self.path.is_symlink():
            return {}
        fd = open_regular(self.path, os.O_RDONLY, "evaluation store")
        with os.fdopen(fd, "rb") as fh:
            lines = fh.read().decode("utf-8", errors="replace").splitlines()
        if not lines:
            return {}
        try:
            head = json.loads(lines[0])
        except json.JSONDecodeError:
            head = None
        if not isinstance(head, dict) or "hash" not in head:
            raise ParameterError(
                f"evaluation store {self.path}: expected a header line with the study hash, got "
                f"{lines[0][:60]!r} (not a store of this program; use a new output folder)")
        if head.get("hash") != self.key:
            raise ParameterError(
                f"evaluation store {self.path}: expected study hash {self.key}, got "
                f"{head.get('hash')} (the study changed; use a new output folder)")
        for field, want in (("names", list(self.names)), ("outputs", list(self.outputs))):
            if head.get(field) != want:
                raise ParameterError(
                    f"evaluation store {self.path}: expected header {field} {want}, got "
                    f"{head.get(field)!r} (another batch's store; use a new output folder)")
        done: dict[int, StoredRow] = {}
        for line in lines[1:]:
            row = self._parse(line)
            if row is None or row[0] in done:
                self.n_rejected += 1
                continue
            done[row[0]] = row[1]
        return done

    def _parse(self, line: str) -> tuple[int, StoredRow] | None:
        try:
            rec = json.loads(line, parse_constant=_refuse_constant)
        except ValueError:  # JSONDecodeError is one
            return None  # a line cut by an interruption, garbage, or a non-JSON token
        if not isinstance(rec, dict):
            return None
        i, x, y, e = rec.get("row"), rec.get("x"), rec.get("y"), rec.get("error")
        if not isinstance(i, int) or isinstance(i, bool) or i < 0:
            return None
        try:  # format 2: the row's checksum; a row without one (an older store) is recomputed
            if rec.get("sum") != row_sum(i, x, y, e):
                return None
        except (TypeError, ValueError):  # values no store writes
            return None
        if not (isinstance(x, list) and isinstance(y, list) and len(y) == len(self.outputs)):
            return None
        if self.names and len(x) != len(self.names):
            return None
        # null is a non-finite x (it then matches only a NaN row of the caller's)
        if not all(v is None or _is_number(v) for v in x):
            return None
        if e is None:
            # a row that did not fail has a finite value per output: a null here is
            # a non-finite output, recomputed rather than trusted
            if not all(_is_number(v) for v in y):
                return None
        elif not (isinstance(e, str) and _is_failure(e) and all(v is None or _is_number(v) for v in y)):
            return None
        nan = math.nan
        return i, StoredRow(np.array([nan if v is None else v for v in x], dtype=float),
                            np.array([nan if v is None else v for v in y], dtype=float), e)

    # -- writing -------------------------------------------------------------------
    def open_for_append(self):
        """Lock the store and open it for appending (writing the header if new)."""
        self._acquire()
        try:
            fd = open_regular(self.path, os.O_RDWR | os.O_CREAT, "evaluation store")
        except BaseException:
            self._release()
            raise
        raw = os.fdopen(fd, "rb+")
        # a kill mid-write leaves a partial last line: cut back to the last newline
        data = raw.read()
        end = data.rfind(b"\n") + 1
        if end < len(data):
            raw.truncate(end)
        raw.seek(end)
        fh = io.TextIOWrapper(raw, encoding="utf-8")
        if end == 0:
            fh.write(json.dumps({"hash": self.key, "names": list(self.names),
                                 "outputs": list(self.outputs), "format": STORE_FORMAT}) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        return fh

    def close(self, fh) -> None:
        fh.close()
        self._release()

    @staticmethod
    def append(fh, rows: Sequence[int], xs, ys, errs: Sequence[str | None]) -> None:
        for i, x, y, e in zip(rows, xs, ys, errs):
            xs_, ys_ = [_finite_or_none(v) for v in x], [_finite_or_none(v) for v in y]
            fh.write(json.dumps({"row": int(i), "x": xs_, "y": ys_, "error": e,
                                 "sum": row_sum(i, xs_, ys_, e)}, allow_nan=False) + "\n")
        fh.flush()
        os.fsync(fh.fileno())

    def _acquire(self) -> None:
        import fcntl

        path = self._lock_path()
        lock = os.fdopen(open_regular(path, os.O_WRONLY | os.O_CREAT, "evaluation store lock"), "w")
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            lock.close()
            raise ParameterError(
                f"evaluation store {self.path}: expected no other run writing to it, got a lock held "
                "by another process (wait for it to finish)") from None
        self._lock = lock

    def _lock_path(self) -> Path:
        return self.path.with_name(self.path.name + ".lock")

    def _release(self) -> None:
        if self._lock is not None:
            # removed while still held, so a finished run folder holds no .lock file
            with contextlib.suppress(OSError):
                os.unlink(self._lock_path())
            self._lock.close()
            self._lock = None
