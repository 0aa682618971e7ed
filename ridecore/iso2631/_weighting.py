"""Analytic whole-body frequency weightings (ISO 2631-1, ISO 2631-4, ISO 8041-1, EN 12299).

Every weighting is the cascade H(s) = Hh(s)·Hl(s)·Ht(s)·Hs(s), s = j2πf, ωi = 2πfi:

    Hh = s² / (s² + ω1 s/Q1 + ω1²)                       band-limiting high-pass
    Hl = ω2² / (s² + ω2 s/Q2 + ω2²)                      band-limiting low-pass
    Ht = K (1 + s/ω3) / (1 + s/(Q4 ω4) + (s/ω4)²)        acceleration-velocity transition
    Hs = (s² + ω5 s/Q5 + ω5²) / (s² + ω6 s/Q6 + ω6²)     upward step

Sources: ISO 2631-1:1997 Annex A, Table A.1 and ISO 8041-1:2017 Table 3 and
Formulae (1)-(5) (Wk, Wd, Wc, We, Wf, Wj, Wb); ISO 2631-4:2001 Annex A, Table A.1
(Wb); EN 12299:2009 (railway Wb, Q4 = 0.63, Q5 = Q6 = 0.8).

The rational forms above are the standard's forms multiplied through by s² or
ω², so that f = 0 evaluates to 0 (the high-pass zero) instead of 0/0.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .._validation import as_float_array, check_choice

__all__ = ["WEIGHTINGS", "weighting"]

_INF = math.inf
_Q_BUTTER = 1.0 / math.sqrt(2.0)  # Q1 = Q2 = 1/√2: second-order Butterworth band limits


class _Params(NamedTuple):
    """One row of ISO 8041-1:2017 Table 3 (frequencies in Hz); ∞ removes a stage."""

    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float
    q5: float
    f6: float
    q6: float
    k: float


# ISO 8041-1:2017 Table 3 = ISO 2631-1:1997 Table A.1 (Wb: ISO 2631-4:2001 Table A.1).
# The Q of a removed stage is irrelevant; 1.0 is only a placeholder.
_TABLE: dict[str, _Params] = {
    "Wk": _Params(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": _Params(0.4, 100.0, 2.0, 2.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0),
    "Wc": _Params(0.4, 100.0, 8.0, 8.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0),
    "We": _Params(0.4, 100.0, 1.0, 1.0, 0.63, _INF, 1.0, _INF, 1.0, 1.0),
    "Wf": _Params(0.08, 0.63, _INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
    "Wj": _Params(0.4, 100.0, _INF, _INF, 1.0, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wb": _Params(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024),
    # EN 12299 prints K = 0.4 on a step normalised to 1 at low frequency; in the
    # ISO normalisation used here (step -> 1 at high frequency) that is
    # 0.4·(4/2.5)² = 1.024. Q1 = 1/√2 as in public EN 12299 implementations
    # (some round it to 0.71: at most +0.4 %, at the 0.4 and 100 Hz band limits).
    "Wb_en12299": _Params(0.4, 100.0, 16.0, 16.0, 0.63, 2.5, 0.80, 4.0, 0.80, 1.024),
}

#: Names accepted by :func:`weighting`.
WEIGHTINGS: tuple[str, ...] = tuple(_TABLE)


def _biquad(s: np.ndarray, w: float, q: float) -> np.ndarray:
    """s² + ω s/Q + ω², the common second-order factor."""
    return s * s + (w / q) * s + w * w


def weighting(name: str, f_hz) -> np.ndarray:
    """Complex frequency weighting H(j2πf) of a whole-body vibration weighting.

    Parameters
    ----------
    name : str
        One of :data:`WEIGHTINGS`: ``"Wk"`` (z, seat; ISO 2631-1), ``"Wd"``
        (x/y, seat), ``"Wc"`` (x, seat-back), ``"We"`` (rotation), ``"Wf"``
        (motion sickness, 0.1-0.5 Hz), ``"Wj"`` (head, recumbent), ``"Wb"``
        (railway vertical; ISO 2631-4:2001 / ISO 8041-1:2017) and
        ``"Wb_en12299"`` (the EN 12299:2009 railway Wb; its Q values make it
        8 % lower than the ISO Wb near 4.3 Hz and 13 % higher near 17 Hz, the
        latter being Q4 = 0.63 against 0.55 at the 16 Hz transition).
    f_hz : array_like, shape (...)
        Frequencies in Hz, any finite real values; H(-f) = conj(H(f)).

    Returns
    -------
    ndarray of complex, shape (...) = f_hz.shape
        Dimensionless weighting (weighted acceleration per unit acceleration).

    Notes
    -----
    H = Hh·Hl·Ht·Hs with, for s = j2πf and ωi = 2πfi::

        Hh = 1/(1 + ω1/(Q1 s) + (ω1/s)²),   Hl = 1/(1 + s/(Q2 ω2) + (s/ω2)²),
        Ht = K(1 + s/ω3)/(1 + s/(Q4 ω4) + (s/ω4)²),
        Hs = (ω5/ω6)²·(1 + s/(Q5 ω5) + (s/ω5)²)/(1 + s/(Q6 ω6) + (s/ω6)²),

    Q1 = Q2 = 1/√2 — ISO 8041-1:2017 Table 3 and Formulae (1)-(5); ISO 2631-1:1997
    Annex A, Table A.1; ISO 2631-4:2001 Annex A, Table A.1 (Wb); EN 12299:2009 (Wb_en12299).
    A corner frequency of ∞ in the table removes that factor.
    """
    name = check_choice(name, "name (frequency weighting)", WEIGHTINGS)
    f = as_float_array(f_hz, "f_hz", "Hz")
    p = _TABLE[name]
    s = 2j * np.pi * f
    w1, w2 = 2 * np.pi * p.f1, 2 * np.pi * p.f2
    h = (s * s / _biquad(s, w1, _Q_BUTTER)) * (w2 * w2 / _biquad(s, w2, _Q_BUTTER))
    if math.isfinite(p.f3):
        h = h * (1.0 + s / (2 * np.pi * p.f3))
    if math.isfinite(p.f4):
        w4 = 2 * np.pi * p.f4
        h = h * (w4 * w4 / _biquad(s, w4, p.q4))
    if math.isfinite(p.f5):
        h = h * (_biquad(s, 2 * np.pi * p.f5, p.q5) / _biquad(s, 2 * np.pi * p.f6, p.q6))
    return p.k * h
