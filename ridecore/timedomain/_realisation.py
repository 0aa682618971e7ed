"""Seeded time-domain realisations of the track irregularities seen by every wheel.

The single-wheelset spectral matrix B(f) (4, 4) of [z_L, z_R, y_L, y_R] at speed
V is :func:`ridecore.track.input_spectral_matrix` of one wheelset (the same
temporal PSDs, left/right cross spectra and cross-spectrum resolutions as the
frequency-domain route).  On a periodic record of N samples at fs (T = N/fs),
with f_k = k/T, k = 1 … ⌈N/2⌉ − 1, the leading wheelset's inputs are

    q_1(t) = Re Σ_k X_k e^{iω_k t},    E[X_k X_kᴴ] = 2 B(f_k) Δf,   Δf = 1/T,

so that E[q qᵀ] = Σ_k B(f_k) Δf ≈ ∫ B df and the one-sided (cross) PSDs are B.
Every model here is left/right symmetric (S_LL = S_RR, see
:mod:`ridecore.track._spectra`) and vertical ⟂ lateral, so each direction
factors exactly into a mean and a half-difference process (as
:func:`ridecore.track.synthesise_trc`):

    X_L = m + h,  X_R = m − h,   S_m = (A + X)/2,  S_h = (A − X)/2,

A the auto- and X the (resolved) cross-PSD.  Wheelset i sees the same profile
delayed by τ_i = (x_1 − x_i)/V (:func:`ridecore.track.wheelset_lags`),
X_k^(i) = X_k e^{−iω_k τ_i}, i.e. q_i(t) = q_1(t − τ_i) exactly on the periodic
record.  The time derivative is analytic, q̇ = Re Σ iω_k X_k e^{iω_k t}.

Two amplitude models (Shinozuka & Deodatis, "Simulation of stochastic processes
by spectral representation", Appl. Mech. Rev. 44 (1991)):

* ``"random-phase"`` (default): |m_k|, |h_k| deterministic, √(2 S Δf), phases
  uniform.  The record's own PSD equals the target at every bin, so
  mean squares over the record scatter only through the interference of
  independent components (none at all for one component), which makes short
  records accurate; the signal is Gaussian only in the limit of many bins.
* ``"gaussian"``: real and imaginary parts N(0, S Δf): a Gaussian process whose
  record mean squares scatter like those of a measured record
  (relative variance 1/(B_e T), Bendat & Piersol, Random Data, ch. 8).

Randomness comes only from ``seed`` (an int, a numpy Generator, or None for fresh
operating-system entropy, i.e. not reproducible).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import ParameterError, as_rng, check_choice, check_name, check_positive
from ..track import as_spectrum, input_names, input_spectral_matrix, wheelset_lags

__all__ = [
    "AMPLITUDES",
    "DEFAULT_FS_HZ",
    "TrackRealisation",
    "track_realisation",
    "realisation_for",
]

#: amplitude models, see the module docstring
AMPLITUDES = ("random-phase", "gaussian")
#: default sample rate, Hz: the ISO weightings are then within 0.15 % of the
#: analogue ones up to 20 Hz (docs/TIMEDOMAIN.md) and the first-order-hold input
#: within (πf/fs)²/3 = 0.03 % in amplitude at 10 Hz
DEFAULT_FS_HZ = 1000.0


@dataclass(frozen=True, eq=False)
class TrackRealisation:
    """A periodic record of the irregularities at every wheel (module docstring).

    fs_hz: sample rate, Hz; n_samples: N, samples at t_k = k/fs, k = 0 … N−1, the
    record repeating with period N/fs.  speed_m_s: V, m/s.  wheelset_x_m
    (n_w,) m and lags_s (n_w,) s: positions and delays τ_i.  names (4 n_w,):
    input names ``w{i}_z_L, w{i}_z_R, w{i}_y_L, w{i}_y_R``.
    f_hz (n_bin,): bin frequencies k/T, Hz.  coefficients (n_bin, 4) complex:
    X_k of the leading wheelset's [z_L, z_R, y_L, y_R], m.  target (n_bin, 4, 4)
    real: the one-sided single-wheelset spectral matrix B(f_k), m²/Hz.
    spectrum: track spectrum name; amplitudes: amplitude model; seed: as given
    (None: not reproducible); adjustments: the cross-spectrum resolutions applied.
    """

    fs_hz: float
    n_samples: int
    speed_m_s: float
    wheelset_x_m: tuple[float, ...]
    lags_s: np.ndarray
    names: tuple[str, ...]
    f_hz: np.ndarray
    coefficients: np.ndarray
    target: np.ndarray
    spectrum: str
    amplitudes: str
    seed: object
    adjustments: tuple[str, ...] = ()

    @property
    def record_s(self) -> float:
        """Record duration T = N/fs, s."""
        return self.n_samples / self.fs_hz

    @property
    def length_m(self) -> float:
        """Track length travelled in the record, V T, m."""
        return self.record_s * self.speed_m_s

    @property
    def t_s(self) -> np.ndarray:
        """Sample times (N,), s."""
        return np.arange(self.n_samples) / self.fs_hz

    def _synth(self, order: int) -> np.ndarray:
        """(N, 4 n_w) of the d^order/dt^order inputs, by one inverse real FFT per wheelset."""
        N = self.n_samples
        w = 2 * math.pi * self.f_hz
        X = self.coefficients * ((1j * w) ** order)[:, None]
        out = np.empty((N, 4 * len(self.lags_s)))
        spec = np.zeros((N // 2 + 1, 4), dtype=complex)
        for i, tau in enumerate(self.lags_s):
            # numpy's irfft is (1/N)[Y_0 + 2 Σ Re(Y_k e^{2πikj/N})]: Y_k = (N/2) X_k
            spec[1 : self.f_hz.size + 1] = 0.5 * N * X * np.exp(-1j * w * tau)[:, None]
            out[:, 4 * i : 4 * i + 4] = np.fft.irfft(spec, n=N, axis=0)
        return out

    def inputs(self) -> np.ndarray:
        """Irregularities u (N, n_in) at t_s, m, columns in :attr:`names` order."""
        return self._synth(0)

    def derivative(self) -> np.ndarray:
        """Their exact time derivative u̇ (N, n_in), m/s (analytic, not differenced)."""
        return self._synth(1)

    def channel(self, name: str) -> np.ndarray:
        """One input (N,), m, e.g. ``"w3_y_L"``."""
        j = self.names.index(check_name(name, self.names, "input"))
        return self.inputs()[:, j]


def track_realisation(
    spectrum,
    speed_m_s: float,
    length_m: float,
    wheelset_x_m,
    *,
    fs_hz: float = DEFAULT_FS_HZ,
    seed=None,
    amplitudes: str = "random-phase",
    vertical_cross: str = "as-given",
    lateral_cross: str = "as-given",
    gamma_max: float = 1.0,
) -> TrackRealisation:
    """A seeded periodic realisation of the wheel-rail irregularities.

    spectrum: a :class:`ridecore.track.TrackSpectrum` or registry name;
    speed_m_s: V, m/s; length_m: track length of the record, m (the record lasts
    T = length_m/V, rounded to whole samples); wheelset_x_m: (n_w,) positions,
    m, leading first (``Model.wheelset_x_m``); fs_hz: sample rate, Hz; seed: int,
    numpy Generator or None; amplitudes: ``"random-phase"`` or ``"gaussian"``;
    vertical_cross, lateral_cross, gamma_max: as in
    :func:`ridecore.track.input_spectral_matrix` (the design's settings).
    """
    spec = as_spectrum(spectrum)
    V = check_positive(speed_m_s, "speed_m_s", "m/s")
    L = check_positive(length_m, "length_m", "m")
    fs = check_positive(fs_hz, "fs_hz", "Hz")
    check_choice(amplitudes, "amplitudes", AMPLITUDES)
    tau = wheelset_lags(wheelset_x_m, V)
    N = int(round(L / V * fs))
    if N < 64:
        raise ParameterError(
            f"length_m: expected a record of at least 64 samples at {fs:g} Hz, got {L:g} m "
            f"at {V:g} m/s ({N} samples)"
        )
    n_bin = (N - 1) // 2  # strictly between 0 and Nyquist
    df = fs / N
    f = df * np.arange(1, n_bin + 1)
    S = input_spectral_matrix(spec, f, V, (0.0,), vertical_cross=vertical_cross,
                              lateral_cross=lateral_cross, gamma_max=gamma_max)
    B = S.S.real  # one wheelset, no lag: real
    rng = as_rng(seed)
    X = np.zeros((n_bin, 4), dtype=complex)
    for col in (0, 2):  # vertical (z_L, z_R), lateral (y_L, y_R)
        A, C = B[:, col, col], B[:, col, col + 1]
        # max(., 0): rounding may leave -1e-30 where the rails are fully coherent
        s_m = np.maximum(0.5 * (A + C), 0.0)
        s_h = np.maximum(0.5 * (A - C), 0.0)
        if amplitudes == "random-phase":
            z = np.sqrt(2.0) * np.exp(2j * math.pi * rng.random((2, n_bin)))
        else:
            g = rng.standard_normal((2, 2, n_bin))
            z = g[:, 0] - 1j * g[:, 1]
        m = np.sqrt(s_m * df) * z[0]
        h = np.sqrt(s_h * df) * z[1]
        X[:, col], X[:, col + 1] = m + h, m - h
    return TrackRealisation(
        fs_hz=fs,
        n_samples=N,
        speed_m_s=V,
        wheelset_x_m=tuple(float(x) for x in np.asarray(wheelset_x_m, dtype=float)),
        lags_s=tau,
        names=input_names(tau.size),
        f_hz=f,
        coefficients=X,
        target=B,
        spectrum=spec.name,
        amplitudes=amplitudes,
        seed=seed if not isinstance(seed, np.random.Generator) else "generator",
        adjustments=tuple(S.adjustments),
    )


def realisation_for(
    model,
    length_m: float,
    *,
    track: str | None = None,
    seed=None,
    fs_hz: float = DEFAULT_FS_HZ,
    amplitudes: str = "random-phase",
) -> TrackRealisation:
    """The realisation a :class:`ridecore.Model` runs on: its speed, its wheelset
    positions, and its design's track spectrum (``track`` overrides the name) and
    cross-spectrum settings, as :func:`ridecore.evaluate` uses them."""
    design = getattr(model, "design", None)
    if design is None:
        raise ParameterError("model: expected a Model built by build_model (with its design), got none")
    s = design.settings
    return track_realisation(
        s.track if track is None else track,
        model.speed_m_s,
        length_m,
        model.wheelset_x_m,
        fs_hz=fs_hz,
        seed=seed,
        amplitudes=amplitudes,
        vertical_cross=s.vertical_cross,
        lateral_cross=s.lateral_cross,
        gamma_max=s.gamma_max,
    )
