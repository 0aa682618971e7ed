"""Multi-start SLSQP with finite-difference gradients evaluated as batches.

Starts: the baseline, then a seeded Latin hypercube (scipy.stats.qmc) of
further starts in the unit cube.  Each start runs SLSQP (Kraft 1988, scipy
``method="SLSQP"``) on the unit cube with the constraint margins as inequality
constraints.  A value (objective and margins) costs one evaluation; a gradient
costs one batch of D forward-difference points ``u + h e_i`` (backward where
``u_i + h > 1``), evaluated in parallel.  The model is a deterministic
frequency-domain computation, smooth in the parameters, so a small step is
accurate: with h = 1e-6 in the unit cube (a 2e-6 relative change of a
stiffness spanning a decade) the round-off error of the difference (~1e-14/h)
is ~1e-8 of the gradient.

The budget is shared: each start may use the remaining evaluations divided by
the starts left; a start that converges early leaves its share to the next.
"""

from __future__ import annotations

import math

import numpy as np

from ._evaluator import BudgetExhausted, Evaluator

__all__ = ["run_local", "FD_STEP", "n_starts"]

#: forward-difference step in the unit cube (see the module docstring)
FD_STEP = 1e-6
#: SLSQP tolerance on the scaled objective (f / |f(baseline)|)
FTOL = 1e-10
#: scaled objective reported where the model fails (1000 x the baseline's)
FAILED_VALUE = 1e3


class _StartBudget(Exception):
    """This start used its share of the budget."""


def n_starts(dim: int, budget: int) -> int:
    """Starts: enough budget for ~10 gradient iterations each (10 (D + 2)
    evaluations), between 1 and 8."""
    return int(max(1, min(8, budget // (10 * (dim + 2)))))


class _Oracle:
    """Values and finite-difference Jacobians at unit-cube points, cached."""

    def __init__(self, ev: Evaluator, scale: float, limit: int):
        self.ev = ev
        self.scale = scale
        self.limit = limit  # evaluations this start may reach (ev.used <= limit)
        self._vals: dict[bytes, tuple[float, np.ndarray]] = {}
        self._grads: dict[bytes, tuple[np.ndarray, np.ndarray]] = {}

    def _batch(self, U: np.ndarray):
        new = U.shape[0]
        if self.ev.used + new > self.limit:
            raise _StartBudget
        return self.ev.evaluate(U)

    def value(self, u: np.ndarray) -> tuple[float, np.ndarray]:
        """Scaled objective and margins; where the model fails (unstable, a bump stop
        engaged at rest) a large objective and violated margins, so that SLSQP's
        line search backs off instead of the start ending."""
        u = np.clip(u, 0.0, 1.0)
        k = u.tobytes()
        if k not in self._vals:
            F, G = self._batch(u[None, :])
            f = F[0] / self.scale
            self._vals[k] = (f if math.isfinite(f) else FAILED_VALUE, G[0])
        return self._vals[k]

    def grad(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        u = np.clip(u, 0.0, 1.0)
        k = u.tobytes()
        if k not in self._grads:
            f0, g0 = self.value(u)
            if f0 == FAILED_VALUE:
                raise _FailedPoint
            D = u.size
            steps = np.where(u + FD_STEP <= 1.0, FD_STEP, -FD_STEP)
            U = np.repeat(u[None, :], D, axis=0)
            U[np.arange(D), np.arange(D)] += steps
            F, G = self._batch(U)
            if not np.all(np.isfinite(F)):
                raise _FailedPoint
            df = (F / self.scale - f0) / steps
            dg = (G - g0[None, :]) / steps[:, None]  # (D, m)
            self._grads[k] = (df, dg.T)
        return self._grads[k]


class _FailedPoint(Exception):
    """The model failed where a gradient is needed (e.g. unstable): end this start."""


def run_local(ev: Evaluator, seed: int | None) -> str:
    """Minimise over the unit cube from several starts; returns the termination message."""
    from scipy.optimize import minimize
    from scipy.stats import qmc

    p = ev.problem
    D = p.dim
    n = n_starts(D, ev.remaining)
    rng = np.random.default_rng(seed)
    starts = [p.u_base]
    if n > 1:
        starts += list(qmc.LatinHypercube(d=D, rng=rng).random(n - 1))
    m = len(p.constraints)
    F0, _ = ev.evaluate(p.u_base[None, :])
    scale = abs(F0[0]) if math.isfinite(F0[0]) and F0[0] != 0 else 1.0
    notes = []
    for j, u0 in enumerate(starts):
        left = len(starts) - j
        if ev.remaining < D + 2:
            notes.append(f"start {j + 1}: no budget left")
            break
        oracle = _Oracle(ev, scale, ev.used + ev.remaining // left)
        cons = []
        if m:
            cons = [{"type": "ineq", "fun": lambda u, o=oracle: o.value(u)[1],
                     "jac": lambda u, o=oracle: o.grad(u)[1]}]
        try:
            res = minimize(
                lambda u, o=oracle: o.value(u)[0], u0, jac=lambda u, o=oracle: o.grad(u)[0],
                method="SLSQP", bounds=[(0.0, 1.0)] * D, constraints=cons,
                options={"maxiter": 10_000, "ftol": FTOL},
            )
            notes.append(f"start {j + 1}: {res.message}")
        except _StartBudget:
            notes.append(f"start {j + 1}: its budget share was used")
        except _FailedPoint:
            notes.append(f"start {j + 1}: the model failed at a requested point")
        except BudgetExhausted:
            notes.append(f"start {j + 1}: budget used")
            break
    return "multi-start SLSQP: " + "; ".join(notes)
