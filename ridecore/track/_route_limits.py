"""The track engineer's limits on a route, and the bounds of the linear model on it.

ONE validator (:func:`check_route`) for every command that reads a route
(``ride run --route``, ``ride simulate --route``, ``route_sections``,
``simulate_route``): a value the physics of the linear model cannot honour is
refused, naming the file's table and key, the value, its unit and the limit.

Curving (circular part of each curve at its line speed V, rail contact spacing
s = 2 b_0 of the design, g = 9.81 m/s²):

* cant h ≤ ``cant_max_m`` and the small-angle limit (cant angle h/s ≤ 0.14 rad);
* cant deficiency D = V² s / (g R) − h ≤ ``cant_deficiency_max_m``; a radius that
  breaks it is refused with the minimum radius for the speed and cant,
  R_min = V² s / (g (h + D_max));
* cant excess E = h − V² s / (g R) ≤ ``cant_excess_max_m``.

Both ramp linearly over a transition (curvature and cant are linear there), so the
circular part bounds them.  Defaults, EN 13803-1 [R] (recalled, not verified
against the printed standard) for conventional passenger vehicles on standard
gauge (1.500 m between the contact points): cant 0.180 m, cant deficiency 0.150 m,
cant excess 0.110 m.  They are heights for the standard-gauge spacing and are
scaled by s / 1.500 to the design's spacing (the same cant angle and the same
cant-deficiency acceleration g D / s); a route file sets its line's own limits in
``[route]`` (``cant_max_m``, ``cant_deficiency_max_m``, ``cant_excess_max_m``, heights
for the design's spacing, used as given).

Events: a dip, joint or switch deeper (or a switch kink larger) than
``event_depth_max_m`` (default 0.05 m, an assumption: ten times a severe dipped
joint, so a depth typed in mm, ``depth_m = 4.0``, is refused) is refused.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._stages import GRAVITY
from .._validation import ParameterError

__all__ = [
    "DEFAULT_LIMITS",
    "LIMIT_KEYS",
    "MAX_CANT_ANGLE",
    "STANDARD_SPACING_M",
    "RouteLimits",
    "check_route",
    "route_limits",
    "wheel_unloading_quasi_static",
]

#: largest cant angle h/s, rad, of the small-angle curving model (timedomain._route)
MAX_CANT_ANGLE = 0.14
#: contact-point spacing EN 13803's heights are given for, m (standard gauge)
STANDARD_SPACING_M = 1.5
#: EN 13803-1 [R] defaults, m, for STANDARD_SPACING_M; event depth: an assumption
DEFAULT_LIMITS = {"cant_max_m": 0.180, "cant_deficiency_max_m": 0.150, "cant_excess_max_m": 0.110,
                  "event_depth_max_m": 0.05}
#: the [route] keys a route file may set (heights for the design's spacing, m)
LIMIT_KEYS = tuple(DEFAULT_LIMITS)
_SOURCE = {"cant_max_m": "EN 13803-1 [R]", "cant_deficiency_max_m": "EN 13803-1 [R]",
           "cant_excess_max_m": "EN 13803-1 [R]", "event_depth_max_m": "an assumption"}


@dataclass(frozen=True)
class RouteLimits:
    """The limits a route is checked against (m), ``spacing_m`` the contact spacing
    (m) and ``source`` {key: where the value comes from}."""

    cant_max_m: float
    cant_deficiency_max_m: float
    cant_excess_max_m: float
    event_depth_max_m: float
    spacing_m: float
    source: dict

    def to_dict(self) -> dict:
        return {"cant_max_m": self.cant_max_m, "cant_deficiency_max_m": self.cant_deficiency_max_m,
                "cant_excess_max_m": self.cant_excess_max_m, "event_depth_max_m": self.event_depth_max_m,
                "spacing_m": self.spacing_m, "source": dict(self.source)}


def route_limits(route, spacing_m: float) -> RouteLimits:
    """The limits of ``route`` for the contact spacing ``spacing_m`` (m): the file's
    own (``route.limits``) or the defaults (module docstring)."""
    own = dict(getattr(route, "limits", ()) or ())
    vals, src = {}, {}
    for k, v in DEFAULT_LIMITS.items():
        if k in own:
            vals[k], src[k] = float(own[k]), "route file"
        elif k == "event_depth_max_m":
            vals[k], src[k] = v, _SOURCE[k]
        else:
            vals[k] = v * spacing_m / STANDARD_SPACING_M
            src[k] = (f"{_SOURCE[k]}, {v:g} m at {STANDARD_SPACING_M:g} m spacing scaled to "
                      f"{spacing_m:g} m")
    return RouteLimits(spacing_m=float(spacing_m), source=src, **vals)


def _why(lim: RouteLimits, key: str) -> str:
    return f"{key} = {getattr(lim, key):.4g} m, {lim.source[key]}"


def check_route(route, design) -> RouteLimits:
    """Refuse (ParameterError) the first section or event of ``route`` beyond the
    limits (module docstring) for ``design``'s contact spacing; return the limits."""
    b0 = float(design.values()["b_0"])
    s = 2.0 * b0
    lim = route_limits(route, s)
    where = f"route {route.name}"
    for sec in route.sections:
        if sec.kind != "curve":
            continue
        at = f"{where}, section {sec.index + 1} ({sec.name})"
        h, R, V = sec.cant_m, sec.radius_m, sec.speed_m_s
        angle_max = MAX_CANT_ANGLE * s
        if h > min(lim.cant_max_m, angle_max):
            why = (_why(lim, "cant_max_m") if lim.cant_max_m <= angle_max else
                   f"cant angle {MAX_CANT_ANGLE} rad over the {s:g} m contact spacing of design "
                   f"{design.name}, the small-angle limit of the curving model")
            raise ParameterError(
                f"{at}: cant_m: expected at most {min(lim.cant_max_m, angle_max):.4g} m ({why}), got {h:g} m"
                + (" (the cant is a height in m, not mm)" if h >= 1.0 else ""))
        balance = V * V * s / (GRAVITY * R)  # the cant that balances V on R, m
        D = balance - h
        if D > lim.cant_deficiency_max_m:
            r_min = V * V * s / (GRAVITY * (h + lim.cant_deficiency_max_m))
            raise ParameterError(
                f"{at}: radius_m: expected at least {r_min:.4g} m at {sec.speed_kmh:g} km/h with cant_m = "
                f"{h:g} m (R_min = V^2 s / (g (h + D_max)), s = {s:g} m; {_why(lim, 'cant_deficiency_max_m')}), "
                f"got {R:g} m (cant deficiency {D:.3g} m, {GRAVITY * D / s:.3g} m/s^2 in the track plane)")
        E = -D
        if E > lim.cant_excess_max_m:
            raise ParameterError(
                f"{at}: cant_m: expected at most {balance + lim.cant_excess_max_m:.4g} m at "
                f"{sec.speed_kmh:g} km/h on radius_m = {R:g} m (balance cant {balance:.3g} m plus "
                f"{_why(lim, 'cant_excess_max_m')}), got {h:g} m (cant excess {E:.3g} m)")
    for e in route.events:
        at = f"{where}, event {e.index + 1} ({e.name})"
        for key, v in (("depth_m", e.depth_m), ("lateral_m", e.lateral_m)):
            if v > lim.event_depth_max_m:
                raise ParameterError(
                    f"{at}: {key}: expected at most {lim.event_depth_max_m:g} m "
                    f"({_why(lim, 'event_depth_max_m')}: beyond it the wheel leaves the linear contact and "
                    f"the suspension its stops), got {v:g} m"
                    + (f" (a length in m: {v:g} mm would be {v / 1000:g} m)" if v >= 1.0 else ""))
    return lim


def wheel_unloading_quasi_static(a_nc_m_s2, roll_coefficient: float, spacing_m: float,
                                 height_m: float) -> float:
    """Quasi-static wheel unloading ΔQ/Q0 of curving (the moment of the cant-deficiency
    acceleration a_nc at the mass-centre height ``height_m`` over the contact spacing,
    the body's outward roll by (1 + s_roll)): 2 h (1 + s_roll) |a_nc| / (g s)."""
    return 2.0 * height_m * (1.0 + roll_coefficient) * abs(float(a_nc_m_s2)) / (GRAVITY * spacing_m)

