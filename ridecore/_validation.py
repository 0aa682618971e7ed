"""One place for input checks and the errors they raise.

Every message follows the python-control convention "expected X, got Y" and
names the parameter, its value and its unit, so that a CLI user sees a single
actionable line (the CLI prints ``str(err)`` and exits non-zero).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable

import numpy as np

__all__ = [
    "RideCoreError",
    "ParameterError",
    "UnstableSystemError",
    "SpectrumError",
    "check_positive",
    "check_nonnegative",
    "check_finite",
    "check_bounds",
    "check_choice",
    "check_name",
    "check_keys",
    "check_table",
    "check_text",
    "check_domain",
    "check_valid_key",
    "check_type",
    "check_int",
    "check_mapping",
    "check_sample",
    "check_names",
    "closest",
    "show",
    "as_rng",
]


class RideCoreError(Exception):
    """Base class of every error ridecore raises on bad input or bad physics."""


class ParameterError(RideCoreError, ValueError):
    """A parameter name, value, unit or bound is not acceptable."""


class BumpStopError(ParameterError):
    """A suspension stop is already engaged at rest: the static deflection uses the
    whole clearance, so the linear model does not hold (the engine's ``bump_stop``)."""


class UnstableSystemError(RideCoreError):
    """The linear system has an eigenvalue with positive real part.

    Typical cause: the speed is above the hunting critical speed.
    """


class SpectrumError(RideCoreError, ValueError):
    """An input spectral matrix is not a valid (Hermitian, coherence <= 1) PSD."""


def closest(name: str, valid: Iterable[str], n: int = 3) -> list[str]:
    """The ``n`` valid names closest to ``name`` (difflib ratio), best first."""
    valid = list(valid)
    hits = difflib.get_close_matches(name, valid, n=n, cutoff=0.5)
    if not hits:
        # fall back to shared-prefix matches so that e.g. "k_56" finds "k_56_z"
        hits = [v for v in valid if v.startswith(name[:3])][:n]
    return hits


def check_name(name: str, valid: Iterable[str], what: str = "parameter") -> str:
    """Return ``name`` if it is in ``valid``, else raise naming the closest ones."""
    valid = list(valid)
    if name in valid:
        return name
    hint = closest(name, valid)
    suggestion = f"; did you mean {', '.join(repr(h) for h in hint)}?" if hint else ""
    raise ParameterError(f"unknown {what} {name!r}{suggestion}")


def check_finite(value: float, name: str, unit: str, *, strict: bool = False) -> float:
    """``value`` as a finite float, else ParameterError naming ``name`` and ``unit``.

    strict: accept only a real number (int or float, numpy's included), as a file
    must hold it: a bool is not a number (TOML ``true`` would be read as 1) and a
    numeric string is refused rather than parsed.  Integers beyond the float range
    (TOML holds them exactly) are refused in either mode.
    """
    # a bool is never a number (True would be read as 1), in either mode: every
    # entry point that checks a value through here refuses evaluate(speed_kmh=True)
    if isinstance(value, bool | np.bool_) or (strict and not isinstance(
            value, int | float | np.integer | np.floating)):
        raise ParameterError(
            f"{name}: expected a number in {unit}, got {show(value)} ({_type_word(value)})"
        )
    if isinstance(value, str | bytes):  # "100" is text, not a speed: refused, not parsed
        raise ParameterError(f"{name}: expected a number in {unit}, got {value!r} (a string)")
    try:
        v = float(value)
    except OverflowError:
        raise ParameterError(
            f"{name}: expected a finite value in {unit}, got an integer of {len(str(abs(int(value))))} "
            f"digits (beyond the float range, ~1.8e308)"
        ) from None
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name}: expected a number in {unit}, got {show(value)}"
        ) from None
    if not math.isfinite(v):
        raise ParameterError(f"{name}: expected a finite value in {unit}, got {v!r}")
    return v


