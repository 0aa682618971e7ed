"""Whole-body vibration metrics from acceleration spectra (ISO 2631, EN 12299, Sperling).

Conventions: frequencies in Hz are ``f_hz``; accelerations in m/s²; one-sided
PSDs in (m/s²)²/Hz with shape (..., n_freq), batch axes first and frequency last.

- Weightings: :func:`weighting`, :data:`WEIGHTINGS` (ISO 2631-1:1997 / ISO 8041-1:2017).
- Bands and integrals: :class:`ThirdOctaveBands`, :func:`third_octave_bands`,
  :func:`band_mean_square`, :func:`integrate_psd`, :func:`weighted_mean_square`,
  :func:`band_weights`.
- Comfort: :data:`AXIS_FACTORS`, :func:`vibration_total_value`, :func:`comfort_label`
  (ISO 2631-1:1997 6.5, 8.2.3 and Annex C).
- Exposure boundaries [R values]: :func:`fdp_boundary`, :func:`reduced_comfort_boundary`,
  :class:`ExposureAssessment`, :func:`assess_exposure`, and for batches
  :func:`exposure_limits`, :func:`longest_exposure`, :data:`BOUNDARY_RANGE_HZ` (ISO 2631-1:1985).
- Railway indices: :func:`sperling_wz`, :func:`sperling_label` (and for batches
  :func:`sperling_weights`, :func:`sperling_from_mean_square`),
  :func:`mean_comfort_nmv`, :func:`nmv_label`.
- Beyond the basic method, from weighted records (ISO 2631-1:1997 6.2-6.3, clause 9):
  :func:`running_rms`, :func:`crest_factor`, :func:`mtvv`, :func:`vdv`, :func:`msdv`,
  :func:`beyond_basic_method` -> :class:`BeyondBasicMethod`.
- EN 12299:2009 from weighted records: :func:`mean_comfort_standard` (N_MV),
  :func:`mean_comfort_seated` (N_VA), :func:`mean_comfort_standing` (N_VD) ->
  :class:`MeanComfort`; :func:`continuous_comfort` -> :class:`ContinuousComfort`;
  :func:`curve_transition_comfort` (P_CT) and its input signals
  :func:`curve_transition_signals` (:func:`pct_lowpass`, :data:`PCT_LOWPASS_HZ`),
  :func:`discrete_event_comfort` (P_DE);
  :func:`block_rms`, :func:`period_percentile`, :data:`EN12299_WEIGHTING` (docs/STANDARDS.md).
- EN 12299:2009 from a spectrum (the exact law of the 5 s mean square of a stationary
  Gaussian record): :func:`block_mean_square_eigenvalues`, :func:`quadratic_form_cdf`,
  :func:`quadratic_form_quantile`, :func:`block_rms_percentiles`,
  :func:`period_percentile_law` -> :class:`PeriodPercentileLaw`.
- ISO 2631-4:2001 (rail, fixed guideway) from acceleration spectra: :func:`iso2631_4` ->
  :class:`Iso2631_4` (Wb vertical, Wd horizontal, floor and seat, k = 1, Annex C),
  :func:`comfort_labels` (Annex C for batches), :data:`ISO2631_4_WEIGHTING`,
  :data:`ISO2631_4_POSITIONS`, :data:`ISO2631_4_AXIS_FACTORS`.

"Sharma & Sharma" in the docstrings is R. C. Sharma and S. K. Sharma, "Ride
analysis of track-vehicle-human body interaction subjected to random excitation",
the paper this project reproduces (eqs. (16)-(19), Figs 10-11).
"""

