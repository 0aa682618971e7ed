"""The frequency grid of the metrics and its quadrature weights.

The grid is log-spaced from its lowest frequency (GRID_F_LO_HZ on a basis that
integrates between band edges, ridecore._basis.FILTER_GRID_F_LO_HZ on one whose
band-limiting filters do the limiting) to the lower edge of the first
1/3-octave band (half density), then
log-spaced with an odd count up to the upper edge of the last band, so every
comfort integral is Simpson's rule in ln f over whole intervals (Press et al.,
Numerical Recipes, 4.1).  All integrals of the metrics are linear in the PSD and
become fixed weight vectors on the grid (Quadrature), cached and read-only.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .. import iso2631
from .._basis import BAND_LIMITING, EDGE_GRID_F_LO_HZ, FILTER_GRID_F_LO_HZ
from .._cache import BoundedCache
from .._validation import ParameterError

__all__ = [
    "DEFAULT_N_FREQ",
    "GRID_F_LO_HZ",
    "TRANSMISSIBILITY_RANGE_HZ",
    "QUADRATURE_WEIGHTS_MAX_N",
    "grid_key",
    "frequency_grid",
    "Quadrature",
    "quadrature",
    "band_weights",
    "refined_peaks",
]


#: number of log-spaced frequencies; docs/PERFORMANCE.md shows the error of a_v
#: against a 20 000-point reference as a function of the grid size
DEFAULT_N_FREQ = 300


#: lowest frequency of the grid (Hz) of a basis integrated between band edges: the
#: working-space variances need the low-frequency response; its ride metrics start
#: at the band edge of f_min_hz (one owner: ridecore._basis)
GRID_F_LO_HZ = EDGE_GRID_F_LO_HZ


def grid_key(settings, n_freq: int) -> tuple:
    """(f_min_hz, f_max_hz, n_freq, band_limiting): the key of the grid and of the
    quadrature of a design's evaluation settings (its evaluation basis)."""
    return (settings.f_min_hz, settings.f_max_hz, int(n_freq), settings.evaluation_basis.band_limiting)


#: transmissibility range of the paper (VSTH/VBTH analysis section), Hz
TRANSMISSIBILITY_RANGE_HZ = (1.0, 20.0)


#: share of the grid points given to the comfort band [lower edge, upper edge]; the
#: rest cover GRID_F_LO_HZ up to it at half the density (only the working-space
#: variances need them)
_LOW_DENSITY = 0.5


def _segments(f_min_hz: float, f_max_hz: float, n_freq: int,
              band_limiting: str = "band-edges") -> tuple[float, float, float, int, int]:
    """(f0, f_band_lo, f_hi, n_low, n_high): a low segment of n_low points from f0
    (excluding f_band_lo, an even number of intervals) and a high segment of n_high
    points (odd: an even number of intervals for Simpson's rule) from f_band_lo to f_hi."""
    bands = iso2631.third_octave_bands(f_min_hz, f_max_hz)
    lo_band = float(bands.lower_hz[0])
    f_lo = FILTER_GRID_F_LO_HZ if band_limiting == "filters" else GRID_F_LO_HZ
    f0 = min(f_lo, lo_band)
    hi = max(float(bands.upper_hz[-1]), TRANSMISSIBILITY_RANGE_HZ[1])
    L_low, L_high = math.log(lo_band / f0), math.log(hi / lo_band)
    share = L_high / (L_high + _LOW_DENSITY * L_low)
    n_high = int(round(n_freq * share)) | 1  # odd
    n_low = n_freq - n_high
    if L_low == 0.0:
        n_low = 0
    elif n_low % 2:
        n_low += 1
    return f0, lo_band, hi, n_low, n_high


