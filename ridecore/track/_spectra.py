"""Spatial track-irregularity spectra and their temporal form at a speed.

Conventions (used by every function of :mod:`ridecore.track`):

* Spatial frequency Ω in rad/m; spatial PSDs are ONE-SIDED, in m²/(rad/m), so that
  the variance of the irregularity is ``∫_0^∞ S(Ω) dΩ`` (m²).
* Temporal PSDs are ONE-SIDED, in m²/Hz, functions of the frequency f in Hz.
* Every model answers four per-rail questions with the same meaning:

  ``vertical(Ω)``        auto-PSD of one rail's vertical unevenness, S_zLzL = S_zRzR
  ``vertical_cross(Ω)``  real left/right cross-PSD of vertical unevenness, S_zLzR
  ``lateral(Ω)``         auto-PSD of one rail's lateral alignment, S_yLyL = S_yRyR
  ``lateral_cross(Ω)``   real left/right cross-PSD of lateral alignment, S_yLyR

  Left and right are statistically symmetric (S_LL = S_RR) in every model here.

* Models that give a mean profile v = (z_L + z_R)/2 and a cross-level height
  difference d = z_L − z_R (v and d uncorrelated) map to rails by
  z_L = v + d/2, z_R = v − d/2:

      S_zLzL = S_zRzR = S_v + S_d/4,        S_zLzR = S_v − S_d/4.

  A cross-level given as an angle c = (z_L − z_R)/(2b) (b: half contact spacing,
  m) has S_d = (2b)²·S_c. Alignment a = (y_L + y_R)/2 and gauge deviation
  g = y_L − y_R map to rails the same way: S_yLyL = S_a + S_g/4,
  S_yLyR = S_a − S_g/4. These relations guarantee |S_LR| ≤ S_LL (coherence ≤ 1).

Sources are cited per model: Sharma & Sharma, "Ride analysis of track-vehicle-human
body interaction subjected to random excitation" (the paper: Table 6, eq. 5);
Hamid, Rasmussen, Baluja & Yang, "Analytical descriptions of track geometry
variations", FRA report, as reproduced by Garg & Dukkipati, *Dynamics of Railway
Vehicle Systems* (1984) (FRA classes); ORE B176 (ORE C116 / ERRI) (German low and
high interference spectra).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np

from .._validation import (
    ParameterError,
    as_float_array,
    check_choice,
    check_finite,
    check_name,
    check_positive,
)

__all__ = [
    "TrackSpectrum",
    "PaperPowerLaw",
    "FraSpectrum",
    "OreB176Spectrum",
    "fra_class",
    "ore_b176",
    "TRACK_SPECTRA",
    "get_spectrum",
    "as_spectrum",
    "TrackPSD",
    "temporal_psd",
    "BROAD_GAUGE_HALF_CONTACT_SPACING_M",
    "CHANNELS",
]

TWO_PI = 2.0 * math.pi
MM2_TO_M2 = 1.0e-6
CM2_TO_M2 = 1.0e-4

#: the four per-rail spectra every model provides, in this order
CHANNELS = ("vertical", "vertical_cross", "lateral", "lateral_cross")

#: Half the lateral distance between the wheel-rail contact points on Indian broad
#: gauge, m. Derived, not measured: (1676 mm gauge + ~74 mm, i.e. ~37 mm per rail
#: from the gauge face to the tread contact point) / 2 ≈ 0.875 m; the standard-gauge
#: analogue is the 0.75 m used by ORE B176.
BROAD_GAUGE_HALF_CONTACT_SPACING_M = 0.875


def _omega(Omega) -> np.ndarray:
    """Ω as a float array (any shape) of positive finite spatial frequencies, rad/m.

    Zero is refused because the power laws and the 1/Ω² spectra are infinite there.
    """
    a = as_float_array(Omega, "Omega", "rad/m")
    if a.size and not np.all(a > 0.0):
        raise ParameterError(
            f"Omega: expected positive spatial frequencies in rad/m, got minimum {a.min():g} rad/m"
        )
    return a


class TrackSpectrum:
    """Interface of a spatial track spectrum model (see the module docstring).

    Subclasses are frozen dataclasses with the fields ``name`` (registry name),
    ``source`` (the original publication) and ``units`` (a note on the units of
    their parameters), and implement the four per-rail methods, each mapping an
    array Ω (rad/m, any shape, > 0) to a one-sided PSD of the same shape in
    m²/(rad/m).
    """

    name: str
    source: str
    units: str

    def vertical(self, Omega) -> np.ndarray:
        """Auto-PSD of one rail's vertical unevenness S_zLzL(Ω), m²/(rad/m), shape of Ω."""
        raise NotImplementedError

    def vertical_cross(self, Omega) -> np.ndarray:
        """Real left/right cross-PSD S_zLzR(Ω) of vertical unevenness, m²/(rad/m)."""
        raise NotImplementedError

    def lateral(self, Omega) -> np.ndarray:
        """Auto-PSD of one rail's lateral alignment S_yLyL(Ω), m²/(rad/m), shape of Ω."""
        raise NotImplementedError

    def lateral_cross(self, Omega) -> np.ndarray:
        """Real left/right cross-PSD S_yLyR(Ω) of lateral alignment, m²/(rad/m)."""
        raise NotImplementedError

    def coherence(self, Omega, direction: str = "vertical") -> np.ndarray:
        """Magnitude-squared L/R coherence γ²(Ω) = S_LR²/(S_LL·S_RR), shape of Ω.

        ``direction`` is "vertical" or "lateral". A value above 1 means the model is
        not a valid two-rail spectrum at that Ω (see :func:`check_coherence`).
        """
        check_choice(direction, "direction", ("vertical", "lateral"))
        auto = getattr(self, direction)(Omega)
        cross = getattr(self, direction + "_cross")(Omega)
        return cross**2 / auto**2


