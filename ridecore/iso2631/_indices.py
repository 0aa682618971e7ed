"""Railway ride indices from spectra: Sperling's Wz and the EN 12299 mean comfort N_MV."""

from __future__ import annotations

import math

import numpy as np

from .._validation import ParameterError, check_choice, check_nonnegative
from ._bands import _check_spectrum, integrate_psd

__all__ = [
    "sperling_wz",
    "sperling_from_mean_square",
    "sperling_weights",
    "sperling_label",
    "mean_comfort_nmv",
    "nmv_label",
]

_AXES = ("z", "y")
# Lateral Sperling weighting is 1.25 × the vertical one (Sperling & Betzhold 1956).
_LATERAL_GAIN = 1.25
# Sperling's sinusoid formula Wz = 0.896·(b³·F(f)/f)^(1/10), b the PEAK amplitude
# in cm/s², is (B(f)·b)^0.3 once F(f)/f is folded into B(f). For a random signal
# the one-sided mean square ∫B²G df stands for (B·b)²/2, hence the factor 2; 1e4
# turns (m/s²)² into (cm/s²)². The "1/6.67" often printed is 0.15 rounded.
_PEAK_SQ_PER_MS = 2.0
_CM2_PER_M2 = 1.0e4
_EXPONENT = 0.15
# Passenger-comfort scale, Sperling & Betzhold (1956): value reached -> perception.
_SPERLING_SCALE = (
    (4.0, "extremely unpleasant; prolonged exposure harmful"),
    (3.5, "extremely irregular, unpleasant"),
    (3.25, "very irregular"),
    (3.0, "strong, irregular, but still tolerable"),
    (2.5, "more pronounced but not unpleasant"),
    (2.0, "clearly noticeable"),
    (1.0, "just noticeable"),
)
# [R] EN 12299:2009 mean comfort scale, upper bounds of each class.
_NMV_SCALE = (
    (1.5, "very comfortable"),
    (2.5, "comfortable"),
    (3.5, "medium"),
    (4.5, "uncomfortable"),
    (math.inf, "very uncomfortable"),
)


def _sperling_weighting(f: np.ndarray, axis: str) -> np.ndarray:
    """Sperling ride-comfort weighting |B(f)|, dimensionless, shape = f_hz.shape.

    B_z(f) = 0.588·{[1.911 f² + (0.25 f²)²] / [(1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²]}^½,
    B_y = 1.25·B_z, f in Hz — Sperling & Betzhold (1956) [R], in the rational form
    given by Garg & Dukkipati, Dynamics of Railway Vehicle Systems (1984) [R].
    (Some codes print 0.2777 for 0.277: < 0.3 % change in B near 2 Hz.)
    """
    f2 = f * f
    num = 1.911 * f2 + (0.25 * f2) ** 2
    den = (1 - 0.277 * f2) ** 2 + (1.563 * f - 0.0368 * f * f2) ** 2
    b = 0.588 * np.sqrt(num / den)
    return _LATERAL_GAIN * b if axis == "y" else b


def sperling_wz(
    f_hz,
    psd,
    axis: str = "z",
    f_lo_hz: float = 0.5,
    f_hi_hz: float = 30.0,
    *,
    outside: str = "raise",
):
    """Sperling ride index Wz from a one-sided acceleration PSD.

    Parameters
    ----------
    f_hz : array_like, shape (n_freq,)
        Strictly increasing, non-negative frequency grid in Hz.
    psd : array_like, shape (..., n_freq)
        One-sided acceleration PSD G_a in (m/s²)²/Hz (SI, not cm/s²).
    axis : {"z", "y"}
        Vertical (B_z) or lateral (B_y = 1.25 B_z) weighting.
    f_lo_hz, f_hi_hz : float
        Integration range in Hz, default 0.5-30 Hz.
    outside : {"raise", "zero"}
        As in :func:`integrate_psd`.

    Returns
    -------
    ndarray, shape (...)
        Wz = [2·10⁴·∫ B²(f) G_a(f) df]^0.15, i.e. the spectral form
        Wz = [∫ B² G df]^(1/6.67) with G the PEAK-amplitude density in (cm/s²)²/Hz
        (Sperling & Betzhold 1956 [R]). It equals the Forstberg form
        Wz = 4.42·a_B^0.3 with a_B = (∫ B² G_a df)^½ in m/s² (Forstberg, Ride
        comfort and motion sickness in tilting trains, KTH, 2000 [R]), because
        2^0.15·10^0.6 = 4.417. Without the factor 2 (one-sided
        mean square read as amplitude²) the result is 2^0.15 = 1.11 times lower.
    """
    f, p = _check_spectrum(f_hz, psd)
    axis = check_choice(axis, "axis", _AXES)
    ms = integrate_psd(f, _sperling_weighting(f, axis) ** 2 * p, f_lo_hz, f_hi_hz, outside=outside)
    return sperling_from_mean_square(ms)


