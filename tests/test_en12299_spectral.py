"""EN 12299 mean-comfort percentiles from a spectrum (ridecore.iso2631._en12299_spectral):
the block mean-square eigenvalues against the closed form of a first-order low-pass
process, the CDF of Σ λ χ²_1 against closed forms, Imhof's integral and Monte Carlo,
and the block r.m.s. percentiles and the period law against time-domain records
processed by the existing block_rms / period_percentile."""

from __future__ import annotations

import ast
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import integrate, signal, special

from ridecore._validation import ParameterError
from ridecore.iso2631 import _en12299_spectral as sp
from ridecore.iso2631._en12299 import block_rms, period_percentile
from ridecore.iso2631._en12299_spectral import (
    block_mean_square_eigenvalues,
    block_rms_percentiles,
    period_percentile_law,
    quadratic_form_cdf,
    quadratic_form_quantile,
)

FS = 50.0          # Hz, the module's default
M = 250            # samples per 5 s block at FS
PER_PERIOD = 60 * M


def _simpson_ln(f: np.ndarray) -> np.ndarray:
    """Simpson weights in ln f on a log grid with an even number of intervals (the
    rule ridecore's own grids use)."""
    h = math.log(f[1] / f[0])
    c = np.ones(f.size)
    c[1:-1:2] = 4.0
    c[2:-1:2] = 2.0
    return h / 3.0 * c * f


# The caller's grid of the brief (301 points: Simpson needs an even count of intervals)
F_LOG = np.geomspace(0.05, 90.0, 301)
W_LOG = _simpson_ln(F_LOG)


def _lowpass_grid(fc: float):
    """A fine log grid fc·[1e-4, 5e3] for G = G0/(1 + (f/fc)²): 4001 points (step
    ratio 1.0044, so linear interpolation of G is good to ~1e-6 and Simpson to
    ~1e-10); what it leaves out of R(0) is (2/π)(1e-4 + 2e-4) ≈ 2e-4 of σ²."""
    f = fc * np.geomspace(1e-4, 5e3, 4001)
    return f, _simpson_ln(f)


def _ar1_records(fc: float, sigma: float, n_periods: int, rng, chunk: int = 100) -> np.ndarray:
    """Block r.m.s. values (n_periods·60,) of a Gaussian process with
    R(τ) = σ² e^{−2π fc |τ|} sampled at FS: exactly an AR(1) sequence
    a_{i+1} = ρ a_i + σ √(1 − ρ²) ε_i, ρ = e^{−2π fc Δ}, started in its stationary
    law, filtered in chunks of periods to keep memory modest (~12 MB)."""
    rho = math.exp(-2.0 * math.pi * fc / FS)
    b = [sigma * math.sqrt(1.0 - rho * rho)]
    state = np.array([rho * sigma * rng.standard_normal()])
    out = []
    for k0 in range(0, n_periods, chunk):
        k = min(chunk, n_periods - k0)
        a, state = signal.lfilter(b, [1.0, -rho], rng.standard_normal(k * PER_PERIOD), zi=state)
        out.append(block_rms(a, FS))
    return np.concatenate(out)


# ---------------------------------------------------------------------------
# 1. eigenvalues: first-order low-pass, closed forms
# ---------------------------------------------------------------------------


def test_lowpass_mean_and_variance_match_the_exponential_kernel():
    """Σλ = R(0) and Var(m) = 2Σλ² against the sampled block mean square of
    R(lΔ) = σ² r^{|l|/2}, r = e^{−4π fc Δ}:
    Var(m) = (2σ⁴/M²)[M + 2 r (M(1 − r) − (1 − r^M))/(1 − r)²]."""
    fc, G0 = 1.0, 0.02
    f, w = _lowpass_grid(fc)
    G = G0 / (1.0 + (f / fc) ** 2)
    lam = block_mean_square_eigenvalues(f, w, G)
    assert lam.shape == (M,)
    assert np.all(np.diff(lam) <= 0) and lam[-1] >= 0  # sorted descending, clipped at 0
    # mean: the truncated band exactly, G0 fc [atan(f_max/fc) − atan(f_min/fc)];
    # Simpson on this grid is good to ~1e-10, so 1e-8 leaves room for rounding only
    mean_band = G0 * fc * (math.atan(f[-1] / fc) - math.atan(f[0] / fc))
    assert lam.sum() == pytest.approx(mean_band, rel=1e-8)
    # variance: the untruncated closed form; the grid leaves out ~2e-4 of σ² (its
    # R differs by that at τ = 0 only), which moves 2Σλ² by < 5e-4: tolerance 1e-3.
    # A missing 1/M, a wrong lag spacing or the kernel's sign would be off by far more.
    sigma2 = G0 * math.pi * fc / 2.0
    r = math.exp(-4.0 * math.pi * fc / FS)
    var = 2.0 * sigma2**2 / M**2 * (M + 2.0 * r * (M * (1 - r) - (1 - r**M)) / (1 - r) ** 2)
    assert 2.0 * np.sum(lam**2) == pytest.approx(var, rel=1e-3)
    assert lam.sum() == pytest.approx(sigma2, rel=5e-4)


