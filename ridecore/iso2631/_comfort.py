"""Vibration total value and the ISO 2631-1 comfort scale (public transport)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np

from .._validation import ParameterError, check_choice, check_nonnegative

__all__ = ["AXIS_FACTORS", "ANNEX_C_RANGES", "vibration_total_value", "comfort_label"]

#: Named multiplying-factor sets k_i per translational axis (dimensionless).
#:
#: - ``"iso-comfort-seat"``: k_x = k_y = k_z = 1, seated comfort at the seat
#:   surface (ISO 2631-1:1997, 8.2.3; weightings Wd, Wd, Wk).
#: - ``"iso-health"``: k_x = k_y = 1.4, k_z = 1 (ISO 2631-1:1997, clause 7, health).
#: - ``"paper"``: k_y = 1.4, k_z = 1, the choice of Sharma & Sharma's eq. (19).
#:   1.4 is the HEALTH factor; combining it with the comfort scale of Annex C
#:   mixes two clauses of the standard (with "iso-comfort-seat" the paper's
#:   a_wz = 1.24, a_wy = 0.6 m/s² give a_v = 1.38 instead of 1.49 m/s²; both
#:   read "uncomfortable").
AXIS_FACTORS: Mapping[str, Mapping[str, float]] = MappingProxyType(
    {
        "iso-comfort-seat": MappingProxyType({"x": 1.0, "y": 1.0, "z": 1.0}),
        "iso-health": MappingProxyType({"x": 1.4, "y": 1.4, "z": 1.0}),
        "paper": MappingProxyType({"y": 1.4, "z": 1.0}),
    }
)

#: ISO 2631-1:1997 Annex C (C.2.3), the likely reactions in public transport as
#: printed: (reaction, lower a_v, upper a_v) in m/s²; the ranges OVERLAP on purpose
#: (reactions vary between people), so a probability of "a class" is not defined:
#: the probability of exceeding each range's lower end is (studies' uncertainty)
ANNEX_C_RANGES = (
    ("not uncomfortable", 0.0, 0.315),
    ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0),
    ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5),
    ("extremely uncomfortable", 2.0, math.inf),
)

# ISO 2631-1:1997 Annex C break points in m/s², read as non-overlapping
# upper bounds (the printed ranges overlap on purpose, see comfort_label).
_COMFORT_SCALE = (
    (0.315, "not uncomfortable"),
    (0.63, "a little uncomfortable"),
    (1.0, "fairly uncomfortable"),
    (1.6, "uncomfortable"),
    (2.5, "very uncomfortable"),
    (math.inf, "extremely uncomfortable"),
)


def vibration_total_value(
    a_w: Mapping[str, float], factors: str | Mapping[str, float] = "iso-comfort-seat"
) -> float:
    """Vibration total value a_v = (Σ_i k_i² a_wi²)^½ in m/s².

    Parameters
    ----------
    a_w : mapping of str to float or array_like
        Frequency-weighted r.m.s. acceleration per axis in m/s², keys among the
        axes of ``factors`` (e.g. ``{"y": 0.6, "z": 1.24}``); missing axes count 0.
        Values may be arrays of one broadcast batch shape (studies).
    factors : str or mapping of str to float
        A key of :data:`AXIS_FACTORS`, or an explicit ``{axis: k}`` mapping.

    Returns
    -------
    float, or ndarray of the batch shape
        a_v in m/s² — ISO 2631-1:1997, 6.5 (vibration total value; k from 8.2.3
        for comfort, clause 7 for health); Sharma & Sharma's eq. (19) is this
        with k_y = 1.4, k_z = 1.
    """
    if isinstance(factors, str):
        k = AXIS_FACTORS[check_choice(factors, "factors", AXIS_FACTORS)]
    elif isinstance(factors, Mapping):
        k = {ax: check_nonnegative(v, f"factors[{ax!r}]", "1") for ax, v in factors.items()}
    else:
        raise ParameterError(
            f"factors: expected a name in AXIS_FACTORS or a mapping axis -> k, "
            f"got {type(factors).__name__}"
        )
    if not isinstance(a_w, Mapping):
        raise ParameterError(
            f"a_w: expected a mapping axis -> weighted r.m.s. in m/s², got {type(a_w).__name__}"
        )
    total = 0.0
    for axis, value in a_w.items():
        kk = k.get(axis)
        if kk is None:
            raise ParameterError(
                f"a_w: expected axes among {', '.join(repr(a) for a in k)}, got {axis!r}"
            )
        if np.ndim(value):
            a = np.asarray(value, dtype=float)
            if not np.all(np.isfinite(a) & (a >= 0)):
                raise ParameterError(
                    f"a_w[{axis!r}]: expected finite non-negative values in m/s², got {a!r}"
                )
        else:
            a = check_nonnegative(value, f"a_w[{axis!r}]", "m/s²")
        total = total + (kk * a) ** 2
    return np.sqrt(total) if np.ndim(total) else math.sqrt(total)


def comfort_label(a_v: float) -> str:
    """Likely reaction to a vibration total value in public transport.

    Parameters
    ----------
    a_v : float
        Vibration total value (or a single-axis a_w) in m/s², ≥ 0.

    Returns
    -------
    str
        ISO 2631-1:1997 Annex C: ``"not uncomfortable"`` (< 0.315),
        ``"a little uncomfortable"`` (< 0.63), ``"fairly uncomfortable"`` (< 1.0),
        ``"uncomfortable"`` (< 1.6), ``"very uncomfortable"`` (< 2.5), else
        ``"extremely uncomfortable"``. Annex C prints OVERLAPPING ranges
        (0.315-0.63, 0.5-1, 0.8-1.6, 1.25-2.5, > 2) because reactions vary; the
        non-overlapping reading used here takes each range's upper end as the
        break point, which is the common reading in practice. Each break point
        belongs to the worse label (a_v = 1.6 is "very uncomfortable"). Sharma &
        Sharma's a_v = 1.49 m/s² gives "uncomfortable", as the paper states.
    """
    a = check_nonnegative(a_v, "a_v", "m/s²")
    return next(label for bound, label in _COMFORT_SCALE if a < bound)
