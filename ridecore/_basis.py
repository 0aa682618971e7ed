"""The evaluation basis: how a comfort number is formed.

A comfort number is only comparable with another one formed the same way.  An
:class:`EvaluationBasis` names every choice that forms the seat numbers (a_wz,
a_wy, a_v, the 1/3-octave bands, the comfort label) and the EN 12299 floor
numbers (N_MV): the standard and its clause, the frequency weightings, the
assessment band and how it is limited, the axis factors, the position and the
EN 12299 method.  Every result carries the name of its basis, and a label never
covers two bases.

The shipped bases (:data:`BASES`)::

    name                 band (nominal)  limiting     k_x  k_y  k_z  N_MV
    iso2631-1-comfort    0.5-80 Hz       filters      1    1    1    EN 12299 percentiles  (default)
    iso2631-1-health     0.5-80 Hz       filters      1.4  1.4  1    EN 12299 percentiles
    paper                1-80 Hz         band edges   -    1.4  1    r.m.s. approximation

- ``filters``: the weighting's own band-limiting filters (ISO 2631-1:1997 Annex A,
  second-order Butterworth high-pass at 0.4 Hz and low-pass at 100 Hz, ISO
  8041-1:2017 Table 3) do the limiting, as in a measurement: a_w² = ∫ |W(f)|² G(f) df
  over the whole frequency grid, which reaches a decade below the 0.4 Hz corner
  (:data:`FILTER_GRID_F_LO_HZ`), where |H_h|² < 1e-4.
- ``band edges``: a_w² = ∫ |W|² G df between the outer edges of the 1/3-octave
  bands whose nominal frequency lies in [f_min_hz, f_max_hz] (the paper's 1-80 Hz
  gives 0.891-89.1 Hz).  This is the paper's choice; it cuts the carbody's sway
  (0.56 Hz on the paper coach) out of the integral.

Sources: ISO 2631-1:1997 clause 6.4.1 (comfort range 0.5-80 Hz, 8.2.2), 8.2.3 and
Table 1 (comfort at the seat surface: k_x = k_y = k_z = 1), 7.2.3 (health:
k_x = k_y = 1.4, k_z = 1), Annex C (comfort reactions in public transport);
EN 12299:2009 6.7.2 (N_MV from the 95th percentiles of 5 s r.m.s. values);
Sharma & Sharma eq. (19) and the Numerical results section (1-80 Hz, k_y = 1.4).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from ._validation import ParameterError, check_choice

__all__ = [
    "BAND_LIMITING",
    "NMV_METHODS",
    "NMV_METHOD_OF",
    "FILTER_GRID_F_LO_HZ",
    "EDGE_GRID_F_LO_HZ",
    "DEFAULT_BASIS",
    "EvaluationBasis",
    "BASES",
    "basis_named",
    "basis_for",
]

#: how the assessment band is limited (module docstring)
BAND_LIMITING = ("filters", "band-edges")
#: how EN 12299's N_MV is formed: "percentile" = the standard method (95th
#: percentile of the 5 s r.m.s. values, from their exact law, ridecore.iso2631
#: spectral module); "rms" = 6 x the overall r.m.s. per axis (the approximation
#: the paper's basis keeps: 37-40 % below the standard's method on the paper coach)
NMV_METHODS = ("percentile", "rms")
#: the N_MV method of each band limiting (one owner: a basis's nmv_method follows
#: from it): the standard's filters come with the standard's percentile method; the
#: r.m.s. approximation is kept only for the band-edge (paper's) basis
NMV_METHOD_OF = MappingProxyType({"filters": "percentile", "band-edges": "rms"})
#: lowest grid frequency of a ``filters`` basis, Hz: a decade below the 0.4 Hz
#: corner of the band-limiting high-pass, where its |H|² is 1e-4 (ISO 8041-1 Table 3)
FILTER_GRID_F_LO_HZ = 0.04
#: lowest grid frequency of a ``band-edges`` basis, Hz (the working-space variances
#: need the low-frequency response below the band; unchanged from the paper's basis)
EDGE_GRID_F_LO_HZ = 0.1
#: the basis a design gets when its file names none (the standard's comfort basis)
DEFAULT_BASIS = "iso2631-1-comfort"


@dataclass(frozen=True)
class EvaluationBasis:
    """How a comfort number is formed (module docstring).

    name: the basis's name; a basis changed by a design's own f_min_hz, f_max_hz
    or axis_factors is named after its base with the changes
    (``"iso2631-1-comfort+f_min_hz=1"``), so two different bases never share a name.
    title: a readable label; standard: the standard, edition and clauses.
    f_min_hz, f_max_hz: nominal centres of the first and last 1/3-octave band of
    the assessment band, Hz.  band_limiting: "filters" or "band-edges".
    axis_factors: the name of the k set (ridecore.iso2631.AXIS_FACTORS).
    weighting_z, weighting_y: the seat weightings (ISO 2631-1 Table 1: Wk, Wd).
    position: where the seat numbers apply.  nmv_method: "percentile" or "rms".
    source: why this basis (the clause, or the paper's section).
    """

    name: str
    title: str
    standard: str
    f_min_hz: float
    f_max_hz: float
    band_limiting: str
    axis_factors: str
    source: str
    weighting_z: str = "Wk"
    weighting_y: str = "Wd"
    position: str = "seat surface (seat pan), the EN 12299 numbers at the floor under the seat"

    def __post_init__(self) -> None:
        check_choice(self.band_limiting, "band_limiting", BAND_LIMITING)

    @property
    def nmv_method(self) -> str:
        """"percentile" or "rms" (NMV_METHOD_OF of the band limiting)."""
        return NMV_METHOD_OF[self.band_limiting]

    @property
    def grid_f_lo_hz(self) -> float:
        """Lowest frequency of the metrics grid, Hz (FILTER_ / EDGE_GRID_F_LO_HZ)."""
        return FILTER_GRID_F_LO_HZ if self.band_limiting == "filters" else EDGE_GRID_F_LO_HZ

    def factors(self) -> Mapping[str, float]:
        """{axis: k}, dimensionless."""
        from .iso2631 import AXIS_FACTORS

        return AXIS_FACTORS[self.axis_factors]

    def describe(self) -> str:
        """One line: 'iso2631-1-comfort: ISO 2631-1:1997 comfort, 0.5-80 Hz (band-limiting
        filters), k_x = k_y = k_z = 1, seat surface; N_MV: EN 12299 percentiles'."""
        k = ", ".join(f"k_{a} = {v:g}" for a, v in self.factors().items())
        lim = "band-limiting filters" if self.band_limiting == "filters" else "integrated between band edges"
        nmv = ("EN 12299:2009 standard method (P95 of 5 s r.m.s.)" if self.nmv_method == "percentile"
               else "6 x r.m.s. (an approximation, not the standard's method)")
        return (f"{self.name}: {self.title}, {self.f_min_hz:g}-{self.f_max_hz:g} Hz ({lim}), {k}, "
                f"{self.weighting_z}/{self.weighting_y}; N_MV {nmv}")

    def to_dict(self) -> dict:
        return {
            "name": self.name, "title": self.title, "standard": self.standard,
            "f_min_hz": self.f_min_hz, "f_max_hz": self.f_max_hz, "band_limiting": self.band_limiting,
            "axis_factors": self.axis_factors, "k": dict(self.factors()),
            "weighting_z": self.weighting_z, "weighting_y": self.weighting_y,
            "position": self.position, "nmv_method": self.nmv_method, "source": self.source,
        }