def test_lowpass_cdf_at_the_mean_against_monte_carlo():
    """P(m ≤ E m) from the eigenvalues against 20 000 simulated sampled blocks of the
    same process (AR(1) sequences, exact for the exponential kernel)."""
    fc, sigma = 1.0, 0.3
    f, w = _lowpass_grid(fc)
    G = (2.0 * sigma**2 / (math.pi * fc)) / (1.0 + (f / fc) ** 2)
    lam = block_mean_square_eigenvalues(f, w, G)
    p = float(quadratic_form_cdf(lam.sum(), lam))
    rng = np.random.default_rng(1)
    n = 20_000
    rho = math.exp(-2.0 * math.pi * fc / FS)
    a = sigma * rng.standard_normal(n)          # stationary start of each block
    m = a * a
    for _ in range(M - 1):
        a = rho * a + sigma * math.sqrt(1 - rho * rho) * rng.standard_normal(n)
        m += a * a
    m /= M
    emp = np.mean(m <= sigma**2)
    # binomial standard error √(p(1−p)/n) ≈ 0.0035; 4 SE (the grid's 2e-4 of σ² moves
    # p by < 1e-3). The law of m is skewed: p is ~0.53-0.54, not 0.5
    assert abs(emp - p) < 4.0 * math.sqrt(p * (1 - p) / n)
    assert p > 0.52


def test_tent_kernel_resolves_high_frequency_content_on_a_log_grid():
    """Content in 10-40 Hz, where the log grid's spacing (0.25-1 Hz) exceeds 1/T:
    the P95 on F_LOG agrees with a fine linear grid (0.005 Hz) to 0.1 %, where the
    plain cos(2π f_n τ)·weights kernel is +4.6 % off (measured): the bound fails
    if the kernel treats each node as a spectral line."""

    def bump(f):
        return np.where((f >= 10) & (f <= 40), np.sin(np.pi * (f - 10) / 30) ** 2, 0.0)

    fl = np.linspace(10.0, 40.0, 6001)
    wl = np.full(fl.size, fl[1] - fl[0])
    wl[[0, -1]] *= 0.5
    G_log, G_lin = bump(F_LOG), bump(fl)
    G_log = G_log * (0.09 / (G_log @ W_LOG))
    G_lin = G_lin * (0.09 / (G_lin @ wl))
    p_log = block_rms_percentiles(F_LOG, W_LOG, G_log, 95.0)
    p_lin = block_rms_percentiles(fl, wl, G_lin, 95.0)
    assert p_log.shape == (1,)
    assert p_log[0] == pytest.approx(p_lin[0], rel=1e-3)


