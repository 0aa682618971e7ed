"""Physical components of the track-vehicle-human model, one frozen dataclass each.

Field names follow the paper's nomenclature (Sharma & Sharma, "Ride analysis of
track-vehicle-human body interaction subjected to random excitation",
Tables 1-4): ``m_3`` carbody mass, ``k_56_z`` vertical primary stiffness,
``c_ab_z`` head-torso damping, ...  Body numbering (paper Fig. 2):
1 seat back support, 2 seat, 3 carbody, 4 bolster, 5 bogie frame, 6 wheelset.
Human segments (paper Fig. 1): a head & neck, b upper torso, c viscera,
d pelvis, e upper leg.

Sign convention (vehicle frame, right-handed)::

            z (up)
            |
            |   x (forward, direction of travel)
            |  /
            | /
   y <------o          roll theta about x, pitch phi about y, yaw psi about z
 (left)

Every field carries its SI unit and its *kind* in the dataclass field metadata;
the kind decides the check: masses, inertias, stiffnesses and creep coefficients
must be > 0, dampings >= 0, spacings > 0, coordinates may have any sign.
Values per element: where the paper's nomenclature says a Table 3 value is
"1/2 part" or "1/4 part", the value is that of one spring element (see
docs/MODEL.md for how many elements each suspension stage has).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from ._validation import check_finite, check_nonnegative, check_positive

__all__ = [
    "HumanBody",
    "Seat",
    "Carbody",
    "Bolster",
    "BogieFrame",
    "Wheelset",
    "SecondarySuspension",
    "BolsterSuspension",
    "PrimarySuspension",
    "WheelRailContact",
    "TrackElement",
    "COMPONENTS",
    "parameter_units",
    "parameter_kinds",
    "check_parameter",
]

#: kinds whose value must be strictly positive
POSITIVE_KINDS = frozenset(
    {"mass", "inertia", "stiffness", "creep", "length", "ratio", "clearance"}
)
#: kinds whose value must be >= 0
NONNEGATIVE_KINDS = frozenset({"damping", "height"})


def _p(unit: str, kind: str):
    return field(metadata={"unit": unit, "kind": kind})


def check_value(name: str, value: float, unit: str, kind: str) -> float:
    """The check of one parameter value by its kind (see POSITIVE_KINDS)."""
    if kind in POSITIVE_KINDS:
        return check_positive(value, name, unit)
    if kind in NONNEGATIVE_KINDS:
        return check_nonnegative(value, name, unit)
    return check_finite(value, name, unit)


def check_parameter(name: str, value: float) -> float:
    """``value`` as float if it is acceptable for parameter ``name``, else ParameterError."""
    return check_value(name, value, _UNITS[name], _KINDS[name])


class _Component:
    """Mixin: validate every field against its kind after construction."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            check_value(f.name, getattr(self, f.name), f.metadata["unit"], f.metadata["kind"])

    @classmethod
    def from_parameters(cls, values: dict[str, float]):
        return cls(**{f.name: float(values[f.name]) for f in dataclasses.fields(cls)})


@dataclass(frozen=True)
class HumanBody(_Component):
    """Seated human with backrest, 5 lumped segments x (vertical z, longitudinal x).

    Connections (paper Table 1, Fig. 1): vertical a-b, b-c, b-d, c-d, b-backrest,
    d-seat, e-seat; longitudinal b-c, d-e, b-backrest, d-seat, e-seat.  The head
    has no longitudinal connection in Table 1, so ``a.x`` is a free coordinate that
    no input reaches (it is dropped from the response computation).
    """

    m_a: float = _p("kg", "mass")  # head & neck
    m_b: float = _p("kg", "mass")  # upper torso
    m_c: float = _p("kg", "mass")  # viscera
    m_d: float = _p("kg", "mass")  # pelvis
    m_e: float = _p("kg", "mass")  # upper leg
    k_ab_z: float = _p("N/m", "stiffness")
    c_ab_z: float = _p("N*s/m", "damping")
    k_bc_z: float = _p("N/m", "stiffness")
    c_bc_z: float = _p("N*s/m", "damping")
    k_bd_z: float = _p("N/m", "stiffness")
    c_bd_z: float = _p("N*s/m", "damping")
    k_cd_z: float = _p("N/m", "stiffness")
    c_cd_z: float = _p("N*s/m", "damping")
    k_b_z: float = _p("N/m", "stiffness")  # upper torso - backrest
    c_b_z: float = _p("N*s/m", "damping")
    k_d_z: float = _p("N/m", "stiffness")  # pelvis - seat
    c_d_z: float = _p("N*s/m", "damping")
    k_e_z: float = _p("N/m", "stiffness")  # upper leg - seat
    c_e_z: float = _p("N*s/m", "damping")
    k_bc_x: float = _p("N/m", "stiffness")
    c_bc_x: float = _p("N*s/m", "damping")
    k_de_x: float = _p("N/m", "stiffness")
    c_de_x: float = _p("N*s/m", "damping")
    k_b_x: float = _p("N/m", "stiffness")
    c_b_x: float = _p("N*s/m", "damping")
    k_d_x: float = _p("N/m", "stiffness")
    c_d_x: float = _p("N*s/m", "damping")
    k_e_x: float = _p("N/m", "stiffness")
    c_e_x: float = _p("N*s/m", "damping")


