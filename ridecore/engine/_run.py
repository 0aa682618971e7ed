"""The one engine: a sample X (N, D) through a model callable, in fixed chunks.

The model is any callable ``fn(X_chunk) -> RowResults`` with an ``outputs``
attribute (a :class:`~ridecore.engine.RideFunction`, or an analytic function
wrapped by :class:`~ridecore.engine.VectorFunction`), as SALib and pymoo take
their models.  Chunks are the fixed blocks [k c, (k+1) c) of the row range, each
evaluated in one call with one BLAS thread (threadpoolctl), sequentially, by
joblib's loky processes or by a dask.distributed cluster through joblib's dask
backend.  The same rows share a chunk for 1 or 2 workers and after a resume,
so results are bit-identical.  Rows come back in input order; a row that fails
carries its :class:`~ridecore.engine.Failure` and never stops the batch.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
import warnings
from concurrent.futures import BrokenExecutor
from dataclasses import dataclass

import numpy as np

from .._validation import ParameterError, RideCoreError, check_choice, check_int, check_sample, show
from ._failure import FAILURE_KINDS
from ._progress import Progress
from ._store import EvaluationStore

__all__ = ["BatchResult", "evaluate_batch", "failure_counts", "BACKENDS", "CHUNK_SIZE", "WorkerWarning"]

BACKENDS = ("loky", "sequential", "dask")
#: rows per chunk.  A chunk is one batched pass (one assembly, stacked eigen-
#: decompositions, metrics as matrix products over the chunk), which amortises the
#: per-chunk Python work; 16 rows take ~40 ms on the paper design, so loky's ~1 ms
#: dispatch (0.5 ms of it pickling the callable) stays small and progress stays
#: frequent.  The rule: the smallest chunk at which the time per design stops
#: falling while the chunk's working set (its H_e: 5.5 MB at 16 rows) still sits
#: in cache.  Measured on the suspension study's Sobol' sample, one thread, chunk
#: sizes interleaved round by round on a shared 2-core VM: 8 rows ~8 % slower per
#: design than 16, 32 within +-4 % of 16, 64 and 128 slower.  Fixed, not derived
#: from the worker count: the same rows share a chunk whatever the workers and after
#: a resume (batched products may round differently from chunk to chunk at the last bit)
CHUNK_SIZE = 16


class WorkerWarning(UserWarning):
    """A worker process of the batch stopped and was replaced (its rows were re-run)."""


#: the start of loky's warning when it replaces a worker that stopped (joblib 1.6)
_LOKY_WORKER_STOPPED = "A worker stopped while some jobs were given to the executor"


@dataclass(frozen=True)
class BatchResult:
    """Y: (N, n_out) float, NaN where a row failed; ok: (N,) bool;
    errors: (N,) "kind: reason" or None; outputs, names: column and parameter
    names; n_computed: rows computed in this call (the rest came from the store);
    n_rejected: stored lines that failed validation (recomputed); elapsed_s: wall
    time of this call, s."""

    Y: np.ndarray
    ok: np.ndarray
    errors: tuple[str | None, ...]
    outputs: tuple[str, ...]
    names: tuple[str, ...]
    n_computed: int
    elapsed_s: float
    n_rejected: int = 0

    @property
    def n_failed(self) -> int:
        return int((~self.ok).sum())

    def failure_counts(self) -> dict[str, int]:
        """{failure kind: rows} of the failed rows (see :func:`failure_counts`)."""
        return failure_counts(self.errors, self.Y)

    def summary(self) -> str:
        rate = self.n_computed / self.elapsed_s if self.elapsed_s > 0 else float("inf")
        line = (
            f"{self.Y.shape[0]} evaluations ({self.n_computed} computed, "
            f"{self.Y.shape[0] - self.n_computed} from store) in {self.elapsed_s:.1f} s, "
            f"{rate:.1f} evaluations/s"
        )
        if self.n_rejected:
            line += f"; {self.n_rejected} stored lines rejected and recomputed"
        if self.n_failed:
            line += f"; {self.n_failed} failed (" + ", ".join(
                f"{n} {k}" for k, n in self.failure_counts().items()) + ")"
        return line


def failure_counts(errors, Y) -> dict[str, int]:
    """{failure kind: rows} of the rows that failed (an error "kind: reason") or gave a
    non-finite output ("non-finite output"), kinds in FAILURE_KINDS order."""
    counts: dict[str, int] = {}
    for e, y in zip(errors, np.asarray(Y, dtype=float)):
        if e is None and np.all(np.isfinite(y)):
            continue
        kind = (e or "non-finite output").split(":", 1)[0]
        counts[kind] = counts.get(kind, 0) + 1
    order = {k: i for i, k in enumerate(FAILURE_KINDS)}
    return dict(sorted(counts.items(), key=lambda kv: order.get(kv[0], len(order))))


def _chunks(idx: np.ndarray, chunk_size: int) -> list[np.ndarray]:
    """The rows ``idx`` grouped by the fixed blocks [k c, (k+1) c) of the row range."""
    if idx.size == 0:
        return []
    group = idx // chunk_size
    return np.split(idx, np.flatnonzero(np.diff(group)) + 1)


def _run_chunk(fn, rows_x):
    """fn(rows_x) with one BLAS thread; returns (Y, errors as strings)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        res = fn(np.asarray(rows_x, dtype=float))
    return np.asarray(res.Y, dtype=float), [None if f is None else str(f) for f in res.failures]


