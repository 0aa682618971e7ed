"""Running a study: sample -> batch evaluation (with a resumable store) -> indices.

A run folder holds ``study.json`` (the resolved study, its seed and hash),
``evaluations.jsonl`` (``ridecore._batch.EvaluationStore``: every finished row,
written as it arrives) and the reports.  ``--resume`` finds the folder whose
recorded hash equals the study's and evaluates only the missing rows; the
hash covers the base design, the parameters and bounds, the sample, the
outputs, speed and track, so a changed study never mixes with old rows.
``--resume`` with a larger n (:func:`find_extendable`) extends a folder whose
sample is the first rows of the new one (Sobol' base rows continue in the
scrambled sequence of the same seed; SALib's seeded Morris trajectories too): a
new run folder is seeded with the stored rows (:func:`copy_rows`) and only the new
rows are computed, bit-identical to a fresh run at the larger n.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ridecore import DEFAULT_OUT, ParameterError, write_text
from ridecore.engine import (
    BatchResult,
    EvaluationStore,
    RideFunction,
    VectorFunction,
    evaluate_batch,
    failure_counts,
    open_regular,
    study_hash,
)

from ._convergence import Convergence, convergence
from ._methods import OutputIndices, analyse, minimum_settled_n
from ._precheck import check_work, estimate_work
from ._study import Study

__all__ = [
    "StudyResult",
    "run_study",
    "analyse_study",
    "find_run_dir",
    "find_extendable",
    "copy_rows",
    "STORE_NAME",
    "STUDY_RECORD",
]

STORE_NAME = "evaluations.jsonl"
STUDY_RECORD = "study.json"


@dataclass(frozen=True)
class StudyResult:
    """X: (n_rows, D) sample, SI; Y: (n_rows, n_out) outputs, NaN where a row
    failed; errors: per row the failure reason or None; indices: by output;
    convergence: indices at N/4, N/2, N; batch: the engine's result (timing)."""

    study: Study
    key: str
    X: np.ndarray
    Y: np.ndarray
    errors: tuple[str | None, ...]
    indices: dict[str, OutputIndices]
    convergence: Convergence
    batch: BatchResult | None

    @property
    def n_evaluations(self) -> int:
        return int(self.X.shape[0])

    @property
    def n_failed(self) -> int:
        return int(sum(1 for i in range(self.Y.shape[0])
                       if self.errors[i] is not None or not np.all(np.isfinite(self.Y[i]))))

    @property
    def warnings(self) -> tuple[str, ...]:
        w = [x for o in self.indices.values() for x in o.warnings]
        return tuple(w) + self.convergence.warnings

    def summary(self) -> str:
        s = self.batch.summary() if self.batch is not None else (
            f"{self.n_evaluations} given rows (no evaluation)")
        if self.n_failed and self.batch is None:
            s += "; " + ", ".join(f"{n} {k}" for k, n in failure_counts(self.errors, self.Y).items())
        if self.n_failed:
            s += (f"; failed rows: {self.n_failed} of {self.n_evaluations} "
                  f"({_failure_policy(self.study.method.name)})")
        return s

    def to_dict(self) -> dict:
        """The ``--json`` document: indices by output and parameter, with CIs."""
        d = {
            "study": self.study.name,
            "method": self.study.method.name,
            "index_title": self.study.method.info.title,
            "conf_level": self.study.method.conf_level,
            "n": self.study.method.n,
            "minimum_settled_n": minimum_settled_n(self.study.method),
            "seed": self.study.seed,
            "hash": self.key,
            "indices": {o: r.to_dict() for o, r in self.indices.items()},
            "ranking": {o: [p.parameter for p in r.ranked()] for o, r in self.indices.items()},
            "convergence": self.convergence.to_dict(),
            "evaluations": self.n_evaluations,
            "failed": self.n_failed,
            "failures": failure_counts(self.errors, self.Y),
            "summary": self.summary(),
            "warnings": list(self.warnings),
        }
        if self.study.method.second_order and self.study.method.name == "sobol":
            d["second_order"] = {o: [p.to_dict() for p in r.second_order]
                                 for o, r in self.indices.items()}
        return d