def _power_law_si(Omega, C: float, n: float) -> np.ndarray:
    """Paper eq. 5, P(Ω_c) = C·Ω_c^n [mm²/(cycle/m), Ω_c in cycle/m], in SI.

    With Ω = 2π·Ω_c rad/m the same variance per band needs
    S(Ω) dΩ = P(Ω_c) dΩ_c·1e-6, hence S(Ω) = P(Ω/2π)·1e-6/(2π) m²/(rad/m).
    """
    return C * (Omega / TWO_PI) ** n * (MM2_TO_M2 / TWO_PI)


@dataclass(frozen=True)
class PaperPowerLaw(TrackSpectrum):
    """Power-law track spectra of the paper, eq. 5 and Table 6.

    Governing equation (paper eq. 5, the time-lag factor "T" of the printed
    exponent ``n·T`` is applied separately as a phase, see
    :func:`input_spectral_matrix`):

        P(Ω_c) = C·Ω_c^n,  P in mm²/(cycle/m), Ω_c in cycle/m (one-sided, assumed),

    converted to SI as S(Ω) = P(Ω/2π)·1e-6/(2π) in m²/(rad/m) for Ω in rad/m.

    Table 6 of the paper (defaults):

    ========================================================  ======  =======
    PSD input                                                 C       n
    ========================================================  ======  =======
    auto-PSD, vertical unevenness (``vertical``)              0.0946  −2.1271
    cross-PSD, vertical, left/right (``vertical_cross``)      0.0246  −2.3726
    auto-PSD, lateral irregularity (``lateral``)              0.0546  −2.2576
    cross-PSD, lateral, left/right (``lateral_cross``)        0.278   −2.2982
    ========================================================  ======  =======

    As printed, the lateral cross-PSD is about 5× the auto-PSD at every Ω
    (coherence ≈ 26 > 1), which no pair of real signals can have; the vertical
    cross-PSD exceeds the auto-PSD only for Ω_c < ~0.0041 cycle/m (wavelengths
    > ~240 m). See :func:`input_spectral_matrix` for the explicit resolutions and
    :meth:`swapped` for the "two lateral rows swapped" reading.

    Parameters (all C in mm²/(cycle/m), n dimensionless) can be set to a fit from
    measured data (:func:`spectrum_from_trc`). Auto C must be > 0; a cross C may be
    of either sign (negative: anti-correlated rails) or zero.
    """

    vertical_C: float = 0.0946
    vertical_n: float = -2.1271
    vertical_cross_C: float = 0.0246
    vertical_cross_n: float = -2.3726
    lateral_C: float = 0.0546
    lateral_n: float = -2.2576
    lateral_cross_C: float = 0.278
    lateral_cross_n: float = -2.2982
    name: str = "paper"
    source: str = (
        "Sharma & Sharma, Ride analysis of track-vehicle-human body interaction "
        "subjected to random excitation, eq. 5 and Table 6 (TRC measurements, RDSO)"
    )
    units: str = (
        "C in mm^2/(cycle/m), n dimensionless, P(Omega_c) = C Omega_c^n, Omega_c in cycle/m"
    )

    def __post_init__(self):
        for ch in CHANNELS:
            C = check_finite(getattr(self, ch + "_C"), f"{ch}_C", "mm^2/(cycle/m)")
            check_finite(getattr(self, ch + "_n"), f"{ch}_n", "1")
            if not ch.endswith("_cross") and C <= 0.0:
                raise ParameterError(
                    f"{ch}_C: expected a positive auto-PSD constant in mm^2/(cycle/m), "
                    f"got {C:g} mm^2/(cycle/m)"
                )

    def vertical(self, Omega) -> np.ndarray:
        """S_zLzL(Ω) = P(Ω/2π)·1e-6/(2π), P = C_v·Ω_c^n_v (Table 6 row 1), m²/(rad/m)."""
        return _power_law_si(_omega(Omega), self.vertical_C, self.vertical_n)

    def vertical_cross(self, Omega) -> np.ndarray:
        """S_zLzR(Ω), Table 6 row 2 converted as :meth:`vertical`, m²/(rad/m)."""
        return _power_law_si(_omega(Omega), self.vertical_cross_C, self.vertical_cross_n)

    def lateral(self, Omega) -> np.ndarray:
        """S_yLyL(Ω), Table 6 row 3 converted as :meth:`vertical`, m²/(rad/m)."""
        return _power_law_si(_omega(Omega), self.lateral_C, self.lateral_n)

    def lateral_cross(self, Omega) -> np.ndarray:
        """S_yLyR(Ω), Table 6 row 4 converted as :meth:`vertical`, m²/(rad/m)."""
        return _power_law_si(_omega(Omega), self.lateral_cross_C, self.lateral_cross_n)

    def table(self) -> dict[str, tuple[float, float]]:
        """``{channel: (C [mm²/(cycle/m)], n)}`` for the four :data:`CHANNELS`."""
        return {ch: (getattr(self, ch + "_C"), getattr(self, ch + "_n")) for ch in CHANNELS}

    def swapped(self, direction: str = "lateral", name: str | None = None) -> PaperPowerLaw:
        """A copy with the auto and cross (C, n) of ``direction`` exchanged.

        ``swapped("lateral")`` reads the paper's two lateral rows of Table 6 the other
        way round (auto C = 0.278, n = −2.2982; cross C = 0.0546, n = −2.2576), which
        gives a coherence (0.0546/0.278)²·Ω_c^0.081 ≈ 0.04 < 1 at all track
        wavelengths: the "paper-swapped-lateral" spectrum. Whether the table rows
        were transposed in print is an assumption; the paper does not say.
        """
        check_choice(direction, "direction", ("vertical", "lateral"))
        a, c = direction, direction + "_cross"
        changes = {
            a + "_C": getattr(self, c + "_C"),
            a + "_n": getattr(self, c + "_n"),
            c + "_C": getattr(self, a + "_C"),
            c + "_n": getattr(self, a + "_n"),
            "name": name if name is not None else f"{self.name}-swapped-{direction}",
            "source": self.source + f"; {direction} auto and cross rows swapped (assumption)",
        }
        return replace(self, **changes)

    def crossover(self, direction: str) -> float:
        """Ω_c* (cycle/m) where |cross| = auto: (C_a/|C_x|)^(1/(n_x − n_a)); nan if none.

        For n_x < n_a the cross-PSD exceeds the auto-PSD (coherence > 1) below Ω_c*,
        for n_x > n_a above it.
        """
        Ca, na = getattr(self, direction + "_C"), getattr(self, direction + "_n")
        Cx, nx = abs(getattr(self, direction + "_cross_C")), getattr(self, direction + "_cross_n")
        if Cx == 0.0 or nx == na:
            return math.nan
        with np.errstate(over="ignore"):
            return float(np.exp(math.log(Ca / Cx) / (nx - na)))

    def describe(self, direction: str) -> str:
        """One-line text naming the (C, n) rows whose cross-PSD exceeds the auto-PSD."""
        a, c = direction, direction + "_cross"
        Ca, na = getattr(self, a + "_C"), getattr(self, a + "_n")
        Cx, nx = getattr(self, c + "_C"), getattr(self, c + "_n")
        star = self.crossover(direction)
        if not math.isfinite(star) or star > 1e3 or star < 1e-6:
            where = "at all track wavelengths" if abs(Cx) > Ca else ""
        else:
            side = "below" if nx < na else "above"
            where = f"{side} Omega = {star:.3g} cycle/m"
        return (
            f"the cross-PSD (C={Cx:g}, n={nx:g}) is larger than the auto-PSD "
            f"(C={Ca:g}, n={na:g}) {where}".rstrip()
        )


