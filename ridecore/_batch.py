"""Batch evaluation engine: a sample matrix X (N, D) of named parameters -> Y (N, n_out).

The contract is SALib's ProblemSpec one: row i of X holds values (SI) of the
parameters ``names`` that override a base design; Y[i] holds the requested
RideMetrics outputs.  Rows are evaluated by joblib (loky processes, 2 workers by
default, or a dask.distributed cluster through joblib's dask backend), in fixed
chunks of CHUNK_SIZE rows, each chunk in one batched pass
(ridecore._evaluate.evaluate_rows), with one BLAS thread per worker
(threadpoolctl): 1 and 2 workers give bit-identical results.
Results come back in input order.  Rows that cannot be evaluated (unstable,
invalid after the overrides) give NaN and their reason; they never stop a batch.
An optional :class:`EvaluationStore` records every finished chunk as it
arrives, so an interrupted batch resumes without recomputing anything.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._design import Design, load_design
from ._validation import ParameterError, RideCoreError, check_choice, check_name

__all__ = [
    "BatchResult",
    "EvaluationStore",
    "Progress",
    "evaluate_batch",
    "evaluate_designs",
    "study_hash",
    "BACKENDS",
]

BACKENDS = ("loky", "sequential", "dask")
#: rows per chunk.  A chunk is evaluated in one batched pass (one assembly, stacked
#: eigen-decompositions, metrics as matrix products over the chunk), which amortises
#: the per-design Python work; 16 rows take ~70 ms on the paper design, so loky's
#: ~1 ms dispatch stays small and progress updates stay frequent.  Fixed, not derived
#: from the worker count: the same rows share a chunk for 1 or 2 workers and after a
#: resume, so results are bit-identical (batched products may round differently
#: from chunk to chunk at the last bit)
CHUNK_SIZE = 16


@dataclass(frozen=True)
class BatchResult:
    """Y: (N, n_out) float, NaN where a row failed; ok: (N,) bool;
    errors: (N,) reason or None; outputs, names: column and parameter names;
    n_computed: rows computed in this call (the rest came from the store);
    elapsed_s: wall time of this call, s."""

    Y: np.ndarray
    ok: np.ndarray
    errors: tuple[str | None, ...]
    outputs: tuple[str, ...]
    names: tuple[str, ...]
    n_computed: int
    elapsed_s: float

    @property
    def n_failed(self) -> int:
        return int((~self.ok).sum())

    def summary(self) -> str:
        rate = self.n_computed / self.elapsed_s if self.elapsed_s > 0 else float("inf")
        line = (
            f"{self.Y.shape[0]} evaluations ({self.n_computed} computed, "
            f"{self.Y.shape[0] - self.n_computed} from store) in {self.elapsed_s:.1f} s, "
            f"{rate:.1f} evaluations/s"
        )
        if self.n_failed:
            reasons: dict[str, int] = {}
            for e in self.errors:
                if e is not None:
                    key = e.split(":")[0][:60]
                    reasons[key] = reasons.get(key, 0) + 1
            line += f"; {self.n_failed} failed (" + "; ".join(
                f"{n}x {r}" for r, n in reasons.items()) + ")"
        return line


def study_hash(payload: Mapping) -> str:
    """Stable short hash of a JSON-serialisable description of a batch."""
    text = json.dumps(payload, sort_keys=True, default=_json_default)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    raise TypeError(type(o).__name__)


class EvaluationStore:
    """Append-only JSON-lines store of finished rows for one batch (keyed by hash).

    Line 1 is a header ``{"hash": ..., "outputs": [...], "n": N}``; each further
    line ``{"row": i, "y": [...], "error": null|str}``.  Every chunk is flushed and
    fsync'ed as it arrives, so a run killed part-way loses at most the chunks in
    flight.  A truncated last line (killed mid-write) is ignored on reading.
    """

    def __init__(self, path: str | Path, key: str, outputs: Sequence[str], n: int):
        self.path = Path(path)
        self.key = key
        self.outputs = tuple(outputs)
        self.n = int(n)

    def load(self) -> dict[int, tuple[list[float], str | None]]:
        if not self.path.exists():
            return {}
        done: dict[int, tuple[list[float], str | None]] = {}
        with self.path.open() as fh:
            lines = fh.read().splitlines()
        if not lines:
            return {}
        try:
            head = json.loads(lines[0])
        except json.JSONDecodeError:
            return {}
        if head.get("hash") != self.key:
            raise ParameterError(
                f"evaluation store {self.path}: expected study hash {self.key}, got "
                f"{head.get('hash')} (the study changed; use a new output folder)"
            )
        for line in lines[1:]:
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by an interruption
            done[int(rec["row"])] = (rec["y"], rec.get("error"))
        return done

    def open_for_append(self):
        new = not self.path.exists() or self.path.stat().st_size == 0
        if not new:
            # a kill mid-write leaves a partial last line: cut back to the last newline
            # so that the next record starts on a line of its own
            with self.path.open("rb+") as raw:
                data = raw.read()
                end = data.rfind(b"\n") + 1
                if end < len(data):
                    raw.truncate(end)
            new = end == 0
        fh = self.path.open("a")
        if new:
            fh.write(json.dumps({"hash": self.key, "outputs": list(self.outputs), "n": self.n}) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
        return fh

    @staticmethod
    def append(fh, rows: Sequence[int], ys: Sequence[Sequence[float]], errs: Sequence[str | None]):
        for i, y, e in zip(rows, ys, errs):
            fh.write(json.dumps({"row": int(i), "y": [_finite_or_none(v) for v in y], "error": e}) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def _finite_or_none(v):
    v = float(v)
    return v if math.isfinite(v) else None


class Progress:
    """Progress bar on stderr with rate and remaining time."""

    def __init__(self, total: int, label: str = "evaluations", enabled: bool = True, done: int = 0):
        self.total, self.done, self.label = total, done, label
        self.start_done = done
        self.enabled = enabled and total > 0
        self.t0 = time.perf_counter()
        self._last = 0.0
        self.tty = sys.stderr.isatty()

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        now = time.perf_counter()
        if not self.tty and now - self._last < 2.0 and self.done < self.total:
            return
        self._last = now
        el = now - self.t0
        rate = (self.done - self.start_done) / el if el > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("nan")
        width = 30
        filled = int(width * self.done / self.total)
        bar = "#" * filled + "-" * (width - filled)
        msg = (f"[{bar}] {self.done}/{self.total} {self.label}, {rate:.1f}/s, "
               f"{'%.0f' % eta if math.isfinite(eta) else '?'} s left")
        end = "\r" if self.tty and self.done < self.total else "\n"
        print(msg, end=end, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------
# row evaluation (runs in the workers)
# ---------------------------------------------------------------------------


def _per_speed(eval_kwargs: Mapping) -> list[dict]:
    """The evaluate keywords once per speed of ``speeds_kmh`` (or the one set)."""
    speeds = eval_kwargs.get("speeds_kmh")
    kw = {k: v for k, v in eval_kwargs.items() if k != "speeds_kmh"}
    return [dict(speed_kmh=v, **kw) for v in speeds] if speeds else [kw]


def _mean_outputs(metrics: Sequence, outputs: Sequence[str]) -> list[float]:
    """Each output averaged over the RideMetrics of the speeds."""
    return [float(np.mean([m.value(o) for m in metrics])) for o in outputs]


def _metric_row(design: Design, outputs: Sequence[str], eval_kwargs: Mapping) -> list[float]:
    """The outputs of one whole design (``speeds_kmh``: averaged over the speeds)."""
    from ._evaluate import WorkingSpaceWarning, evaluate

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WorkingSpaceWarning)
        return _mean_outputs([evaluate(design, **kw) for kw in _per_speed(eval_kwargs)], outputs)


def _metric_rows(base: Design, names, rows_x, outputs: Sequence[str], eval_kwargs: Mapping):
    """(ys, errs) of a chunk of override rows, evaluated in one batched pass
    (ridecore._evaluate.evaluate_rows); outputs averaged over ``speeds_kmh``."""
    from ._evaluate import WorkingSpaceWarning, evaluate_rows

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", WorkingSpaceWarning)
        per_speed = [evaluate_rows(base, names, rows_x, **kw) for kw in _per_speed(eval_kwargs)]
    ys, errs = [], []
    for results in zip(*per_speed):
        err = next((r for r in results if isinstance(r, RideCoreError)), None)
        if err is not None:
            ys.append([math.nan] * len(outputs))
            errs.append(f"{type(err).__name__}: {err}")
        else:
            ys.append(_mean_outputs(results, outputs))
            errs.append(None)
    return ys, errs


def _run_chunk(base: Design, names, rows_x, outputs, eval_kwargs, func):
    """Evaluate a chunk of rows with one BLAS thread; returns (ys, errors)."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        threadpool_limits = None
    ctx = threadpool_limits(limits=1) if threadpool_limits is not None else _null()
    with ctx:
        if func is None:
            return _metric_rows(base, names, np.asarray(rows_x, dtype=float), outputs, eval_kwargs)
        ys, errs = [], []
        for x in rows_x:
            try:
                ys.append([float(v) for v in func(np.asarray(x, dtype=float))])
                errs.append(None)
            except RideCoreError as err:
                ys.append([math.nan] * len(outputs))
                errs.append(f"{type(err).__name__}: {err}")
    return ys, errs


