"""Designs: complete, sourced parameter sets stored as TOML.

A design file holds every physical parameter of the model (``[parameters]``),
each with its SI value, unit and source, plus the evaluation settings
(``[evaluation]``: speed, track spectrum, frequency range, axis factors, ...),
each with a source.  A file is either complete or names a ``base`` design it
inherits from and overrides a few values; there are no hidden defaults.

File layout::

    name = "paper"
    description = "..."
    # base = "paper"          # optional: inherit, then override below

    [evaluation]
    speed_kmh = { value = 100.0, source = "paper, Validation section" }

    [parameters]
    m_3 = { value = 33740.0, unit = "kg", source = "paper Table 2" }
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from ._components import COMPONENTS, check_parameter, parameter_units
from ._validation import (
    ParameterError,
    check_choice,
    check_finite,
    check_name,
    check_positive,
)

__all__ = [
    "Parameter",
    "EvaluationSettings",
    "Design",
    "load_design",
    "design_names",
    "DESIGN_DIR",
]

DESIGN_DIR = Path(__file__).parent / "designs"

#: track-element configurations (docs/MODEL.md): none = rails rigid under the
#: contact springs; paper = one 4-DoF element under the leading wheelset (the
#: paper's 54-DoF count); per-wheelset = one element under each wheelset.
TRACK_ELEMENT_CHOICES = ("none", "paper", "per-wheelset")
CROSS_CHOICES = ("as-given", "coherence-limit", "swap", "uncorrelated")
#: how the bump-stop clearances d_45_z, d_56_z are read: from the static
#: equilibrium, or from the spring's free length (the static deflection uses part)
BUMP_STOP_REFERENCES = ("equilibrium", "free-length")


@dataclass(frozen=True)
class Parameter:
    """One physical parameter: SI value, unit and where the value comes from."""

    name: str
    value: float
    unit: str
    source: str


@dataclass(frozen=True)
class EvaluationSettings:
    """How a design is evaluated (not physics of the vehicle itself).

    speed_kmh: running speed, km/h (edge unit, converted to m/s inside).
    track: name of the track spectrum (``ridecore.track``).
    lateral_cross / vertical_cross: how the left/right cross-spectra are used
    ("as-given", "coherence-limit", "swap", "uncorrelated"); gamma_max is the
    coherence limit (dimensionless) used by "coherence-limit".
    axis_factors: name of the ISO 2631-1 axis-factor set for a_v.
    f_min_hz, f_max_hz: frequency range of the comfort metrics, Hz.
    track_elements: "none", "paper" or "per-wheelset".
    bump_stop_reference: "free-length" (clearance d minus the static deflection)
    or "equilibrium" (clearance d from the static position).
    sources: where each setting comes from.
    """

    speed_kmh: float
    track: str
    lateral_cross: str
    vertical_cross: str
    gamma_max: float
    axis_factors: str
    f_min_hz: float
    f_max_hz: float
    track_elements: str
    bump_stop_reference: str
    sources: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_positive(self.speed_kmh, "speed_kmh", "km/h")
        check_positive(self.f_min_hz, "f_min_hz", "Hz")
        check_positive(self.f_max_hz, "f_max_hz", "Hz")
        if not self.f_min_hz < self.f_max_hz:
            raise ParameterError(
                f"frequency range: expected f_min_hz < f_max_hz, got "
                f"[{self.f_min_hz:g}, {self.f_max_hz:g}] Hz"
            )
        check_choice(self.track_elements, "track_elements", TRACK_ELEMENT_CHOICES)
        check_choice(self.bump_stop_reference, "bump_stop_reference", BUMP_STOP_REFERENCES)
        check_choice(self.lateral_cross, "lateral_cross", CROSS_CHOICES)
        check_choice(self.vertical_cross, "vertical_cross", CROSS_CHOICES)
        check_positive(self.gamma_max, "gamma_max", "1")
        if self.gamma_max > 1.0:
            raise ParameterError(f"gamma_max: expected a coherence limit <= 1, got {self.gamma_max:g}")

    def __reduce__(self):
        # MappingProxyType does not pickle: rebuild from plain dicts (for multiprocessing)
        state = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        state["sources"] = dict(self.sources)
        return (_settings_from_state, (state,))

    def replace(self, **changes) -> EvaluationSettings:
        unknown = [k for k in changes if k not in _SETTING_NAMES]
        if unknown:
            check_name(unknown[0], _SETTING_NAMES, "evaluation setting")
        return dataclasses.replace(self, **changes)


_SETTING_NAMES = tuple(f.name for f in dataclasses.fields(EvaluationSettings) if f.name != "sources")


@dataclass(frozen=True)
class Design:
    """A complete, validated design.  Immutable: overrides return a new Design."""

    name: str
    description: str
    parameters: Mapping[str, Parameter]
    settings: EvaluationSettings
    base: str | None = None
    path: str | None = None

    def __reduce__(self):
        # MappingProxyType does not pickle: rebuild from plain dicts (for multiprocessing)
        return (
            _design_from_state,
            (self.name, self.description, dict(self.parameters), self.settings, self.base, self.path),
        )

    # -- access ---------------------------------------------------------------
    def __getitem__(self, name: str) -> float:
        return self.parameters[check_name(name, self.parameters)].value

    def values(self) -> dict[str, float]:
        """All parameter values in SI units, by name."""
        return {k: p.value for k, p in self.parameters.items()}

    def identity(self) -> dict:
        """What determines this design's results: every value (SI) and every
        evaluation setting (not the sources), JSON-serialisable (for hashes)."""
        s = self.settings
        return {"values": self.values(),
                "settings": {f.name: getattr(s, f.name) for f in dataclasses.fields(s) if f.name != "sources"}}

    def components(self) -> dict[str, object]:
        """The physical components (frozen dataclasses), by class name."""
        vals = self.values()
        return {c.__name__: c.from_parameters(vals) for c in COMPONENTS}

    # -- derivation -----------------------------------------------------------
    def with_overrides(
        self,
        overrides: Mapping[str, float],
        *,
        name: str | None = None,
        source: str = "override",
    ) -> Design:
        """A new design with some parameter values replaced (SI units).

        Unknown names raise ParameterError naming the closest valid names;
        non-positive masses, inertias and stiffnesses raise ParameterError naming
        the parameter, value and unit.
        """
        params = dict(self.parameters)
        for key, value in overrides.items():
            check_name(key, params)
            old = params[key]
            v = check_parameter(key, value)  # the rest of the design is already valid
            params[key] = Parameter(key, v, old.unit, source)
        return _make_design(
            name or f"{self.name}*",
            self.description,
            params,
            self.settings,
            base=self.name,
            path=None,
            validate=False,
        )

    def with_settings(self, **changes) -> Design:
        return dataclasses.replace(self, settings=self.settings.replace(**changes))

    # -- output ---------------------------------------------------------------
    def to_toml(self) -> str:
        """The complete design as TOML text (no base: every value written)."""
        lines = [f"name = {_q(self.name)}", f"description = {_q(self.description)}", ""]
        lines.append("[evaluation]")
        for key in _SETTING_NAMES:
            val = getattr(self.settings, key)
            src = self.settings.sources.get(key, "")
            lines.append(f"{key} = {{ value = {_toml_value(val)}, source = {_q(src)} }}")
        lines += ["", "[parameters]"]
        for p in self.parameters.values():
            lines.append(
                f"{p.name} = {{ value = {_toml_value(p.value)}, unit = {_q(p.unit)}, "
                f"source = {_q(p.source)} }}"
            )
        return "\n".join(lines) + "\n"

    def save(self, path: str | Path, *, overwrite: bool = False) -> Path:
        path = Path(path)
        if path.exists() and not overwrite:
            raise ParameterError(f"design file {path}: expected a new path, got an existing file")
        path.write_text(self.to_toml())
        return path


def _settings_from_state(state: dict) -> EvaluationSettings:
    state = dict(state)
    state["sources"] = MappingProxyType(dict(state["sources"]))
    return EvaluationSettings(**state)


def _design_from_state(name, description, params, settings, base, path) -> Design:
    return Design(name, description, MappingProxyType(dict(params)), settings, base, path)


def _q(s: str) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _toml_value(v) -> str:
    if isinstance(v, str):
        return _q(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else _q(str(v))
    return repr(v)


# ---------------------------------------------------------------------------
# loading
# ---------------------------------------------------------------------------


def design_names() -> list[str]:
    """Names of the designs shipped in ridecore/designs."""
    return shipped_names(DESIGN_DIR)


def shipped_names(folder: Path) -> list[str]:
    """Names (file stems) of the TOML files shipped in ``folder``."""
    return sorted(p.stem for p in folder.glob("*.toml"))


def resolve_toml(ref: str | Path, shipped_dir: Path, what: str, *, kind: str | None = None,
                 relative_to: Path | None = None) -> Path:
    """Path of ``ref``: a TOML path (it must exist; a relative one is also tried
    against ``relative_to``) or the name of a TOML shipped in ``shipped_dir``
    (designs, study presets, problem presets).  what: the word in messages
    ("design", "study", "problem"); kind: the word for an unknown name (default
    ``what``).  An unknown name raises ParameterError naming the closest ones."""
    ref_s = str(ref)
    p = Path(ref_s)
    if p.suffix == ".toml" or p.exists():
        if not p.is_absolute() and relative_to is not None and not p.exists():
            p = relative_to / p
        if not p.exists():
            raise ParameterError(f"{what} file {ref_s!r}: expected an existing file, got none")
        return p
    shipped = shipped_dir / f"{ref_s}.toml"
    if shipped.exists():
        return shipped
    check_name(ref_s, shipped_names(shipped_dir), kind or what)  # raises, naming the closest
    raise ParameterError(f"{what} {ref_s!r}: expected a shipped name or a TOML path")


def _resolve(ref: str | Path, relative_to: Path | None = None) -> Path:
    p = Path(str(ref))
    if p.is_dir() and (p / "optimised.toml").exists():  # an optimisation run folder
        return p / "optimised.toml"
    return resolve_toml(ref, DESIGN_DIR, "design", relative_to=relative_to)


def load_design(ref: str | Path) -> Design:
    """Load a design by shipped name (``"paper"``), TOML path, or optimisation folder."""
    return _load(_resolve(ref), seen=())


def _load(path: Path, seen: tuple[Path, ...]) -> Design:
    path = path.resolve()
    if path in seen:
        raise ParameterError(f"design {path}: expected no inheritance cycle, got {' -> '.join(map(str, seen))}")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ParameterError(f"design file {path}: invalid TOML ({err})") from None
    name = data.get("name", path.stem)
    description = data.get("description", "")
    base_ref = data.get("base")
    raw_params = data.get("parameters", {})
    raw_eval = data.get("evaluation", {})
    unknown_top = set(data) - {"name", "description", "base", "parameters", "evaluation"}
    if unknown_top:
        key = sorted(unknown_top)[0]
        check_name(key, ["name", "description", "base", "parameters", "evaluation"], "design key")

    units = parameter_units()
    if base_ref is not None:
        base = _load(_resolve(base_ref, relative_to=path.parent), seen + (path,))
        params = dict(base.parameters)
        settings_vals = {k: getattr(base.settings, k) for k in _SETTING_NAMES}
        sources = dict(base.settings.sources)
    else:
        params, settings_vals, sources = {}, {}, {}

    for key, entry in raw_params.items():
        check_name(key, units)
        value, unit, source = _entry(entry, key, units[key], path)
        params[key] = Parameter(key, value, unit, source)
    for key, entry in raw_eval.items():
        check_name(key, _SETTING_NAMES, "evaluation setting")
        if not isinstance(entry, dict) or "value" not in entry or "source" not in entry:
            raise ParameterError(
                f"{path.name}: evaluation setting {key}: expected {{ value = ..., source = ... }}, "
                f"got {entry!r}"
            )
        settings_vals[key] = entry["value"]
        sources[key] = str(entry["source"])

    missing_p = [k for k in units if k not in params]
    if missing_p:
        raise ParameterError(
            f"design {name!r} ({path.name}): incomplete, expected every parameter or a base design, "
            f"missing {', '.join(missing_p[:6])}{' ...' if len(missing_p) > 6 else ''}"
        )
    missing_s = [k for k in _SETTING_NAMES if k not in settings_vals]
    if missing_s:
        raise ParameterError(
            f"design {name!r} ({path.name}): incomplete [evaluation], missing {', '.join(missing_s)}"
        )
    settings = EvaluationSettings(
        **{k: _setting_type(k, settings_vals[k]) for k in _SETTING_NAMES},
        sources=MappingProxyType(sources),
    )
    # parameters in the canonical (component) order, so files and matrices are stable
    ordered = {k: params[k] for k in units}
    return _make_design(name, description, ordered, settings, base=base_ref, path=str(path))


def _setting_type(key: str, value):
    if key in {"speed_kmh", "gamma_max", "f_min_hz", "f_max_hz"}:
        return check_finite(value, key, "see [evaluation]")
    return str(value)


def _entry(entry, key: str, unit: str, path: Path) -> tuple[float, str, str]:
    if not isinstance(entry, dict) or "value" not in entry or "source" not in entry:
        raise ParameterError(
            f"{path.name}: parameter {key}: expected {{ value = ..., unit = ..., source = ... }}, "
            f"got {entry!r}"
        )
    got_unit = str(entry.get("unit", unit))
    if got_unit != unit:
        raise ParameterError(
            f"{path.name}: parameter {key}: expected SI unit {unit!r}, got {got_unit!r}"
        )
    value = check_finite(entry["value"], key, unit)
    return value, unit, str(entry["source"])


def _make_design(name, description, params, settings, *, base, path, validate=True) -> Design:
    design = Design(
        name=name,
        description=description,
        parameters=MappingProxyType(dict(params)),
        settings=settings,
        base=base,
        path=path,
    )
    if validate:
        design.components()  # validates every value against its kind (positivity, ...)
    return design