def check_int(value, name: str, lower: int | None = None, upper: int | None = None, what: str = "") -> int:
    """``value`` as an int if it is an integer (Python's or numpy's; not a bool, not a
    float such as 300.5 or 300.0, not a string) within [lower, upper], else
    ParameterError naming ``name``; ``what`` says what the count counts ("frequencies")."""
    noun = f"an integer number of {what}" if what else "an integer"
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise ParameterError(f"{name}: expected {noun}, got {show(value)} ({_type_word(value)})")
    v = int(value)
    if (lower is not None and v < lower) or (upper is not None and v > upper):
        span = (f"from {lower} to {upper}" if lower is not None and upper is not None
                else f"of at least {lower}" if lower is not None else f"of at most {upper}")
        raise ParameterError(f"{name}: expected {noun} {span}, got {v}")
    return v


def check_mapping(value, name: str, what: str = "{name: value}") -> dict:
    """``value`` as a dict if it is a mapping with string keys, else ParameterError
    naming ``name`` and what was expected (a string or a list of pairs is no mapping)."""
    from collections.abc import Mapping

    if not isinstance(value, Mapping):
        raise ParameterError(f"{name}: expected a mapping {what}, got {show(value)} ({_type_word(value)})")
    for k in value:
        if not isinstance(k, str):
            raise ParameterError(f"{name}: expected string keys (parameter names), got the key {k!r} "
                                 f"({_type_word(k)})")
    return dict(value)


def show(value, limit: int = 60) -> str:
    """``value`` for a one-line message: an array by its shape and dtype, anything else
    by its repr on one line, cut to ``limit`` characters."""
    if isinstance(value, np.ndarray):
        return f"an array of shape {value.shape} ({value.dtype})"
    text = " ".join(repr(value).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _type_word(value) -> str:
    """The TOML word for a value's type, for messages."""
    if isinstance(value, bool | np.bool_):
        return "a boolean"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list | tuple):
        return "an array"
    if isinstance(value, int | np.integer):
        return "an integer"
    if isinstance(value, float | np.floating):
        return "a float"
    return type(value).__name__


def check_text(value, name: str) -> str:
    """``value`` if it is a string (a name, a source, a note), else ParameterError."""
    if not isinstance(value, str):
        raise ParameterError(f"{name}: expected a string, got {value!r} ({_type_word(value)})")
    return value


def check_table(value, name: str) -> dict:
    """``value`` if it is a table (a mapping), else ParameterError."""
    if not isinstance(value, dict):
        raise ParameterError(f"{name}: expected a table, got {value!r} ({_type_word(value)})")
    return value


def check_keys(table, valid: Iterable[str], where: str) -> None:
    """Every key of ``table`` is one of ``valid``, else ParameterError naming
    ``where`` (the file and table), the key, the closest valid keys and the list."""
    valid = list(valid)
    for key in table:
        if key not in valid:
            hint = closest(str(key), valid)
            suggestion = f"; did you mean {', '.join(repr(h) for h in hint)}?" if hint else ""
            raise ParameterError(
                f"{where}: unknown key {key!r}{suggestion} (expected one of "
                f"{', '.join(repr(v) for v in valid)})"
            )


def check_domain(value: float, name: str, unit: str, lower: float, upper: float, why: str) -> float:
    """``value`` if lower <= value <= upper, else ParameterError naming the
    parameter, value, unit, the allowed domain and why it is the domain."""
    if not lower <= value <= upper:
        raise ParameterError(
            f"{name}: expected a value in [{lower:g}, {upper:g}] {unit} ({why}), got {value:g} {unit}"
        )
    return value


def check_positive(value: float, name: str, unit: str) -> float:
    """``value`` as float, or ParameterError if it is not finite and > 0."""
    v = check_finite(value, name, unit)
    if v <= 0.0:
        raise ParameterError(f"{name}: expected a positive value in {unit}, got {v:g} {unit}")
    return v


def check_nonnegative(value: float, name: str, unit: str) -> float:
    v = check_finite(value, name, unit)
    if v < 0.0:
        raise ParameterError(
            f"{name}: expected a non-negative value in {unit}, got {v:g} {unit}"
        )
    return v


def check_bounds(lower: float, upper: float, name: str, unit: str) -> tuple[float, float]:
    """Check lower < upper (both finite); return them as floats."""
    lo = check_finite(lower, f"{name} lower bound", unit)
    hi = check_finite(upper, f"{name} upper bound", unit)
    if not lo < hi:
        raise ParameterError(
            f"{name}: expected lower bound < upper bound, got [{lo:g}, {hi:g}] {unit}"
        )
    return lo, hi