def _check_b(b_m: float) -> float:
    return check_positive(b_m, "b_m (half contact spacing)", "m")


@dataclass(frozen=True)
class FraSpectrum(TrackSpectrum):
    """FRA track classes 1–6 (Hamid, Rasmussen, Baluja & Yang, FRA report; as given by
    Garg & Dukkipati 1984), one-sided in Ω (rad/m).

    Governing equations, with A in m²·rad/m and Ω, Ω_c, Ω_s in rad/m:

        S_v(Ω) = k·A_v·Ω_c² / [Ω²·(Ω² + Ω_c²)]                mean vertical profile
        S_a(Ω) = k·A_a·Ω_c² / [Ω²·(Ω² + Ω_c²)]                alignment
        S_d(Ω) = 4·k·A_v·Ω_c² / [(Ω² + Ω_c²)·(Ω² + Ω_s²)]      cross-level height
                                                               difference d = z_L − z_R

    Per rail (module docstring): vertical = S_v + S_d/4, vertical_cross = S_v − S_d/4.
    The source gives no gauge spectrum with these parameters, so the alignment is
    taken as common to both rails (gauge variation neglected): lateral_cross =
    lateral = S_a (coherence exactly 1) — an assumption.

    The formulas, A_v, A_a, Ω_s, Ω_c = 0.8245 rad/m and k = 0.25 (range 0.25–1) are
    [R]: recalled from the usual reproduction, not checked against the FRA report.
    Reading S_v as the mean profile (z_L + z_R)/2, uncorrelated with d, and the
    spectra as one-sided in rad/m, are assumptions. ``b_m`` (half contact spacing,
    m) only converts d to a roll angle (:meth:`cross_level_angle`); the rail height
    spectra do not depend on it.
    """

    track_class: int
    A_v: float
    A_a: float
    Omega_s: float
    Omega_c: float = 0.8245
    k: float = 0.25
    b_m: float = BROAD_GAUGE_HALF_CONTACT_SPACING_M
    name: str = ""
    source: str = (
        "Hamid, Rasmussen, Baluja & Yang, Analytical descriptions of track geometry "
        "variations (FRA report), as given by Garg & Dukkipati, Dynamics of Railway "
        "Vehicle Systems (1984) [R]"
    )
    units: str = "A_v, A_a in m^2 rad/m (table: cm^2 rad/m x 1e-4); Omega_s, Omega_c in rad/m"

    def __post_init__(self):
        check_positive(self.A_v, "A_v", "m^2 rad/m")
        check_positive(self.A_a, "A_a", "m^2 rad/m")
        check_positive(self.Omega_s, "Omega_s", "rad/m")
        check_positive(self.Omega_c, "Omega_c", "rad/m")
        check_positive(self.k, "k", "1")
        _check_b(self.b_m)

    def profile(self, Omega) -> np.ndarray:
        """Mean vertical profile S_v(Ω) = k·A_v·Ω_c²/[Ω²(Ω²+Ω_c²)], m²/(rad/m)."""
        W = _omega(Omega)
        return self.k * self.A_v * self.Omega_c**2 / (W**2 * (W**2 + self.Omega_c**2))

    def cross_level(self, Omega) -> np.ndarray:
        """Cross-level height difference S_d(Ω) = 4kA_vΩ_c²/[(Ω²+Ω_c²)(Ω²+Ω_s²)], m²/(rad/m)."""
        W = _omega(Omega)
        return (
            4.0 * self.k * self.A_v * self.Omega_c**2
            / ((W**2 + self.Omega_c**2) * (W**2 + self.Omega_s**2))
        )

    def cross_level_angle(self, Omega) -> np.ndarray:
        """Roll angle c = d/(2b): S_c = S_d/(2b)², rad²/(rad/m), b = ``b_m``."""
        return self.cross_level(Omega) / (2.0 * self.b_m) ** 2

    def vertical(self, Omega) -> np.ndarray:
        """S_zLzL = S_v + S_d/4 (z_L = v + d/2), m²/(rad/m), shape of Ω."""
        return self.profile(Omega) + 0.25 * self.cross_level(Omega)

    def vertical_cross(self, Omega) -> np.ndarray:
        """S_zLzR = S_v − S_d/4 (z_R = v − d/2, v ⟂ d), m²/(rad/m), shape of Ω."""
        return self.profile(Omega) - 0.25 * self.cross_level(Omega)

    def lateral(self, Omega) -> np.ndarray:
        """S_yLyL = S_a(Ω) = k·A_a·Ω_c²/[Ω²(Ω²+Ω_c²)], m²/(rad/m), shape of Ω."""
        W = _omega(Omega)
        return self.k * self.A_a * self.Omega_c**2 / (W**2 * (W**2 + self.Omega_c**2))

    def lateral_cross(self, Omega) -> np.ndarray:
        """S_yLyR = S_a(Ω): both rails share the alignment (no gauge spectrum), m²/(rad/m)."""
        return self.lateral(Omega)