def test_eigenvalues_batch_shapes_cache_and_fresh_results():
    f, w = F_LOG, W_LOG
    G = np.stack([1 / (1 + (f / 2) ** 2), 4 / (1 + (f / 2) ** 2), np.zeros_like(f)])
    lam = block_mean_square_eigenvalues(f, w, G[None])      # (1, 3, n_freq)
    assert lam.shape == (1, 3, M)
    assert np.allclose(lam[0, 1], 4 * lam[0, 0], rtol=1e-12, atol=0)  # linear in G
    assert np.all(lam[0, 2] == 0)
    # an odd M (fs = 50.2 Hz: 251 samples) goes through the other half-size split;
    # it must equal one full eigvalsh of the Toeplitz matrix
    lam_odd = block_mean_square_eigenvalues(f, w, G[0], fs_hz=50.2)
    R = sp._autocorrelation(f, w, G[0], 50.2, 251) / 251
    i = np.arange(251)
    full = np.sort(np.linalg.eigvalsh(R[np.abs(i[:, None] - i[None, :])]))[::-1]
    assert lam_odd.shape == (251,)
    assert np.allclose(lam_odd, np.maximum(full, 0), rtol=0, atol=1e-13 * full[0])
    # the cached kernel is read-only; results are fresh arrays a caller may edit
    K = sp._lag_kernel(np.ascontiguousarray(f).tobytes(), FS, M)
    assert not K.flags.writeable
    lam[...] = -1.0
    assert np.all(block_mean_square_eigenvalues(f, w, G)[:2] > 0)


# ---------------------------------------------------------------------------
# 2. the law of Σ λ χ²_1
# ---------------------------------------------------------------------------

# The rule's error is ≲ 2e-11 absolute (measured over 1e-12 ≤ F ≤ 1 − 1e-12); 1e-10
# leaves a margin and would still catch any real error (a wrong side, a missed
# branch, a factor in a node weight is off by ≥ 1e-6)
CDF_TOL = 1e-10


def test_cdf_one_eigenvalue_is_scaled_chi2_1():
    lam = 0.7
    x = lam * np.geomspace(1e-8, 60.0, 200)
    assert np.allclose(quadratic_form_cdf(x, [lam]), special.erf(np.sqrt(x / (2 * lam))), rtol=0, atol=CDF_TOL)


def test_cdf_two_equal_eigenvalues_is_exponential():
    lam = 0.3
    x = lam * np.geomspace(1e-8, 80.0, 200)
    assert np.allclose(quadratic_form_cdf(x, [lam, lam]), -np.expm1(-x / (2 * lam)), rtol=0, atol=CDF_TOL)


@pytest.mark.parametrize("k", [3, 7, 60, 500])
def test_cdf_k_equal_eigenvalues_is_chi2_k(k):
    """χ²_k through the regularised lower gamma P(k/2, x/(2λ)), from the extreme
    lower to the extreme upper tail (the concentrated k = 500 tests the survival
    side of the contour)."""
    lam = 2.0
    u = np.concatenate([np.geomspace(1e-12, 0.5, 30), 1 - np.geomspace(1e-12, 0.5, 30)])
    x = 2 * lam * special.gammaincinv(k / 2, u)
    F = quadratic_form_cdf(x, np.full(k, lam))
    assert np.allclose(F, special.gammainc(k / 2, x / (2 * lam)), rtol=0, atol=CDF_TOL)


def _imhof(x: float, lam: np.ndarray) -> float:
    """Imhof (1961) eq. 3.2 by adaptive quadrature, independently of the contour,
    on [0, U] with |integrand| ≤ 1/(u ρ(u)) < 1e-14 beyond U."""
    def g(u):
        th = 0.5 * np.sum(np.arctan(lam * u)) - 0.5 * x * u
        return math.sin(th) / (u * math.exp(0.25 * np.sum(np.log1p((lam * u) ** 2))))
    U = 1.0
    while 1.0 / (U * math.exp(0.25 * np.sum(np.log1p((lam * U) ** 2)))) > 1e-14:
        U *= 2.0
    v, _ = integrate.quad(g, 0.0, U, limit=2000, epsabs=1e-13, epsrel=1e-12)
    return 0.5 - v / math.pi


@pytest.mark.parametrize("case", ["spread", "dominant"])
def test_cdf_against_imhof_integral(case):
    """A spread λ set, and one dominant λ above 200 tiny ones (the narrow-band
    degenerate case, a concentrated remainder under a χ²_1).  quad's own error
    estimate is ~1e-12 here.  The spread case meets CDF_TOL; the dominant one is the
    contour's hardest case (measured ~1e-9 just above the remainder's total 0.2,
    x ≈ 0.3-0.4), tolerance 3e-9 there, still 1000x below anything that matters
    for a 1e-6 quantile."""
    rng = np.random.default_rng(3)
    if case == "spread":
        lam = rng.exponential(size=12) ** 2
        x, tol = lam.sum() * np.array([0.05, 0.1, 0.3, 1.0, 1.5, 6.0]), CDF_TOL
    else:
        lam = np.r_[3.0, np.full(200, 1e-3)]
        x, tol = np.array([0.15, 0.25, 0.3, 0.33, 0.38, 1.0, 5.0, 20.0]), 3e-9
    F = quadratic_form_cdf(x, lam)
    assert np.allclose(F, [_imhof(v, lam) for v in x], rtol=0, atol=tol)