class _null:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def _chunks(idx: np.ndarray, chunk_size: int | None) -> list[np.ndarray]:
    """The rows still to do, grouped by the fixed blocks [k c, (k+1) c) of the full
    row range: a chunk holds the same rows whatever the number of workers and
    however often the batch was resumed (the store records whole chunks)."""
    if idx.size == 0:
        return []
    c = CHUNK_SIZE if chunk_size is None else int(chunk_size)
    if c < 1:
        raise ParameterError(f"chunk_size: expected at least 1 row per chunk, got {chunk_size}")
    group = idx // c
    return np.split(idx, np.flatnonzero(np.diff(group)) + 1)


def evaluate_batch(
    base: Design | str | None,
    names: Sequence[str],
    X,
    outputs: Sequence[str] = ("a_v",),
    *,
    speed_kmh: float | None = None,
    speeds_kmh: Sequence[float] | None = None,
    track: str | None = None,
    n_jobs: int = 2,
    backend: str = "loky",
    scheduler: str | None = None,
    chunk_size: int | None = None,
    store: EvaluationStore | None = None,
    progress: bool = True,
    func: Callable[[np.ndarray], Sequence[float]] | None = None,
) -> BatchResult:
    """Evaluate every row of X (N, D) as overrides of ``base``.

    names: D parameter names (SI values in X).  outputs: RideMetrics fields
    (``RideMetrics.NUMERIC``).  speeds_kmh: average each output over these
    speeds (instead of one speed_kmh).  backend: "loky" (processes, n_jobs
    workers), "sequential" (in process) or "dask" (joblib's dask backend on the
    cluster at ``scheduler``, or a new LocalCluster of n_jobs workers).
    func: evaluate ``func(x)`` instead of the ride model (analytic test
    functions, e.g. Ishigami; base may then be None).
    Returns a BatchResult with rows in input order.
    """
    check_choice(backend, "backend", BACKENDS)
    X = np.atleast_2d(np.asarray(X, dtype=float))
    names = tuple(names)
    outputs = tuple(outputs)
    if X.shape[1] != len(names):
        raise ParameterError(
            f"X: expected {len(names)} columns (one per parameter), got shape {X.shape}"
        )
    if int(n_jobs) < 1:
        raise ParameterError(f"n_jobs: expected at least 1 worker, got {n_jobs}")
    if func is None:
        from ._evaluate import RideMetrics

        base = base if isinstance(base, Design) else load_design(base)
        for n in names:
            check_name(n, base.parameters)
        valid = RideMetrics.NUMERIC + ("working_space.primary_z", "working_space.bolster_z")
        for o in outputs:
            check_name(o, valid, "output")
    eval_kwargs: dict = {}
    if speed_kmh is not None:
        eval_kwargs["speed_kmh"] = float(speed_kmh)
    if speeds_kmh:
        eval_kwargs["speeds_kmh"] = [float(v) for v in speeds_kmh]
    if track is not None:
        eval_kwargs["track"] = track

    N = X.shape[0]
    Y = np.full((N, len(outputs)), np.nan)
    errors: list[str | None] = [None] * N
    done = store.load() if store is not None else {}
    for i, (y, e) in done.items():
        if 0 <= i < N:
            Y[i] = [np.nan if v is None else v for v in y]
            errors[i] = e
    todo = np.array([i for i in range(N) if i not in done], dtype=int)
    bar = Progress(N, enabled=progress, done=N - todo.size)
    t0 = time.perf_counter()
    fh = store.open_for_append() if store is not None else None
    try:
        chunks = _chunks(todo, chunk_size)
        for rows, (ys, errs) in _dispatch(base, names, X, outputs, eval_kwargs, func, chunks,
                                          n_jobs, backend, scheduler):
            Y[rows] = ys
            for i, e in zip(rows, errs):
                errors[i] = e
            if fh is not None:
                EvaluationStore.append(fh, rows, ys, errs)
            bar.update(len(rows))
    finally:
        if fh is not None:
            fh.close()
    elapsed = time.perf_counter() - t0
    ok = np.array([e is None for e in errors]) & np.all(np.isfinite(Y), axis=1)
    return BatchResult(Y, ok, tuple(errors), outputs, names, int(todo.size), elapsed)