# FRA class parameters [R]: A_v, A_a in cm²·rad/m, Ω_s in rad/m (Ω_c = 0.8245 rad/m).
_FRA_TABLE = {
    1: (1.2107, 3.3634, 0.6046),
    2: (1.0181, 1.2107, 0.9308),
    3: (0.6816, 0.4128, 0.8520),
    4: (0.5376, 0.3027, 1.1312),
    5: (0.2095, 0.0762, 0.8209),
    6: (0.0339, 0.0339, 0.4380),
}


def fra_class(track_class: int, *, k: float = 0.25,
              b_m: float = BROAD_GAUGE_HALF_CONTACT_SPACING_M) -> FraSpectrum:
    """FRA class ``track_class`` (1 worst … 6 best) spectrum, see :class:`FraSpectrum`.

    Parameters [R] (A in cm²·rad/m, converted here ×1e-4 to m²·rad/m; Ω_s in rad/m;
    Ω_c = 0.8245 rad/m for all classes), Hamid et al. FRA report / Garg & Dukkipati
    (1984):

    =====  ======  ======  ======
    class  A_v     A_a     Ω_s
    =====  ======  ======  ======
    1      1.2107  3.3634  0.6046
    2      1.0181  1.2107  0.9308
    3      0.6816  0.4128  0.8520
    4      0.5376  0.3027  1.1312
    5      0.2095  0.0762  0.8209
    6      0.0339  0.0339  0.4380
    =====  ======  ======  ======

    ``k`` (dimensionless, 0.25–1, default 0.25 [R]) scales every spectrum; ``b_m``
    (m) is the half contact spacing, default 0.875 m (Indian broad gauge, derived).
    """
    if isinstance(track_class, bool) or track_class not in _FRA_TABLE:
        raise ParameterError(
            f"track_class: expected an FRA class 1, 2, 3, 4, 5 or 6, got {track_class!r}"
        )
    A_v, A_a, Omega_s = _FRA_TABLE[track_class]
    return FraSpectrum(
        track_class=track_class,
        A_v=A_v * CM2_TO_M2,
        A_a=A_a * CM2_TO_M2,
        Omega_s=Omega_s,
        k=k,
        b_m=b_m,
        name=f"fra{track_class}",
    )


