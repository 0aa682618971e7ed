"""ridecore: track-vehicle-human ride comfort model (see docs/MODEL.md).

Public API (shapes and units in each docstring):

- designs: :func:`load_design`, :class:`Design`, :func:`design_names`
- model: :func:`build_model`, :func:`build_human_model`, :class:`Model`
- FRF core: :func:`frf`, :class:`FrfResult`; modes: :func:`modes`, :func:`hunting_speed`
- comfort: :func:`evaluate` -> :class:`RideMetrics`, :func:`analyse`, :func:`weighting`
- track inputs: the :mod:`ridecore.track` subpackage; ISO 2631: :mod:`ridecore.iso2631`
"""

from ._compare import CompareRow, CompareTable, compare_designs
from ._design import Design, EvaluationSettings, Parameter, design_names, load_design
from ._evaluate import RideAnalysis, RideMetrics, RideSpectra, analyse, evaluate, ride_spectra
from ._frf import FrfResult, frf
from ._model import Model, build_human_model, build_model
from ._modes import HuntingResult, Mode, hunting_speed, modes
from ._validation import (
    ParameterError,
    RideCoreError,
    SpectrumError,
    UnstableSystemError,
)
from .iso2631 import weighting

__all__ = [
    "Design",
    "EvaluationSettings",
    "Parameter",
    "design_names",
    "load_design",
    "Model",
    "build_model",
    "build_human_model",
    "FrfResult",
    "frf",
    "Mode",
    "modes",
    "HuntingResult",
    "hunting_speed",
    "RideMetrics",
    "RideSpectra",
    "RideAnalysis",
    "evaluate",
    "analyse",
    "ride_spectra",
    "weighting",
    "CompareRow",
    "CompareTable",
    "compare_designs",
    "RideCoreError",
    "ParameterError",
    "UnstableSystemError",
    "SpectrumError",
]
