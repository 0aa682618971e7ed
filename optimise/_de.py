"""Differential evolution (scipy.optimize.differential_evolution), one batch per generation.

scipy's ``vectorized=True`` mode hands the whole trial population (D, S) to
one call; that call is one :class:`~optimise._evaluator.Evaluator` batch, run
by the batch engine on n_jobs workers.  The alternative, ``workers=`` a map,
would give the same rows, but scipy then calls the objective once per member
and cannot pass the constraints in the same batch.  With ``vectorized`` the
constraint function (also vectorised) is called first on the trial population
and evaluates it; the objective call for the feasible members then hits the
evaluator's cache.  The rows do not depend on the number of workers (one BLAS
thread each), and scipy's random stream depends only on ``seed``, so the
result is identical for 1 and 2 workers.

Constraints are handled by scipy's feasibility rules (Lampinen 2002: feasible
beats infeasible, among infeasible the smaller violation wins).  The initial
population is a seeded Latin hypercube with the baseline as its first member,
so the optimum is never worse than a feasible baseline.  Trial members that
violate a constraint computable without the model (static deflection, linear)
are rejected without a model evaluation.  Storn & Price (1997).
"""

from __future__ import annotations

import numpy as np

from ._evaluator import BudgetExhausted, Evaluator
from ._problem import FEAS_TOL

__all__ = ["run_de", "population_size"]


def population_size(dim: int, budget: int) -> int:
    """S members: 10 D (scipy's default is 15 D), but at least 5 generations'
    worth of budget (S <= budget / 5) and never fewer than scipy's minimum of 5."""
    return int(max(5, min(10 * dim, budget // 5)))


def run_de(ev: Evaluator, seed: int | None) -> str:
    """Minimise over the unit cube; returns the termination message."""
    from scipy.optimize import NonlinearConstraint, differential_evolution
    from scipy.stats import qmc

    p = ev.problem
    D = p.dim
    S = population_size(D, ev.remaining)
    if ev.remaining < S:
        return "budget smaller than one population"
    # generations until the budget is used: members skipped for violating a
    # model-free constraint cost nothing, so the evaluator's BudgetExhausted
    # ends the run rather than a fixed count
    maxiter = ev.remaining // S - 1 if not p.model_free.any() else 100_000
    rng = np.random.default_rng(seed)
    init = qmc.LatinHypercube(d=D, rng=rng).random(S)
    init[0] = p.u_base
    m = len(p.constraints)

    def _F(Ut):  # (D, S) -> (S,)
        F, _ = ev.evaluate(np.asarray(Ut).T)
        return F

    mf = p.model_free

    def _G(Ut):  # (D, S) -> (m, S)
        U = np.atleast_2d(np.asarray(Ut).T)
        # members that violate a model-free constraint (static deflection, linear)
        # are infeasible whatever the model says: skip their model evaluation and
        # report the model columns as satisfied (unknown)
        G = np.nan_to_num(p.model_free_margins(p.to_x(U)), nan=0.0)
        ok = np.all(G[:, mf] >= -FEAS_TOL, axis=1)
        if ok.any():
            G[ok] = ev.evaluate(U[ok])[1]
        return G.T

    cons = (NonlinearConstraint(_G, 0.0, np.inf),) if m else ()
    try:
        res = differential_evolution(
            _F, [(0.0, 1.0)] * D, init=init, maxiter=max(maxiter, 0), popsize=S,
            strategy="best1bin", mutation=(0.5, 1.0), recombination=0.7,
            rng=rng, polish=False, tol=0.0, atol=0.0, updating="deferred",
            vectorized=True, constraints=cons,
        )
        return f"differential evolution: {res.message} ({res.nit} generations of {S})"
    except BudgetExhausted:
        return f"differential evolution: budget of {ev.budget} evaluations used"
