"""optimise: minimise ride-comfort metrics over bounded design variables.

``optimise(problem, method)`` with method "de" (scipy differential evolution),
"local" (multi-start SLSQP) or "surrogate" (trust-region sequential convex
optimisation with cvxpy); problems are presets (``seat``, ``suspension``) or
TOML files (:func:`load_problem`), or analytic (``Problem(func=...)``).
docs/OPTIMISATION.md compares the methods.  CLI: ``ride optimise``.
"""

from ._evaluator import BudgetExhausted, Evaluation, Evaluator
from ._pareto import ParetoObjective, ParetoResult, hypervolume, knee_point, non_dominated, pareto
from ._problem import (
    FEAS_TOL,
    STAGES,
    CurvingConstraint,
    HuntingConstraint,
    LinearConstraint,
    ModesConstraint,
    Objective,
    Problem,
    StaticDeflectionConstraint,
    Variable,
    WorkingSpaceConstraint,
    load_problem,
    problem_names,
    static_deflection_m,
)
from ._result import ConstraintMargin, OptimisationResult, VariableResult
from ._robust import (
    DEFAULT_MAX_EXCEEDANCE,
    RobustProblem,
    ScatterSample,
    evaluate_robust,
    parse_statistic,
    robust,
    robust_optimise,
    sample_from_scatter,
)
from ._run import METHODS, optimise, optimum_design

__all__ = [
    "robust",
    "robust_optimise",
    "evaluate_robust",
    "RobustProblem",
    "ScatterSample",
    "sample_from_scatter",
    "parse_statistic",
    "DEFAULT_MAX_EXCEEDANCE",
    "pareto",
    "ParetoResult",
    "ParetoObjective",
    "knee_point",
    "non_dominated",
    "hypervolume",
    "optimise",
    "optimum_design",
    "METHODS",
    "Problem",
    "Variable",
    "Objective",
    "WorkingSpaceConstraint",
    "StaticDeflectionConstraint",
    "CurvingConstraint",
    "HuntingConstraint",
    "ModesConstraint",
    "LinearConstraint",
    "load_problem",
    "problem_names",
    "static_deflection_m",
    "STAGES",
    "FEAS_TOL",
    "OptimisationResult",
    "VariableResult",
    "ConstraintMargin",
    "Evaluation",
    "Evaluator",
    "BudgetExhausted",
]
