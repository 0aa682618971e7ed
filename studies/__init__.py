"""studies: global sensitivity analysis and parameter sweeps of ride comfort.

- studies: :func:`load_study` (TOML file or preset: seat, suspension, human,
  carbody, all) -> :class:`Study`; :func:`run_study` -> :class:`StudyResult`
  (indices per output with bootstrap CIs, convergence at N/4, N/2, N);
  :func:`analyse_study` for a sample already evaluated.
- methods through SALib (:mod:`studies._methods`): ``METHODS`` (sobol, morris,
  efast, rbd-fast, delta), :func:`generate_sample`, :func:`analyse`,
  :class:`ParameterSpec`, :class:`MethodSettings`, :class:`OutputIndices`.
- sweeps: :func:`parameter_sweep`, :func:`speed_sweep` -> :class:`SweepResult`.
- CLI: ``ride sensitivity`` and ``ride sweep`` (``_cli_sensitivity``, ``_cli_sweep``).
"""

from ._convergence import Convergence, OutputConvergence, convergence
from ._methods import (
    METHODS,
    IndexEstimate,
    MethodInfo,
    MethodSettings,
    OutputIndices,
    PairIndex,
    ParameterIndices,
    ParameterSpec,
    analyse,
    analyse_output,
    generate_sample,
    salib_problem,
)
from ._run import StudyResult, analyse_study, find_run_dir, model_function, run_study
from ._study import PRESET_DIR, Study, load_study, preset_names, study_from_dict
from ._sweep import SweepResult, SweepRow, parameter_sweep, speed_sweep, sweep_values

__all__ = [
    "Study",
    "load_study",
    "study_from_dict",
    "preset_names",
    "PRESET_DIR",
    "StudyResult",
    "run_study",
    "model_function",
    "analyse_study",
    "find_run_dir",
    "METHODS",
    "MethodInfo",
    "MethodSettings",
    "ParameterSpec",
    "IndexEstimate",
    "ParameterIndices",
    "PairIndex",
    "OutputIndices",
    "salib_problem",
    "generate_sample",
    "analyse",
    "analyse_output",
    "Convergence",
    "OutputConvergence",
    "convergence",
    "SweepResult",
    "SweepRow",
    "parameter_sweep",
    "speed_sweep",
    "sweep_values",
]