@dataclass(frozen=True)
class OreB176Spectrum(TrackSpectrum):
    """German low/high interference track spectra, ORE B176 (ORE C116 / ERRI).

    Governing equations, one-sided, Ω, Ω_c, Ω_r, Ω_s in rad/m, A in m·rad:

        S_v(Ω) = A_v·Ω_c² / [(Ω² + Ω_r²)(Ω² + Ω_c²)]                 mean vertical
        S_a(Ω) = A_a·Ω_c² / [(Ω² + Ω_r²)(Ω² + Ω_c²)]                 alignment
        S_c(Ω) = (A_v/b²)·Ω_c²·Ω² / [(Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²)]  cross-level
                 angle c = (z_L − z_R)/(2b), rad²/(rad/m)
        S_g(Ω) = A_g·Ω_c²·Ω² / [(Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²)]       gauge g = y_L − y_R

    Rail height difference: S_d = (2b)²·S_c = 4·A_v·Ω_c²·Ω²/[…], so the rail inputs
    do not depend on b; ``b_m`` (half contact spacing, m, default 0.875 m for Indian
    broad gauge, derived) sets only the roll-angle spectrum :meth:`cross_level_angle`.
    This keeps the cross-level *height* statistics of the standard-gauge
    measurements (b = 0.75 m in ORE B176) when the spectrum is applied to broad
    gauge — an assumption (track tolerances are specified as heights, in mm).

    Per rail (module docstring): vertical = S_v + S_d/4, vertical_cross = S_v − S_d/4,
    lateral = S_a + S_g/4, lateral_cross = S_a − S_g/4 (v ⟂ d, a ⟂ g assumed).

    Parameters (as implemented in public code, VTCM_simulation German.py, output in
    m²/(rad/m)): Ω_c = 0.8246, Ω_r = 0.0206, Ω_s = 0.4380 rad/m; low interference
    A_v = 4.032e-7, A_a = 2.119e-7, A_g = 5.32e-8 m·rad; high interference
    A_v = 1.080e-6, A_a = 6.125e-7, A_g = 1.032e-7 m·rad. The values were checked
    against that code, not against the ORE report itself.
    """

    level: str
    A_v: float
    A_a: float
    A_g: float
    Omega_c: float = 0.8246
    Omega_r: float = 0.0206
    Omega_s: float = 0.4380
    b_m: float = BROAD_GAUGE_HALF_CONTACT_SPACING_M
    name: str = ""
    source: str = "ORE B176 (ORE C116 / ERRI), German low/high interference track spectra"
    units: str = "A_v, A_a, A_g in m rad; Omega_c, Omega_r, Omega_s in rad/m; b_m in m"

    def __post_init__(self):
        for p, unit in (("A_v", "m rad"), ("A_a", "m rad"), ("A_g", "m rad"),
                        ("Omega_c", "rad/m"), ("Omega_r", "rad/m"), ("Omega_s", "rad/m")):
            check_positive(getattr(self, p), p, unit)
        _check_b(self.b_m)

    def _den(self, W: np.ndarray) -> np.ndarray:
        return (W**2 + self.Omega_r**2) * (W**2 + self.Omega_c**2)

    def profile(self, Omega) -> np.ndarray:
        """Mean vertical profile S_v(Ω) = A_vΩ_c²/[(Ω²+Ω_r²)(Ω²+Ω_c²)], m²/(rad/m)."""
        W = _omega(Omega)
        return self.A_v * self.Omega_c**2 / self._den(W)

    def alignment(self, Omega) -> np.ndarray:
        """Mean alignment S_a(Ω) = A_aΩ_c²/[(Ω²+Ω_r²)(Ω²+Ω_c²)], m²/(rad/m)."""
        W = _omega(Omega)
        return self.A_a * self.Omega_c**2 / self._den(W)

    def cross_level_angle(self, Omega) -> np.ndarray:
        """S_c(Ω) = (A_v/b²)Ω_c²Ω²/[(Ω²+Ω_r²)(Ω²+Ω_c²)(Ω²+Ω_s²)], rad²/(rad/m)."""
        W = _omega(Omega)
        return (self.A_v / self.b_m**2) * self.Omega_c**2 * W**2 / (
            self._den(W) * (W**2 + self.Omega_s**2)
        )

    def cross_level(self, Omega) -> np.ndarray:
        """Rail height difference d = z_L − z_R: S_d = (2b)²·S_c, m²/(rad/m)."""
        return (2.0 * self.b_m) ** 2 * self.cross_level_angle(Omega)

    def gauge(self, Omega) -> np.ndarray:
        """S_g(Ω) = A_gΩ_c²Ω²/[(Ω²+Ω_r²)(Ω²+Ω_c²)(Ω²+Ω_s²)], m²/(rad/m), g = y_L − y_R."""
        W = _omega(Omega)
        return self.A_g * self.Omega_c**2 * W**2 / (self._den(W) * (W**2 + self.Omega_s**2))

    def vertical(self, Omega) -> np.ndarray:
        """S_zLzL = S_v + S_d/4, m²/(rad/m), shape of Ω."""
        return self.profile(Omega) + 0.25 * self.cross_level(Omega)

    def vertical_cross(self, Omega) -> np.ndarray:
        """S_zLzR = S_v − S_d/4, m²/(rad/m), shape of Ω."""
        return self.profile(Omega) - 0.25 * self.cross_level(Omega)

    def lateral(self, Omega) -> np.ndarray:
        """S_yLyL = S_a + S_g/4 (y_L = a + g/2), m²/(rad/m), shape of Ω."""
        return self.alignment(Omega) + 0.25 * self.gauge(Omega)

    def lateral_cross(self, Omega) -> np.ndarray:
        """S_yLyR = S_a − S_g/4 (y_R = a − g/2, a ⟂ g), m²/(rad/m), shape of Ω."""
        return self.alignment(Omega) - 0.25 * self.gauge(Omega)


