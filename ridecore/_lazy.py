"""Imports deferred to first use, so that start-up (``ride --version``, ``ride --help``,
``ride list``) does not pay for modules only some commands need (issue 25: scipy.signal
alone is about 1 s of a 1.35 s ``import ridecore.cli``).

``signal = lazy_module("scipy.signal")`` stands where ``from scipy import signal`` stood:
``signal.welch(...)`` imports scipy.signal on the first attribute read and reads from
the real module from then on.  ``find_peaks = lazy_function("scipy.signal", "find_peaks")``
does the same for one function.  Nothing is put into ``sys.modules`` but what a normal
import of the module puts there, when it is first used; no global state changes.
tests/test_startup.py keeps the heavy modules out of ``import ridecore.cli``.
"""

from __future__ import annotations

import functools
import importlib
from typing import Any

__all__ = ["lazy_module", "lazy_function", "signal", "scipy", "find_peaks", "get_lapack_funcs",
           "connected_components"]


class _LazyModule:
    """A stand-in for module ``name`` that imports it on the first attribute read."""

    __slots__ = ("_name", "_module")

    def __init__(self, name: str) -> None:
        object.__setattr__(self, "_name", name)
        object.__setattr__(self, "_module", None)

    def __getattr__(self, attr: str) -> Any:
        module = self._module
        if module is None:
            module = importlib.import_module(self._name)
            object.__setattr__(self, "_module", module)
        return getattr(module, attr)

    def __setattr__(self, attr: str, value: Any) -> None:
        raise AttributeError(f"lazy module {self._name!r} is read-only")

    def __repr__(self) -> str:
        state = "imported" if self._module is not None else "not yet imported"
        return f"<lazy module {self._name!r} ({state})>"

    def __dir__(self) -> list[str]:
        return dir(importlib.import_module(self._name))


def lazy_module(name: str) -> Any:
    """A stand-in for ``import name`` that imports it when an attribute is first read."""
    return _LazyModule(name)


def lazy_function(module: str, name: str):
    """A stand-in for ``from module import name`` (a function) that imports
    ``module`` on the first call."""

    @functools.cache
    def _target():
        return getattr(importlib.import_module(module), name)

    def call(*args, **kwargs):
        return _target()(*args, **kwargs)

    call.__name__ = call.__qualname__ = name
    call.__doc__ = f"``{module}.{name}``, imported on the first call."
    return call


# the deferred modules and functions ridecore's own modules import from here, each in
# place of the one import line it replaces (``from .._lazy import signal``)
signal = lazy_module("scipy.signal")
scipy = lazy_module("scipy")
find_peaks = lazy_function("scipy.signal", "find_peaks")
get_lapack_funcs = lazy_function("scipy.linalg.lapack", "get_lapack_funcs")
connected_components = lazy_function("scipy.sparse.csgraph", "connected_components")
