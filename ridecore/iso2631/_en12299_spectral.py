"""EN 12299:2009 mean-comfort percentiles from a spectrum: the exact law of the 5 s
mean square of a stationary Gaussian acceleration.

The standard's mean comfort (EN 12299:2009 6.7, [R]; time domain in
:mod:`ridecore.iso2631._en12299`) cuts the weighted floor acceleration a(t) into
consecutive blocks of T = 5 s, takes the r.m.s. of each, and reads the 95th (or
50th) percentile of the 60 block values of each 5 min period.  For a stationary
zero-mean Gaussian a(t) with one-sided PSD G(f), (m/s²)²/Hz, the mean square of one
block sampled at fs,

    m = (1/M) Σ_{i<M} a(iΔ)²,          M = round(T fs),  Δ = 1/fs,

is a Gaussian quadratic form, so (Imhof 1961, eq. 1.1)

    m = Σ_j λ_j χ²_{1,j},   λ_j = eigenvalues of C,   C_ik = R((i−k)Δ) / M,
    R(τ) = ∫_0^∞ G(f) cos(2π f τ) df,

with independent χ²_1 variables.  This is exact for the sampled block the
standard's procedure computes, and tends to the continuous block mean square as
fs grows (see :data:`DEFAULT_FS_HZ` for the measured convergence).

- :func:`block_mean_square_eigenvalues`: λ (..., M) from G (..., n_freq).
- :func:`quadratic_form_cdf`, :func:`quadratic_form_quantile`: the exact law of
  Σ λ_j χ²_1 (λ ≥ 0), vectorised over batch axes.
- :func:`block_rms_percentiles`: population quantiles of the 5 s block r.m.s.
- :func:`period_percentile_law` -> :class:`PeriodPercentileLaw`: the expected value
  and standard deviation of one 5 min period's percentile as the standard computes
  it (numpy's linear percentile of 60 block values).

Conventions: frequencies ``f_hz`` in Hz, PSDs (..., n_freq) with batch axes first
and frequency last, accelerations in m/s², mean squares in m²/s⁴.

References
----------
J. P. Imhof, "Computing the distribution of quadratic forms in normal variables",
Biometrika 48 (1961) 419-426.
S. O. Rice, "Distribution of quadratic forms in normal random variables -
evaluation by numerical integration", SIAM J. Sci. Stat. Comput. 1 (1980) 438-448,
and C. W. Helstrom's comment on it, ibid. 4 (1983) 353-356 (the inversion integral
on a contour through the saddle point) [R: recalled, not checked].
L. N. Trefethen and J. A. C. Weideman, "The exponentially convergent trapezoidal
rule", SIAM Review 56 (2014) 385-458 (its error e^{−2πd/h}).
H. A. David and H. N. Nagaraja, Order Statistics, 3rd ed., Wiley 2003, 2.1-2.2
(distributions of order statistics).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .._validation import ParameterError, as_float_array, check_positive

__all__ = [
    "DEFAULT_FS_HZ",
    "PeriodPercentileLaw",
    "block_mean_square_eigenvalues",
    "quadratic_form_cdf",
    "quadratic_form_quantile",
    "block_rms_percentiles",
    "period_percentile_law",
]

#: Default sample rate of the block mean square, Hz (M = 250 samples per 5 s block).
#: Rule: the mean Σλ = R(0) does not depend on fs; the spread does, through the
#: sampled sum of R(lΔ)², i.e. the square integral of the spectrum folded about
#: fs/2, which exceeds the continuous one when content above fs/2 folds onto
#: content below it.  So fs/2 must sit where the weighted spectrum's tail is small:
#: the weighted floor accelerations (Wb, Wd) hold little above ~30 Hz, and
#: fs = 50 Hz folds only that tail about 25 Hz.  Measured on the grid
#: np.geomspace(0.05, 90, 301) (Simpson in ln f; 301 for an even count of
#: intervals) with the 5 s block r.m.s. P95, changes between fs and 4 fs:
#:
#: - first-order low-pass noise G ∝ 1/(1 + (f/2 Hz)²) cut at 80 Hz (the slowest
#:   tail tried): +0.40 % at 25 Hz against 100 Hz, **+0.076 % at 50 Hz against
#:   200 Hz**, +0.001 % at 100 Hz against 400 Hz (the P50 moves < 0.004 %);
#: - a Wb-weighted floor response (carbody modes 1.2 Hz, ζ = 0.15 and 9 Hz,
#:   ζ = 0.05, white input, cut at 80 Hz): +0.003 % at 25 Hz, +0.0004 % at 50 Hz.
#:
#: Both are far below the scatter of one 5 min P95 across periods (2-5 %,
#: :func:`period_percentile_law`).
DEFAULT_FS_HZ = 50.0
#: Length of one block, s (EN 12299:2009 6.6.2, [R]; ridecore.iso2631._en12299.BLOCK_S).
_BLOCK_S = 5.0
#: Blocks per 5 min period (EN 12299:2009 6.6.3, [R]).
_N_BLOCKS = 60

# The Bromwich contour (see _inversion): trapezoid step in t (units of the saddle's
# Gaussian width), node count (t up to 9.75: e^{−γt²} < 1e-20 on top of the
# integrand's own decay) and the parabola's bend γ, chosen by measurement against
# closed forms (χ²_k, k = 1..5000, 1e-12 ≤ F ≤ 1 − 1e-12) and Imhof's integral: at
# h = 0.25 with 40 nodes (17 % cheaper than h = 0.2 with 48, same worst case)
# γ = 0.5 gives ≤ 2e-11 on χ²_k and ~1e-9 for one dominant λ over a concentrated
# remainder; γ = 0.3 or 0.4 gain on χ²_k (1e-14) but lose on that case (4e-8,
# 4e-9), γ = 1 loses the few-λ cases (5e-6): the worst case decides
_H = 0.25
_N_NODES = 40
_GAMMA = 0.5
# w₋ x above which the survival side is used for x above the mean (measured:
# 1.0-3.0 all give the same errors on the χ²_k table; 1.5 is in the middle)
_SURVIVAL_WX = 1.5
# elements per chunk of the (points, nodes, eigenvalues) arrays: ~4 MB each
_CHUNK = 1 << 19
# step in ln x at which the quantile search stops (1e-9 relative in x, well inside
# the 1e-6 asked), the CDF error below which F − p is not resolved, and a cap on
# the Newton steps (3-5 are typical)
_QUANTILE_TOL = 1e-9
_CDF_NOISE = 2e-11
_QUANTILE_ITER = 60
# tail probability left outside the grid of the order-statistic integrals
_TAIL = 1e-12
# points of the y grid of the order-statistic integrals (trapezoid rule; the
# integrands are smooth bumps that vanish at both ends, and the cumulative T(u)
# carries an end correction): measured against 801 points, 121 points give the
# mean to 1e-13 and the s.d. to ~2e-6 relative (51 points: 1e-13 and 5e-5) for
# P95, P50 and P10
_N_GRID = 121


# ---------------------------------------------------------------------------
# validation
# ---------------------------------------------------------------------------


def _spectrum(f_hz, weights, G):
    """(f, w, G) as float arrays after the checks every function shares."""
    f = as_float_array(f_hz, "f_hz", "Hz", ndim=1)
    if f.size < 2:
        raise ParameterError(f"f_hz: expected at least 2 frequencies in Hz, got {f.size}")
    if f[0] < 0 or np.any(np.diff(f) <= 0):
        raise ParameterError(
            "f_hz: expected non-negative, strictly increasing frequencies in Hz, got "
            f"a grid from {f[0]:g} to {f[-1]:g} Hz that is not"
        )
    w = as_float_array(weights, "weights", "Hz", ndim=1)
    if w.shape != f.shape:
        raise ParameterError(f"weights: expected shape {f.shape} (one per frequency of f_hz), got {w.shape}")
    if np.any(w < 0):
        raise ParameterError(
            f"weights: expected non-negative quadrature weights in Hz, got {float(w.min()):g} Hz"
        )
    g = np.asarray(G, dtype=float)
    if g.ndim == 0 or g.shape[-1] != f.size:
        raise ParameterError(
            f"G: expected a PSD of shape (..., {f.size}) in (m/s²)²/Hz (frequency last, as "
            f"f_hz), got shape {g.shape}"
        )
    if not np.all(np.isfinite(g)):
        raise ParameterError("G: expected finite values in (m/s²)²/Hz, got non-finite entries")
    if np.any(g < 0):
        raise ParameterError(
            f"G: expected a non-negative PSD in (m/s²)²/Hz, got {float(g.min()):g} (m/s²)²/Hz"
        )
    return f, w, g


def _lam(lam) -> np.ndarray:
    a = np.asarray(lam, dtype=float)
    if a.ndim == 0 or a.shape[-1] == 0:
        raise ParameterError(f"lam: expected eigenvalues of shape (..., n) in m²/s⁴, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError("lam: expected finite eigenvalues in m²/s⁴, got non-finite entries")
    if np.any(a < 0):
        raise ParameterError(
            f"lam: expected non-negative eigenvalues in m²/s⁴ (a positive semi-definite form), "
            f"got {float(a.min()):g} m²/s⁴"
        )
    return a


def _percent(q, name: str = "q") -> np.ndarray:
    a = as_float_array(q, name, "%")
    if np.any((a <= 0) | (a >= 100)):
        bad = a[(a <= 0) | (a >= 100)].flat[0]
        raise ParameterError(f"{name}: expected percentiles in (0, 100) %, got {bad:g} %")
    return a


def _block_samples(block_s, fs_hz) -> tuple[float, float, int]:
    T = check_positive(block_s, "block_s", "s")
    fs = check_positive(fs_hz, "fs_hz", "Hz")
    M = round(T * fs)
    if M < 1:
        raise ParameterError(
            f"fs_hz: expected at least one sample per block of {T:g} s, got {fs:g} Hz "
            f"({T * fs:g} samples)"
        )
    return T, fs, M


# ---------------------------------------------------------------------------
# 1. the eigenvalues of the block mean square
# ---------------------------------------------------------------------------


# 8 entries: a kernel is M·n_freq·8 bytes (0.6 MB for 250 x 301, 16 MB for 500 x 4001)
@functools.lru_cache(maxsize=8)
def _lag_kernel(f_key: bytes, fs: float, M: int) -> np.ndarray:
    """K (M, n_freq) with R(lΔ) = K[l] @ G exactly when G is piecewise linear
    between the grid nodes: K[l, n] = ∫ hat_n(f) cos(2π f l Δ) df, hat_n the
    linear interpolation basis (the "tent" of node n).  Read-only: cached.

    Why not cos(2π f_n τ) times the caller's weights: on a log grid the spacing
    exceeds 1/T = 0.2 Hz above ~8 Hz, so at the long lags of a 5 s block the sum
    treats each node as a spectral line (two degrees of freedom per node instead of
    2 T per Hz) and overstates the spread of m.  Integrating the tent exactly
    averages the cosine over the node's cell.  Measured on np.geomspace(0.05, 90,
    301) against a fine linear grid: content in 10-40 Hz moves the P95 of the block
    r.m.s. by +4.6 % with the plain cosine and by −0.002 % with the tent; for smooth
    spectra falling off above a few Hz both stay within 0.05 % (the tent, which
    interpolates a sharp resonance linearly, −0.02 % to −0.05 % for ζ = 0.05 at 9 Hz).

    Closed form: with D(x, y) = e^{iω(x+y)/2} sinc(ω(y−x)/2), ω = 2πτ, the tent on
    [a, b, c] transforms to (i/ω)(D(a,b) − D(b,c)), the end half-tents to
    (D(b,c) − e^{iωb})/(iω) and (e^{iωb} − D(a,b))/(iω); their real parts below.
    """
    f = np.frombuffer(f_key, dtype=float)
    tau = np.arange(M) / fs
    om = 2.0 * np.pi * tau[:, None]                       # (M, 1), rad/Hz
    mid = 0.5 * (f[1:] + f[:-1])
    half = np.sinc(tau[:, None] * np.diff(f))             # sinc(ω h / 2) with numpy's sinc
    cell = np.sin(om * mid) * half                        # Im D over each interval (M, n−1)
    right = np.concatenate([cell, np.sin(om * f[-1])], axis=1)   # node n's right interval
    left = np.concatenate([np.sin(om * f[0]), cell], axis=1)     # node n's left interval
    with np.errstate(divide="ignore", invalid="ignore"):
        K = (right - left) / om
    # τ = 0: the tent's area, the trapezoid weight
    dt = np.diff(f)
    K[0] = 0.5 * (np.concatenate([dt, [0.0]]) + np.concatenate([[0.0], dt]))
    K.flags.writeable = False
    return K


def _toeplitz_eigvalsh(R: np.ndarray) -> np.ndarray:
    """Eigenvalues (..., M), ascending, of the symmetric Toeplitz matrices with first
    rows R (..., M).  A symmetric Toeplitz matrix is centrosymmetric, so its
    eigenvectors are symmetric or skew under reversal and the problem splits into
    two of half the size (A. Cantoni and P. Butler, Linear Algebra Appl. 13 (1976)
    275-288, [R]):
    about 2.3x faster than one eigvalsh of size M (measured, M = 250-400)."""
    M = R.shape[-1]
    p = M // 2
    i = np.arange(p)
    A = R[..., np.abs(i[:, None] - i[None, :])]
    if M % 2 == 0:
        H = R[..., (M - 1) - i[:, None] - i[None, :]]
        ev = np.linalg.eigvalsh(np.stack([A + H, A - H]))  # one batched call
        out = np.concatenate([ev[0], ev[1]], axis=-1)
    else:
        H = R[..., (M - 1) - i[:, None] - i[None, :]]
        c = R[..., p - i]
        S = np.empty(R.shape[:-1] + (p + 1, p + 1))
        S[..., :p, :p] = A + H
        S[..., :p, p] = S[..., p, :p] = math.sqrt(2.0) * c
        S[..., p, p] = R[..., 0]
        ev_s = np.linalg.eigvalsh(S)
        out = ev_s if p == 0 else np.concatenate([ev_s, np.linalg.eigvalsh(A - H)], axis=-1)
    return np.sort(out, axis=-1)


def block_mean_square_eigenvalues(f_hz, weights, G, *, block_s: float = _BLOCK_S,
                                  fs_hz: float = DEFAULT_FS_HZ) -> np.ndarray:
    """Eigenvalues λ of the block mean square m = Σ_j λ_j χ²_1 of a Gaussian process.

    m = (1/M) Σ_{i<M} a(iΔ)² over one block of block_s at fs_hz (M = round(block_s
    fs_hz), Δ = 1/fs_hz) has λ = eig(C), C_ik = R((i−k)Δ)/M, R(τ) = ∫ G cos(2π f τ) df.

    Parameters
    ----------
    f_hz : array_like, (n_freq,)
        Strictly increasing frequencies, Hz (any grid; ≥ 2 points).
    weights : array_like, (n_freq,)
        Non-negative quadrature weights, Hz, with ∫ G df ≈ Σ weights·G (e.g.
        Simpson in ln f).  They fix the mean: Σ λ = R(0) = Σ weights·G exactly.
    G : array_like, (..., n_freq)
        One-sided PSD of the (weighted) acceleration, (m/s²)²/Hz, batch axes first.
    block_s : float
        Block length T, s (EN 12299: 5 s).
    fs_hz : float
        Sample rate of the block, Hz; :data:`DEFAULT_FS_HZ` (50 Hz) by measurement.

    Returns
    -------
    lam : ndarray, (..., M)
        λ sorted descending, m²/s⁴, clipped at 0 (rounding leaves ~1e-16 Σλ
        negative values).

    Notes
    -----
    R at the M lags is one product G @ K.T with a kernel K (M, n_freq) cached per
    (grid, fs, M), read-only.  K integrates the cosine exactly over the linear
    interpolant of G between nodes (see ``_lag_kernel``: a log grid is too coarse
    at high frequency for the plain cos(2π f_n τ) at lags up to 5 s), and R is then
    scaled so that R(0) = Σ weights·G, the caller's mean square.  Content above
    fs/2 folds (aliases) into the sampled block as in a measurement sampled at fs
    without an anti-alias filter.  G should be small at the grid's ends: a
    spectrum cut where it is large (e.g. flat down to f_min) has the cut's long
    sinc correlation in R (a first-order low-pass at 1 Hz cut at 0.05 Hz: adjacent
    blocks correlated 0.02 instead of the uncut 0.008).

    The eigenvalues of the symmetric Toeplitz C come from two half-size
    ``np.linalg.eigvalsh`` calls (``_toeplitz_eigvalsh``), batched over the PSDs.
    Cost per PSD (one BLAS thread, batch of 16, 301 frequencies; the machine was
    shared, so ranges): 1-3 ms at M = 250, 3-7 ms at M = 400 (one eigvalsh of size
    M: 2-5 ms and 6-16 ms).  Many BLAS threads on such small matrices cost more than
    they gain (measured 2-8x slower on 2 cores): limit them, e.g. with threadpoolctl.
    """
    f, w, g = _spectrum(f_hz, weights, G)
    _, fs, M = _block_samples(block_s, fs_hz)
    R = _autocorrelation(f, w, g, fs, M) / M
    return np.maximum(_toeplitz_eigvalsh(R)[..., ::-1], 0.0)


def _autocorrelation(f, w, g, fs: float, n_lags: int) -> np.ndarray:
    """R(lΔ), l < n_lags, (..., n_lags) in m²/s⁴: one product with the cached tent
    kernel, scaled so that R(0) = Σ w G (the caller's quadrature of the mean square)."""
    K = _lag_kernel(np.ascontiguousarray(f).tobytes(), fs, n_lags)
    R = g @ K.T
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(R[..., 0] > 0, (g @ w) / R[..., 0], 0.0)
    return R * scale[..., None]


def _adjacent_correlation(R: np.ndarray, M: int) -> np.ndarray:
    """Correlation coefficient of the mean squares of two consecutive blocks of M
    samples, from R(lΔ), l < 2M (exact for a Gaussian process):
    Cov(m_1, m_2) ∝ Σ_{l=1}^{2M−1} (M − |l − M|) R(lΔ)², Var(m) ∝
    Σ_{|l|<M} (M − |l|) R(lΔ)² (Isserlis: Cov(a_i², a_k²) = 2 R²)."""
    l = np.arange(2 * M)
    R2 = np.square(R)
    var = M * R2[..., 0] + 2.0 * (R2[..., 1:M] @ (M - l[1:M]).astype(float))
    cov = R2[..., 1:] @ (M - np.abs(l[1:] - M)).astype(float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(var > 0, cov / var, 0.0)


# ---------------------------------------------------------------------------
# 2. the law of Σ λ_j χ²_1
# ---------------------------------------------------------------------------


def _saddles(x: np.ndarray, two_lam: np.ndarray):
    """Real saddle points of the Bromwich integrand e^{x s} L(s)/s, x (k,), 2λ (k, n).

    On each side of the pole, Φ(s) = x s + ln L(s) − ln|s| is convex with
    Φ'(s) = x − 1/s − Σ λ_j/(1 + 2λ_j s), Φ''(s) = 1/s² + Σ 2λ_j²/(1 + 2λ_j s)² > 0,
    so each side has one saddle (a minimum along the real axis, a maximum along
    the imaginary direction):

    - ŝ₊ > 0 (right of the pole; the CDF): 1/x < ŝ₊ < (1 + n/2)/x, since
      Σ λ/(1 + 2λs) < n/(2s); bisection in ln s, 16 steps (≤ 1e-4 in ln s);
    - ŝ₋ ∈ (−1/(2λ_max), 0) (between the pole and the first branch point; the
      survival function): bisection in logit(−2λ_max s) on [−36, 36], 20 steps.

    The contour only has to pass near a saddle, so these precisions are ample.
    Returns (ŝ₊, w₊, ŝ₋, w₋), w = 1/√Φ'' the Gaussian width of the integrand
    along the imaginary direction."""
    n_pos = np.count_nonzero(two_lam > 0, axis=-1)
    lam = 0.5 * two_lam

    def dphi(sv):
        return x - 1.0 / sv - (lam / (1.0 + two_lam * sv[:, None])).sum(axis=-1)

    def width(sv):
        return 1.0 / np.sqrt(1.0 / sv**2 + 0.5 * np.square(two_lam / (1.0 + two_lam * sv[:, None])).sum(axis=-1))

    lo, hi = -np.log(x), np.log1p(0.5 * n_pos) - np.log(x)
    for _ in range(16):
        mid = 0.5 * (lo + hi)
        neg = dphi(np.exp(mid)) < 0
        lo, hi = np.where(neg, mid, lo), np.where(neg, hi, mid)
    s_pos = np.exp(0.5 * (lo + hi))
    inv_edge = 1.0 / two_lam.max(axis=-1)                 # −1/(2λ_max) is the first branch point
    lo, hi = np.full(x.shape, -36.0), np.full(x.shape, 36.0)
    for _ in range(20):
        mid = 0.5 * (lo + hi)
        pos = dphi(-inv_edge / (1.0 + np.exp(-mid))) > 0   # Φ' falls from +∞ (s → 0−) to −∞
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
    s_neg = -inv_edge / (1.0 + np.exp(-0.5 * (lo + hi)))
    return s_pos, width(s_pos), s_neg, width(s_neg)


def _inversion(x: np.ndarray, row: np.ndarray, two_lam: np.ndarray, pdf: bool):
    """CDF (and density) of Σ λ_j χ²_1 at x > 0 from the Bromwich integral

        F(x) = (1/2πi) ∫_Γ e^{x s} L(s) ds / s,   L(s) = E e^{−s m} = Π_j (1 + 2λ_j s)^(−1/2),

    the inversion of φ(t) = L(−it) that Imhof's formula writes on the real axis
    (Γ the imaginary axis there).  Here Γ passes through a real saddle point ŝ
    (Rice 1980; Helstrom 1983) on the parabola

        s(t) = ŝ + i w t − (γ/x) t²,   t ∈ ℝ,  w = 1/√Φ''(ŝ),  γ = 1/2,

    which crosses the real axis only at ŝ, so it never meets the pole at 0 or the
    branch cut (−∞, −1/(2λ_max)], and along which e^{x s} adds a Gaussian decay
    e^{−γ t²} to the integrand's own (the algebraic tail of a law with one or
    two dominant λ is the reason Imhof's integral is slow).  The integrand is
    conjugate-symmetric, so F = (h/π) Σ'_k Im[g(s(t_k)) s'(t_k)], t_k = k h, by the
    trapezoid rule, which converges as e^{−2π d/h} for an integrand analytic in
    |Im t| < d (Trefethen & Weideman 2014); the nearest singularity lies at
    d ≳ min(1, w x) here, and h = 0.25 with 40 nodes (t ≤ 9.75) gives ≲ 2e-11
    absolute for χ²_k, k = 1..5000, over 1e-12 ≤ F ≤ 1 − 1e-12 (measured).  The
    hardest case found is one dominant λ over many small ones just above the small
    ones' total (there their e^{−μ s} takes back part of the bend's decay): ~1e-9
    (against Imhof's integral by adaptive quadrature).

    Side: ŝ₊ > 0 gives F; ŝ₋ ∈ (−1/(2λ_max), 0) gives F − 1 (the contour then
    leaves the pole, residue 1, on its right).  The survival side is used above
    the mean where the law is concentrated (w₋ x ≥ 1.5): there the CDF side's
    integrand is dominated by the pole's slowly decaying e^{(x−μ)s}/s; for one or
    two dominant λ the CDF side is the accurate one (the branch point is then
    within a width of ŝ₋).  The density uses the same contour with L(s) for L(s)/s.
    x (k,) > 0 the points, row (k,) the row of two_lam (B, n) = 2λ of each point
    (every point of every batch element in one pass: no loop over designs).
    """
    mean = 0.5 * two_lam.sum(axis=-1)
    t = np.arange(_N_NODES) * _H
    wt = np.full(_N_NODES, _H / np.pi)
    wt[0] *= 0.5
    F = np.empty(x.shape)
    P = np.empty(x.shape) if pdf else None
    # chunks of points so that each (points, nodes, eigenvalues) array stays ~4 MB
    step = max(1, _CHUNK // (_N_NODES * two_lam.shape[-1]))
    for j0 in range(0, x.size, step):
        xs, rs = x[j0:j0 + step], row[j0:j0 + step]
        tl = two_lam[rs]                                   # (k, n)
        sp, wp, sn, wn = _saddles(xs, tl)
        surv = (xs > mean[rs]) & (wn * xs >= _SURVIVAL_WX)
        s0 = np.where(surv, sn, sp)[:, None]
        w = np.where(surv, wn, wp)[:, None]
        bend = (_GAMMA / xs)[:, None]
        re = s0 - bend * t * t                             # s(t) on the parabola, (k, nodes)
        im = w * t
        # ln L(s) = −½ Σ ln(1 + 2λ s) in real arithmetic, in place (~6x faster than
        # complex log1p): 1 + 2λs = a + ib with b = 2λ w t ≥ 0, so arg = arctan(b/a)
        # + π where a < 0 (b = 0 only at t = 0, where a = 1 + 2λŝ > 0)
        a = re[..., None] * tl[:, None, :]
        a += 1.0
        b = im[..., None] * tl[:, None, :]
        n_left = np.count_nonzero(a < 0, axis=-1)
        with np.errstate(divide="ignore"):
            q = np.divide(b, a)
        arg = np.arctan(q, out=q).sum(axis=-1) + np.pi * n_left
        a *= a
        b *= b
        a += b
        log_mod = np.log(a, out=a).sum(axis=-1)            # Σ ln|1 + 2λs|²
        s = re + 1j * im
        e = np.exp(xs[:, None] * s - 0.25 * log_mod - 0.5j * arg) * (1j * w - 2.0 * bend * t)
        F[j0:j0 + step] = (e / s).imag @ wt + surv
        if pdf:
            P[j0:j0 + step] = e.imag @ wt
    return F, P


def _cdf_pdf(x: np.ndarray, lam: np.ndarray, pdf: bool = False):
    """CDF (and density) at x (..., n_x) for lam (..., n), batch axes broadcast, with
    the edge cases: x ≤ 0 gives 0 (density 0); an all-zero λ (m ≡ 0) gives F = 1
    for x ≥ 0."""
    batch = np.broadcast_shapes(x.shape[:-1], lam.shape[:-1])
    x = np.broadcast_to(x, batch + x.shape[-1:])
    lam = np.broadcast_to(lam, batch + lam.shape[-1:])
    zero = ~np.any(lam > 0, axis=-1)[..., None]            # (..., 1)
    pos = x > 0
    two_lam = 2.0 * np.where(zero, 1.0, lam).reshape(-1, lam.shape[-1])
    row = np.repeat(np.arange(two_lam.shape[0]), x.shape[-1])
    Fv, Pv = _inversion(np.where(pos, x, 1.0).reshape(-1), row, two_lam, pdf)
    # the rule's rounding (~1e-13) may leave F a hair outside [0, 1]
    Fv = np.clip(Fv.reshape(x.shape), 0.0, 1.0)
    Fv = np.where(zero, (x >= 0).astype(float), np.where(pos, Fv, 0.0))
    if pdf:
        Pv = np.where(zero | ~pos, 0.0, np.maximum(Pv.reshape(x.shape), 0.0))
        return Fv, Pv
    return Fv


def quadratic_form_cdf(x, lam):
    """Exact CDF of Q = Σ_j λ_j χ²_{1,j} (independent χ²_1, λ_j ≥ 0).

    Imhof (1961, eq. 3.2): P(Q ≤ x) = 1/2 − (1/π) ∫_0^∞ sin θ(u) / (u ρ(u)) du,
    θ(u) = ½ Σ arctan(λ_j u) − x u/2, ρ(u) = Π (1 + λ_j² u²)^{1/4}: the Gil-Pelaez
    inversion of φ(t) = Π (1 − 2iλ_j t)^{−1/2} along the real t axis.  The same
    inversion integral, written for the Laplace transform L(s)/s of the CDF
    (L(s) = φ(is) = Π (1 + 2λ_j s)^{−1/2}), is evaluated here on a contour moved
    through the integrand's real saddle point and bent to the left (Rice 1980;
    Helstrom 1983): the integrand then falls off like a Gaussian instead of
    oscillating with an algebraic tail (as u^{−3/2} when one λ dominates), so a
    fixed 40-node trapezoid rule serves every batch element; see ``_inversion``.
    Absolute error ≲ 2e-11 against the closed forms of χ²_k (k = 1..5000), ~1e-9 at
    worst against Imhof's integral for one dominant λ over a concentrated remainder
    (tests/test_en12299_spectral.py).  Degenerate cases: one dominant λ (narrow
    band), all λ equal (χ²_k) and many tiny λ are covered by the same rule.

    Parameters
    ----------
    x : array_like, (..., n_x)
        Points, m²/s⁴ (any unit, the unit of λ); a scalar gives a scalar axis.
    lam : array_like, (..., n)
        Non-negative weights λ_j, batch axes broadcast against those of x.

    Returns
    -------
    ndarray, broadcast batch shape + (n_x,)
        P(Q ≤ x); 0 for x ≤ 0 unless every λ is 0 (Q ≡ 0: then 1 for x ≥ 0).

    References
    ----------
    J. P. Imhof, "Computing the distribution of quadratic forms in normal
    variables", Biometrika 48 (1961) 419-426.
    """
    xa = as_float_array(x, "x", "m²/s⁴")
    lam = _lam(lam)
    scalar = xa.ndim == 0
    F = _cdf_pdf(np.atleast_1d(xa), lam)
    return F[..., 0] if scalar else F


def _quantile(p: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """x with F(x) = p, p (..., n_p) in (0, 1), lam (..., n) ≥ 0; 0 where λ ≡ 0."""
    from scipy.special import gammaincinv  # lazy: start-up time

    batch = np.broadcast_shapes(p.shape[:-1], lam.shape[:-1])
    p = np.broadcast_to(p, batch + p.shape[-1:])
    lam = np.broadcast_to(lam, batch + lam.shape[-1:])
    lam2 = lam.reshape(-1, lam.shape[-1])
    zero = ~np.any(lam2 > 0, axis=-1)
    lam2 = np.where(zero[:, None], 1.0, lam2)
    row = np.repeat(np.arange(lam2.shape[0]), p.shape[-1])
    pf = p.reshape(-1)
    # start: the two-moment (Satterthwaite) gamma, Q ≈ g χ²_h, g = Σλ²/Σλ, h = (Σλ)²/Σλ²
    s1, s2 = lam2.sum(axis=-1)[row], np.square(lam2).sum(axis=-1)[row]
    z = np.log(s2 / s1 * 2.0 * gammaincinv(0.5 * s1 * s1 / s2, pf))
    lo = np.full(z.shape, -np.inf)
    hi = np.full(z.shape, np.inf)
    act = np.arange(z.size)
    two_lam = 2.0 * lam2
    # safeguarded Newton on F(e^z) − p in z = ln x, dF/dz = x f(x) > 0, on the points
    # not yet converged only: a step that leaves the bracket found so far bisects
    # it, steps are capped at 1 in z.  From the gamma start, 3-5 steps.
    for _ in range(_QUANTILE_ITER):
        za = z[act]
        x = np.exp(za)
        F, P = _inversion(x, row[act], two_lam, pdf=True)
        d = F - pf[act]
        lo[act] = np.where(d < 0, np.maximum(lo[act], za), lo[act])
        hi[act] = np.where(d >= 0, np.minimum(hi[act], za), hi[act])
        slope = x * P
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            step = np.where(slope > 0, -d / slope, -np.sign(d))
        step = np.clip(np.nan_to_num(step, nan=0.0), -1.0, 1.0)
        zn = za + step
        la, ha = lo[act], hi[act]
        both = np.isfinite(la) & np.isfinite(ha)
        out = (zn <= la) | (zn >= ha)
        zn = np.where(out & both, 0.5 * (la + ha), np.where(out, za + np.where(d < 0, 1.0, -1.0), zn))
        # converged: the step is below the tolerance, or F − p is at the rule's
        # rounding level (it cannot tell nearer points apart)
        done = (np.abs(zn - za) < _QUANTILE_TOL) | (np.abs(d) < _CDF_NOISE) | (both & (ha - la < _QUANTILE_TOL))
        z[act] = np.where(np.abs(d) < _CDF_NOISE, za, zn)
        act = act[~done]
        if act.size == 0:
            break
    x = np.where(zero[row], 0.0, np.exp(z))
    return x.reshape(p.shape)


def quadratic_form_quantile(q, lam):
    """Quantile of Q = Σ_j λ_j χ²_{1,j} (λ_j ≥ 0): x with P(Q ≤ x) = q.

    Parameters
    ----------
    q : array_like, (..., n_q)
        Probabilities in (0, 1) (not percent).
    lam : array_like, (..., n)
        Non-negative weights λ_j, batch axes broadcast against those of q.

    Returns
    -------
    ndarray, broadcast batch shape + (n_q,)
        The quantiles, unit of λ; 0 where every λ is 0.

    Notes
    -----
    A vectorised, bracketed root find in ln x over every (batch, q) pair at once:
    Newton steps on F (the density comes from the same contour integral as the CDF,
    :func:`quadratic_form_cdf`), started from the two-moment gamma (Satterthwaite)
    quantile, falling back to bisection of the bracket found so far; converged
    pairs leave the iteration.  Stops at a step of 1e-9 in ln x or where
    |F − q| ≤ 2e-11; with the CDF's own error ε (≲ 2e-11, ~1e-9 at worst) the
    relative error of the quantile is ≲ max(1e-9, ε/(x f(x))): below 1e-7 for
    0.001 ≤ q ≤ 0.999.
    """
    qa = as_float_array(q, "q", "1")
    if np.any((qa <= 0) | (qa >= 1)):
        raise ParameterError(
            f"q: expected probabilities in (0, 1), got {qa[(qa <= 0) | (qa >= 1)].flat[0]:g}"
        )
    lam = _lam(lam)
    scalar = qa.ndim == 0
    x = _quantile(np.atleast_1d(qa), lam)
    return x[..., 0] if scalar else x


# ---------------------------------------------------------------------------
# 3. block r.m.s. percentiles
# ---------------------------------------------------------------------------


def block_rms_percentiles(f_hz, weights, G, q=(50.0, 95.0), *, block_s: float = _BLOCK_S,
                          fs_hz: float = DEFAULT_FS_HZ) -> np.ndarray:
    """Population percentiles of the block r.m.s. of a stationary Gaussian acceleration.

    The q-th percentile of the r.m.s. of one block is √(x_q) with P(m ≤ x_q) = q/100,
    m the block mean square (:func:`block_mean_square_eigenvalues`,
    :func:`quadratic_form_quantile`).

    Parameters
    ----------
    f_hz, weights, G :
        As :func:`block_mean_square_eigenvalues`: (n_freq,) Hz, (n_freq,) Hz and
        (..., n_freq) (m/s²)²/Hz.
    q : float or sequence of float
        Percentiles in (0, 100), %.
    block_s, fs_hz : float
        Block length, s, and sample rate, Hz.

    Returns
    -------
    ndarray, (..., len(q))
        The block r.m.s. percentiles, m/s² (a trailing axis of one for a scalar q).
    """
    qa = np.atleast_1d(_percent(q))
    if qa.ndim != 1:
        raise ParameterError(f"q: expected a percentile or a sequence of them in %, got shape {qa.shape}")
    lam = block_mean_square_eigenvalues(f_hz, weights, G, block_s=block_s, fs_hz=fs_hz)
    return np.sqrt(_quantile(qa / 100.0, lam))


# ---------------------------------------------------------------------------
# 4. the law of one period's percentile
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class PeriodPercentileLaw:
    """Law of one period's EN 12299 percentile of the block r.m.s. values.

    Fields (arrays of the batch shape of G, or floats for one PSD):

    q : float
        Percentile, % (95 for a_P95, 50 for a_P50).
    n_blocks : int
        Blocks per period (60: 5 min of 5 s blocks).
    block_s, fs_hz : float
        Block length, s, and sample rate of the block law, Hz.
    rule : str
        How one period's value is formed from its n_blocks values: numpy's
        "linear" percentile (Hyndman & Fan type 7), as
        :func:`ridecore.iso2631.period_percentile`.
    quantile : float or ndarray
        The population q-quantile of one block's r.m.s., m/s².
    mean : float or ndarray
        Expected value of one period's percentile, m/s².
    std : float or ndarray
        Its standard deviation across periods, m/s², for independent blocks.
    adjacent_correlation : float or ndarray
        Correlation coefficient of the mean squares of two consecutive blocks
        (exact for the Gaussian process, dimensionless): the check of the
        independence that ``mean`` and ``std`` assume.  Below ~0.05 the blocks are
        as good as independent; content below ~0.2 Hz raises it.
    """

    q: float
    n_blocks: int
    block_s: float
    fs_hz: float
    rule: str
    quantile: float | np.ndarray
    mean: float | np.ndarray
    std: float | np.ndarray
    adjacent_correlation: float | np.ndarray

    def __post_init__(self):
        # frozen result: its arrays cannot be edited in place either
        for k in ("quantile", "mean", "std", "adjacent_correlation"):
            v = getattr(self, k)
            if isinstance(v, np.ndarray):
                v.setflags(write=False)

    def to_dict(self) -> dict:
        """JSON-ready: arrays as nested lists."""
        out = {}
        for k in ("q", "n_blocks", "block_s", "fs_hz", "rule", "quantile", "mean", "std",
                  "adjacent_correlation"):
            v = getattr(self, k)
            out[k] = np.asarray(v).tolist() if isinstance(v, np.ndarray) else v
        return out


def _trapz(y: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Trapezoid rule along the last axis, spacing dx (..., 1)."""
    return (y.sum(axis=-1) - 0.5 * (y[..., 0] + y[..., -1])) * dx[..., 0]


def _order_statistic_law(lam: np.ndarray, qv: float, n: int):
    """(population q-quantile, mean, s.d.) of numpy's linear q-th percentile of n iid
    block r.m.s. values whose mean squares are Σ λ_j χ²_1, lam (..., M): the
    computation behind :func:`period_percentile_law`, in m/s² (unit of √λ)."""
    from scipy.special import betaincinv, gammaln  # lazy: start-up time

    batch = lam.shape[:-1]
    # numpy's "linear" rule, with its own arithmetic for h
    h = (n - 1) * (qv / 100.0)
    k0 = math.floor(h)
    g = h - k0
    a = k0 + 1                                             # 1-based order of the lower value
    b = min(a + 1, n)
    # grid bounds: the 1e-12 lower tail of Y_(a) and the 1e-12 upper tail of Y_(b)
    u_lo = float(betaincinv(a, n - a + 1, _TAIL))
    u_hi = 1.0 - float(betaincinv(n - b + 1, b, _TAIL))
    ends = _quantile(np.array([u_lo, u_hi, qv / 100.0]), lam)  # (..., 3) in m²/s⁴
    y_q = np.sqrt(ends[..., 2])
    zero = ~(ends[..., 1] > 0)
    y_lo = np.sqrt(ends[..., :1])
    y_hi = np.where(zero[..., None], 1.0, np.sqrt(ends[..., 1:2]))
    t = np.linspace(0.0, 1.0, _N_GRID)
    y = y_lo + (y_hi - y_lo) * t                           # (..., n_grid), m/s²
    dy = y_hi - y_lo
    Fm, fm = _cdf_pdf(np.square(y), np.where(zero[..., None], 1.0, lam), pdf=True)
    F = np.clip(Fm, 0.0, 1.0)
    f = 2.0 * y * fm                                       # density of Y = √m
    with np.errstate(divide="ignore"):
        logF, log1mF = np.log(F), np.log1p(-F)

    def density(k):
        """Density of Y_(k) on the grid, normalised on it (removes the 1e-12 tails
        and the rule's error from the total mass)."""
        logc = math.log(k) + gammaln(n + 1) - gammaln(k + 1) - gammaln(n - k + 1)
        with np.errstate(invalid="ignore"):
            d = np.exp(logc + (k - 1) * logF + (n - k) * log1mF) * f
        d = np.nan_to_num(d)
        mass = _trapz(d, dy)[..., None]
        return d / np.where(mass > 0, mass, 1.0), mass

    fa, mass_a = density(a)
    mu_a = _trapz(y * fa, dy)[..., None]
    var_a = _trapz(np.square(y - mu_a) * fa, dy)
    if g > 0:
        fb, _ = density(b)
        mu_b = _trapz(y * fb, dy)[..., None]
        var_b = _trapz(np.square(y - mu_b) * fb, dy)
        # f_a(u) S(u), S(u) = E[Y_(b) | Y_(a) = u] − u = T(u) / (1−F(u))^{n−a},
        # T(u) = ∫_u^∞ (1−F)^{n−a} dz: the (1−F)^{n−a} cancels (no 0/0 in the tail)
        tail = np.exp((n - a) * log1mF)
        step = dy / (_N_GRID - 1)
        seg = 0.5 * (tail[..., 1:] + tail[..., :-1]) * step
        T = np.concatenate([np.cumsum(seg[..., ::-1], axis=-1)[..., ::-1],
                            np.zeros(batch + (1,))], axis=-1)
        # end correction of the cumulative trapezoid (Euler-Maclaurin, the
        # derivative −(n−a)(1−F)^{n−a−1} f of the integrand is known): fourth order
        # instead of second in the step (the upper end's term is ~0, the tail being gone)
        with np.errstate(invalid="ignore"):
            d_tail = np.nan_to_num(-(n - a) * np.exp((n - a - 1) * log1mF) * f)
        T = T + step * step / 12.0 * d_tail
        logc = math.log(a) + gammaln(n + 1) - gammaln(a + 1) - gammaln(n - a + 1)
        with np.errstate(invalid="ignore"):
            faS = np.nan_to_num(np.exp(logc + (a - 1) * logF) * f * T)
        faS = faS / np.where(mass_a > 0, mass_a, 1.0)     # the normalisation of f_a
        cov = _trapz((y - mu_a) * (y - mu_b) * fa, dy) + _trapz((y - mu_a) * faS, dy)
        mean = (1.0 - g) * mu_a[..., 0] + g * mu_b[..., 0]
        var = (1.0 - g) ** 2 * var_a + g * g * var_b + 2.0 * g * (1.0 - g) * cov
    else:
        mean, var = mu_a[..., 0], var_a
    std = np.sqrt(np.maximum(var, 0.0))
    mean = np.where(zero, 0.0, mean)
    std = np.where(zero, 0.0, std)

    return y_q, mean, std


def period_percentile_law(f_hz, weights, G, q: float = 95.0, *, n_blocks: int = _N_BLOCKS,
                          block_s: float = _BLOCK_S, fs_hz: float = DEFAULT_FS_HZ) -> PeriodPercentileLaw:
    """Expected value and spread of one period's q-th percentile of block r.m.s. values.

    One period's value as the time-domain :func:`ridecore.iso2631.period_percentile`
    computes it: numpy's default ("linear", Hyndman & Fan type 7) percentile of the
    n = n_blocks block r.m.s. values Y_1..Y_n — the rule chosen here because it is
    the one the time-domain path uses, so the two agree period by period (the
    standard's own interpolation rule is [R], not checked) — with h = (n−1) q/100,
    a = ⌊h⌋ + 1, g = h − ⌊h⌋,

        P = (1 − g) Y_(a) + g Y_(a+1)          (95 %, n = 60: a = 57, g = 0.05),

    Y_(k) the k-th smallest.  The Y_i are taken as independent draws from the exact
    block law F(y) = P(m ≤ y²) (:func:`quadratic_form_cdf`).  Then (David &
    Nagaraja 2003, 2.1-2.2) Y_(k) has the density
    k C(n,k) F^{k−1} (1−F)^{n−k} f, its CDF is the regularised incomplete beta
    I_{F(y)}(k, n−k+1), and given Y_(a) = u, Y_(a+1) is the least of n−a draws above
    u, so E[Y_(a+1) | u] = u + ∫_u^∞ ((1−F(z))/(1−F(u)))^{n−a} dz, which gives
    Cov(Y_(a), Y_(a+1)) from one-dimensional integrals.  The integrals run on a
    uniform grid in y between the 1e-12 tails of the two order statistics
    (trapezoid rule; the integrands vanish at both ends).

    **Independence.** The n blocks of a period are treated as independent draws.
    Consecutive 5 s blocks share only the correlation across their common edge:
    the correlation of their mean squares is of order τ_c/T, τ_c the correlation
    time of a(t), so the assumption holds when τ_c ≪ 5 s, i.e. for weighted floor
    accelerations whose content lies above ~0.5 Hz (τ_c = 1/(2π f_c) = 0.16 s for
    a first-order low-pass at 1 Hz: correlation 0.008).  It fails for content below
    ~0.2 Hz (τ_c ≳ 1 s: quasi-static curving, slow roll, a carbody mode with little
    damping): neighbouring blocks then move together; the marginal law of each
    block, ``quantile``, stays exact, the mean of the percentile moves little, but
    the spread across periods exceeds ``std``.  The returned
    ``adjacent_correlation`` measures this for the given spectrum.

    Parameters
    ----------
    f_hz, weights, G :
        As :func:`block_mean_square_eigenvalues`: (n_freq,) Hz, (n_freq,) Hz and
        (..., n_freq) (m/s²)²/Hz.
    q : float
        Percentile in (0, 100), %.
    n_blocks : int
        Block values per period (EN 12299: 60).
    block_s, fs_hz : float
        Block length, s, and sample rate of the block law, Hz.

    Returns
    -------
    PeriodPercentileLaw
        quantile, mean and std in m/s², adjacent_correlation, each of the batch
        shape of G (floats for one PSD).
    """
    qv = float(_percent(q))
    if isinstance(n_blocks, bool) or not isinstance(n_blocks, int | np.integer) or n_blocks < 2:
        raise ParameterError(f"n_blocks: expected an integer of at least 2 block values, got {n_blocks!r}")
    n = int(n_blocks)
    f, w, gsp = _spectrum(f_hz, weights, G)
    T, fs, M = _block_samples(block_s, fs_hz)
    R = _autocorrelation(f, w, gsp, fs, 2 * M)            # lags of two blocks
    lam = np.maximum(_toeplitz_eigvalsh(R[..., :M] / M)[..., ::-1], 0.0)
    y_q, mean, std = _order_statistic_law(lam, qv, n)
    rho = _adjacent_correlation(R, M)

    def out(v):
        return float(v) if v.ndim == 0 else v

    return PeriodPercentileLaw(q=qv, n_blocks=n, block_s=T, fs_hz=fs,
                               rule="numpy linear (type 7), as period_percentile",
                               quantile=out(y_q), mean=out(mean), std=out(std),
                               adjacent_correlation=out(rho))