def test_cdf_against_monte_carlo():
    rng = np.random.default_rng(4)
    lam = rng.uniform(0.1, 2.0, size=8)
    n = 200_000
    q = (rng.standard_normal((n, lam.size)) ** 2) @ lam
    x = np.quantile(q, [0.05, 0.3, 0.5, 0.8, 0.95, 0.99])
    F = quadratic_form_cdf(x, lam)
    emp = np.array([np.mean(q <= v) for v in x])
    # binomial standard error at each point; 4 SE jointly for 6 points
    assert np.all(np.abs(F - emp) < 4 * np.sqrt(F * (1 - F) / n))


def test_quantile_round_trip_accuracy_and_batches():
    rng = np.random.default_rng(5)
    lam = np.stack([rng.exponential(size=250) ** 3,                   # spread
                    np.r_[5.0, np.full(249, 1e-4)],                   # one dominant
                    np.full(250, 0.01),                               # all equal
                    np.zeros(250)])                                   # m ≡ 0
    q = np.array([1e-3, 0.05, 0.5, 0.95, 0.999])
    x = quadratic_form_quantile(q, lam)
    assert x.shape == (4, 5)
    assert np.all(x[3] == 0)
    assert np.all(np.diff(x[:3], axis=-1) > 0)
    # |F(x) − q| at the CDF's own error; the quantile's relative error is then
    # ≲ 2e-11/(x f(x)) ≤ 1e-7 here, checked directly against χ²_250 below
    assert np.allclose(quadratic_form_cdf(x[:3], lam[:3]), q, rtol=0, atol=1e-10)
    chi2 = 0.01 * 2 * special.gammaincinv(125, q)
    assert np.allclose(x[2], chi2, rtol=1e-8, atol=0)
    # broadcasting: one q row against a batch of λ, and scalars
    assert quadratic_form_quantile(0.95, lam[2]) == pytest.approx(chi2[3], rel=1e-8)
    assert float(quadratic_form_cdf(0.0, lam[0])) == 0.0
    assert float(quadratic_form_cdf(0.0, lam[3])) == 1.0 and float(quadratic_form_cdf(-1.0, lam[3])) == 0.0


# ---------------------------------------------------------------------------
# 3. block r.m.s. percentiles and the period law against the time domain
# ---------------------------------------------------------------------------


def test_order_statistic_law_against_iid_monte_carlo():
    """The order-statistic algebra alone: numpy's percentile of 60 iid draws of
    √(Σ λ χ²_1), 20 000 periods.  Standard errors: mean σ/√n (0.7 % of σ), s.d.
    σ/√(2(n−1)) (0.5 %); 3.5 SE each."""
    rng = np.random.default_rng(6)
    lam = np.array([0.5, 0.4, 0.3, 0.2, 0.15, 0.1, 0.05, 0.02])
    n_p = 20_000
    y = np.sqrt((rng.standard_normal((n_p, 60, lam.size)) ** 2) @ lam)
    for q in (95.0, 50.0):
        emp = np.percentile(y, q, axis=-1)
        y_q, mean, std = sp._order_statistic_law(lam, q, 60)
        assert abs(emp.mean() - mean) < 3.5 * std / math.sqrt(n_p)
        assert emp.std(ddof=1) == pytest.approx(std, rel=3.5 / math.sqrt(2 * (n_p - 1)))
        # and the population quantile against the pooled draws (binomial, 4 SE)
        p = np.mean(y <= y_q)
        assert abs(p - q / 100) < 4 * math.sqrt(q / 100 * (1 - q / 100) / y.size)


