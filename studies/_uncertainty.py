"""Uncertainty propagation (issue 16): a scatter file's distributions through the engine.

Sample: a scrambled Sobol' sequence (``scipy.stats.qmc.Sobol``, the seed; n a power
of 2) on the unit cube of the scatter's D inputs, mapped by the inverse CDFs of
``ridecore.Marginal`` (scipy.stats) and, for a track mix, the discrete
inverse CDF of the mix.  The rows go through the one engine
(``ridecore.engine.evaluate_batch``: fixed chunks, loky/Dask workers, the resumable
``EvaluationStore``), so 1 or 2 workers and a resumed run give bit-identical results.

Results per output, on the rows that evaluated (a failed row, e.g. a design
unstable at the speed, is counted and left out):

- mean, std (ddof = 1), and the 5/50/95 % percentiles, each with a distribution-free
  order-statistic confidence interval (``scipy.stats.quantile_test``: the ranks
  whose binomial coverage is at least the confidence level; exact for independent
  rows, conservative for a scrambled Sobol' sample, whose stratification makes the
  order statistics less variable).  A bound that needs more rows than there are
  (the 5 % point's lower bound from 32 rows) is null.
- a_v: the probability of exceeding the lower end of each ISO 2631-1 Annex C range
  (``ridecore.iso2631.ANNEX_C_RANGES``; the printed ranges overlap, so class shares are not
  defined), on the design's evaluation basis;
  working_space.*: the probability of exceeding the working space (ratio > 1), with a
  Clopper-Pearson interval (``scipy.stats.binomtest``; conservative for QMC likewise).
- method "pce": a polynomial chaos expansion (OpenTURNS, least squares on the same
  rows, Hermite germs for normal and lognormal inputs, Legendre for uniform ones,
  total degree p the largest with at most n/2 terms) gives mean, std and the
  Sobol' indices S1, ST of every continuous input; docs/UNCERTAINTY.md says why
  OpenTURNS and not chaospy.  A track mix (a discrete input, which a chaos in
  continuous germs cannot hold) gets one chaos per track spectrum on that spectrum's
  own rows (``pce_by_track``: moments and indices conditional on the track).  Every
  chaos states its leave-one-out Q2: below PCE_Q2_FLAG (0.5) it is flagged, below
  PCE_Q2_REFUSE (0) its moments and indices are refused, the sample's own beside.
- optionally SALib's Saltelli/Jansen S1, ST from their own sample (``salib_n``
  base rows) through the same engine, beside the PCE's.
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ridecore import HUMAN_MASSES, PASSENGER, TRACK, Design, ParameterError, Scatter, check_sample_size, write_text
from ridecore.engine import (
    BatchResult,
    EvaluationStore,
    RideFunction,
    RowResults,
    evaluate_batch,
    study_hash,
)

from ._methods import MethodSettings, OutputIndices, ParameterSpec, analyse, generate_sample
from ._precheck import check_work, estimate_work
from ._run import STORE_NAME, check_record

__all__ = ["ScatterFunction", "UncertaintyResult", "OutputStats", "Percentile", "PceResult",
           "propagate", "unit_sample", "describe", "comfort_exceedance", "exceedance",
           "fit_pce", "pce_degree", "check_pce_degree", "check_pce_plan", "METHODS", "MIN_ROWS", "PERCENTILES",
           "CONF_LEVEL", "SALIB_STORE", "PCE_Q2_FLAG", "PCE_Q2_REFUSE"]

METHODS = ("qmc", "pce")
#: the percentiles reported, %
PERCENTILES = (5.0, 50.0, 95.0)
#: confidence level of every interval
CONF_LEVEL = 0.95
#: polynomial chaos: rows per term at least this (least squares needs more rows than
#: terms; 2 is the usual oversampling, Hosder et al. 2007, AIAA 2007-1939)
PCE_OVERSAMPLING = 2
#: the largest total degree tried (the paper design's outputs are smooth in the
#: tolerances of a scatter file: degree 2-4 fits them; 10 leaves room for Ishigami)
PCE_MAX_DEGREE = 10
SALIB_STORE = "salib.jsonl"
#: leave-one-out Q2 below this: the chaos represents the rows poorly; its moments and
#: indices are reported with a warning in the result and the table (an assumption: half
#: the variance unexplained on rows it was not fitted to)
PCE_Q2_FLAG = 0.5
#: Q2 below this (worse than the rows' own mean) or not finite (a row of leverage 1):
#: the chaos does not represent the rows; its moments and indices are refused (None),
#: the sample's mean and std stand beside
PCE_Q2_REFUSE = 0.0


def _min_rows(conf: float = CONF_LEVEL) -> int:
    """The fewest rows whose median has a two-sided ``conf`` order-statistic interval
    with both bounds (the sample's extremes cover the median with probability
    1 - 2 * 0.5**n, so n >= 6 at 95 %), raised to the next power of 2 (a sample size
    is one): below it the mean, std and percentile intervals are reported but marked
    unsettled, with this minimum in the warning."""
    n = 1
    while 2.0 * 0.5 ** n > 1.0 - conf:
        n += 1
    return 1 << (n - 1).bit_length()


#: rows below which the statistics are unsettled (8 at CONF_LEVEL 95 %; _min_rows says why)
MIN_ROWS = _min_rows()


# ---------------------------------------------------------------------------
# the model: scatter columns -> the ride function
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class ScatterFunction:
    """X (N, D) in the scatter's columns -> RowResults (engine contract).

    The passenger column (total mass, kg) becomes the human masses scaled by one
    factor (nominal_i * m / sum nominal); the track column picks the spectrum of the
    mix (one RideFunction per spectrum, the rows of each batched); every other
    column (design parameters, ``speed_kmh``) goes to RideFunction as it is."""

    base: Design
    names: tuple[str, ...]
    outputs: tuple[str, ...]
    tracks: tuple[str, ...]
    n_freq: int | None = None

    def __call__(self, X) -> RowResults:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        cols = [j for j, n in enumerate(self.names) if n not in (PASSENGER, TRACK)]
        names = [self.names[j] for j in cols]
        parts = [X[:, cols]]
        if PASSENGER in self.names:
            m = X[:, self.names.index(PASSENGER)]
            nominal = np.array([float(self.base.parameters[h].value) for h in HUMAN_MASSES])
            parts.append(m[:, None] * (nominal / nominal.sum())[None, :])
            names += list(HUMAN_MASSES)
        Xr = np.hstack(parts)
        if TRACK in self.names:
            which = X[:, self.names.index(TRACK)].astype(int)
        else:
            which = np.zeros(X.shape[0], dtype=int)
        Y = np.full((X.shape[0], len(self.outputs)), np.nan)
        fails: list = [None] * X.shape[0]
        for k, track in enumerate(self.tracks):  # a loop over spectra, each one batched pass
            rows = np.flatnonzero(which == k)
            if rows.size == 0:
                continue
            fn = RideFunction(self.base, tuple(names), self.outputs, track=track, n_freq=self.n_freq)
            res = fn(Xr[rows])
            Y[rows] = res.Y
            for i, f in zip(rows, res.failures):
                fails[i] = f
        return RowResults(Y, tuple(fails))


def model_of(scatter: Scatter) -> ScatterFunction:
    return ScatterFunction(scatter.design, scatter.names, scatter.outputs,
                           tuple(t for t, _ in scatter.tracks))


# ---------------------------------------------------------------------------
# statistics
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Percentile:
    """The q % percentile (output units) and its CONF_LEVEL order-statistic interval
    (None where a bound needs more rows)."""

    q: float
    value: float
    lower: float | None
    upper: float | None

    def to_dict(self) -> dict:
        return {"q": self.q, "value": self.value, "lower": self.lower, "upper": self.upper}


@dataclass(frozen=True)
class OutputStats:
    """Distribution of one output over the rows that evaluated (n_ok of n)."""

    output: str
    n: int
    n_ok: int
    mean: float
    std: float
    minimum: float
    maximum: float
    percentiles: tuple[Percentile, ...]

    @property
    def settled(self) -> bool:
        """False below MIN_ROWS evaluated rows (the median's interval is not bounded)."""
        return self.n_ok >= MIN_ROWS

    def to_dict(self) -> dict:
        return {"output": self.output, "n": self.n, "n_ok": self.n_ok, "mean": self.mean,
                "std": self.std, "min": self.minimum, "max": self.maximum,
                "percentiles": [p.to_dict() for p in self.percentiles],
                "settled": self.settled, "min_rows": MIN_ROWS}


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def describe(y, output: str = "y", *, percentiles: Sequence[float] = PERCENTILES,
             conf: float = CONF_LEVEL) -> OutputStats:
    """Mean, std, min, max and percentiles with order-statistic CIs of y (n,) (NaN
    rows left out).  ParameterError when fewer than 2 rows evaluated."""
    from scipy import stats

    y = np.asarray(y, dtype=float).ravel()
    ok = y[np.isfinite(y)]
    if ok.size < 2:
        raise ParameterError(f"{output}: expected at least 2 evaluated rows for its distribution, "
                             f"got {ok.size} of {y.size}")
    pts = []
    for q in percentiles:
        ci = stats.quantile_test(ok, q=float(np.quantile(ok, q / 100.0)), p=q / 100.0) \
            .confidence_interval(conf)
        pts.append(Percentile(float(q), float(np.quantile(ok, q / 100.0)), _num(ci.low), _num(ci.high)))
    return OutputStats(output, int(y.size), int(ok.size), float(ok.mean()), float(ok.std(ddof=1)),
                       float(ok.min()), float(ok.max()), tuple(pts))


def comfort_exceedance(a_v, basis: str, conf: float = CONF_LEVEL) -> dict[str, dict]:
    """The probability that a_v (n,) m/s² exceeds the lower end of each ISO 2631-1:1997
    Annex C range above the first (ridecore.iso2631.ANNEX_C_RANGES), each with its
    Clopper-Pearson interval (:func:`exceedance`), keyed "a_v > 0.315 m/s²".  The
    printed ranges overlap (reactions vary), so shares of "classes" are not defined;
    exceedance of each boundary is.  basis: the evaluation basis a_v is formed on,
    named in every entry."""
    from ridecore.iso2631 import ANNEX_C_RANGES

    out = {}
    for label, lower, _ in ANNEX_C_RANGES[1:]:
        e = exceedance(a_v, lower, conf)
        out[f"a_v > {lower:g} m/s²"] = {**e, "reaction": f"{label} or worse begins (ISO 2631-1 Annex C)",
                                        "basis": basis}
    return out


def exceedance(y, limit: float = 1.0, conf: float = CONF_LEVEL) -> dict:
    """P(y > limit) over the evaluated rows with its Clopper-Pearson interval."""
    from scipy import stats

    y = np.asarray(y, dtype=float)
    ok = y[np.isfinite(y)]
    k = int(np.count_nonzero(ok > limit))
    if ok.size == 0:
        return {"limit": limit, "exceeded": 0, "n_ok": 0, "probability": None, "lower": None,
                "upper": None}
    ci = stats.binomtest(k, int(ok.size)).proportion_ci(conf, method="exact")
    return {"limit": limit, "exceeded": k, "n_ok": int(ok.size), "probability": k / ok.size,
            "lower": float(ci.low), "upper": float(ci.high)}


# ---------------------------------------------------------------------------
# polynomial chaos (OpenTURNS)
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class PceResult:
    """Per output: mean, std, S1 and ST per input (``names``); degree, terms and rows
    of the fit; q2: leave-one-out coefficient of determination per output (1: exact).
    verdict per output: "fits" (Q2 >= PCE_Q2_FLAG), "poor" (reported, flagged) or
    "refused" (Q2 < PCE_Q2_REFUSE or not finite: mean, std, S1, ST are None);
    sample_mean, sample_std: the same rows' own statistics, beside them."""

    names: tuple[str, ...]
    degree: int
    terms: int
    rows: int
    mean: dict[str, float]
    std: dict[str, float]
    S1: dict[str, dict[str, float]]
    ST: dict[str, dict[str, float]]
    q2_loo: dict[str, float | None] = field(default_factory=dict)
    verdict: dict[str, str] = field(default_factory=dict)
    sample_mean: dict[str, float] = field(default_factory=dict)
    sample_std: dict[str, float] = field(default_factory=dict)

    def warnings(self, label: str = "") -> list[str]:
        """One line per output whose chaos does not fit (module constants)."""
        out = []
        for o, v in self.verdict.items():
            if v == "fits":
                continue
            q = self.q2_loo.get(o)
            q = "not finite (a row of leverage 1)" if q is None else f"{q:.3g}"
            what = ("its mean, std and Sobol' indices are refused" if v == "refused"
                    else "its mean, std and Sobol' indices are unreliable")
            out.append(f"polynomial chaos{label} of {o} (degree {self.degree}, {self.terms} terms, {self.rows} rows): "
                       f"leave-one-out Q2 {q}, below {PCE_Q2_REFUSE if v == 'refused' else PCE_Q2_FLAG:g}: {what}; "
                       f"the sample's mean {self.sample_mean[o]:.4g}, std {self.sample_std[o]:.4g}"
                       + ("; lower --degree or raise --n" if v == "refused" else ""))
        return out

    def to_dict(self) -> dict:
        return {"library": _ot_version(), "names": list(self.names), "degree": self.degree,
                "terms": self.terms, "rows": self.rows, "mean": self.mean, "std": self.std,
                "S1": self.S1, "ST": self.ST, "q2_loo": self.q2_loo, "verdict": self.verdict,
                "q2_thresholds": {"flag": PCE_Q2_FLAG, "refuse": PCE_Q2_REFUSE},
                "sample_mean": self.sample_mean, "sample_std": self.sample_std,
                "warnings": self.warnings()}


def _ot():
    try:
        import openturns as ot
    except ImportError:
        raise ParameterError("--method pce: expected OpenTURNS installed (pip install openturns, "
                             "the 'uq' extra), got ImportError; use --method qmc") from None
    return ot


def _ot_version() -> str:
    return f"openturns {_ot().__version__}"


def pce_degree(d: int, rows: int, oversampling: int = PCE_OVERSAMPLING) -> int:
    """The largest total degree p <= PCE_MAX_DEGREE whose C(d + p, p) terms are at most
    rows / oversampling; ParameterError when not even degree 1 fits."""
    p = 0
    while p < PCE_MAX_DEGREE and math.comb(d + p + 1, p + 1) * oversampling <= rows:
        p += 1
    if p == 0:
        raise ParameterError(f"--method pce: expected at least {oversampling * (d + 1)} evaluated rows "
                             f"for a degree-1 chaos in {d} inputs, got {rows} (raise --n)")
    return p


def check_pce_degree(d: int, rows: int, degree: int, oversampling: int = PCE_OVERSAMPLING) -> int:
    """degree if a total-degree chaos in d inputs, C(d + degree, degree) terms, has at
    least ``oversampling`` rows per term among ``rows`` (least squares and its
    leave-one-out check need more rows than terms); else ParameterError naming --degree."""
    if isinstance(degree, bool) or not isinstance(degree, int | np.integer) or degree < 1:
        raise ParameterError(f"--degree: expected an integer >= 1, got {degree!r}")
    terms = math.comb(d + int(degree), int(degree))
    if terms * oversampling > rows:
        raise ParameterError(f"--degree: a total degree {degree} in {d} inputs has {terms} terms, which needs "
                             f"at least {oversampling * terms} rows ({oversampling} per term), got {rows} rows; "
                             f"lower --degree (or leave it out: the largest that fits) or raise --n")
    return int(degree)


def check_pce_plan(scatter: Scatter, n: int, seed: int, degree: int | None) -> dict[str, int]:
    """Refuse (ParameterError) a chaos the sample cannot support, before anything is
    evaluated or any folder made: OpenTURNS present, and per track spectrum (one chaos
    each for a mix, on its own rows of the n-row sample of ``seed``) enough rows for
    ``degree`` or for degree 1.  Returns {track: rows}."""
    _ot()
    if len(scatter.tracks) == 1:
        rows = {scatter.tracks[0][0]: n}
    else:
        X = scatter.inputs(unit_sample(scatter.dimension, n, seed))
        tk = X[:, scatter.names.index(TRACK)].astype(int)
        rows = {name: int(np.count_nonzero(tk == k)) for k, (name, _) in enumerate(scatter.tracks)}
    d = len(scatter.marginals)
    for name, r in rows.items():
        where = "" if len(rows) == 1 else f" (track {name}: {r} of the {n} rows, one chaos per track spectrum)"
        try:
            pce_degree(d, r) if degree is None else check_pce_degree(d, r, degree)
        except ParameterError as err:
            raise ParameterError(f"{err}{where}") from None
    return rows


def _chaos(ot, marginals, Z, Y, degree):
    germs = [ot.Normal(0.0, 1.0) if m.germ == "normal" else ot.Uniform(-1.0, 1.0) for m in marginals]
    facts = [ot.HermiteFactory() if m.germ == "normal" else ot.LegendreFactory() for m in marginals]
    basis = ot.OrthogonalProductPolynomialFactory(facts)
    terms = basis.getEnumerateFunction().getStrataCumulatedCardinal(degree)
    algo = ot.FunctionalChaosAlgorithm(ot.Sample(np.ascontiguousarray(Z)), ot.Sample(np.ascontiguousarray(Y)),
                                       ot.JointDistribution(germs), ot.FixedStrategy(basis, terms),
                                       ot.LeastSquaresStrategy())
    algo.run()
    return algo.getResult(), int(terms)


def fit_pce(marginals, U, Y, outputs: Sequence[str], degree: int | None = None) -> PceResult:
    """Polynomial chaos of Y (n, n_out) in the germs of U (n, D) (the continuous
    inputs' unit values); rows with a non-finite output are left out."""
    ot = _ot()
    U = np.atleast_2d(np.asarray(U, dtype=float))
    Y = np.asarray(Y, dtype=float).reshape(U.shape[0], len(outputs))
    ok = np.all(np.isfinite(Y), axis=1)
    Z = np.column_stack([m.to_germ(U[ok, j]) for j, m in enumerate(marginals)])
    Yo = Y[ok]
    p = pce_degree(len(marginals), int(ok.sum())) if degree is None else \
        check_pce_degree(len(marginals), int(ok.sum()), degree)
    res, terms = _chaos(ot, marginals, Z, Yo, p)
    vec = ot.FunctionalChaosRandomVector(res)
    mean, cov = np.array(vec.getMean()), np.array(vec.getCovariance())
    sob = ot.FunctionalChaosSobolIndices(res)
    names = tuple(m.name for m in marginals)
    S1 = {o: {n: float(sob.getSobolIndex(i, k)) for i, n in enumerate(names)} for k, o in enumerate(outputs)}
    ST = {o: {n: float(sob.getSobolTotalIndex(i, k)) for i, n in enumerate(names)} for k, o in enumerate(outputs)}
    # leave-one-out Q2 (analytic for least squares, OpenTURNS' FunctionalChaosValidation):
    # the chaos's accuracy on rows it was not fitted to, not its fit to its own rows
    q2 = np.array(ot.FunctionalChaosValidation(res).computeR2Score())
    r2 = {o: _num(q2[k]) for k, o in enumerate(outputs)}
    verdict = {o: ("refused" if r2[o] is None or r2[o] < PCE_Q2_REFUSE else
                   "poor" if r2[o] < PCE_Q2_FLAG else "fits") for o in outputs}
    mean_d = {o: float(mean[k]) for k, o in enumerate(outputs)}
    std_d = {o: float(math.sqrt(max(cov[k, k], 0.0))) for k, o in enumerate(outputs)}
    for o in outputs:  # a chaos that does not represent its rows reports nothing of its own
        if verdict[o] == "refused":
            mean_d[o] = std_d[o] = None
            S1[o] = {n: None for n in names}
            ST[o] = {n: None for n in names}
    return PceResult(names, p, terms, int(ok.sum()), mean_d, std_d, S1, ST, r2, verdict,
                     {o: float(np.mean(Yo[:, k])) for k, o in enumerate(outputs)},
                     {o: float(np.std(Yo[:, k], ddof=1)) if Yo.shape[0] > 1 else math.nan
                      for k, o in enumerate(outputs)})


# ---------------------------------------------------------------------------
# the run
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class UncertaintyResult:
    """X: (n, D) inputs (scatter.names; SI, km/h, kg, track index); U: their unit
    values; Y: (n, n_out) outputs, NaN where a row failed; errors per row."""

    scatter: Scatter
    method: str
    n: int
    seed: int
    key: str
    U: np.ndarray
    X: np.ndarray
    Y: np.ndarray
    errors: tuple[str | None, ...]
    stats: dict[str, OutputStats]
    comfort: dict[str, dict] | None
    exceedance: dict[str, dict]
    pce: PceResult | None
    salib: dict[str, OutputIndices] | None
    batch: BatchResult | None
    warnings: tuple[str, ...] = ()
    #: a track mix: one chaos per track spectrum {track: PceResult} (pce is None)
    pce_by_track: dict | None = None

    @property
    def n_failed(self) -> int:
        return int(np.count_nonzero(~np.all(np.isfinite(self.Y), axis=1)))

    def summary(self) -> str:
        s = self.batch.summary() if self.batch is not None else f"{self.n} rows"
        return s + (f"; failed rows: {self.n_failed} of {self.n} (left out)" if self.n_failed else "")

    def to_dict(self) -> dict:
        """The strict-JSON document (``uncertainty.json``, ``--json``)."""
        return {
            "scatter": self.scatter.to_dict(), "method": self.method, "n": self.n, "seed": self.seed,
            "hash": self.key, "conf_level": CONF_LEVEL,
            "percentile_ci": "order statistics, distribution-free (scipy.stats.quantile_test)",
            "statistics": {o: s.to_dict() for o, s in self.stats.items()},
            "basis": self.scatter.design.settings.evaluation_basis.to_dict(),
            "comfort_exceedance": self.comfort,
            "working_space_exceeded": self.exceedance,
            "pce": None if self.pce is None else self.pce.to_dict(),
            "pce_by_track": None if self.pce_by_track is None else {
                k: v.to_dict() for k, v in self.pce_by_track.items()},
            "salib": None if self.salib is None else {o: r.to_dict() for o, r in self.salib.items()},
            "evaluations": self.n, "failed": self.n_failed, "summary": self.summary(),
            "warnings": list(self.warnings),
        }


def _check_enough_rows(Y, errors, n: int, label: str) -> None:
    """ParameterError, naming why the rows failed (by kind, with the first reason),
    when fewer than 2 rows evaluated: the statistics have nothing to stand on."""
    from collections import Counter

    ok = int(np.count_nonzero(np.all(np.isfinite(Y), axis=1)))
    if ok >= 2:
        return
    errs = [e for e in errors if e]
    kinds = Counter(e.split(":", 1)[0].strip() for e in errs)
    why = ", ".join(f"{c} {k}" for k, c in kinds.most_common())
    first = next((f"row {i}: {e}" for i, e in enumerate(errors) if e), "no reason recorded")
    every = "all " if ok == 0 and len(errs) == n else ""
    raise ParameterError(
        f"uncertainty {label}: expected at least 2 evaluated rows for the statistics, got {ok} of {n} "
        f"({every}{len(errs)} failed: {why or 'unknown'}; first {first[:160]}); narrow the scatter "
        "(e.g. the speed below the hunting speed) or check the design")


def unit_sample(d: int, n: int, seed: int) -> np.ndarray:
    """U (n, d): the first n points of the scrambled Sobol' sequence of ``seed``."""
    from scipy.stats import qmc

    n = check_sample_size(n)
    return qmc.Sobol(d, scramble=True, seed=int(seed)).random_base2(int(math.log2(n)))


def propagate(scatter: Scatter, *, n: int, seed: int, method: str = "qmc", run_dir: str | Path | None = None,
              n_jobs: int = 2, backend: str = "loky", scheduler: str | None = None,
              progress: bool = True, func=None, degree: int | None = None,
              salib_n: int | None = None, max_evaluations: int | None = None) -> UncertaintyResult:
    """Propagate ``scatter`` with n rows (a power of 2) of the Sobol' sample of ``seed``.

    method: "qmc" (statistics of the sample) or "pce" (a chaos fitted on the same
    rows adds mean, std and Sobol' indices).  run_dir: folder of the resumable
    store (rows already there are reused, bit-identical).  func: a model in the
    engine's contract in place of the ride model (analytic checks).  salib_n:
    SALib Saltelli base rows (a power of 2) for S1, ST beside the chaos's.
    Work that cannot fit is refused before the sample is drawn."""
    from ridecore import check_choice

    check_choice(method, "--method", METHODS)
    n = check_sample_size(n, "--n")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(f"--seed: expected a non-negative integer, got {seed!r}")
    if method == "pce" and not scatter.marginals:
        raise ParameterError("--method pce: expected at least one continuous input, got none")
    d = scatter.dimension
    rows = n + (0 if salib_n is None else check_sample_size(salib_n, "--salib") * (d + 2))
    est = estimate_work(None, d, len(scatter.outputs), n_jobs=n_jobs, rows=rows, store=run_dir is not None)
    check_work(est, f"uncertainty {scatter.label}", max_evaluations=max_evaluations, out=run_dir)
    if method == "pce":
        check_pce_plan(scatter, n, seed, degree)  # before anything is evaluated

    U = unit_sample(d, n, seed)
    X = scatter.inputs(U)
    key = study_hash(scatter.hash_payload(X))
    fn = model_of(scatter) if func is None else func
    store = None
    if run_dir is not None:
        run_dir = Path(run_dir)
        run_dir.mkdir(parents=True, exist_ok=True)
        write_record(run_dir, scatter, key, n, seed)
        store = EvaluationStore(run_dir / STORE_NAME, key, scatter.outputs, scatter.names)
    batch = evaluate_batch(fn, X, n_jobs=n_jobs, backend=backend, scheduler=scheduler, store=store,
                           progress=progress)
    Y = batch.Y
    warns = []
    stats = {}
    _check_enough_rows(Y, batch.errors, n, scatter.label)
    for k, o in enumerate(scatter.outputs):
        stats[o] = describe(Y[:, k], o)
    comfort = (comfort_exceedance(Y[:, scatter.outputs.index("a_v")], scatter.design.settings.evaluation_basis.name)
               if "a_v" in scatter.outputs else None)
    exc = {o: exceedance(Y[:, k]) for k, o in enumerate(scatter.outputs) if o.startswith("working_space.")}
    nf = int(np.count_nonzero(~np.all(np.isfinite(Y), axis=1)))
    if nf:
        warns.append(f"{nf} of {n} rows failed and are left out of the statistics "
                     f"(their inputs are in samples.csv)")
    few = sorted({s.n_ok for s in stats.values() if not s.settled})
    if few:
        warns.append(f"statistics unsettled: {few[0]} evaluated rows, below the minimum of {MIN_ROWS} "
                     f"(the fewest whose median has a {CONF_LEVEL:.0%} order-statistic interval); "
                     f"raise --n to {MIN_ROWS} or more")
    pce, by_track = None, None
    if method == "pce":
        cont = [j for j, nm in enumerate(scatter.names) if nm != TRACK]
        # the plan was checked before the run; failed rows can still leave too few for the
        # degree: then no chaos, said in the warnings, and the sample's statistics stand
        # (a refusal here would come after the run folder and the evaluations)
        if len(scatter.tracks) == 1:
            try:
                pce = fit_pce(scatter.marginals, U[:, cont], Y, scatter.outputs, degree)
                warns += pce.warnings()
            except ParameterError as err:
                warns.append(f"polynomial chaos not fitted ({nf} failed rows left too few): {err}")
        else:  # one chaos per track spectrum, on that spectrum's rows (module docstring)
            tk = X[:, scatter.names.index(TRACK)].astype(int)
            by_track = {}
            for k, (name, _) in enumerate(scatter.tracks):
                m = tk == k
                try:
                    by_track[name] = fit_pce(scatter.marginals, U[m][:, cont], Y[m], scatter.outputs, degree)
                    warns += by_track[name].warnings(f" on track {name}")
                except ParameterError as err:
                    warns.append(f"polynomial chaos on track {name} not fitted ({nf} failed rows left too few): {err}")
    salib = None
    if salib_n is not None:
        salib = _salib(scatter, fn, salib_n, seed, run_dir, n_jobs, backend, scheduler, progress)
    return UncertaintyResult(scatter, method, n, int(seed), key, U, X, Y, tuple(batch.errors), stats,
                             comfort, exc, pce, salib, batch, tuple(warns), by_track)


def _salib(scatter, fn, n_base, seed, run_dir, n_jobs, backend, scheduler, progress):
    """SALib's Sobol' S1, ST: its Saltelli sample of the unit cube (studies' one
    sampler and analyser, failed blocks dropped as in a study), mapped by the same
    inverse CDFs and evaluated by the same engine."""
    ms = MethodSettings("sobol", n=int(n_base))
    specs = tuple(ParameterSpec(nm, 0.0, 1.0) for nm in scatter.names)
    U = generate_sample(ms, specs, seed)
    X = scatter.inputs(U)
    key = study_hash({**scatter.hash_payload(X), "kind": "uncertainty-salib"})
    store = None if run_dir is None else EvaluationStore(Path(run_dir) / SALIB_STORE, key, scatter.outputs,
                                                         scatter.names)
    b = evaluate_batch(fn, X, n_jobs=n_jobs, backend=backend, scheduler=scheduler, store=store,
                       progress=progress)
    return analyse(ms, specs, U, b.Y, scatter.outputs, seed)


def write_record(run_dir: Path, scatter: Scatter, key: str, n: int, seed: int) -> None:
    """The run record (``study.json``, as a study's, so ``--resume`` finds the folder
    by its hash): refuses a folder of another sample."""
    rec = check_record(run_dir, key, "the scatter, design, n or seed changed")
    doc = {"hash": key, "rows": n, "label": scatter.label, "study": {**scatter.to_dict(), "seed": seed, "n": n}}
    write_text(rec, json.dumps(doc, indent=2) + "\n")  # never through a planted link
