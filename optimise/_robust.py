"""Robust design (issue 16): minimise a statistic of the objective under a scatter.

A robust problem wraps a :class:`~optimise.Problem` (its variables, bounds,
objective and constraints) and a fixed :class:`ScatterSample` of the uncertain
inputs, n_scatter rows.  One candidate design x (D,) is evaluated as one batch
of n_scatter model rows: the candidate's values for the design variables, the
sample's values for the uncertain parameters.  Every candidate sees the *same*
rows (common random numbers), so the statistic is a deterministic, smooth
function of x that the unchanged optimisers (:func:`optimise.optimise`: "de",
"local", "surrogate") can minimise.

- objective: ``"mean+Kstd"`` (mean + K * std, std with ddof = 1, as
  ``ride uncertainty`` reports it; ``"mean"`` is K = 0) or ``"pQ"`` (the Q %
  percentile, numpy's linear interpolation, 0 < Q < 100) of the problem's
  objective over the n_scatter rows.  Only minimised objectives (``sense="min"``).
- probabilistic constraints, p = ``max_exceedance`` (default 0.05, stated in
  every result): P(working space of a stage exceeded) <= p, and
  P(hunting speed < required) <= p, over the sample.  With n rows at most
  k = floor(p n) may exceed; that is exactly the (n - k)-th smallest ratio
  <= limit (the k+1-th smallest hunting speed >= required), so the row's
  ``working_space.<stage>`` and ``hunting_speed_kmh`` columns hold these order
  statistics and the problem's own margins ``1 - r / limit`` and
  ``v / required - 1`` become the probabilistic constraints unchanged: a
  continuous function of x (an exceedance count is a step function).  The
  exceeded fractions are reported beside them (``exceedance.*`` columns).
  Static-deflection and linear constraints stay on the candidate's own values.
- a scattered design variable: its scatter acts **multiplicatively** around the
  candidate's value, ``x_row = x_candidate * s / s_nominal`` (s: the sample
  value, s_nominal: the value it scatters about, the base design's); tolerances
  of springs and dampers are relative (a CoV), so a ±10 % spring stays ±10 %
  of whatever rate the optimiser picks.  Every other scattered parameter takes
  the sample value itself; ``speed_kmh`` is the running speed (km/h); a
  per-row track spectrum gives a track-quality mix.
- a candidate with any failed row (unstable, bump stop at rest) fails as a
  whole, naming how many rows failed and the first reason: its statistic is
  undefined, and the optimisers treat a failed row as infeasible.

Through the :class:`~optimise.Evaluator`: one candidate = one stored row (the
statistics), so the budget counts candidates, the store and resume work as for
a nominal run, and 1 or 2 workers give bit-identical rows (the engine's chunks
of candidates are fixed; each chunk's scatter rows go through the kernel in
fixed blocks of ROW_BLOCK rows).

The sample is a plain object built by the caller (studies' scatter files
cannot be read from optimise: the two packages are independent); docs/ROBUST.md
gives the recipe and the checks.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np

from ridecore import ParameterError, check_name
from ridecore.engine import HUNTING, SPEED, Failure, RowResults, VectorFunction, evaluate_batch

from ._problem import FEAS_TOL, ConstraintSpec, Problem
from ._run import optimise

__all__ = ["ScatterSample", "sample_from_scatter", "RobustProblem", "Statistic", "robust", "robust_optimise",
           "evaluate_robust", "DEFAULT_MAX_EXCEEDANCE", "ROW_BLOCK", "parse_statistic"]

#: default p of P(limit exceeded) <= p: the 95 % non-exceedance customary for a
#: characteristic value (EN 1990 Annex D, 5 %/95 % fractiles); stated in every result
DEFAULT_MAX_EXCEEDANCE = 0.05
#: scatter rows per kernel call: bounds a worker's memory whatever n_scatter (the
#: engine's chunk of 16 candidates times n_scatter rows in one call would grow without
#: bound); measured: a process evaluating blocks of 128 suspension rows with hunting
#: peaks at 0.44 GB resident.  Fixed, so the rows and their rounding do not depend on
#: the workers
ROW_BLOCK = 128
_STAT_RE = re.compile(r"^mean(?:\+(\d+(?:\.\d*)?|\.\d+)std)?$|^p(\d+(?:\.\d*)?)$")


# ---------------------------------------------------------------------------
# the sample and the statistic
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ScatterSample:
    """n rows of the uncertain inputs, fixed for every candidate.

    names: (P,) design parameter names, or ``speed_kmh`` (ridecore.engine.SPEED);
    values: (n, P) the sample (SI; km/h for the speed); nominal: (P,) the value
    each column scatters about (the base design's; used where a column is also a
    design variable: multiplicative, module docstring); tracks: None (the
    problem's track) or (n,) spectrum names (ridecore.track), one per row;
    label: where it came from (stated in results).
    """

    names: tuple[str, ...]
    values: np.ndarray
    nominal: tuple[float, ...]
    tracks: tuple[str, ...] | None = None
    label: str = ""

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        object.__setattr__(self, "names", names)
        V = np.atleast_2d(np.asarray(self.values, dtype=float))
        if V.ndim != 2 or V.shape[1] != len(names):
            raise ParameterError(f"scatter sample: expected values of shape (n, {len(names)}) "
                                 f"(one column per name), got {np.shape(self.values)}")
        if V.shape[0] < 2:
            raise ParameterError(f"scatter sample: expected at least 2 rows (a std needs 2), got {V.shape[0]}")
        if not np.all(np.isfinite(V)):
            raise ParameterError("scatter sample: expected finite values, got NaN or infinity")
        if len(set(names)) != len(names):
            raise ParameterError(f"scatter sample: expected each name once, got {list(names)}")
        nominal = tuple(float(v) for v in self.nominal)
        if len(nominal) != len(names):
            raise ParameterError(f"scatter sample: expected {len(names)} nominal values, got {len(nominal)}")
        V = V.copy()
        V.setflags(write=False)
        object.__setattr__(self, "values", V)
        object.__setattr__(self, "nominal", nominal)
        if self.tracks is not None:
            tracks = tuple(str(t) for t in self.tracks)
            if len(tracks) != V.shape[0]:
                raise ParameterError(f"scatter sample: expected one track per row ({V.shape[0]}), "
                                     f"got {len(tracks)}")
            object.__setattr__(self, "tracks", tracks)
        if not names and self.tracks is None:
            raise ParameterError("scatter sample: expected at least one uncertain input, got none")

    @property
    def n(self) -> int:
        return int(self.values.shape[0])

    def identity(self) -> dict:
        """What determines the evaluations: names, nominal, tracks and the sample's bytes."""
        return {"names": list(self.names), "nominal": list(self.nominal),
                "tracks": None if self.tracks is None else list(self.tracks),
                "shape": list(self.values.shape),
                "sha256": hashlib.sha256(np.ascontiguousarray(self.values).tobytes()).hexdigest()}

    def to_dict(self) -> dict:
        return {"label": self.label, "n": self.n, "names": list(self.names),
                "nominal": list(self.nominal),
                "tracks": None if self.tracks is None else sorted(set(self.tracks))}


@dataclass(frozen=True)
class Statistic:
    """``kind`` "mean_std" (mean + k std, ddof 1) or "percentile" (q %)."""

    text: str
    kind: str
    k: float = 0.0
    q: float = 0.0

    def __call__(self, Y: np.ndarray) -> np.ndarray:
        """The statistic over axis 1 of Y (N, n) -> (N,)."""
        if self.kind == "percentile":
            return np.quantile(Y, self.q / 100.0, axis=1)
        return Y.mean(axis=1) + self.k * Y.std(axis=1, ddof=1)


def parse_statistic(text: str) -> Statistic:
    """"mean", "mean+2std", "mean+1.5std" or "p95" -> Statistic (ParameterError otherwise)."""
    m = _STAT_RE.match(str(text).replace(" ", ""))
    if m is None:
        raise ParameterError(f"statistic: expected mean, mean+Kstd (K >= 0, e.g. mean+2std) or pQ "
                             f"(0 < Q < 100, e.g. p95), got {text!r}")
    if m.group(2) is not None:
        q = float(m.group(2))
        if not 0.0 < q < 100.0:
            raise ParameterError(f"statistic: expected a percentile 0 < Q < 100 %, got p{m.group(2)}")
        return Statistic(str(text), "percentile", q=q)
    return Statistic(str(text), "mean_std", k=float(m.group(1) or 0.0))


def _allowed(p: float, n: int) -> int:
    """Rows that may exceed a limit with P(exceeded) <= p over n rows: floor(p n)."""
    return int(math.floor(p * n + 1e-9))  # 1e-9: p n = 0.05 * 20 must give 1, not 0.999...


# ---------------------------------------------------------------------------
# the model function: candidates -> statistics
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RobustFunction:
    """X (N, D) candidates -> RowResults (N, len(outputs)) of statistics (engine contract).

    inner: the problem's row function with names = the D variables then the
    scatter-only columns; S: (n, P) sample; target: (P,) column of each sample
    column in the inner names (< D: a design variable, scaled multiplicatively);
    nominal: (P,); track_of: (n,) index into tracks (None: one track);
    reductions: per output, (kind, inner column, argument) (see :meth:`_reduce`).
    """

    inner: object
    n_var: int
    S: np.ndarray
    target: tuple[int, ...]
    nominal: tuple[float, ...]
    tracks: tuple[str, ...] | None
    track_of: tuple[int, ...] | None
    statistic: Statistic
    reductions: tuple[tuple[str, int, float], ...]
    outputs: tuple[str, ...]

    def rows(self, X: np.ndarray) -> np.ndarray:
        """Inner inputs (N, n, D_inner): the candidates broadcast over the sample."""
        N, D = X.shape
        n, P = self.S.shape
        d_in = D + sum(1 for t in self.target if t >= D)
        Z = np.empty((N, n, d_in))
        Z[:, :, :D] = X[:, None, :]
        for c, t in enumerate(self.target):
            if t < D:  # a scattered design variable: its relative scatter around the candidate
                Z[:, :, t] = X[:, None, t] * (self.S[None, :, c] / self.nominal[c])
            else:
                Z[:, :, t] = self.S[None, :, c]
        return Z

    def __call__(self, X) -> RowResults:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        N = X.shape[0]
        n = self.S.shape[0]
        Z = self.rows(X).reshape(N * n, -1)
        n_in = len(self.inner.outputs)
        Yi = np.full((N * n, n_in), np.nan)
        fails: list[Failure | None] = [None] * (N * n)
        groups = [(None, np.arange(N * n))]
        if self.tracks is not None:
            which = np.tile(np.asarray(self.track_of), N)
            groups = [(t, np.flatnonzero(which == k)) for k, t in enumerate(self.tracks)]
        for track, idx in groups:  # a loop over spectra, each batched in fixed blocks
            fn = self.inner if track is None else replace(self.inner, track=track)
            for s in range(0, idx.size, ROW_BLOCK):
                b = idx[s:s + ROW_BLOCK]
                res = fn(Z[b])
                Yi[b] = res.Y
                for i, f in zip(b, res.failures):
                    fails[i] = f
        Yi = Yi.reshape(N, n, n_in)
        Y = self._reduce(Yi)
        out_fail: list[Failure | None] = [None] * N
        for i in range(N):
            bad = [f for f in fails[i * n:(i + 1) * n] if f is not None]
            if bad:
                out_fail[i] = Failure(bad[0].kind, f"{len(bad)} of {n} scatter rows failed; first: {bad[0].reason}")
                Y[i] = np.nan
        return RowResults(Y, tuple(out_fail))

    def _reduce(self, Yi: np.ndarray) -> np.ndarray:
        """(N, n, n_in) -> (N, len(outputs)).  Kinds: stat (the statistic), mean, std,
        upper (the (n - k)-th smallest, k = argument), lower (the (k+1)-th smallest),
        above / below (fraction of rows past the argument, by more than FEAS_TOL of it)."""
        n = Yi.shape[1]
        cols = []
        for kind, j, a in self.reductions:
            y = Yi[:, :, j]
            if kind == "stat":
                cols.append(self.statistic(y))
            elif kind == "mean":
                cols.append(y.mean(axis=1))
            elif kind == "std":
                cols.append(y.std(axis=1, ddof=1))
            elif kind == "upper":
                cols.append(np.sort(y, axis=1)[:, n - 1 - int(a)])
            elif kind == "lower":
                cols.append(np.sort(y, axis=1)[:, int(a)])
            # exceeded as the margins count it: past the limit by more than FEAS_TOL of it
            # (an optimum on an active constraint sits there to round-off)
            elif kind == "above":
                cols.append(np.count_nonzero(y > a * (1.0 + FEAS_TOL), axis=1) / n)
            else:  # "below"
                cols.append(np.count_nonzero(y < a * (1.0 - FEAS_TOL), axis=1) / n)
        return np.column_stack(cols)


# ---------------------------------------------------------------------------
# the robust problem
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class RobustProblem(Problem):
    """``Problem`` whose rows are statistics under ``scatter`` (module docstring).

    statistic: "mean+Kstd" or "pQ"; max_exceedance: p in [0, 1); ratios: an
    analytic problem's limit-state columns, returned by ``func`` after the
    objective (``func(z) -> (1 + len(ratios),)``, z = the D variables then the
    scatter-only columns), each constrained as P(ratio > 1) <= p.
    """

    scatter: ScatterSample | None = None
    statistic: str = "mean+2std"
    max_exceedance: float = DEFAULT_MAX_EXCEEDANCE
    ratios: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        super().__post_init__()
        s = self.scatter
        if s is None:
            raise ParameterError(f"problem {self.name!r}: expected a scatter sample for robust design, got none")
        parse_statistic(self.statistic)
        p = self.max_exceedance
        if isinstance(p, bool) or not isinstance(p, int | float) or not (0.0 <= p < 1.0):
            raise ParameterError(f"max exceedance: expected a probability 0 <= p < 1, got {p!r}")
        if self.objective.sense != "min":
            raise ParameterError(f"problem {self.name!r}: robust design minimises a statistic; expected "
                                 f"objective sense 'min', got {self.objective.sense!r}")
        if self.func is not None:
            if s.tracks is not None or SPEED in s.names:
                raise ParameterError("scatter sample: an analytic problem takes no track or speed_kmh column")
            return
        for nm in s.names:
            if nm != SPEED:
                check_name(nm, self.base.parameters, "scatter parameter")
        for nm, v in zip(s.names, s.nominal):
            if nm in self.names and v == 0.0:
                raise ParameterError(f"scatter sample: {nm} is a design variable scattered "
                                     f"multiplicatively: expected a non-zero nominal, got 0")
        if SPEED in s.names and self.objective.speeds_kmh:
            raise ParameterError(f"problem {self.name!r}: expected either objective speeds_kmh or a "
                                 f"speed_kmh scatter, got both ({list(self.objective.speeds_kmh)} km/h)")
        if s.tracks is not None and self.objective.track is not None:
            raise ParameterError(f"problem {self.name!r}: expected either an objective track or a track "
                                 f"scatter, got both (track {self.objective.track!r})")
        if s.tracks is not None:
            from ridecore.track import get_spectrum

            for t in sorted(set(s.tracks)):
                get_spectrum(t)  # a one-line error naming an unknown spectrum

    # -- rows ------------------------------------------------------------------------
    @property
    def allowed(self) -> int:
        """k = floor(p n): rows of the sample that may exceed a limit."""
        return _allowed(self.max_exceedance, self.scatter.n)

    @property
    def outputs(self) -> tuple[str, ...]:
        base = super().outputs
        extra = ("objective.mean", "objective.std")
        extra += tuple(f"ratio.{r}" for r in self.ratios)
        limits = tuple(f"working_space.{s}" for s in self.ws_stages)
        limits += tuple(f"ratio.{r}" for r in self.ratios)
        if self.hunting is not None:
            limits += (HUNTING,)
        return base + extra + tuple(f"exceedance.{c}" for c in limits)

    def _reductions(self, inner_outputs) -> tuple[tuple[str, int, float], ...]:
        col = {c: j for j, c in enumerate(inner_outputs)}
        k = self.allowed
        red: list[tuple[str, int, float]] = []
        for o in self.outputs:
            if o == "objective":
                red.append(("stat", 0, 0.0))
            elif o == "objective.mean":
                red.append(("mean", 0, 0.0))
            elif o == "objective.std":
                red.append(("std", 0, 0.0))
            elif o.startswith("exceedance.ratio."):
                red.append(("above", col[o.removeprefix("exceedance.")], 1.0))
            elif o.startswith("exceedance.working_space."):
                red.append(("above", col[o.removeprefix("exceedance.")], self.working_space.limit))
            elif o == f"exceedance.{HUNTING}":
                red.append(("below", col[HUNTING], self.hunting.required_kmh))
            elif o.startswith(("working_space.", "ratio.")):
                red.append(("upper", col[o], float(k)))
            elif o == HUNTING:
                red.append(("lower", col[o], float(k)))
            else:  # the reported metrics (a_v, a_wz, ...): their means over the sample
                red.append(("mean", col[o], 0.0))
        return tuple(red)

    def candidate_hunting(self):
        """The constraint's whole search: a robust row's hunting column is an order
        statistic of the sample's speeds, reported as such (not stopped at the constraint)."""
        from ridecore.engine import HuntingSearch

        return HuntingSearch() if self.hunting is None else self.hunting.search

    def model_function(self) -> RobustFunction:
        s = self.scatter
        D = self.dim
        extra = [nm for nm in s.names if nm not in self.names]
        target = tuple(self.names.index(nm) if nm in self.names else D + extra.index(nm) for nm in s.names)
        names = self.names + tuple(extra)
        if self.func is not None:
            inner = VectorFunction(self.func, names, ("objective",) + tuple(f"ratio.{r}" for r in self.ratios))
        else:
            inner = replace(super().model_function(), names=names)
        track_names = track_of = None
        if s.tracks is not None:
            track_names = tuple(dict.fromkeys(s.tracks))
            track_of = tuple(track_names.index(t) for t in s.tracks)
        # inner column names: an analytic problem's own; a ride problem's row columns
        # are the problem's outputs (its RideFunction returns the metric in column 0)
        inner_cols = inner.outputs if self.func is not None else super().outputs
        return RobustFunction(inner, D, np.asarray(s.values), target, s.nominal, track_names, track_of,
                              parse_statistic(self.statistic), self._reductions(inner_cols), self.outputs)

    @property
    def constraints(self) -> tuple[ConstraintSpec, ...]:
        return super().constraints + tuple(
            ConstraintSpec(f"ratio.{r}", 1.0, "1", "ratio") for r in self.ratios)

    def _columns(self, X, Y):
        G, V = super()._columns(X, Y)
        if not self.ratios:
            return G, V
        n = X.shape[0]
        cols = {c: i for i, c in enumerate(self.outputs)}
        R = np.column_stack([np.full(n, np.nan) if Y is None else Y[:, cols[f"ratio.{r}"]]
                             for r in self.ratios])
        return np.hstack([G, 1.0 - R]), np.hstack([V, R])

    def identity(self) -> dict:
        d = super().identity()
        d["robust"] = {"scatter": self.scatter.identity(), "statistic": self.statistic,
                       "max_exceedance": self.max_exceedance, "ratios": list(self.ratios),
                       "row_block": ROW_BLOCK, "variable_scatter": "multiplicative"}
        return d

    def describe(self) -> dict:
        """The robust settings, for a result's JSON."""
        return {"statistic": self.statistic, "max_exceedance": self.max_exceedance,
                "allowed_exceeding_rows": self.allowed, "variable_scatter": "multiplicative",
                "scatter": self.scatter.to_dict()}


def robust(problem: Problem, scatter: ScatterSample, *, statistic: str = "mean+2std",
           max_exceedance: float = DEFAULT_MAX_EXCEEDANCE, ratios=()) -> RobustProblem:
    """``problem`` made robust: minimise ``statistic`` of its objective under ``scatter``
    with P(limit exceeded) <= ``max_exceedance`` (module docstring)."""
    values = {f.name: getattr(problem, f.name) for f in fields(Problem)}
    return RobustProblem(**values, scatter=scatter, statistic=statistic,
                         max_exceedance=max_exceedance, ratios=tuple(ratios))


def robust_optimise(problem: Problem, scatter: ScatterSample, method: str = "surrogate", *,
                    statistic: str = "mean+2std", max_exceedance: float = DEFAULT_MAX_EXCEEDANCE,
                    ratios=(), budget: int = 60, seed: int | None = 0, n_jobs: int = 1,
                    store: str | Path | None = None, resume_from: str | Path | None = None,
                    progress: bool = False):
    """:func:`optimise.optimise` of :func:`robust` ``(problem, scatter, ...)``: budget counts
    candidates (each n_scatter model rows).  Returns (RobustProblem, OptimisationResult)."""
    rp = robust(problem, scatter, statistic=statistic, max_exceedance=max_exceedance, ratios=ratios)
    return rp, optimise(rp, method, budget=budget, seed=seed, n_jobs=n_jobs, store=store,
                        resume_from=resume_from, progress=progress)


def evaluate_robust(problem: RobustProblem, X, *, n_jobs: int = 1):
    """Rows of SI candidates X (n, D) under the problem's sample (the same rows as an
    optimisation's): (Y (n, len(outputs)), F (n,), G (n, m), errors (n,)) through the
    one engine (e.g. the nominal optimum under the robust problem's scatter)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    res = evaluate_batch(problem.model_function(), X, n_jobs=n_jobs,
                         backend="sequential" if n_jobs == 1 else "loky", progress=False)
    F, G, _ = problem.assess(X, res.Y)
    return res.Y, F, G, res.errors


def sample_from_scatter(scatter, n: int, seed: int) -> ScatterSample:
    """The fixed sample of a scatter file (``ridecore.load_scatter``) for robust design:
    n rows (a power of 2) of a scrambled Sobol' sequence with ``seed``, mapped by each
    marginal's inverse CDF (``Scatter.inputs``).  The passenger mass becomes the five
    human masses scaled together (nominal_i · M / Σ nominal, as ``ride uncertainty``
    does), the track mix one spectrum name per row."""
    from scipy.stats import qmc

    from ridecore import HUMAN_MASSES, PASSENGER, TRACK, check_sample_size

    n = check_sample_size(n, "--n-scatter")
    U = qmc.Sobol(scatter.dimension, scramble=True, seed=int(seed)).random_base2(int(math.log2(n)))
    X = scatter.inputs(U)
    names = list(scatter.names)
    cols = [j for j, nm in enumerate(names) if nm not in (PASSENGER, TRACK)]
    out_names = [names[j] for j in cols]
    parts = [X[:, cols]]
    if PASSENGER in names:
        m = X[:, names.index(PASSENGER)]
        nominal = np.array([float(scatter.design.parameters[h].value) for h in HUMAN_MASSES])
        parts.append(m[:, None] * (nominal / nominal.sum())[None, :])
        out_names += list(HUMAN_MASSES)
    tracks = None
    if TRACK in names:
        which = X[:, names.index(TRACK)].astype(int)
        tracks = tuple(scatter.tracks[k][0] for k in which)
    V = np.hstack(parts)
    nominal = tuple(float(scatter.design.settings.speed_kmh) if nm == SPEED else float(scatter.design[nm])
                    for nm in out_names)
    return ScatterSample(tuple(out_names), V, nominal, tracks, label=scatter.label)