def check_choice(value: str, name: str, choices: Iterable[str]) -> str:
    choices = list(choices)
    if value in choices:
        return value
    hint = closest(str(value), choices)
    suggestion = f"; did you mean {', '.join(repr(h) for h in hint)}?" if hint else ""
    raise ParameterError(
        f"{name}: expected one of {', '.join(repr(c) for c in choices)}, got {value!r}{suggestion}"
    )


def as_float_array(x, name: str, unit: str, ndim: int | None = None) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if ndim is not None and a.ndim != ndim:
        raise ParameterError(f"{name}: expected a {ndim}-d array in {unit}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{name}: expected finite values in {unit}, got non-finite entries")
    return a


def check_sample(X, n_cols: int | None, name: str = "X") -> np.ndarray:
    """``X`` as a float array (N, n_cols): a sample of N rows, one column per parameter
    (a 1-d array is one row).  ParameterError naming ``name`` for anything else:
    more than 2 dimensions, the wrong number of columns, text or objects (a string
    "1.0" is refused, not parsed), booleans."""
    try:
        raw = np.asarray(X)
    except (TypeError, ValueError) as err:  # ragged nested lists
        raise ParameterError(f"{name}: expected a 2-d array of numbers (N rows, one column per parameter), "
                             f"got {type(X).__name__} that is no array ({err})") from None
    if raw.dtype.kind not in "iuf":
        what = {"U": "strings", "S": "bytes", "O": "objects", "b": "booleans", "c": "complex numbers"}.get(
            raw.dtype.kind, f"dtype {raw.dtype}")
        raise ParameterError(f"{name}: expected a 2-d array of real numbers (N rows, one column per "
                             f"parameter), got {what} (dtype {raw.dtype}, shape {raw.shape})")
    if raw.ndim > 2:
        raise ParameterError(f"{name}: expected a 2-d array (N rows, one column per parameter), got shape "
                             f"{raw.shape} ({raw.ndim}-d)")
    a = np.atleast_2d(raw.astype(float))
    if n_cols is not None and a.shape[1] != n_cols:
        raise ParameterError(f"{name}: expected {n_cols} columns (one per parameter), got shape {a.shape}")
    return a


def check_names(value, name: str) -> tuple[str, ...]:
    """``value`` as a tuple of strings (parameter or output names), else ParameterError
    naming ``name``: a bare string is refused (it would be read letter by letter)."""
    if isinstance(value, str) or not isinstance(value, Iterable):
        raise ParameterError(f"{name}: expected a sequence of names (a tuple or list of strings), got "
                             f"{show(value)} ({_type_word(value)})")
    out = tuple(value)
    for v in out:
        if not isinstance(v, str):
            raise ParameterError(f"{name}: expected names (strings), got {show(v)} ({_type_word(v)})")
    return out


def as_rng(seed) -> np.random.Generator:
    """A numpy Generator from ``seed``: a non-negative int, a Generator, or None
    (fresh OS entropy, deliberately not reproducible)."""
    if seed is None:
        return np.random.default_rng()
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0:
        return np.random.default_rng(int(seed))
    raise ParameterError(f"seed: expected a non-negative int, a numpy Generator or None, got {seed!r}")


def check_valid_key(key: str, valid, where: str, what: str) -> None:
    """``key`` in ``valid``, else ParameterError naming ``where`` (the file and
    table), the key and the closest valid keys (the strict schema of study,
    problem and scatter files)."""
    try:
        check_name(key, valid, what)
    except ParameterError as err:
        raise ParameterError(f"{where}: {err}") from None


def check_type(value, kind: type, name: str):
    """``value`` if it has the TOML type ``kind`` (float: any real number, not a
    bool; int: an integer, not a bool), else ParameterError naming ``name``."""
    if kind is float:
        return check_finite(value, name, "1", strict=True)
    ok = isinstance(value, kind) and (kind is bool or not isinstance(value, bool))
    if not ok:
        word = {str: "a string", int: "an integer", bool: "true or false", list: "an array",
                dict: "a table"}[kind]
        raise ParameterError(f"{name}: expected {word}, got {value!r}")
    return value
