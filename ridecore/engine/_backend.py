"""Choosing the engine's backend from the user's --backend, --scheduler and --jobs."""

from __future__ import annotations

import warnings

from .._validation import ParameterError, check_choice
from ._run import BACKENDS, max_workers

__all__ = ["resolve_backend", "WorkerCountWarning"]


class WorkerCountWarning(UserWarning):
    """More workers were asked for than this machine has cores."""


def resolve_backend(backend: str | None, scheduler: str | None, jobs: int) -> tuple[str, int]:
    """(backend, workers): ``backend`` if given, else dask when a ``scheduler`` is
    given, else loky; a scheduler needs dask, ``jobs`` at least one worker, and a
    local backend is capped at the cores available (with a warning).  Checked
    before any run folder is made."""
    backend = backend or ("dask" if scheduler else "loky")
    check_choice(backend, "backend", BACKENDS)
    if scheduler and backend != "dask":
        raise ParameterError(f"--scheduler: expected --backend dask, got --backend {backend}")
    if int(jobs) < 1:
        raise ParameterError(f"--jobs: expected at least 1 worker, got {jobs}")
    cores = max_workers()
    if backend != "dask" or not scheduler:
        if int(jobs) > cores:
            warnings.warn(f"--jobs {jobs}: this machine has {cores} cores; using {cores} workers",
                          WorkerCountWarning, stacklevel=2)
            jobs = cores
    return backend, int(jobs)