BASES: Mapping[str, EvaluationBasis] = MappingProxyType({
    "iso2631-1-comfort": EvaluationBasis(
        "iso2631-1-comfort", "ISO 2631-1:1997 comfort",
        "ISO 2631-1:1997 8.2 (comfort: 0.5-80 Hz, 8.2.2; k = 1 at the seat surface, 8.2.3), Annex A "
        "(band limiting), Annex C; EN 12299:2009 6.7.2 (N_MV)",
        0.5, 80.0, "filters", "iso-comfort-seat",
        "ISO 2631-1:1997 8.2: the standard's comfort assessment of a seated passenger"),
    "iso2631-1-health": EvaluationBasis(
        "iso2631-1-health", "ISO 2631-1:1997 health",
        "ISO 2631-1:1997 clause 7 (health: k_x = k_y = 1.4, k_z = 1, 7.2.3), Annex A (band limiting); "
        "EN 12299:2009 6.7.2 (N_MV)",
        0.5, 80.0, "filters", "iso-health",
        "ISO 2631-1:1997 clause 7: the health factors (the a_v of the axes; the standard assesses "
        "health on the dominant axis where the axes differ)"),
    "paper": EvaluationBasis(
        "paper", "Sharma & Sharma's basis",
        "Sharma & Sharma eq. (19) (k_y = 1.4: ISO 2631-1's health factor with its comfort scale) and "
        "Numerical results (1-80 Hz)",
        1.0, 80.0, "band-edges", "paper",
        "the paper's own choices, kept to reproduce its numbers (docs/VALIDATION.md)"),
})


def basis_named(name: str) -> EvaluationBasis:
    """The shipped basis ``name`` (ParameterError naming the closest)."""
    return BASES[check_choice(name, "basis", BASES)]


def _g(v: float) -> str:
    return f"{v:g}"


def basis_for(name: str, f_min_hz: float, f_max_hz: float, axis_factors: str) -> EvaluationBasis:
    """The basis ``name`` as a design uses it: where its own f_min_hz, f_max_hz or
    axis_factors differ from the basis's, a variant named after them
    (``paper+f_min_hz=0.5``), so no name covers two bases."""
    base = basis_named(name)
    changed = [(k, v) for k, v, b in (("f_min_hz", f_min_hz, base.f_min_hz), ("f_max_hz", f_max_hz, base.f_max_hz))
               if float(v) != b]
    if axis_factors != base.axis_factors:
        changed.append(("axis_factors", axis_factors))
    if not changed:
        return base
    if not float(f_min_hz) < float(f_max_hz):
        raise ParameterError(f"frequency range: expected f_min_hz < f_max_hz, got [{f_min_hz:g}, {f_max_hz:g}] Hz")
    tag = "+".join(f"{k}={_g(v) if isinstance(v, float) else v}" for k, v in changed)
    return EvaluationBasis(
        f"{base.name}+{tag}", f"{base.title}, changed ({tag.replace('+', ', ')})", base.standard,
        float(f_min_hz), float(f_max_hz), base.band_limiting, axis_factors,
        f"{base.source}; changed by the design's settings: {tag.replace('+', ', ')}")
