"""One-third-octave bands and exact integration of one-sided acceleration PSDs.

Band n has the exact (base-10) mid-band frequency fm = 10^(n/10) Hz and edges
fm·10^(∓1/20) (IEC 61260-1:2014, base-10 system), and is labelled with the
ISO 266:1997 preferred ("nominal") frequency. ISO 2631-1:1997 (clause 6) evaluates
the weighted r.m.s. from band values as a_w = [Σ (W_i a_i)²]^½, with a_i² the mean
square in band i.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._validation import (
    ParameterError,
    as_float_array,
    check_choice,
    check_finite,
    check_positive,
)
from ._weighting import weighting

__all__ = [
    "ThirdOctaveBands",
    "third_octave_bands",
    "band_mean_square",
    "integrate_psd",
    "weighted_mean_square",
    "band_weights",
]

# ISO 266:1997 preferred one-third-octave frequencies (R10 series) × 100, as integers:
# an exact integer times or divided by an exact power of ten is rounded once, to the
# double nearest the decimal (0.63, not 6.3*0.1 = 0.6300000000000001).
_MANTISSAS_X100 = np.array([100, 125, 160, 200, 250, 315, 400, 500, 630, 800], dtype=float)
_MANTISSAS_X100.setflags(write=False)  # module state: nobody may edit it in place
_OUTSIDE = ("raise", "zero")
# Exact outer edges of the nominal 0.5-80 Hz bands (n = -3 ... 19): the
# ISO 2631-1:1997 frequency range for health, comfort and perception.
_F_LO_HZ = 10.0 ** (-7 / 20)
_F_HI_HZ = 10.0 ** (39 / 20)


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class ThirdOctaveBands:
    """A contiguous set of one-third-octave bands; every array has shape (n_band,).

    Attributes
    ----------
    index : ndarray of int
        Band number n (n = 0 is the 1 Hz band).
    nominal_hz : ndarray
        ISO 266:1997 preferred frequency in Hz (0.5, 0.63, 0.8, 1, 1.25, ...),
        the label used by the ISO 2631-1:1997 tables.
    centre_hz : ndarray
        Exact mid-band frequency fm = 10^(n/10) Hz (IEC 61260-1:2014, base 10).
    lower_hz, upper_hz : ndarray
        Exact band edges fm·10^(-1/20) and fm·10^(+1/20) Hz (IEC 61260-1:2014);
        computed as 10^((2n ∓ 1)/20) so that ``upper_hz[i]`` and
        ``lower_hz[i + 1]`` are the same double and the bands tile exactly.
    """

    index: np.ndarray
    nominal_hz: np.ndarray
    centre_hz: np.ndarray
    lower_hz: np.ndarray
    upper_hz: np.ndarray

    def __len__(self) -> int:
        return int(self.index.size)


def third_octave_bands(f_min_hz: float = 0.5, f_max_hz: float = 80.0) -> ThirdOctaveBands:
    """The one-third-octave bands whose NOMINAL frequency lies in [f_min_hz, f_max_hz].

    Parameters
    ----------
    f_min_hz, f_max_hz : float
        Range of nominal band frequencies in Hz, inclusive (0.5-80 Hz gives the
        23 bands of ISO 2631-1:1997; 1-80 Hz gives 20).

    Returns
    -------
    ThirdOctaveBands
        Arrays of shape (n_band,); fm = 10^(n/10), edges fm·10^(∓1/20)
        (IEC 61260-1:2014), nominal labels from ISO 266:1997.
    """
    lo = check_positive(f_min_hz, "f_min_hz", "Hz")
    hi = check_positive(f_max_hz, "f_max_hz", "Hz")
    if lo > hi:
        raise ParameterError(
            f"f_min_hz, f_max_hz: expected f_min_hz <= f_max_hz, got [{lo:g}, {hi:g}] Hz"
        )
    n = np.arange(int(np.floor(10 * np.log10(lo))) - 1, int(np.ceil(10 * np.log10(hi))) + 2)
    e = n // 10 - 2
    m = _MANTISSAS_X100[n % 10]
    nominal = np.where(e >= 0, m * 10.0 ** np.abs(e), m / 10.0 ** np.abs(e))
    # relative slack so that a caller's 0.1*5 or 25/1e0 selects the band it names
    keep = (nominal >= lo * (1 - 1e-9)) & (nominal <= hi * (1 + 1e-9))
    if not keep.any():
        raise ParameterError(
            f"f_min_hz, f_max_hz: expected a range containing a nominal one-third-octave "
            f"frequency, got [{lo:g}, {hi:g}] Hz"
        )
    n, nominal = n[keep], nominal[keep]
    return ThirdOctaveBands(
        index=_readonly(n),
        nominal_hz=_readonly(nominal),
        centre_hz=_readonly(10.0 ** (n / 10)),
        lower_hz=_readonly(10.0 ** ((2 * n - 1) / 20)),
        upper_hz=_readonly(10.0 ** ((2 * n + 1) / 20)),
    )


def _check_bands(bands) -> None:
    if not isinstance(bands, ThirdOctaveBands):
        raise ParameterError(
            "bands: expected a ThirdOctaveBands (see third_octave_bands), "
            f"got {type(bands).__name__}"
        )


def _check_spectrum(f_hz, psd) -> tuple[np.ndarray, np.ndarray]:
    f = as_float_array(f_hz, "f_hz", "Hz", ndim=1)
    if f.size < 2:
        raise ParameterError(f"f_hz: expected at least 2 frequencies in Hz, got {f.size}")
    if f[0] < 0:
        raise ParameterError(
            f"f_hz: expected non-negative frequencies in Hz (one-sided PSD), got {f[0]:g} Hz"
        )
    steps = np.diff(f)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise ParameterError(
            f"f_hz: expected strictly increasing frequencies in Hz, got f_hz[{i}] = {f[i]:g} Hz "
            f"followed by f_hz[{i + 1}] = {f[i + 1]:g} Hz"
        )
    p = as_float_array(psd, "psd", "(m/s²)²/Hz")
    if p.ndim < 1 or p.shape[-1] != f.size:
        raise ParameterError(
            f"psd: expected shape (..., {f.size}) matching f_hz in (m/s²)²/Hz, got {p.shape}"
        )
    if np.any(p < 0):
        raise ParameterError(
            f"psd: expected a non-negative one-sided PSD in (m/s²)²/Hz, got minimum {p.min():g}"
        )
    return f, p


def _edges(f: np.ndarray, x: np.ndarray, outside: str) -> np.ndarray:
    """Integration end points, clipped to the grid ("zero") or refused ("raise")."""
    outside = check_choice(outside, "outside", _OUTSIDE)
    if outside == "zero":
        return np.clip(x, f[0], f[-1])
    if x.min() < f[0] or x.max() > f[-1]:
        raise ParameterError(
            f"f_hz: expected a grid covering the integration range "
            f"[{x.min():.6g}, {x.max():.6g}] Hz, got [{f[0]:.6g}, {f[-1]:.6g}] Hz "
            f"(extend the grid, or pass outside='zero' to take the PSD as 0 beyond it)"
        )
    return x


def _primitive(f: np.ndarray, p: np.ndarray, x: np.ndarray) -> np.ndarray:
    """∫ from f[0] to x of the piecewise-linear interpolant of p; shape (..., x.size).

    Exact for a PSD linear between grid points: cumulative trapezoid up to the
    grid point below x plus the closed-form integral of the linear piece, so a
    band edge between grid points costs no extra error.
    """
    df = np.diff(f)
    cum = np.concatenate(
        [np.zeros(p.shape[:-1] + (1,)), np.cumsum(0.5 * (p[..., 1:] + p[..., :-1]) * df, -1)],
        axis=-1,
    )
    j = np.clip(np.searchsorted(f, x, side="right") - 1, 0, f.size - 2)
    t = x - f[j]
    slope = (p[..., j + 1] - p[..., j]) / df[j]
    return cum[..., j] + p[..., j] * t + 0.5 * slope * t * t


def integrate_psd(f_hz, psd, f_lo_hz: float, f_hi_hz: float, *, outside: str = "raise"):
    """Mean square ∫_{f_lo}^{f_hi} G(f) df of a one-sided PSD, linear in f between samples.

    Parameters
    ----------
    f_hz : array_like, shape (n_freq,)
        Strictly increasing, non-negative frequency grid in Hz (need not be uniform).
    psd : array_like, shape (..., n_freq)
        One-sided PSD G(f) ≥ 0 in (m/s²)²/Hz, frequency on the last axis.
    f_lo_hz, f_hi_hz : float
        Integration limits in Hz, f_lo_hz < f_hi_hz.
    outside : {"raise", "zero"}
        Limits outside the grid raise ParameterError, or take G = 0 there.

    Returns
    -------
    ndarray, shape (...)
        Mean square in (m/s²)²: a² = ∫ G(f) df (one-sided PSD; Bendat & Piersol,
        Random Data, ch. 5), with G linearly interpolated between samples.
    """
    f, p = _check_spectrum(f_hz, psd)
    lo = check_finite(f_lo_hz, "f_lo_hz", "Hz")
    hi = check_finite(f_hi_hz, "f_hi_hz", "Hz")
    if not lo < hi:
        raise ParameterError(
            f"f_lo_hz, f_hi_hz: expected f_lo_hz < f_hi_hz, got [{lo:g}, {hi:g}] Hz"
        )
    x = _edges(f, np.array([lo, hi]), outside)
    prim = _primitive(f, p, x)
    return (prim[..., 1] - prim[..., 0])[()]


def band_mean_square(f_hz, psd, bands: ThirdOctaveBands, *, outside: str = "raise") -> np.ndarray:
    """Mean square in each one-third-octave band, integrated over its exact edges.

    Parameters
    ----------
    f_hz : array_like, shape (n_freq,)
        Strictly increasing, non-negative frequency grid in Hz.
    psd : array_like, shape (..., n_freq)
        One-sided acceleration PSD in (m/s²)²/Hz.
    bands : ThirdOctaveBands
        Bands from :func:`third_octave_bands`.
    outside : {"raise", "zero"}
        Band edges outside the grid raise ParameterError, or take G = 0 there.

    Returns
    -------
    ndarray, shape (..., n_band)
        a_i² = ∫_{fm·10^(-1/20)}^{fm·10^(1/20)} G(f) df in (m/s²)² (the band values
        of ISO 2631-1:1997 clause 6; Sharma & Sharma's eq. (16) uses the rounded
        edges 0.89·fm and 1.12·fm).
        The PSD is interpolated linearly to each edge, so adjacent bands share the
        edge value and Σ_i a_i² equals :func:`integrate_psd` over
        [lower_hz[0], upper_hz[-1]] to rounding (absolute error ~ 1e-16 × total).
    """
    f, p = _check_spectrum(f_hz, psd)
    _check_bands(bands)
    edges = np.append(bands.lower_hz, bands.upper_hz[-1])  # contiguous: upper[i] == lower[i+1]
    prim = _primitive(f, p, _edges(f, edges, outside))
    return np.diff(prim, axis=-1)


def weighted_mean_square(
    f_hz,
    psd,
    name: str,
    f_lo_hz: float = _F_LO_HZ,
    f_hi_hz: float = _F_HI_HZ,
    *,
    outside: str = "raise",
):
    """Continuous frequency-weighted mean square a_w² = ∫ |W(f)|² G(f) df.

    Parameters
    ----------
    f_hz : array_like, shape (n_freq,)
        Strictly increasing, non-negative frequency grid in Hz.
    psd : array_like, shape (..., n_freq)
        One-sided acceleration PSD in (m/s²)²/Hz.
    name : str
        Weighting name, see :data:`WEIGHTINGS`.
    f_lo_hz, f_hi_hz : float
        Limits in Hz; default the exact outer edges 10^-0.35 = 0.4467 Hz and
        10^1.95 = 89.13 Hz of the nominal 0.5-80 Hz bands (ISO 2631-1:1997 range).
    outside : {"raise", "zero"}
        As in :func:`integrate_psd`.

    Returns
    -------
    ndarray, shape (...)
        a_w² in (m/s²)²: the spectral form of the ISO 2631-1:1997 weighted r.m.s.,
        a_w² = ∫ |W(f)|² G_a(f) df, with the analytic W of :func:`weighting`
        (ISO 8041-1:2017 Table 3). The product |W|²·G is sampled on f_hz and
        interpolated linearly, so the grid must resolve W and G.
    """
    f, p = _check_spectrum(f_hz, psd)
    w2 = np.abs(weighting(name, f)) ** 2
    return integrate_psd(f, w2 * p, f_lo_hz, f_hi_hz, outside=outside)


def band_weights(name: str, bands: ThirdOctaveBands, convention: str = "nominal") -> np.ndarray:
    """Weighting factors |W| for one-third-octave band values, shape (n_band,).

    Parameters
    ----------
    name : str
        Weighting name, see :data:`WEIGHTINGS`.
    bands : ThirdOctaveBands
        Bands from :func:`third_octave_bands`.
    convention : {"nominal", "exact"}
        ``"nominal"`` (default): |W| at the ISO 266 nominal frequencies, which
        reproduces ISO 2631-1:1997 Tables 3 and 4 (3 significant figures) and is
        the convention of Sharma & Sharma's eqs. (17)-(18). ``"exact"``: |W| at the
        exact centres 10^(n/10), which reproduces ISO 8041-1:2017 Annex B
        (4 significant figures). Per band they differ by up to 1.9 % near
        0.125-0.16 Hz and by at most 1.1 % (at 80 Hz) within 0.5-80 Hz; in a_w
        for broadband spectra by well under 1 %.

    Returns
    -------
    ndarray, shape (n_band,)
        Dimensionless W_i, for a_w = [Σ (W_i a_i)²]^½ (ISO 2631-1:1997, clause 6).
    """
    _check_bands(bands)
    convention = check_choice(convention, "convention", ("nominal", "exact"))
    f = bands.nominal_hz if convention == "nominal" else bands.centre_hz
    return np.abs(weighting(name, f))