@dataclass(frozen=True)
class Seat(_Component):
    """Seat back support (body 1, vertical) and seat (body 2, vertical + lateral).

    Both are attached to the carbody at the point (x_23, y_23, z_23) measured
    from the carbody mass centre.
    """

    m_1: float = _p("kg", "mass")
    m_2: float = _p("kg", "mass")
    k_13_z: float = _p("N/m", "stiffness")
    c_13_z: float = _p("N*s/m", "damping")
    k_23_z: float = _p("N/m", "stiffness")
    c_23_z: float = _p("N*s/m", "damping")
    k_23_y: float = _p("N/m", "stiffness")
    c_23_y: float = _p("N*s/m", "damping")
    x_23: float = _p("m", "coordinate")
    y_23: float = _p("m", "coordinate")
    z_23: float = _p("m", "coordinate")


@dataclass(frozen=True)
class Carbody(_Component):
    """Rigid carbody (body 3): vertical, lateral, roll, pitch, yaw."""

    m_3: float = _p("kg", "mass")
    I_3_x: float = _p("kg*m^2", "inertia")
    I_3_y: float = _p("kg*m^2", "inertia")
    I_3_z: float = _p("kg*m^2", "inertia")


@dataclass(frozen=True)
class Bolster(_Component):
    """Bolster (body 4): vertical, lateral, roll.  Its yaw follows the bogie frame
    (anchor links), its pitch and longitudinal motion are not modelled; so I_4_z
    adds to the bogie yaw inertia and I_4_y enters no DoF."""

    m_4: float = _p("kg", "mass")
    I_4_x: float = _p("kg*m^2", "inertia")
    I_4_y: float = _p("kg*m^2", "inertia")
    I_4_z: float = _p("kg*m^2", "inertia")


@dataclass(frozen=True)
class BogieFrame(_Component):
    """Bogie frame (body 5): vertical, lateral, roll, pitch, yaw."""

    m_5: float = _p("kg", "mass")
    I_5_x: float = _p("kg*m^2", "inertia")
    I_5_y: float = _p("kg*m^2", "inertia")
    I_5_z: float = _p("kg*m^2", "inertia")


@dataclass(frozen=True)
class Wheelset(_Component):
    """Wheelset (body 6): vertical, lateral, roll, yaw.  Spin (pitch) is not a DoF,
    so I_6_y enters no equation (the gyroscopic coupling is neglected)."""

    m_6: float = _p("kg", "mass")
    I_6_x: float = _p("kg*m^2", "inertia")
    I_6_y: float = _p("kg*m^2", "inertia")
    I_6_z: float = _p("kg*m^2", "inertia")
    r_0: float = _p("m", "length")  # nominal rolling radius
    lambda_e: float = _p("1", "ratio")  # equivalent conicity
    b_0: float = _p("m", "length")  # half distance between contact points


@dataclass(frozen=True)
class SecondarySuspension(_Component):
    """Carbody-bolster connection (side bearers and centre pivot), suffix 34.

    Two elements per bolster at y = +/- b_34, at the bolster's mass-centre height.
    ``x_34`` is the half distance between bogie centres, ``z_34`` the height of the
    carbody mass centre above the bolster mass centre.
    """

    k_34_z: float = _p("N/m", "stiffness")
    c_34_z: float = _p("N*s/m", "damping")
    k_34_y: float = _p("N/m", "stiffness")
    c_34_y: float = _p("N*s/m", "damping")
    k_34_x: float = _p("N/m", "stiffness")
    c_34_x: float = _p("N*s/m", "damping")
    b_34: float = _p("m", "length")
    x_34: float = _p("m", "length")
    z_34: float = _p("m", "height")