_ORE_TABLE = {  # A_v, A_a, A_g in m·rad, ORE B176 as in VTCM_simulation German.py
    "low": (4.032e-7, 2.119e-7, 5.32e-8),
    "high": (1.080e-6, 6.125e-7, 1.032e-7),
}


def ore_b176(level: str = "low", *,
             b_m: float = BROAD_GAUGE_HALF_CONTACT_SPACING_M) -> OreB176Spectrum:
    """ORE B176 (ORE C116 / ERRI) German spectrum, "low" or "high" interference.

    See :class:`OreB176Spectrum` for the equations; A_v, A_a, A_g (m·rad):
    low 4.032e-7, 2.119e-7, 5.32e-8; high 1.080e-6, 6.125e-7, 1.032e-7;
    Ω_c = 0.8246, Ω_r = 0.0206, Ω_s = 0.4380 rad/m. ``b_m`` in m (default 0.875,
    Indian broad gauge, derived).
    """
    check_choice(level, "level", tuple(_ORE_TABLE))
    A_v, A_a, A_g = _ORE_TABLE[level]
    return OreB176Spectrum(level=level, A_v=A_v, A_a=A_a, A_g=A_g, b_m=b_m, name=f"ore-{level}")


_PAPER = PaperPowerLaw()

#: read-only registry ``{name: TrackSpectrum}`` used by :func:`get_spectrum`
TRACK_SPECTRA: Mapping[str, TrackSpectrum] = MappingProxyType(
    {
        "paper": _PAPER,
        "paper-swapped-lateral": _PAPER.swapped("lateral", name="paper-swapped-lateral"),
        **{f"fra{k}": fra_class(k) for k in range(1, 7)},
        "ore-low": ore_b176("low"),
        "ore-high": ore_b176("high"),
    }
)


