"""ridecore: track-vehicle-human ride comfort model (see docs/MODEL.md)."""

from ._validation import (
    ParameterError,
    RideCoreError,
    SpectrumError,
    UnstableSystemError,
)

__all__ = [
    "RideCoreError",
    "ParameterError",
    "UnstableSystemError",
    "SpectrumError",
]