def _failure_policy(method: str) -> str:
    return {
        "sobol": "Sobol' base blocks holding them dropped",
        "morris": "Morris trajectories holding them dropped",
        "efast": "filled by interpolation along the search curve",
    }.get(method, "rows dropped")


def analyse_study(study: Study, X, Y, *, key: str = "", errors: Sequence[str | None] = (),
                  batch: BatchResult | None = None) -> StudyResult:
    """Indices and convergence of a study from its sample X and outputs Y."""
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float).reshape(X.shape[0], len(study.outputs))
    ms, params = study.method, study.parameters
    final = analyse(ms, params, X, Y, study.outputs, study.seed)
    conv = convergence(ms, params, X, Y, study.outputs, study.seed, final=final)
    errs = tuple(errors) if errors else tuple(None for _ in range(X.shape[0]))
    return StudyResult(study, key, X, Y, errs, final, conv, batch)


def run_study(
    study: Study,
    *,
    run_dir: str | Path | None = None,
    n_jobs: int = 2,
    backend: str = "loky",
    scheduler: str | None = None,
    progress: bool = True,
    func: Callable[[np.ndarray], Sequence[float]] | None = None,
) -> StudyResult:
    """Sample, evaluate (rows already in ``run_dir``'s store are not
    recomputed) and analyse ``study``.

    run_dir: folder of the evaluation store (None: no store).  n_jobs,
    backend, scheduler: see ``ridecore.engine.evaluate_batch``.  func:
    evaluate ``func(x)`` instead of the ride model (analytic test functions), or
    any model in the engine's contract (a callable with ``outputs``).
    Work that cannot fit this machine's memory or disk is refused
    (ParameterError, ``studies._precheck.check_work``) before the sample is drawn.
    """
    est = estimate_work(study.method, len(study.parameters), len(study.outputs), n_jobs=n_jobs,
                        store=run_dir is not None)
    check_work(est, f"study {study.label}", max_evaluations=est.rows, out=run_dir)
    X = study.sample()
    key = study_hash(study.hash_payload(X))
    store = None
    if run_dir is not None:
        run_dir = Path(run_dir)
        run_dir.mkdir(parents=True, exist_ok=True)
        _write_record(run_dir, study, key, X.shape[0])
        path = run_dir / STORE_NAME  # EvaluationStore cuts a partial last line itself
        store = EvaluationStore(path, key, study.outputs, study.names)
    batch = evaluate_batch(model_function(study, func), X, n_jobs=n_jobs, backend=backend,
                           scheduler=scheduler, store=store, progress=progress)
    return analyse_study(study, X, batch.Y, key=key, errors=batch.errors, batch=batch)


def model_function(study: Study, func=None):
    """The study's model in the engine's contract: a RideFunction of its design,
    parameters, outputs, speed and track; or ``func`` (wrapped per row when it is a
    plain function x (D,) -> y)."""
    if func is None:
        speeds = () if study.speed_kmh is None else (study.speed_kmh,)
        return RideFunction(study.design, study.names, study.outputs, speeds_kmh=speeds, track=study.track)
    if hasattr(func, "outputs"):
        return func
    return VectorFunction(func, study.names, study.outputs)


def check_record(run_dir: Path, key: str, changed: str = "the study changed") -> Path:
    """The run record's path in ``run_dir``; ParameterError if the folder holds the
    record of another sample (its hash is not ``key``), naming both hashes."""
    rec = run_dir / STUDY_RECORD
    if rec.exists() or rec.is_symlink():
        old = read_record(rec)
        if old.get("hash") not in (None, key):
            raise ParameterError(
                f"run folder {run_dir}: expected study hash {key}, got {old.get('hash')} "
                f"({changed}; start a new run without --resume)"
            )
    return rec


#: the largest run record read: a record is ~2 kB; a cap refuses a runaway file
MAX_RECORD_BYTES = 1 << 20


