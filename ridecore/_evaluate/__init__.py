"""From a design to its ride-comfort metrics: the one function studies call.

Pipeline (paper eqs 14-19, ISO 2631-1:1997):

1. model at speed V (``build_model``), FRF H (n_freq, n_out, n_in) of the
   selected outputs (``frf``);
2. input spectral matrix S_qq (n_freq, n_in, n_in) of the track, with the
   wheelset time lags (``ridecore.track.input_spectral_matrix``);
3. response spectral matrix S_yy = H S_qq H^H (the paper's eq. 14 writes H^T;
   for complex H the conjugate transpose is the correct one), acceleration
   PSD G_a = w^4 S_yy (eq. 15);
4. a_w^2 = ∫|W|^2 G_a df (continuous) and Σ (W_i a_i)^2 over 1/3-octave bands
   (eqs 16-18), a_v = sqrt(Σ k_i^2 a_wi^2) (eq. 19);
5. exposure boundaries, Sperling Wz, EN 12299 N_MV, VSTH/VBTH (eqs 20-21) as
   the H1 estimate S_head,seat / S_seat,seat, and the 3-sigma working space of
   the suspension springs against their bump-stop clearances (Table 3).

Modules, one job each: ``_grid`` (frequency grid, quadrature weights, peak
refinement), ``_spectra`` (model, track input and response spectra),
``_kernel`` (the batch-first metrics kernel), ``_results`` (RideMetrics,
RideAnalysis, the working-space check), ``_pipeline`` (evaluate, analyse,
evaluate_rows).  The names below are the subpackage's seam: code elsewhere in
ridecore and the tests import them from here, never from a module.
"""

from ._grid import (
    DEFAULT_N_FREQ,
    GRID_F_LO_HZ,
    QUADRATURE_WEIGHTS_MAX_N,
    TRANSMISSIBILITY_RANGE_HZ,
    Quadrature,
    band_weights,
    frequency_grid,
    grid_key,
    quadrature,
    refined_peaks,
)
from ._kernel import MetricArrays, metric_arrays
from ._pipeline import analyse, evaluate, evaluate_rows
from ._results import (
    PAPER_REPORTED,
    OutputLabel,
    RideAnalysis,
    RideMetrics,
    WorkingSpaceWarning,
    output_axis_label,
    output_labels,
    output_title,
)
from ._spectra import RideSpectra, input_psd, ride_outputs, ride_spectra, ride_spectra_batch

__all__ = [
    "RideMetrics",
    "RideSpectra",
    "evaluate",
    "analyse",
    "RideAnalysis",
    "ride_spectra",
    "ride_spectra_batch",
    "evaluate_rows",
    "frequency_grid",
    "grid_key",
    "DEFAULT_N_FREQ",
    "PAPER_REPORTED",
    "WorkingSpaceWarning",
    "OutputLabel",
    "output_labels",
    "output_title",
    "output_axis_label",
    # the kernel's seams (tests, benchmarks, the engine)
    "GRID_F_LO_HZ",
    "TRANSMISSIBILITY_RANGE_HZ",
    "QUADRATURE_WEIGHTS_MAX_N",
    "Quadrature",
    "quadrature",
    "band_weights",
    "refined_peaks",
    "input_psd",
    "ride_outputs",
    "MetricArrays",
    "metric_arrays",
]