@dataclass(frozen=True)
class BolsterSuspension(_Component):
    """Bolster-bogie frame connection (bolster coil springs, hangers), suffix 45.

    Four elements per bogie (paper: k_45 is "1/4 part"), two per side at
    y = +/- b_45, at the bogie frame's mass-centre height.  ``Z_45`` is the height
    of the bolster mass centre above the bogie frame's (blank in paper Table 2).
    ``d_45_z`` is the bump-stop clearance and ``k_45_z_stop`` the stiffness beyond
    it (paper Table 3 piecewise characteristic).
    """

    k_45_z: float = _p("N/m", "stiffness")
    c_45_z: float = _p("N*s/m", "damping")
    k_45_y: float = _p("N/m", "stiffness")
    c_45_y: float = _p("N*s/m", "damping")
    b_45: float = _p("m", "length")
    Z_45: float = _p("m", "height")
    d_45_z: float = _p("m", "clearance")
    k_45_z_stop: float = _p("N/m", "stiffness")


@dataclass(frozen=True)
class PrimarySuspension(_Component):
    """Bogie frame-wheelset connection (axle-box springs and dashpots), suffix 56.

    Four elements per bogie, one per axle box at (+/- x_56, +/- b_56), at axle
    height; ``z_56`` is the height of the bogie frame mass centre above the axle.
    """

    k_56_z: float = _p("N/m", "stiffness")
    c_56_z: float = _p("N*s/m", "damping")
    k_56_y: float = _p("N/m", "stiffness")
    c_56_y: float = _p("N*s/m", "damping")
    k_56_x: float = _p("N/m", "stiffness")
    c_56_x: float = _p("N*s/m", "damping")
    b_56: float = _p("m", "length")
    x_56: float = _p("m", "length")
    z_56: float = _p("m", "height")
    d_56_z: float = _p("m", "clearance")
    k_56_z_stop: float = _p("N/m", "stiffness")


@dataclass(frozen=True)
class WheelRailContact(_Component):
    """Wheel-rail contact per wheel: linearised Hertz normal stiffness and Kalker's
    linear creep coefficients (Kalker 1979), F_x = -f_11 xi_x,
    F_y = -f_22 xi_y - f_23 xi_sp, M_z = f_23 xi_y - f_33 xi_sp."""

    k_H: float = _p("N/m", "stiffness")
    f_11: float = _p("N", "creep")
    f_22: float = _p("N", "creep")
    f_23: float = _p("N*m", "creep")
    f_33: float = _p("N*m^2", "creep")


@dataclass(frozen=True)
class TrackElement(_Component):
    """Two-layer discrete track element under a wheelset (paper Table 4, Fig. 3).

    Rail panel: vertical, lateral and roll ("rotation") of the two rails; sleeper:
    vertical.  Values are per wheel (per rail).  The sleeper has no lateral DoF, so
    the lateral pad and ballast springs act in series (docs/MODEL.md).
    """

    m_r: float = _p("kg", "mass")
    m_s: float = _p("kg", "mass")
    k_p_z: float = _p("N/m", "stiffness")
    c_p_z: float = _p("N*s/m", "damping")
    k_p_y: float = _p("N/m", "stiffness")
    c_p_y: float = _p("N*s/m", "damping")
    k_s_z: float = _p("N/m", "stiffness")
    c_s_z: float = _p("N*s/m", "damping")
    k_s_y: float = _p("N/m", "stiffness")
    c_s_y: float = _p("N*s/m", "damping")
    I_r: float = _p("m^4", "inertia")  # rail second moment of area (not used by the lumped element)
    A_r: float = _p("m^2", "inertia")  # rail cross-section area (not used by the lumped element)


COMPONENTS = (
    HumanBody,
    Seat,
    Carbody,
    Bolster,
    BogieFrame,
    Wheelset,
    SecondarySuspension,
    BolsterSuspension,
    PrimarySuspension,
    WheelRailContact,
    TrackElement,
)


def parameter_units() -> dict[str, str]:
    """Map every parameter name to its SI unit."""
    return {f.name: f.metadata["unit"] for c in COMPONENTS for f in dataclasses.fields(c)}


def parameter_kinds() -> dict[str, str]:
    return {f.name: f.metadata["kind"] for c in COMPONENTS for f in dataclasses.fields(c)}


_UNITS = parameter_units()
_KINDS = parameter_kinds()