from ._bands import (
    ThirdOctaveBands,
    band_mean_square,
    band_weights,
    integrate_psd,
    third_octave_bands,
    weighted_mean_square,
)
from ._boundaries import (
    BOUNDARY_RANGE_HZ,
    ExposureAssessment,
    assess_exposure,
    exposure_limits,
    fdp_boundary,
    longest_exposure,
    reduced_comfort_boundary,
)
from ._comfort import ANNEX_C_RANGES, AXIS_FACTORS, comfort_label, vibration_total_value
from ._en12299 import (
    BLOCK_S,
    CC_WINDOW_S,
    EN12299_WEIGHTING,
    PCT_CONSTANTS,
    PCT_JERK_S,
    PCT_LOWPASS_HZ,
    PCT_LOWPASS_ORDER,
    PDE_CONSTANTS,
    PERIOD_S,
    ContinuousComfort,
    CurveTransitionSignals,
    MeanComfort,
    block_rms,
    continuous_comfort,
    curve_transition_comfort,
    curve_transition_signals,
    discrete_event_comfort,
    mean_comfort_seated,
    mean_comfort_standard,
    mean_comfort_standing,
    pct_lowpass,
    period_percentile,
    standing_comfort_index,
)
from ._en12299_spectral import (
    DEFAULT_FS_HZ as EN12299_SPECTRAL_FS_HZ,
)
from ._en12299_spectral import (
    PeriodPercentileLaw,
    block_mean_square_eigenvalues,
    block_rms_percentiles,
    period_percentile_law,
    quadratic_form_cdf,
    quadratic_form_quantile,
)
from ._indices import (
    mean_comfort_nmv,
    nmv_label,
    sperling_from_mean_square,
    sperling_label,
    sperling_weights,
    sperling_wz,
)
from ._iso2631_4 import (
    ISO2631_4_AXIS_FACTORS,
    ISO2631_4_POSITIONS,
    ISO2631_4_WEIGHTING,
    Iso2631_4,
    comfort_labels,
    iso2631_4,
)
from ._running import (
    CREST_FACTOR_LIMIT,
    MTVV_RATIO_LIMIT,
    MTVV_WINDOW_S,
    VDV_RATIO_LIMIT,
    BeyondBasicMethod,
    beyond_basic_method,
    crest_factor,
    msdv,
    mtvv,
    running_rms,
    vdv,
)
from ._weighting import WEIGHTINGS, weighting

__all__ = [
    "WEIGHTINGS",
    "weighting",
    "ThirdOctaveBands",
    "third_octave_bands",
    "band_mean_square",
    "integrate_psd",
    "weighted_mean_square",
    "band_weights",
    "AXIS_FACTORS",
    "ANNEX_C_RANGES",
    "vibration_total_value",
    "comfort_label",
    "fdp_boundary",
    "reduced_comfort_boundary",
    "ExposureAssessment",
    "assess_exposure",
    "exposure_limits",
    "longest_exposure",
    "BOUNDARY_RANGE_HZ",
    "sperling_wz",
    "sperling_weights",
    "sperling_from_mean_square",
    "sperling_label",
    "mean_comfort_nmv",
    "nmv_label",
    "CREST_FACTOR_LIMIT",
    "MTVV_RATIO_LIMIT",
    "VDV_RATIO_LIMIT",
    "MTVV_WINDOW_S",
    "BeyondBasicMethod",
    "beyond_basic_method",
    "running_rms",
    "crest_factor",
    "mtvv",
    "vdv",
    "msdv",
    "EN12299_WEIGHTING",
    "BLOCK_S",
    "PERIOD_S",
    "CC_WINDOW_S",
    "PCT_CONSTANTS",
    "PDE_CONSTANTS",
    "MeanComfort",
    "ContinuousComfort",
    "block_rms",
    "period_percentile",
    "mean_comfort_standard",
    "mean_comfort_seated",
    "mean_comfort_standing",
    "standing_comfort_index",
    "continuous_comfort",
    "curve_transition_comfort",
    "discrete_event_comfort",
    "PCT_LOWPASS_HZ",
    "PCT_LOWPASS_ORDER",
    "PCT_JERK_S",
    "CurveTransitionSignals",
    "pct_lowpass",
    "curve_transition_signals",
    "EN12299_SPECTRAL_FS_HZ",
    "PeriodPercentileLaw",
    "block_mean_square_eigenvalues",
    "block_rms_percentiles",
    "period_percentile_law",
    "quadratic_form_cdf",
    "quadratic_form_quantile",
    "ISO2631_4_WEIGHTING",
    "ISO2631_4_POSITIONS",
    "ISO2631_4_AXIS_FACTORS",
    "Iso2631_4",
    "iso2631_4",
    "comfort_labels",
]