def _dispatch(base, names, X, outputs, eval_kwargs, func, chunks, n_jobs, backend, scheduler):
    """Yield (rows, (ys, errs)) per chunk, in chunk order."""
    if not chunks:
        return
    if backend == "sequential":
        for rows in chunks:
            yield rows, _run_chunk(base, names, X[rows], outputs, eval_kwargs, func)
        return
    from joblib import Parallel, delayed, parallel_config

    tasks = (delayed(_run_chunk)(base, names, X[rows], outputs, eval_kwargs, func) for rows in chunks)
    if backend == "loky":
        with parallel_config(backend="loky", n_jobs=int(n_jobs), inner_max_num_threads=1):
            par = Parallel(return_as="generator")
            yield from zip(chunks, par(tasks))
        return
    client, cluster = _dask_client(scheduler, n_jobs)
    try:
        with parallel_config(backend="dask"):
            par = Parallel(return_as="generator")
            yield from zip(chunks, par(tasks))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _dask_client(scheduler: str | None, n_jobs: int):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ParameterError(
            "backend 'dask': expected dask.distributed installed (pip install 'ridecore[dask]'), "
            "got ImportError"
        ) from None
    if scheduler:
        return Client(scheduler), None
    cluster = LocalCluster(
        n_workers=int(n_jobs), threads_per_worker=1, processes=True,
        host="127.0.0.1", dashboard_address=None,
    )
    return Client(cluster), cluster