def read_record(path: Path) -> dict:
    """The run record ``path`` (study.json) as a dict, read only if it is a regular file
    (no link, pipe or device) of at most MAX_RECORD_BYTES; ParameterError naming the
    record and its damage (not JSON, where; not an object; a hash that is no string)."""
    fd = open_regular(path, os.O_RDONLY, "run record")
    with os.fdopen(fd, "rb") as fh:
        raw = fh.read(MAX_RECORD_BYTES + 1)
    if len(raw) > MAX_RECORD_BYTES:
        raise ParameterError(f"run record {path}: expected at most {MAX_RECORD_BYTES} bytes, got more "
                             "(not a record of this program; start a new run without --resume)")
    try:
        doc = json.loads(raw.decode("utf-8"), parse_constant=_no_constant)
    except UnicodeDecodeError as err:
        raise ParameterError(f"run record {path}: expected UTF-8 JSON, got byte {raw[err.start]:#04x} at offset "
                             f"{err.start} (damaged; start a new run without --resume)") from None
    except ValueError as err:
        raise ParameterError(f"run record {path}: expected JSON, got damage at line {getattr(err, 'lineno', '?')} "
                             f"column {getattr(err, 'colno', '?')} ({getattr(err, 'msg', err)}; start a new run "
                             "without --resume)") from None
    if not isinstance(doc, dict):
        raise ParameterError(f"run record {path}: expected a JSON object, got {type(doc).__name__} "
                             "(damaged; start a new run without --resume)")
    for field, kind in (("hash", str), ("label", str), ("rows", int), ("study", dict)):
        if field in doc and (not isinstance(doc[field], kind) or isinstance(doc[field], bool)):
            raise ParameterError(f"run record {path}: {field}: expected {kind.__name__}, got {doc[field]!r} "
                                 "(damaged; start a new run without --resume)")
    return doc


def _no_constant(token: str):
    raise ValueError(f"non-JSON token {token}")


def _write_record(run_dir: Path, study: Study, key: str, n_rows: int) -> None:
    rec = check_record(run_dir, key)
    write_text(rec, json.dumps({"hash": key, "rows": n_rows, "label": study.label,
                                "study": study.to_dict()}, indent=2) + "\n")  # never through a link
    write_text(run_dir / "study.toml", study.to_toml())


def recorded_seed(study: Study, out: str | Path | None) -> int | None:
    """Seed of the latest run folder of this study (name and method) under ``out``."""
    for d in _candidate_dirs(out):
        rec = _read_record(d)
        if rec and rec.get("label") == study.label:
            return rec["study"].get("seed")
    return None


def _read_record(d: Path) -> dict | None:
    """The record of folder ``d``, None where it is damaged (a folder being looked
    through, not the one resumed: check_record names the damage of that one)."""
    try:
        return read_record(d / STUDY_RECORD)
    except ParameterError:
        return None


def _candidate_dirs(out: str | Path | None) -> list[Path]:
    base = Path(DEFAULT_OUT if out is None else out)
    if (base / STUDY_RECORD).exists():
        return [base]
    if not base.is_dir():
        return []
    dirs = [d for d in base.iterdir() if (d / STUDY_RECORD).exists()]
    return sorted(dirs, key=lambda d: (d / STUDY_RECORD).stat().st_mtime, reverse=True)


def find_run_dir(study: Study, key: str, out: str | Path | None) -> Path:
    """The run folder to resume: ``out`` itself if it is a run folder of this
    study, else the latest folder under ``out`` (default outputs/) whose recorded
    hash is ``key``.  ParameterError when there is none."""
    dirs = _candidate_dirs(out)
    for d in dirs:
        rec = _read_record(d)
        if rec and rec.get("hash") == key:
            return d
    base = Path(DEFAULT_OUT if out is None else out)
    same = [d.name for d in dirs if (_read_record(d) or {}).get("label") == study.label]
    hint = (f"; folders of {study.label} with other settings: {', '.join(same[:3])}"
            if same else "")
    for d in dirs:  # a damaged record may be the folder meant: say which and how
        try:
            read_record(d / STUDY_RECORD)
        except ParameterError as err:
            hint += f"; {err}"
            break
    raise ParameterError(
        f"--resume: expected a run folder of study {study.label} with hash {key} in {base}, "
        f"got none{hint}"
    )