def sperling_from_mean_square(ms):
    """Sperling Wz from the B-weighted mean square.

    Parameters
    ----------
    ms : float or array_like, any shape (batch axes)
        ∫ B² G_a df, (m/s²)², non-negative (e.g. ``sperling_weights(f) @ G_a``).

    Returns
    -------
    float or ndarray, shape of ``ms``
        Wz = (2·10⁴·ms)^0.15 (see :func:`sperling_wz` for the derivation).
    """
    return (_PEAK_SQ_PER_MS * _CM2_PER_M2 * ms) ** _EXPONENT


def sperling_weights(f_hz, axis: str = "z", f_lo_hz: float = 0.5, f_hi_hz: float = 30.0) -> np.ndarray:
    """Quadrature weights of the Sperling mean square on one grid.

    Returns w (n_freq,) with ``w @ G_a`` = ∫ B² G_a df over [f_lo_hz, f_hi_hz] of
    :func:`sperling_wz` for any acceleration PSD G_a ((m/s²)²/Hz, frequency last)
    on ``f_hz``: the integral is linear in G_a, so it is applied once to the
    identity (for studies that evaluate thousands of spectra on one grid).
    """
    f = np.asarray(f_hz, dtype=float)
    axis = check_choice(axis, "axis", _AXES)
    eye = _sperling_weighting(f, axis)[:, None] ** 2 * np.eye(f.size)
    return np.ascontiguousarray(integrate_psd(f, eye, f_lo_hz, f_hi_hz, outside="raise"))


def sperling_label(wz: float) -> str:
    """Passenger-comfort reading of a Sperling index (Sperling & Betzhold 1956 [R]).

    Parameters
    ----------
    wz : float
        Sperling index, ≥ 0 (dimensionless).

    Returns
    -------
    str
        The perception of the highest scale value reached: 1 "just noticeable",
        2 "clearly noticeable", 2.5 "more pronounced but not unpleasant",
        3 "strong, irregular, but still tolerable", 3.25 "very irregular",
        3.5 "extremely irregular, unpleasant", 4 "extremely unpleasant; prolonged
        exposure harmful"; below 1 "not noticeable". E.g. Wz = 2.7 has reached 2.5
        but not 3. (The separate vehicle ride-quality scale, 1 very good ... 5
        dangerous, is a different reading of the same number.)
    """
    w = check_nonnegative(wz, "wz", "1")
    return next((label for bound, label in _SPERLING_SCALE if w >= bound), "not noticeable")


def mean_comfort_nmv(a_wd_x, a_wd_y, a_wb_z):
    """EN 12299 mean comfort index N_MV (standard method, floor measurement).

    Parameters
    ----------
    a_wd_x, a_wd_y : float or array_like, broadcastable
        Wd-weighted r.m.s. floor acceleration, longitudinal and lateral, in m/s².
    a_wb_z : float or array_like
        Wb-weighted r.m.s. floor acceleration, vertical, in m/s².

    Returns
    -------
    float or ndarray, broadcast shape
        N_MV = 6·[(a_XP95^Wd)² + (a_YP95^Wd)² + (a_ZP95^Wb)²]^½, dimensionless
        (EN 12299:2009, mean comfort standard method).

    Notes
    -----
    The standard takes a_P95, the 95th percentile of 60 consecutive 5 s r.m.s.
    values over 5 min: pass those (the time domain's period percentiles, or the
    frequency domain's exact law, ridecore.iso2631.block_rms_percentiles).  Given
    the overall r.m.s. instead (the paper basis's approximation) N_MV is biased LOW:
    37-40 % on the paper coach, whose lateral floor content is narrow-band (the
    sway), where P95/r.m.s. is 1.5 (docs/STANDARDS.md 3.1).
    """
    parts = []
    for name, value in (("a_wd_x", a_wd_x), ("a_wd_y", a_wd_y), ("a_wb_z", a_wb_z)):
        a = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(a)) or np.any(a < 0):
            raise ParameterError(
                f"{name}: expected finite non-negative weighted r.m.s. in m/s², got {value!r}"
            )
        parts.append(a)
    x, y, z = np.broadcast_arrays(*parts)
    return (6.0 * np.sqrt(x * x + y * y + z * z))[()]


def nmv_label(n_mv: float) -> str:
    """EN 12299 comfort class of N_MV.

    Parameters
    ----------
    n_mv : float
        Mean comfort index, ≥ 0 (dimensionless).

    Returns
    -------
    str
        [R] EN 12299:2009 scale: < 1.5 "very comfortable", < 2.5 "comfortable",
        < 3.5 "medium", < 4.5 "uncomfortable", else "very uncomfortable"
        (a break point belongs to the worse class).
    """
    n = check_nonnegative(n_mv, "n_mv", "1")
    return next(label for bound, label in _NMV_SCALE if n < bound)
