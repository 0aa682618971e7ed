"""One result type for every optimisation method."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ._evaluator import Evaluation

__all__ = ["OptimisationResult", "VariableResult", "ConstraintMargin", "AT_BOUND_TOL"]

#: a variable is flagged at a bound within this fraction of its (log) range
AT_BOUND_TOL = 1e-4


@dataclass(frozen=True)
class VariableResult:
    """One design variable: bounds, baseline and optimum (SI, ``unit``);
    at_bound: "lower", "upper" or "" (within AT_BOUND_TOL of the search range)."""

    name: str
    unit: str
    scale: str
    lower: float
    upper: float
    baseline: float
    optimum: float
    at_bound: str


@dataclass(frozen=True)
class ConstraintMargin:
    """A constraint at one design: raw value and limit (``unit``) and the
    normalised margin (>= 0 satisfied; -0.1 = 10 % past the limit)."""

    name: str
    value: float
    limit: float
    unit: str
    margin: float

    @property
    def satisfied(self) -> bool:
        from ._problem import FEAS_TOL

        return self.margin >= -FEAS_TOL


@dataclass(frozen=True)
class OptimisationResult:
    """The outcome of :func:`optimise.optimise`, whatever the method.

    optimum: the best feasible evaluation (or, if none was feasible, the one
    closest to feasible; then ``feasible`` is False); baseline: the base design
    (or an analytic problem's start).  objective values are the metric as
    reported (a maximised metric is not sign-flipped).  outputs: the names of
    the columns of ``Evaluation.outputs``.  history: every evaluation in order.
    evaluations: distinct designs evaluated (budget used), n_computed: those
    computed in this run (the rest came from a resumed history).
    """

    problem: str
    method: str
    seed: int | None
    budget: int
    objective_name: str
    sense: str
    feasible: bool
    optimum: Evaluation
    baseline: Evaluation
    variables: tuple[VariableResult, ...]
    constraints: tuple[ConstraintMargin, ...]
    baseline_constraints: tuple[ConstraintMargin, ...]
    outputs: tuple[str, ...]
    evaluations: int
    n_computed: int
    history: tuple[Evaluation, ...]
    message: str

    # -- convenience ---------------------------------------------------------------
    @property
    def x(self) -> dict[str, float]:
        """Optimum variable values, SI, by name."""
        return {v.name: v.optimum for v in self.variables}

    @property
    def objective(self) -> float:
        return self.optimum.objective

    @property
    def baseline_objective(self) -> float:
        return self.baseline.objective

    def metrics(self, which: str = "optimum") -> Mapping[str, float]:
        """Row outputs (a_v, a_wz, ... working space, hunting) of "optimum" or "baseline"."""
        ev = self.optimum if which == "optimum" else self.baseline
        return dict(zip(self.outputs, ev.outputs))

    def best_so_far(self) -> np.ndarray:
        """(n,) best feasible objective after each evaluation (NaN before the first)."""
        sign = -1.0 if self.sense == "max" else 1.0
        out = np.full(len(self.history), np.nan)
        best = math.inf
        for i, e in enumerate(self.history):
            if e.feasible and sign * e.objective < best:
                best = sign * e.objective
            out[i] = sign * best if math.isfinite(best) else np.nan
        return out

    def evaluations_to_within(self, rel: float = 0.01, target: float | None = None) -> int | None:
        """Evaluations needed until the best feasible objective was within ``rel``
        (relative) of ``target`` (default: this run's optimum); None if never."""
        target = self.objective if target is None else target
        tol = rel * abs(target)
        b = self.best_so_far()
        sign = -1.0 if self.sense == "max" else 1.0
        for i, v in enumerate(b):
            if np.isfinite(v) and sign * (v - target) <= tol:
                return i + 1
        return None

    def to_dict(self) -> dict:
        """JSON-ready summary (no history; see ``history_rows``)."""
        return {
            "problem": self.problem,
            "method": self.method,
            "seed": self.seed,
            "budget": self.budget,
            "objective_name": self.objective_name,
            "sense": self.sense,
            "feasible": self.feasible,
            "objective": self.objective,
            "baseline_objective": self.baseline_objective,
            "variables": [v.__dict__ for v in self.variables],
            "constraints": [c.__dict__ for c in self.constraints],
            "baseline_constraints": [c.__dict__ for c in self.baseline_constraints],
            "optimum_outputs": dict(self.metrics("optimum")),
            "baseline_outputs": dict(self.metrics("baseline")),
            "evaluations": self.evaluations,
            "n_computed": self.n_computed,
            "message": self.message,
        }

    def history_header(self, names) -> list[str]:
        return (["index"] + list(names) + list(self.outputs)
                + [f"margin:{c.name}" for c in self.constraints]
                + ["feasible", "best_so_far", "error"])

    def history_rows(self):
        """Rows for the history CSV (header from ``history_header(variable names)``)."""
        best = self.best_so_far()
        for e, b in zip(self.history, best):
            yield ([e.index] + list(e.x) + list(e.outputs) + list(e.margins)
                   + [int(e.feasible), b, e.error or ""])