def find_extendable(study: Study, out: str | Path | None) -> tuple[Path, str, int] | None:
    """(folder, its hash, rows) of the latest run folder under ``out`` that holds this
    study at a smaller n whose sample is the first rows of this one (Sobol'
    base rows and SALib's seeded Morris trajectories continue); None when no folder
    holds the study at another n.  ParameterError, naming why and what to do, when
    one does but cannot be extended (larger n, or a sample that does not continue)."""
    X = None
    for d in _candidate_dirs(out):
        rec = _read_record(d)
        if not rec or rec.get("label") != study.label:
            continue
        n_old = (rec.get("study") or {}).get("method", {}).get("n")
        if isinstance(n_old, bool) or not isinstance(n_old, int) or n_old == study.method.n:
            continue
        try:
            old = study.with_changes(n=n_old)
        except ParameterError:
            continue
        X_old = old.sample()
        key_old = study_hash(old.hash_payload(X_old))
        if rec.get("hash") != key_old:
            continue  # another study of the same name, or other settings
        where = f"--resume: run folder {d} holds study {study.label} at n = {n_old}"
        if n_old > study.method.n:
            raise ParameterError(
                f"{where}, expected a smaller n to extend to n = {study.method.n}, got a larger one "
                f"(a study cannot shrink: resume with --n {n_old}, or start a new run without --resume)")
        X = study.sample() if X is None else X
        if X.shape[0] < X_old.shape[0] or X[: X_old.shape[0]].tobytes() != X_old.tobytes():
            raise ParameterError(
                f"{where}, expected a sample that continues to n = {study.method.n}, got one that does "
                f"not: {_no_prefix_reason(study.method.name)}; start a new run without --resume")
        return d, key_old, int(X_old.shape[0])
    return None


def _no_prefix_reason(method: str) -> str:
    return {
        "efast": "eFAST's search-curve frequencies depend on n, so no row recurs",
        "rbd-fast": "a Latin hypercube of n rows is not an extension of a smaller one",
        "delta": "a Latin hypercube of n rows is not an extension of a smaller one",
        "morris": "the Morris trajectories at this n are drawn differently",
    }.get(method, f"{method}'s sample at the larger n does not start with the stored rows")


def copy_rows(src: Path, src_key: str, dst: Path, study: Study, key: str) -> int:
    """Seed the store of the new run folder ``dst`` with the valid rows of ``src``'s
    store (hash ``src_key``); returns the rows copied.  The engine still checks
    every row's x bit for bit against the new sample, and reuses whole chunks only."""
    old = EvaluationStore(src / STORE_NAME, src_key, study.outputs, study.names)
    rows = old.load()
    new = EvaluationStore(dst / STORE_NAME, key, study.outputs, study.names)
    fh = new.open_for_append()
    try:
        idx = sorted(rows)
        if idx:
            EvaluationStore.append(fh, idx, [rows[i].x for i in idx], [rows[i].y for i in idx],
                                   [rows[i].error for i in idx])
    finally:
        new.close(fh)
    return len(idx)


def read_given(study: Study, path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """X (n, D) and Y (n, n_out) from an earlier run's results CSV (or its
    folder): columns named after the study's parameters and outputs; empty
    cells are failed rows (NaN)."""
    import csv

    p = Path(path)
    if p.is_dir():
        p = p / "results.csv"
    if not p.exists():
        raise ParameterError(f"--given: expected a results CSV or run folder, got {str(path)!r}")
    with p.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 2:
        raise ParameterError(f"--given {p}: expected a header and rows, got {len(rows)} lines")
    head = rows[0]
    cols = []
    for name in study.names + study.outputs:
        if name not in head:
            raise ParameterError(f"--given {p}: expected a column {name!r}, got columns "
                                 f"{', '.join(head[:8])}{' ...' if len(head) > 8 else ''}")
        cols.append(head.index(name))

    def num(s: str) -> float:
        try:
            return float(s)
        except ValueError:
            return math.nan

    A = np.array([[num(r[c]) if c < len(r) else math.nan for c in cols] for r in rows[1:]])
    d = len(study.names)
    X, Y = A[:, :d], A[:, d:]
    if not np.all(np.isfinite(X)):
        raise ParameterError(f"--given {p}: expected finite parameter values in every row")
    return X, Y
