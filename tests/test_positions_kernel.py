"""Issue 25: the per-position kernel (position_metric_arrays) computes only the map's
metrics; on the same spectra it returns the metrics kernel's own values.

Tolerance 1e-12 relative: the two kernels run the same operations on the same
operands (measured: equal to the last bit or within a few ulp where numpy picks
another reduction order for a smaller operand), far inside any physical meaning."""

from __future__ import annotations

import numpy as np
import pytest

import ridecore
from ridecore._evaluate import grid_key, metric_arrays
from ridecore._evaluate._kernel import position_metric_arrays
from ridecore._evaluate._spectra import _spectra
from ridecore._positions import POSITION_METRICS


@pytest.mark.parametrize("basis", ["iso2631-1-comfort", "iso2631-1-health", "paper"])
@pytest.mark.parametrize("name", ["paper", "intercity-flex"])
def test_lean_kernel_equals_the_metrics_kernel(name, basis):
    d = ridecore.load_design(name).with_settings(basis=basis)
    k = np.array([0.7, 1.0, 1.6]) * d["k_45_y"]  # three designs in one batch
    sp = _spectra(d, {"k_45_y": k}, None, None, 300)
    f_key = grid_key(d.settings, 300)
    fs = d.settings.axis_factors
    full = metric_arrays(f_key, sp.outputs, sp.He, sp.B, sp.P, fs, "fdp")
    lean = position_metric_arrays(f_key, sp.outputs, sp.P, fs)
    assert set(lean) == set(POSITION_METRICS)
    for m in POSITION_METRICS:
        np.testing.assert_allclose(lean[m], getattr(full, m), rtol=1e-12, atol=0, err_msg=m)


def test_map_equals_each_position_alone():
    """One map of 20 positions against each position evaluated on its own: the
    positions share one response, each reads its own floor rows (1e-12: only the
    batch's GEMM shapes differ)."""
    d = ridecore.load_design("paper")
    pos = ridecore.map_positions(d, 20, 0.0)
    pm = ridecore.position_metrics(d, pos)
    for i in (0, 7, 19):
        one = ridecore.position_metrics(d, [pos[i]])
        for m in POSITION_METRICS:
            np.testing.assert_allclose(getattr(one, m)[0], getattr(pm, m)[i], rtol=1e-12, atol=0, err_msg=m)