@functools.lru_cache(maxsize=32)
def frequency_grid(
    f_min_hz: float, f_max_hz: float, n_freq: int = DEFAULT_N_FREQ, band_limiting: str = "band-edges"
) -> np.ndarray:
    """Grid (about n_freq points) in Hz: log-spaced from the lowest grid frequency of
    ``band_limiting`` (GRID_F_LO_HZ, or FILTER_GRID_F_LO_HZ for "filters") to the exact
    lower band edge of f_min_hz at half density, then log-spaced, with an odd count,
    from that edge to the exact upper band edge of f_max_hz (and at least 20 Hz).
    The band edge is a grid node, so the comfort integrals use Simpson's rule in
    ln f over whole intervals (Quadrature).  Read-only: the result is cached."""
    if int(n_freq) < 50:
        raise ParameterError(f"n_freq: expected at least 50 frequencies, got {n_freq}")
    if band_limiting not in BAND_LIMITING:
        raise ParameterError(f"band_limiting: expected one of {', '.join(BAND_LIMITING)}, got {band_limiting!r}")
    f0, lo_band, hi, n_low, n_high = _segments(f_min_hz, f_max_hz, int(n_freq), band_limiting)
    low = np.geomspace(f0, lo_band, n_low + 1)[:-1] if n_low else np.empty(0)
    f = np.concatenate([low, np.geomspace(lo_band, hi, n_high)])
    f.flags.writeable = False
    return f


def _simpson_ln_f(f: np.ndarray) -> np.ndarray:
    """Weights w (n,) with Σ w G ≈ ∫ G df over a log-spaced grid with an even number
    of intervals: Simpson's rule in u = ln f on G(f) f (Press et al., Numerical
    Recipes, 4.1; fourth order in the step, where trapezoids are second order)."""
    h = math.log(f[1] / f[0])
    c = np.ones(f.size)
    c[1:-1:2] = 4.0
    c[2:-1:2] = 2.0
    return h / 3.0 * c * f


#: largest grid for which the band matrix is precomputed (it comes from applying the
#: band integrator to the identity: memory grows as n_freq^2)
QUADRATURE_WEIGHTS_MAX_N = 1500


@dataclass(frozen=True)
class Quadrature:
    """The integrals of the metrics on one grid (all linear in the PSD) as weights.

    Continuous integrals (a_w, r.m.s., variances) use Simpson's rule in ln f on the
    grid's two log segments: ``comfort`` (the weighted a_w integrals) covers the band
    range on a band-edges basis and the whole grid on a filters basis (the
    weighting's band-limiting filters do the limiting there); ``band`` (the
    unweighted r.m.s. in the assessment band) always the band range; the 1/3-octave
    band values use ridecore.iso2631's band integrator (linear interpolation, exact band
    edges), applied once to the identity
    for grids up to QUADRATURE_WEIGHTS_MAX_N points (cached), directly beyond.
    """

    f: np.ndarray
    bands: object
    n_low: int
    band_matrix: np.ndarray | None
    comfort: np.ndarray  # (n_freq,): the a_w integral ∫ G df (band range, or whole grid: filters)
    full: np.ndarray  # (n_freq,): ∫ G df over the whole grid
    wq: Mapping[str, np.ndarray]  # name -> comfort * |W|^2: ∫ |W|^2 G df (comfort range)
    w4: np.ndarray  # (n_freq,): (2 pi f)^4, displacement PSD -> acceleration PSD
    band: np.ndarray  # (n_freq,): ∫ G df over the band range (zero below it)
    w2: Mapping[str, np.ndarray]  # name -> |W(f)|^2 on the grid
    band_limiting: str = "band-edges"

    def plain(self, G) -> float:
        """∫ G df over the band range."""
        return float(self.band @ G)

    def variance(self, G):
        """∫ G df over the whole grid, for G (n_freq, k) -> (k,)."""
        return self.full @ G