def test_lowpass_records_block_percentiles_and_period_law():
    """First-order low-pass noise (fc = 1 Hz, τ_c = 0.16 s ≪ 5 s), 400 periods of
    5 min as AR(1) records through block_rms and period_percentile."""
    fc, sigma = 1.0, 0.25
    f, w = _lowpass_grid(fc)
    G = (2.0 * sigma**2 / (math.pi * fc)) / (1.0 + (f / fc) ** 2)
    n_p = 400
    blocks = _ar1_records(fc, sigma, n_p, np.random.default_rng(7))
    pq = block_rms_percentiles(f, w, G, (50.0, 95.0))
    # population quantiles: the fraction of the 24 000 blocks below each; binomial SE
    # (√(q(1−q)/n) = 0.0014 at 95 %), 4 SE; the adjacent-block correlation (0.02)
    # inflates it by < 2 %
    for qq, y in zip((0.5, 0.95), pq):
        assert abs(np.mean(blocks <= y) - qq) < 4 * math.sqrt(qq * (1 - qq) / blocks.size)
    for q in (95.0, 50.0):
        law = period_percentile_law(f, w, G, q)
        assert law.adjacent_correlation < 0.05
        emp = period_percentile(blocks, q)
        assert emp.shape == (n_p,)
        # mean over periods within 3 standard errors σ/√n_p
        assert abs(emp.mean() - law.mean) < 3.0 * law.std / math.sqrt(n_p)
        # spread: relative SE of a sample s.d. is 1/√(2(n_p − 1)) = 3.5 %; 3.5 SE,
        # plus 3 % for the neglected adjacent-block correlation (≤ 0.02 here)
        assert emp.std(ddof=1) == pytest.approx(law.std, rel=3.5 / math.sqrt(2 * (n_p - 1)) + 0.03)


def test_resonant_records_period_law():
    """A band-pass resonance (2 Hz, ζ = 0.2, envelope τ = 0.4 s) on the brief's log
    grid up to 25 Hz, synthesised by FFT with Gaussian amplitudes (an exactly
    Gaussian record whose R is the spectrum's to the 1.7e-5 Hz line spacing), 200
    periods through block_rms and period_percentile."""
    f0, zeta = 2.0, 0.2

    def G_of(f):
        num = (2 * zeta * f0 * f) ** 2
        return np.where((f >= 0.05) & (f <= 25.0), 0.01 * num / ((f0**2 - f**2) ** 2 + num), 0.0)

    f = np.geomspace(0.05, 25.0, 301)
    w = _simpson_ln(f)
    n_p = 200
    N = n_p * PER_PERIOD
    fk = np.fft.rfftfreq(N, 1.0 / FS)
    rng = np.random.default_rng(8)
    amp = np.sqrt(G_of(fk) * (FS / N))       # A_k, B_k ~ N(0, G Δf)
    X = (N / 2) * amp * (rng.standard_normal(fk.size) - 1j * rng.standard_normal(fk.size))
    a = np.fft.irfft(X, n=N)
    del X
    blocks = block_rms(a, FS)
    # the record's variance is its spectrum's integral (checks the synthesis' scale)
    assert np.mean(a * a) == pytest.approx(G_of(f) @ w, rel=0.01)
    law = period_percentile_law(f, w, G_of(f), 95.0)
    assert law.adjacent_correlation < 0.1
    emp = period_percentile(blocks, 95.0)
    # 3 SE for the mean; the s.d.'s relative SE is 1/√(2·199) = 5 %, 3.5 SE, plus
    # 5 % for the neglected adjacent-block correlation (its value here ~0.04)
    assert abs(emp.mean() - law.mean) < 3.0 * law.std / math.sqrt(n_p)
    assert emp.std(ddof=1) == pytest.approx(law.std, rel=3.5 / math.sqrt(2 * (n_p - 1)) + 0.05)
    # the population P95 of one block from the pooled blocks (binomial, 4 SE)
    assert abs(np.mean(blocks <= law.quantile) - 0.95) < 4 * math.sqrt(0.95 * 0.05 / blocks.size)


def test_period_law_grid_is_converged(monkeypatch):
    """The order-statistic integrals on _N_GRID = 121 points against 481: the mean
    to 1e-10 and the s.d. to 2e-5 relative (measured ~2e-6 with the cumulative
    integral's end correction, ~2e-4 without it)."""
    G = 1 / (1 + (F_LOG / 2) ** 2)
    coarse = [period_percentile_law(F_LOG, W_LOG, G, q) for q in (95.0, 50.0, 10.0)]
    monkeypatch.setattr(sp, "_N_GRID", 481)
    fine = [period_percentile_law(F_LOG, W_LOG, G, q) for q in (95.0, 50.0, 10.0)]
    for c, f in zip(coarse, fine):
        assert c.mean == pytest.approx(f.mean, rel=1e-10)
        assert c.std == pytest.approx(f.std, rel=2e-5)


