"""Input spectral matrix: coherence resolutions, Hermitian PSD structure, time-lag phases."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ridecore._validation import ParameterError, SpectrumError
from ridecore.track import (
    check_coherence,
    get_spectrum,
    input_spectral_matrix,
    synthesise_profile,
    temporal_psd,
    welch_csd,
    wheelset_lags,
)

V_100 = 100.0 / 3.6  # the paper's 100 km/h, in m/s
# wheelset positions, m: bogie centres ±7.3915 m, wheelbase 2·1.448 m (paper Table 2)
X_ICF = [8.8395, 5.9435, -5.9435, -8.8395]
F_RIDE = np.linspace(0.5, 20.0, 120)  # Hz


def test_paper_as_given_raises_coherence_error():
    with pytest.raises(SpectrumError, match="coherence") as exc:
        input_spectral_matrix("paper", F_RIDE, V_100, X_ICF)
    msg = str(exc.value)
    # names the pair, a frequency in Hz, the value, the offending rows and the fixes
    assert "lateral left/right" in msg and "w1_y_L" in msg and "Hz" in msg
    assert "C=0.278, n=-2.2982" in msg and "coherence-limit" in msg and "swap" in msg
    assert "\n" not in msg  # one line for the CLI


@pytest.mark.parametrize("option", ["coherence-limit", "swap", "uncorrelated"])
def test_paper_lateral_resolutions_pass(option):
    inp = input_spectral_matrix("paper", F_RIDE, V_100, X_ICF, lateral_cross=option)
    assert inp.S.shape == (F_RIDE.size, 16, 16)
    assert inp.names[:4] == ("w1_z_L", "w1_z_R", "w1_y_L", "w1_y_R")
    assert inp.names[-1] == "w4_y_R"
    G = inp.track
    if option == "coherence-limit":  # fully coherent rails where the paper asks for more
        np.testing.assert_array_equal(G.lateral_cross, G.lateral)
        assert inp.clipped_lateral.all() and "lateral_cross clipped" in inp.adjustments[0]
    elif option == "swap":  # the paper-swapped-lateral spectrum
        ref = temporal_psd("paper-swapped-lateral", F_RIDE, V_100)
        np.testing.assert_allclose(G.lateral, ref.lateral, rtol=1e-14)
        np.testing.assert_allclose(G.lateral_cross, ref.lateral_cross, rtol=1e-14)
    else:
        assert np.all(G.lateral_cross == 0.0)
    # the vertical cross is valid at these frequencies (Ω_c = f/V > 0.018 cycle/m)
    assert not inp.clipped_vertical.any()


def test_vertical_cross_clip_reported_where():
    # Ω_c < 0.00414 cycle/m at 100 km/h is f < 0.115 Hz: "as-given" raises there,
    # "coherence-limit" clips exactly those frequencies and says so.
    f = np.geomspace(0.01, 20.0, 200)
    with pytest.raises(SpectrumError, match="vertical left/right coherence"):
        input_spectral_matrix("paper-swapped-lateral", f, V_100, X_ICF)
    inp = input_spectral_matrix("paper-swapped-lateral", f, V_100, X_ICF,
                                vertical_cross="coherence-limit")
    star = get_spectrum("paper").crossover("vertical")  # cycle/m
    np.testing.assert_array_equal(inp.clipped_vertical, f / V_100 < star)
    assert "vertical_cross clipped" in inp.adjustments[0] and "cycle/m" in inp.adjustments[0]
    # partial coherence: gamma_max = 0.5 clips |S_LR| to half the auto-PSD
    half = input_spectral_matrix("paper-swapped-lateral", f, V_100, X_ICF,
                                 vertical_cross="coherence-limit", gamma_max=0.5)
    assert np.all(np.abs(half.track.vertical_cross) <= 0.5 * half.track.vertical * (1 + 1e-15))


@pytest.mark.parametrize("name", ["paper-swapped-lateral", "fra1", "fra6", "ore-low", "ore-high"])
def test_matrix_is_hermitian_psd(name):
    f = np.geomspace(0.2, 80.0, 150)
    inp = input_spectral_matrix(name, f, 160 / 3.6, X_ICF, vertical_cross="coherence-limit")
    S = inp.S
    # built as P ⊗ B with P exactly Hermitian: asymmetry is rounding only
    np.testing.assert_allclose(S, np.conj(np.swapaxes(S, 1, 2)), rtol=0, atol=1e-15 * abs(S).max())
    lam = np.linalg.eigvalsh(S)
    # PSD to rounding: rank-deficient (coherent wheelsets) gives ~1e-16·λ_max negatives
    assert np.all(lam[:, 0] >= -1e-12 * lam[:, -1])
    # diagonal = per-rail auto-PSDs, real
    np.testing.assert_allclose(np.diagonal(S, axis1=1, axis2=2).imag, 0.0, atol=0)


def test_two_wheelset_entries_analytic():
    # S_ij = E[Q_i Q_j*] = S⁰·exp(−iω(τ_i − τ_j)), τ_2 = (x_1 − x_2)/V.
    f = np.array([0.7, 3.0, 11.0])
    x = [1.448, -1.448]
    V = 30.0
    inp = input_spectral_matrix("fra3", f, V, x)
    tau = (x[0] - x[1]) / V
    np.testing.assert_allclose(inp.lags_s, [0.0, tau], rtol=1e-15)
    G = temporal_psd("fra3", f, V)
    w = 2 * math.pi * f
    i = inp.index
    # rounding only: entries are products of exact-formula values
    np.testing.assert_allclose(inp.S[:, i("w2_z_L"), i("w1_z_L")],
                               G.vertical * np.exp(-1j * w * tau), rtol=1e-13)
    np.testing.assert_allclose(inp.S[:, i("w1_z_L"), i("w2_z_L")],
                               G.vertical * np.exp(1j * w * tau), rtol=1e-13)
    np.testing.assert_allclose(inp.S[:, i("w2_z_R"), i("w1_z_L")],
                               G.vertical_cross * np.exp(-1j * w * tau), rtol=1e-13)
    np.testing.assert_allclose(inp.S[:, i("w2_y_L"), i("w1_y_R")],
                               G.lateral_cross * np.exp(-1j * w * tau), rtol=1e-13)
    # vertical and lateral uncorrelated
    assert np.all(inp.S[:, i("w1_z_L"), i("w2_y_L")] == 0)
    assert np.all(inp.S[:, i("w1_y_L"), i("w1_z_R")] == 0)


def test_time_lag_phase_from_delayed_signal():
    # A trailing wheelset k samples behind sees q_2(t) = q_1(t − τ), τ = k·dx/V. The
    # Welch estimate of E[Q_2 Q_1*] must have the phase of S[w2, w1] = −ωτ.
    dx, V, k = 0.404, 25.0, 7
    dt = dx / V
    z = synthesise_profile(get_spectrum("fra5").vertical, 8192 * dx, dx, seed=11)
    q1, q2 = z, np.roll(z, k)  # the synthetic record is periodic: an exact delay
    Wt, S21 = welch_csd(q2, q1, dx_m=dt, nperseg=512, window="hann")
    f = Wt[1:] / (2 * math.pi)
    inp = input_spectral_matrix("fra5", f, V, [0.0, -k * dx])
    err = np.angle(S21[1:] * np.conj(inp.S[:, 4, 0]))
    assert 2 * math.pi * f[-1] * k * dt > math.pi  # the phase wraps: a sign error shows
    # observed over 5 seeds: median |err| ≈ 0.005 rad, max ≈ 0.047 rad (window edges:
    # the k samples not shared by the two segments); a wrong sign gives errors ~2ωτ
    assert np.median(np.abs(err)) < 0.02
    assert np.max(np.abs(err)) < 0.15


def test_wheelset_lags_and_validation():
    np.testing.assert_allclose(wheelset_lags([3.0, 1.0, -2.0], 10.0), [0.0, 0.2, 0.5])
    with pytest.raises(ParameterError, match="decreasing"):
        wheelset_lags([-1.0, 1.0], 10.0)
    with pytest.raises(ParameterError, match="speed_m_s"):
        input_spectral_matrix("fra1", F_RIDE, -1.0, X_ICF)
    with pytest.raises(ParameterError, match="increasing"):
        input_spectral_matrix("fra1", F_RIDE[::-1], V_100, X_ICF)
    with pytest.raises(ParameterError, match="gamma_max"):
        input_spectral_matrix("fra1", F_RIDE, V_100, X_ICF, gamma_max=1.5)
    with pytest.raises(ParameterError, match="did you mean 'coherence-limit'"):
        input_spectral_matrix("fra1", F_RIDE, V_100, X_ICF, lateral_cross="coherence_limit")
    with pytest.raises(ParameterError, match="swap"):
        input_spectral_matrix("fra1", F_RIDE, V_100, X_ICF, lateral_cross="swap")


def test_check_coherence_direct():
    f = np.array([1.0, 2.0])
    ok = np.array([[[2.0, 1.0], [1.0, 1.0]]] * 2)
    check_coherence(ok, f)
    bad = ok.astype(complex)
    bad[1, 0, 1] = 1.0 + 1e-6j  # not Hermitian at 2 Hz
    with pytest.raises(SpectrumError, match="Hermitian.*2 Hz"):
        check_coherence(bad, f)
    over = ok.copy()
    over[0, 0, 1] = over[0, 1, 0] = 1.5  # γ² = 2.25/2 = 1.125 at 1 Hz
    with pytest.raises(SpectrumError, match="coherence 1.12 at 1 Hz"):
        check_coherence(over, f, ("a", "b"))
    # pairwise γ² <= 1 everywhere but not positive semi-definite
    r = 0.9
    M = np.array([[[1, r, r], [r, 1, -r], [r, -r, 1]]], dtype=float)
    with pytest.raises(SpectrumError, match="positive semi-definite"):
        check_coherence(M, [1.0])
    with pytest.raises(ParameterError, match="shape"):
        check_coherence(np.ones((3, 2)))