@functools.lru_cache(maxsize=32)
def band_weights(name: str, f_key) -> np.ndarray:
    """|W| at the nominal band centres (ISO 2631-1 Table 3 convention), cached."""
    w = iso2631.band_weights(name, iso2631.third_octave_bands(f_key[0], f_key[1]))
    w.flags.writeable = False  # cached: a caller's in-place edit must not reach later results
    return w


@functools.lru_cache(maxsize=32)
def quadrature(f_key) -> Quadrature:
    """The Quadrature of the grid f_key = (f_min_hz, f_max_hz, n_freq[, band_limiting]), cached."""
    f = frequency_grid(*f_key)
    limiting = f_key[3] if len(f_key) > 3 else "band-edges"
    bands = iso2631.third_octave_bands(f_key[0], f_key[1])
    n_low = _segments(*f_key)[3]
    band = np.zeros(f.size)
    band[n_low:] = _simpson_ln_f(f[n_low:])
    full = band.copy()
    if n_low:
        full[: n_low + 1] += _simpson_ln_f(f[: n_low + 1])
    comfort = full.copy() if limiting == "filters" else band
    band_matrix = None
    if f.size <= QUADRATURE_WEIGHTS_MAX_N:
        band_matrix = np.ascontiguousarray(iso2631.band_mean_square(f, np.eye(f.size), bands).T)
    # Wk, Wd: ISO 2631-1 seat axes; Wb_en12299: the floor vertical weighting of EN 12299's N_MV
    w2 = {w: np.abs(iso2631.weighting(w, f)) ** 2 for w in ("Wk", "Wd", "Wb_en12299")}
    wq = {w: comfort * v for w, v in w2.items()}
    w4 = (2 * np.pi * f) ** 4
    for a in (band, comfort, full, w4, band_matrix, *wq.values(), *w2.values()):  # cached: read-only
        if a is not None:
            a.flags.writeable = False
    return Quadrature(f, bands, n_low, band_matrix, comfort, full, wq, w4, band, w2, limiting)


def _within(f: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """Indices of f within [lo, hi], cached for the (read-only, cached) grid arrays."""
    key = (id(f), f.size, lo, hi)
    sel = _WITHIN_CACHE.get(key, f)
    if sel is None:
        sel = np.flatnonzero((f >= lo) & (f <= hi))
        if not f.flags.writeable:  # a cached grid: its values cannot change under the key
            sel.flags.writeable = False  # cached: shared by every later caller
            _WITHIN_CACHE.put(key, sel, f)
    return sel


_WITHIN_CACHE = BoundedCache(32)


def refined_peaks(f: np.ndarray, mag: np.ndarray, lo: float, hi: float) -> tuple[np.ndarray, np.ndarray]:
    """Peaks (f_hz (B,), value (B,)) of mag (B, n_freq) within [lo, hi], each refined
    by a parabola through the three samples around the maximum in ln f (the grid is
    log-spaced there); a maximum at the edge of the range is taken as sampled."""
    sel = _within(f, lo, hi)
    i = sel[np.argmax(mag[:, sel], axis=1)]  # (B,)
    rows = np.arange(mag.shape[0])
    inner = (i > sel[0]) & (i < sel[-1])
    im, ip = np.where(inner, i - 1, i), np.where(inner, i + 1, i)
    y0, y1, y2 = mag[rows, im], mag[rows, i], mag[rows, ip]
    # parabola through (x_k, y_k), k = i-1, i, i+1, on the uniform log grid (step h)
    h = np.log(f[np.minimum(i + 1, f.size - 1)] / f[i])
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (y0 - 2 * y1 + y2) / (2 * h * h)
        b = (y2 - y0) / (2 * h)
        refine = inner & (a < 0)
        dx = np.where(refine, np.clip(-b / (2 * np.where(refine, a, -1.0)), -h, h), 0.0)
    f_pk = np.where(refine, f[i] * np.exp(dx), f[i])
    v_pk = np.where(refine, y1 + b * dx + a * dx * dx, y1)
    return f_pk, v_pk
