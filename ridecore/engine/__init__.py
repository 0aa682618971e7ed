"""The evaluation engine: one model contract and one way to run it.

- :class:`RideFunction`: base design + varied parameter names + outputs +
  speeds and speed policy; ``fn(X (N, D)) -> RowResults`` (Y (N, n_out) and a
  typed :class:`Failure` or None per row), every row through the batched kernel.
- :func:`evaluate_batch`: any such callable over a sample, in fixed chunks,
  sequentially, on joblib's loky processes or on Dask, one BLAS thread per
  worker, with one resumable :class:`EvaluationStore` and one :class:`Progress`.
- :class:`VectorFunction`: an analytic function in the same contract.
- per-position outputs ``METRIC@POSITION`` (``a_v@centre``, ``a_v@worst``,
  :func:`position_output`): the seats along the car through the same contract.
"""

from ._backend import SCHEDULER_TIMEOUT_S, WorkerCountWarning, check_scheduler, resolve_backend
from ._failure import FAILURE_KINDS, ROW_ERRORS, Failure, failure_of
from ._function import (
    HUNTING,
    POSITION_SEP,
    SPEED,
    SPEED_POLICIES,
    WORST_X,
    HuntingSearch,
    RideFunction,
    RowResults,
    VectorFunction,
    position_output,
    ride_outputs,
)
from ._limits import MAX_EVALUATIONS, SECONDS_PER_EVALUATION, physical_memory_bytes
from ._progress import Progress
from ._run import (
    BACKENDS,
    CHUNK_SIZE,
    BatchResult,
    WorkerWarning,
    add_engine_arguments,
    evaluate_batch,
    failure_counts,
    max_workers,
)
from ._store import EvaluationStore, StoredRow, open_regular, study_hash

__all__ = [
    "MAX_EVALUATIONS",
    "SECONDS_PER_EVALUATION",
    "physical_memory_bytes",
    "RideFunction",
    "VectorFunction",
    "RowResults",
    "HuntingSearch",
    "SPEED",
    "HUNTING",
    "SPEED_POLICIES",
    "ride_outputs",
    "position_output",
    "POSITION_SEP",
    "WORST_X",
    "Failure",
    "FAILURE_KINDS",
    "ROW_ERRORS",
    "failure_of",
    "evaluate_batch",
    "add_engine_arguments",
    "BatchResult",
    "failure_counts",
    "BACKENDS",
    "CHUNK_SIZE",
    "max_workers",
    "EvaluationStore",
    "open_regular",
    "StoredRow",
    "study_hash",
    "Progress",
    "resolve_backend",
    "check_scheduler",
    "SCHEDULER_TIMEOUT_S",
    "WorkerCountWarning",
    "WorkerWarning",
]
