"""Run folders: every run writes into a new folder, never over an earlier one."""

from __future__ import annotations

import csv
import json
import re
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

__all__ = ["new_run_dir", "write_json", "write_csv", "DEFAULT_OUT"]

#: where runs write unless --out says otherwise (content git-ignored)
DEFAULT_OUT = Path("outputs")


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "-", str(text)).strip("-") or "run"


def new_run_dir(out: str | Path | None, kind: str, label: str = "") -> Path:
    """Create and return ``out/<kind>-<label>-<YYYYmmdd-HHMMSS>[-N]``.

    A suffix -2, -3, ... is added when the folder exists, so an earlier run's
    files are never overwritten.
    """
    base = Path(DEFAULT_OUT if out is None else out)
    base.mkdir(parents=True, exist_ok=True)
    stamp = time.strftime("%Y%m%d-%H%M%S")
    name = "-".join(p for p in (_slug(kind), _slug(label) if label else "", stamp) if p)
    path = base / name
    k = 2
    while True:
        try:
            path.mkdir()
            return path
        except FileExistsError:
            path = base / f"{name}-{k}"
            k += 1


def write_json(path: Path, data) -> Path:
    path.write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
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
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow(r)
    return path