def test_period_law_batch_fields_and_json():
    G = np.stack([1 / (1 + (F_LOG / 2) ** 2), 0.25 / (1 + (F_LOG / 2) ** 2)])
    law = period_percentile_law(F_LOG, W_LOG, G, 95.0)
    assert law.mean.shape == law.std.shape == law.quantile.shape == (2,)
    # the law scales with the amplitude (√G), and a 60-value P95 sits below the
    # population one (the sample percentile's downward bias, ~1 % here)
    assert law.mean[1] == pytest.approx(0.5 * law.mean[0], rel=1e-9)
    assert law.std[1] == pytest.approx(0.5 * law.std[0], rel=1e-7)
    assert np.all(law.mean < law.quantile)
    d = json.loads(json.dumps(law.to_dict()))
    assert d["rule"].startswith("numpy linear") and len(d["mean"]) == 2 and d["n_blocks"] == 60
    one = period_percentile_law(F_LOG, W_LOG, G[0], 50.0)
    assert isinstance(one.mean, float) and isinstance(one.adjacent_correlation, float)
    zero = period_percentile_law(F_LOG, W_LOG, np.zeros_like(F_LOG), 95.0)
    assert zero.mean == 0.0 and zero.std == 0.0 and zero.quantile == 0.0
    with pytest.raises(AttributeError):
        law.mean = 0.0  # frozen
    with pytest.raises(ValueError):
        law.mean[0] = 0.0  # and its arrays read-only


# ---------------------------------------------------------------------------
# 4. validation and imports
# ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG, np.where(F_LOG > 10, np.nan, G)), "G: expected finite"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG, -G), "G: expected a non-negative PSD"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG, G[:-1]), "G: expected a PSD of shape (..., 301)"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG[:-1], G), "weights: expected shape (301,)"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, -W_LOG, G), "weights: expected non-negative"),
        (lambda G: block_mean_square_eigenvalues(F_LOG[::-1], W_LOG, G), "f_hz: expected non-negative, strictly"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG, G, block_s=0.0), "block_s: expected a positive"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG, G, fs_hz=-50.0), "fs_hz: expected a positive"),
        (lambda G: block_mean_square_eigenvalues(F_LOG, W_LOG, G, fs_hz=0.1), "fs_hz: expected at least one sample"),
        (lambda G: block_rms_percentiles(F_LOG, W_LOG, G, (50.0, 100.0)), "q: expected percentiles in (0, 100) %"),
        (lambda G: period_percentile_law(F_LOG, W_LOG, G, 0.0), "q: expected percentiles in (0, 100) %"),
        (lambda G: period_percentile_law(F_LOG, W_LOG, G, 95.0, n_blocks=1), "n_blocks: expected an integer"),
        (lambda G: quadratic_form_cdf(1.0, [1.0, -0.1]), "lam: expected non-negative"),
        (lambda G: quadratic_form_cdf(np.inf, [1.0]), "x: expected finite"),
        (lambda G: quadratic_form_quantile(1.0, [1.0]), "q: expected probabilities in (0, 1)"),
    ],
)
def test_bad_inputs_raise_parameter_error_naming_the_parameter(call, words):
    G = 1 / (1 + (F_LOG / 2) ** 2)
    with pytest.raises(ParameterError) as err:
        call(G)
    assert words in str(err.value)


def test_no_scipy_import_at_module_level():
    """Start-up time: scipy is imported lazily inside the functions that need it."""
    tree = ast.parse(Path(sp.__file__).read_text(encoding="utf-8"))
    top = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
    names = [a.name for n in top if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in top if isinstance(n, ast.ImportFrom)]
    assert not [m for m in names if m.startswith("scipy")]
    assert set(sp.__all__) >= {"block_mean_square_eigenvalues", "quadratic_form_cdf", "quadratic_form_quantile",
                               "block_rms_percentiles", "period_percentile_law", "PeriodPercentileLaw"}
