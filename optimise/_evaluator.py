"""The one gate every optimiser evaluates through: batches, budget, history, resume.

An :class:`Evaluator` takes unit-cube points U (n, D), maps them to SI designs,
evaluates the new ones in one call of the engine (:func:`ridecore.engine.evaluate_batch`
with the problem's model function: a :class:`ridecore.engine.RideFunction`, every
row through the batched kernel and one batched hunting search; n_jobs loky
workers, one BLAS thread each, so 1 and 2 workers give bit-identical rows), and
returns the objective and constraint margins.

- Every distinct SI point is evaluated once (a repeated query is free) and
  counts once against the budget; a batch that would overrun the budget raises
  :class:`BudgetExhausted` before anything is evaluated.
- Every evaluated row goes to the engine's :class:`ridecore.engine.EvaluationStore`
  as the batch returns (row = order of evaluation).  A resumed run copies the
  validated rows of an earlier store into its own: the optimisers are
  deterministic for a given seed, so they replay the same queries, the engine
  finds the stored rows (same x, bit for bit) without computing, and the run
  continues from where the earlier one stopped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ridecore import ParameterError
from ridecore.engine import EvaluationStore, Progress, evaluate_batch, study_hash

from ._problem import FEAS_TOL, Problem

__all__ = ["Evaluator", "BudgetExhausted", "Evaluation", "HISTORY_NAME"]

#: the evaluation store of an optimisation run folder
HISTORY_NAME = "history.jsonl"


class BudgetExhausted(Exception):
    """The next batch would exceed the evaluation budget (nothing was evaluated)."""


@dataclass(frozen=True)
class Evaluation:
    """One evaluated design.

    index: 0-based order of evaluation; x: (D,) SI values; objective: the
    metric as reported (not sign-flipped); margins: (m,) normalised constraint
    margins (>= 0 feasible); values: (m,) raw constraint values (units of
    ``Problem.constraints``); outputs: the row (``Problem.outputs``);
    feasible: inside the bounds and every margin >= -FEAS_TOL; error: why the
    model failed, or None.
    """

    index: int
    x: tuple[float, ...]
    objective: float
    margins: tuple[float, ...]
    values: tuple[float, ...]
    outputs: tuple[float, ...]
    feasible: bool
    in_bounds: bool
    error: str | None


def _key(x: np.ndarray) -> bytes:
    return np.ascontiguousarray(x, dtype=float).tobytes()


class Evaluator:
    """Evaluate unit-cube points of ``problem`` within ``budget`` evaluations.

    n_jobs: batch workers (1: in process, the "sequential" backend).
    store: JSON-lines file to append every evaluation to (None: keep in memory).
    resume_from: an earlier store whose rows are reused as a cache.
    progress: one status line on stderr per batch (throttled when not a TTY).
    """

    def __init__(
        self,
        problem: Problem,
        budget: int,
        *,
        n_jobs: int = 1,
        store: str | Path | None = None,
        resume_from: str | Path | None = None,
        progress: bool = False,
        label: str = "",
    ):
        if int(budget) < 1:
            raise ParameterError(f"budget: expected at least 1 evaluation, got {budget}")
        if int(n_jobs) < 1:
            raise ParameterError(f"jobs: expected at least 1 worker, got {n_jobs}")
        self.problem = problem
        self.budget = int(budget)
        self.n_jobs = int(n_jobs)
        self.label = label
        self.key = study_hash(problem.identity())
        self._fn = problem.model_function()
        self._index: dict[bytes, int] = {}
        self._X: list[np.ndarray] = []
        self._Y: list[np.ndarray] = []
        self._err: list[str | None] = []
        self._F: list[float] = []
        self._G: list[np.ndarray] = []
        self._V: list[np.ndarray] = []
        self._feas: list[bool] = []
        self._best_i: int | None = None
        self.n_computed = 0
        self.n_reused = 0
        self.store = None
        self._scratch = None
        if store is None and resume_from is not None:  # continue into a store of this process's own
            import tempfile

            self._scratch = tempfile.TemporaryDirectory(prefix="ridecore-resume-")
            store = Path(self._scratch.name) / HISTORY_NAME
        if store is not None:
            self.store = EvaluationStore(store, self.key, problem.outputs, problem.names)
            if resume_from is not None:
                self._copy_rows(Path(resume_from))
        self._bar = Progress(self.budget, label=f"evaluations{f' ({label})' if label else ''}", enabled=progress)

    # -- store ---------------------------------------------------------------------
    def _copy_rows(self, path: Path) -> None:
        """Copy the validated rows of an earlier run's store into this run's store."""
        if path.is_dir():
            path = path / HISTORY_NAME
        if not path.is_file():
            raise ParameterError(f"resume: expected an evaluation history at {path}, got none")
        old = EvaluationStore(path, self.key, self.problem.outputs, self.problem.names)
        try:
            rows = old.load()
        except ParameterError as err:
            raise ParameterError(f"resume {path}: expected problem hash {self.key}: {err} "
                                 "(the problem, base design or objective changed)") from None
        fh = self.store.open_for_append()
        try:
            for i in sorted(rows):
                r = rows[i]
                EvaluationStore.append(fh, [i], [r.x], [r.y], [r.error])
        finally:
            self.store.close(fh)

    # -- evaluation ----------------------------------------------------------------
    @property
    def used(self) -> int:
        return len(self._X)

    @property
    def remaining(self) -> int:
        return self.budget - self.used

    def evaluate(self, U) -> tuple[np.ndarray, np.ndarray]:
        """Objective (to minimise) F (n,) and margins G (n, m) at unit-cube points U (n, D)."""
        U = np.atleast_2d(np.asarray(U, dtype=float))
        return self.evaluate_x(self.problem.to_x(U))

    def evaluate_x(self, X) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`evaluate` for SI points X (n, D) (used for an out-of-bounds baseline)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        new: dict[bytes, np.ndarray] = {}
        for x in X:
            k = _key(x)
            if k not in self._index and k not in new:
                new[k] = x
        if len(new) > self.remaining:
            raise BudgetExhausted(
                f"{len(new)} new evaluations requested, {self.remaining} left of {self.budget}")
        if new:
            self._run(list(new.values()))
        idx = [self._index[_key(x)] for x in X]
        return np.array([self._F[i] for i in idx]), np.array([self._G[i] for i in idx]).reshape(
            len(idx), len(self.problem.constraints))

    def _run(self, xs: list[np.ndarray]) -> None:
        Xa = np.array(xs)
        res = evaluate_batch(self._fn, Xa, n_jobs=self.n_jobs,
                             backend="sequential" if self.n_jobs == 1 else "loky",
                             store=self.store, progress=False, row_offset=self.used)
        self.n_computed += res.n_computed
        self.n_reused += len(xs) - res.n_computed
        Ya, errs = res.Y, res.errors
        F, G, V = self.problem.assess(Xa, Ya)
        p = self.problem
        for j, x in enumerate(xs):
            i = len(self._X)
            self._index[_key(x)] = i
            self._X.append(x.copy())
            self._Y.append(Ya[j])
            self._err.append(errs[j])
            self._F.append(float(F[j]))
            self._G.append(G[j])
            self._V.append(V[j])
            in_b = bool(np.all(x >= p.lower) and np.all(x <= p.upper))
            feas = in_b and math.isfinite(F[j]) and bool(np.all(G[j] >= -FEAS_TOL))
            self._feas.append(feas)
            # strict "<": ties keep the earliest point, so the baseline wins ties
            if feas and (self._best_i is None or F[j] < self._F[self._best_i]):
                self._best_i = i
        best = self._best_i
        self._bar.update(len(xs), status="no feasible design yet" if best is None
                         else self.problem.status_text(self._F[best]))

    # -- history -------------------------------------------------------------------
    def record(self, i: int) -> Evaluation:
        p = self.problem
        x = self._X[i]
        in_b = bool(np.all(x >= p.lower) and np.all(x <= p.upper))
        G = self._G[i]
        F = self._F[i]
        feas = self._feas[i]
        sign = -1.0 if p.objective.sense == "max" else 1.0
        return Evaluation(
            index=i, x=tuple(float(v) for v in x), objective=sign * F,
            margins=tuple(float(v) for v in G), values=tuple(float(v) for v in self._V[i]),
            outputs=tuple(float(v) for v in self._Y[i]), feasible=feas, in_bounds=in_b,
            error=self._err[i],
        )

    def history(self) -> tuple[Evaluation, ...]:
        return tuple(self.record(i) for i in range(self.used))

    def best_index(self) -> int | None:
        """Index of the best feasible evaluation (lowest F; ties: earliest), or None."""
        return self._best_i

    def objective_array(self) -> np.ndarray:
        """F (n,) to minimise for every evaluation so far (+inf where failed)."""
        return np.array(self._F)

    def margins_array(self) -> np.ndarray:
        """G (n, m) for every evaluation so far."""
        return np.array(self._G).reshape(self.used, len(self.problem.constraints))

    def points_u(self) -> np.ndarray:
        """Unit-cube coordinates (n, D) of every evaluation so far."""
        return self.problem.to_u(np.array(self._X).reshape(self.used, self.problem.dim))

    def feasible_array(self) -> np.ndarray:
        return np.array(self._feas, dtype=bool)

    def best(self) -> Evaluation | None:
        i = self.best_index()
        return None if i is None else self.record(i)

    def least_violation_index(self) -> int | None:
        """Index of the in-bounds evaluation closest to feasible (sum of negative margins)."""
        best, bi = math.inf, None
        p = self.problem
        for i in range(self.used):
            x = self._X[i]
            if not (np.all(x >= p.lower) and np.all(x <= p.upper)):
                continue
            v = float(np.sum(np.maximum(0.0, -self._G[i]))) if math.isfinite(self._F[i]) else math.inf
            if v < best:
                best, bi = v, i
        return bi