def get_spectrum(name: str) -> TrackSpectrum:
    """The registered spectrum ``name`` (see :data:`TRACK_SPECTRA`).

    Names: "paper", "paper-swapped-lateral", "fra1" … "fra6", "ore-low", "ore-high".
    An unknown name raises ParameterError suggesting the closest names.
    """
    return TRACK_SPECTRA[check_name(str(name), TRACK_SPECTRA, what="track spectrum")]


def as_spectrum(spectrum: str | TrackSpectrum) -> TrackSpectrum:
    """``spectrum`` itself if it is a :class:`TrackSpectrum`, else :func:`get_spectrum`."""
    if isinstance(spectrum, TrackSpectrum):
        return spectrum
    if isinstance(spectrum, str):
        return get_spectrum(spectrum)
    raise ParameterError(
        f"spectrum: expected a track spectrum name or TrackSpectrum, got {type(spectrum).__name__}"
    )


@dataclass(frozen=True, eq=False)
class TrackPSD:
    """Temporal per-rail track PSDs at one speed, one-sided, in m²/Hz.

    Arrays ``vertical``, ``vertical_cross``, ``lateral``, ``lateral_cross`` have shape
    (n_freq,) matching ``f_hz`` (Hz); ``speed_m_s`` in m/s. Meaning of the four
    channels: see :class:`TrackSpectrum`.
    """

    f_hz: np.ndarray
    speed_m_s: float
    vertical: np.ndarray
    vertical_cross: np.ndarray
    lateral: np.ndarray
    lateral_cross: np.ndarray
    spectrum: TrackSpectrum


