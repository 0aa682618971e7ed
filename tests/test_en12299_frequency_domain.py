"""EN 12299 by the standard's method in the frequency domain (issue 23): the N_MV that
``ridecore.evaluate`` reports on the standard's basis against the time domain's own
procedure on simulated records, and the intermediate values' relations.

The frequency-domain values come from the exact law of the 5 s mean square
(ridecore.iso2631.block_mean_square_eigenvalues; its own closed-form and Monte-Carlo
checks are in tests/test_en12299_spectral.py).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import ridecore
from ridecore import iso2631
from ridecore.timedomain import realisation_for, simulate, weighted_record


@pytest.fixture(scope="module")
def standard():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ridecore.WorkingSpaceWarning)
        return ridecore.evaluate(ridecore.load_design("paper"))


@pytest.mark.slow
def test_frequency_domain_nmv_is_the_time_domains_over_twenty_periods(standard):
    """20 five-minute periods of the paper coach at 100 km/h (4 Gaussian records of 1500 s,
    seeds 0-3: reproducible), each period's N_MV by the standard's procedure (5 s r.m.s.,
    the 95th percentile of the period's 60 blocks, ridecore.iso2631.mean_comfort_standard).
    Their mean lies within two standard errors of the frequency domain's expected value of
    one period's N_MV.  fs = 512 Hz: the first-order-hold input and the bilinear weightings
    at that rate keep the records' weighted r.m.s. within 0.5 % of the spectra's (at 256 Hz
    the vertical one is 2.3 % low, too coarse for this check); measured: 2.640 +- 0.038
    against 2.658 (0.5 SE)."""
    en = standard.en12299
    model = ridecore.build_model(ridecore.load_design("paper"))
    fs = 512.0
    values = []
    for seed in range(4):
        r = realisation_for(model, 1500.0 * model.speed_m_s, seed=seed, fs_hz=fs, amplitudes="gaussian")
        resp = simulate(model, r, accelerations=("floor_y", "floor_z"), displacements=())
        fy = weighted_record(resp.signal("floor_y"), fs, "Wd", periodic=True)
        fz = weighted_record(resp.signal("floor_z"), fs, "Wb_en12299", periodic=True)
        values += list(np.atleast_1d(iso2631.mean_comfort_standard(np.zeros_like(fy), fy, fz, fs).index))
    v = np.array(values)
    assert v.size == 20
    se = v.std(ddof=1) / math.sqrt(v.size)
    assert abs(v.mean() - en["N_MV_period_mean"]) <= 2.0 * se, (v.mean(), se, en["N_MV_period_mean"])
    # the predicted spread of one period against the records' (20 periods: the sample s.d.
    # is within about 32 % of the true one at 2 sigma, chi-square with 19 d.o.f.; the
    # adjacent-block correlation the law neglects, 0.18 laterally, widens it: 45 %)
    assert v.std(ddof=1) == pytest.approx(en["N_MV_period_sd"], rel=0.45)


def test_the_standard_methods_values_hold_their_formulas(standard):
    """N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2) with a_XP95 = 0 (no longitudinal DoF),
    N_VD = 3 sqrt(16 a_XP50^2 + 4 a_YP50^2 + a_ZP50^2) + 5 a_YP95 (EN 12299:2009 6.7.3),
    C_C95 = the P95 of the 5 s r.m.s. (a moving 5 s r.m.s. has one block's law); P95 above
    P50 above 0; to round-off (1e-12)."""
    en = standard.en12299
    assert standard.basis["nmv_method"] == "percentile"
    assert standard.n_mv == pytest.approx(6.0 * math.hypot(en["a_YP95"], en["a_ZP95"]), rel=1e-12)
    assert en["N_VD"] == pytest.approx(3.0 * math.sqrt(4 * en["a_YP50"] ** 2 + en["a_ZP50"] ** 2)
                                       + 5.0 * en["a_YP95"], rel=1e-12)
    assert (en["C_Cy95"], en["C_Cz95"]) == (en["a_YP95"], en["a_ZP95"])
    assert en["a_YP95"] > en["a_YP50"] > 0 and en["a_ZP95"] > en["a_ZP50"] > 0
    # a period's expected value lies below the population P95 (the linear percentile of 60
    # draws sits between the 57th and 58th order statistics: the 94.2-95.8 % points), by
    # less than one period's spread
    assert 0 < standard.n_mv - en["N_MV_period_mean"] < en["N_MV_period_sd"]


def test_the_paper_basis_keeps_its_approximation_named(paper):
    """On the paper's basis N_MV stays 6 x the overall r.m.s. (the pinned 1.64), with no
    percentile values: one label, one method."""
    m = ridecore.evaluate(paper)
    assert m.basis["nmv_method"] == "rms" and m.en12299 == {}
    assert m.n_mv == pytest.approx(1.6386, abs=5e-4)


def test_a_batch_gives_each_designs_standard_nmv(standard):
    """evaluate_rows (the engine's batched kernel) and evaluate agree on N_MV and its
    percentiles to round-off of the stacked eigen-decompositions (1e-9)."""
    d = ridecore.load_design("paper")
    rows = ridecore.evaluate_rows(d, ["k_45_y"], [[d["k_45_y"]], [0.8 * d["k_45_y"]]])
    assert rows[0].n_mv == pytest.approx(standard.n_mv, rel=1e-9)
    for k in ("a_YP95", "a_ZP95", "N_VD"):
        assert rows[0].en12299[k] == pytest.approx(standard.en12299[k], rel=1e-9)
    alone = ridecore.evaluate(d.with_overrides({"k_45_y": 0.8 * d["k_45_y"]}))
    assert rows[1].n_mv == pytest.approx(alone.n_mv, rel=1e-9)