def evaluate_designs(
    designs: Sequence[Design],
    outputs: Sequence[str],
    *,
    speed_kmh: float | None = None,
    speeds_kmh: Sequence[float] | None = None,
    track: str | None = None,
    n_jobs: int = 2,
    backend: str = "loky",
    scheduler: str | None = None,
    progress: bool = False,
    metrics: bool = False,
):
    """Evaluate whole designs in parallel (e.g. ``ride compare``).

    Returns a list, per design, of either the RideMetrics (``metrics=True``) or
    the output values, or the error message string for a design that failed.
    """
    check_choice(backend, "backend", BACKENDS)
    kw: dict = {}
    if speed_kmh is not None:
        kw["speed_kmh"] = float(speed_kmh)
    if track is not None:
        kw["track"] = track
    tasks = [(d, tuple(outputs), kw, tuple(speeds_kmh or ()), metrics) for d in designs]
    if backend == "sequential" or len(designs) == 1:
        return [_design_task(*t) for t in tasks]
    from joblib import Parallel, delayed, parallel_config

    with parallel_config(backend="loky", n_jobs=int(n_jobs), inner_max_num_threads=1):
        return Parallel()(delayed(_design_task)(*t) for t in tasks)


def _design_task(design, outputs, kw, speeds, metrics):
    from ._evaluate import WorkingSpaceWarning, evaluate

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", WorkingSpaceWarning)
            if metrics:
                if speeds:
                    return [evaluate(design, speed_kmh=v, **{k: x for k, x in kw.items() if k != "speed_kmh"})
                            for v in speeds]
                return evaluate(design, **kw)
            return _metric_row(design, outputs, {**kw, "speeds_kmh": list(speeds)})
    except RideCoreError as err:
        return f"{type(err).__name__}: {err}"