def check_frequencies(f_hz) -> np.ndarray:
    """f_hz as a 1-d float array, positive and strictly increasing (Hz)."""
    f = as_float_array(f_hz, "f_hz", "Hz", ndim=1)
    if f.size == 0:
        raise ParameterError("f_hz: expected at least one frequency in Hz, got an empty array")
    if f[0] <= 0.0:
        raise ParameterError(f"f_hz: expected positive frequencies in Hz, got {f[0]:g} Hz")
    if f.size > 1 and not np.all(np.diff(f) > 0.0):
        k = int(np.argmin(np.diff(f)))
        raise ParameterError(
            f"f_hz: expected strictly increasing frequencies in Hz, got {f[k]:g} Hz "
            f"followed by {f[k + 1]:g} Hz"
        )
    return f


def temporal_psd(spectrum: str | TrackSpectrum, f_hz, speed_m_s: float) -> TrackPSD:
    """Per-rail temporal PSDs G(f), m²/Hz, seen at speed V by a wheel.

    Governing relation (a profile q(x) travelled at constant V gives q(t) = q(Vt),
    so Ω = 2πf/V and, conserving the variance per band, G(f) df = S(Ω) dΩ):

        G(f) = S(Ω = 2πf/V) · 2π/V,       ∫ G(f) df = ∫ S(Ω) dΩ.

    Parameters: ``spectrum`` a :class:`TrackSpectrum` or registry name;
    ``f_hz`` (n_freq,) positive, strictly increasing, Hz; ``speed_m_s`` V > 0, m/s.
    Returns a :class:`TrackPSD` with (n_freq,) arrays in m²/Hz.
    """
    spec = as_spectrum(spectrum)
    f = check_frequencies(f_hz)
    V = check_positive(speed_m_s, "speed_m_s", "m/s")
    Omega = TWO_PI * f / V
    jac = TWO_PI / V  # dΩ/df, (rad/m)/Hz
    return TrackPSD(
        f_hz=f,
        speed_m_s=V,
        vertical=spec.vertical(Omega) * jac,
        vertical_cross=spec.vertical_cross(Omega) * jac,
        lateral=spec.lateral(Omega) * jac,
        lateral_cross=spec.lateral_cross(Omega) * jac,
        spectrum=spec,
    )