def max_workers() -> int:
    """Cores this process may use (the cap on n_jobs)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        return os.cpu_count() or 1


def evaluate_batch(
    fn,
    X,
    *,
    n_jobs: int = 2,
    backend: str = "loky",
    scheduler: str | None = None,
    chunk_size: int | None = None,
    store: EvaluationStore | None = None,
    progress: bool | Progress = True,
    row_offset: int = 0,
) -> BatchResult:
    """Evaluate every row of X (N, D) with the model callable ``fn``.

    fn: ``fn(X_chunk (n, D)) -> RowResults`` (Y (n, n_out), failures (n,)) with
    attributes ``outputs`` (and ``names``, D of them, if it has names).
    backend: "loky" (processes, n_jobs workers), "sequential" (in process) or
    "dask" (joblib's dask backend on the cluster at ``scheduler``, or a new
    LocalCluster of n_jobs workers).  store: rows already in it (same x, bit for
    bit) are reused by whole chunks, the others appended as they finish;
    row_offset: index of X[0] in the store (a batch that grows batch by batch,
    as an optimiser's).  progress: a bar on stderr (or a Progress to advance).
    Returns a BatchResult with rows in input order.
    """
    if not callable(fn) or isinstance(getattr(fn, "outputs", None), str) or not isinstance(
            getattr(fn, "outputs", None), tuple | list):
        raise ParameterError(f"fn: expected a model callable with outputs (a RideFunction or VectorFunction), "
                             f"got {show(fn)} ({type(fn).__name__})")
    check_choice(backend, "backend", BACKENDS)
    names = tuple(getattr(fn, "names", ()))
    outputs = tuple(fn.outputs)
    X = check_sample(X, len(names) if names else None)
    n_jobs = check_int(n_jobs, "n_jobs", 1, what="workers")
    c = CHUNK_SIZE if chunk_size is None else check_int(chunk_size, "chunk_size", 1, what="rows per chunk")
    row_offset = check_int(row_offset, "row_offset", 0, what="rows")
    if store is not None and not isinstance(store, EvaluationStore):
        raise ParameterError(f"store: expected an EvaluationStore or None, got {show(store)}")
    N = X.shape[0]
    Y = np.full((N, len(outputs)), np.nan)
    errors: list[str | None] = [None] * N
    stored = store.load() if store is not None else {}
    n_rejected = store.n_rejected if store is not None else 0
    have = np.zeros(N, dtype=bool)
    for i in range(N):
        r = stored.get(row_offset + i)
        if r is not None and r.x.shape == X[i].shape and r.x.tobytes() == X[i].tobytes():
            have[i] = True
        elif r is not None:
            n_rejected += 1  # a row that is not the one asked for: recompute it
    # reuse whole chunks only (a chunk evaluated in one pass rounds as one): a chunk
    # is whole when every row of its block [k c, (k+1) c) is stored
    reuse = np.repeat(np.logical_and.reduceat(have, np.arange(0, N, c)), c)[:N] if N else have
    for i in np.flatnonzero(reuse):
        r = stored[row_offset + i]
        Y[i], errors[i] = r.y, r.error
    todo = np.flatnonzero(~reuse)
    chunks = _chunks(todo, c)
    t0 = time.perf_counter()
    with contextlib.ExitStack() as stack:
        # connect to (or start) the cluster before the bar and the store: a scheduler
        # that fails its handshake is then one error line, with no bar drawn after it
        # and no store opened
        if backend == "dask" and chunks:
            stack.enter_context(_dask_session(scheduler, n_jobs))
        own_bar = not isinstance(progress, Progress)
        bar = Progress(N, enabled=bool(progress), done=N - todo.size) if own_bar else progress
        if own_bar:
            # a batch that stops on an error closes its bar before the error is shown
            stack.callback(bar.close)
        else:
            bar.update(N - todo.size)
        fh = store.open_for_append() if store is not None and todo.size else None
        if fh is not None:
            stack.callback(store.close, fh)
        for rows, (ys, errs) in _dispatch(fn, X, chunks, n_jobs, backend):
            Y[rows] = ys
            for i, e in zip(rows, errs):
                errors[i] = e
            if fh is not None:
                EvaluationStore.append(fh, rows + row_offset, X[rows], ys, errs)
            bar.update(len(rows))
    elapsed = time.perf_counter() - t0
    ok = np.array([e is None for e in errors], dtype=bool) & np.all(np.isfinite(Y), axis=1)
    return BatchResult(Y, ok, tuple(errors), outputs, names, int(todo.size), elapsed, n_rejected)


@contextlib.contextmanager
def _worker_failures(backend: str):
    """Worker trouble as one clear line: a worker that dies (killed for memory, a
    crash in native code) ends the batch with a RideCoreError instead of joblib's
    or dask's traceback, and loky's two-line warning about a replaced worker
    becomes one :class:`WorkerWarning`.  Warnings are recorded only inside the
    block (and every other one re-issued as it was)."""
    killed: tuple[type[BaseException], ...] = (BrokenExecutor,)
    if backend == "dask":
        with contextlib.suppress(ImportError):
            from distributed import KilledWorker

            killed = (BrokenExecutor, KilledWorker)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("default")
        try:
            yield
        except killed as err:
            raise RideCoreError(
                f"backend {backend!r}: a worker process died ({type(err).__name__}; killed for "
                f"memory or crashed); rows finished before it are kept in the store, rerun with "
                f"--resume or fewer --jobs") from None
    for w in seen:
        if issubclass(w.category, UserWarning) and str(w.message).startswith(_LOKY_WORKER_STOPPED):
            warnings.warn("a worker process stopped and was replaced (out of memory or a crash); "
                          "its rows were re-run", WorkerWarning, stacklevel=4)
        else:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno, source=w.source)


def _dispatch(fn, X, chunks, n_jobs, backend):
    """Yield (rows, (ys, errs)) per chunk, in chunk order, as each completes (the
    engine advances the progress bar and the store on each).  The dask backend runs
    on the client of the enclosing :func:`_dask_session`."""
    if not chunks:
        return
    if backend == "sequential" or (backend == "loky" and (int(n_jobs) == 1 or len(chunks) == 1)):
        for rows in chunks:
            yield rows, _run_chunk(fn, X[rows])
        return
    from joblib import Parallel, delayed, parallel_config

    tasks = (delayed(_run_chunk)(fn, X[rows]) for rows in chunks)
    # no memory-mapping of arguments (a chunk is 16 rows: nothing to gain) and any
    # scratch file in the temp folder the user configured (TMPDIR), not /dev/shm
    scratch = dict(temp_folder=tempfile.gettempdir(), max_nbytes=None)
    if backend == "loky":
        with _worker_failures(backend), parallel_config(
                backend="loky", n_jobs=min(int(n_jobs), len(chunks)), inner_max_num_threads=1,
                **scratch):
            yield from zip(chunks, Parallel(return_as="generator")(tasks))
        return
    with _worker_failures(backend), parallel_config(backend="dask", **scratch):
        yield from zip(chunks, Parallel(return_as="generator")(tasks))


@contextlib.contextmanager
def _dask_session(scheduler: str | None, n_jobs: int):
    """A dask client (the current one inside the block, which joblib's dask backend
    uses) on the cluster at ``scheduler`` or on a new LocalCluster of n_jobs workers;
    both closed at the end of the block."""
    client, cluster = _dask_client(scheduler, n_jobs)
    try:
        yield client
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
        from ._backend import check_scheduler  # _backend imports this module

        check_scheduler(scheduler, "scheduler")
        try:
            return Client(scheduler, timeout="10s"), None
        except Exception as err:
            # the check reads only the first frame's length: a server gone since, or one
            # that frames like dask and then sends garbage, fails inside dask's handshake
            # with whatever its parser raises (struct.error, ValueError, msgpack's
            # errors, CommClosedError, OSError, TimeoutError, ...): every one of them
            # means the same thing to the user
            kind = type(err).__qualname__
            if type(err).__module__ != "builtins":  # struct.error, not a bare "error"
                kind = f"{type(err).__module__}.{kind}"
            detail = (str(err).strip().splitlines() or [""])[0][:200]
            raise ParameterError(
                f"scheduler {scheduler}: expected a dask scheduler, got a server that is not one "
                f"(its handshake failed: {kind}{': ' + detail if detail else ''})") from None
    # the workers' scratch space (spilled data, locks) in the temp folder the user
    # configured (TMPDIR), whatever dask's own configuration says
    cluster = LocalCluster(
        n_workers=int(n_jobs), threads_per_worker=1, processes=True,
        host="127.0.0.1", dashboard_address=None, local_directory=tempfile.gettempdir(),
    )
    return Client(cluster), cluster


def add_engine_arguments(p) -> None:
    """The engine's command-line options, one wording for every batch command:
    ``--jobs`` (workers, default 2), ``--backend`` (BACKENDS) and ``--scheduler``."""
    p.add_argument("--jobs", type=int, default=2, metavar="J", help="workers (default 2)")
    p.add_argument("--backend", choices=BACKENDS, default=None,
                   help="loky (default), sequential, or dask (with --scheduler, or a LocalCluster)")
    p.add_argument("--scheduler", default=None, metavar="ADDR",
                   help="dask.distributed scheduler address, e.g. tcp://10.0.0.5:8786")
