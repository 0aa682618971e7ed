"""EN 12299:2009 ride comfort for railway passengers from weighted acceleration records.

Edition: EN 12299:2009 (the edition the repository's N_MV cites); what the 2024
revision changes, and the verification status of every constant, is in
docs/STANDARDS.md. [V] = checked against a cited public source, [R] = recalled,
not checked against the standard's text.

Records are weighted accelerations in m/s² of shape (..., n_samples), batch
axes first and time last, at ``fs_hz`` — weighted with the EN 12299 weightings
of :data:`EN12299_WEIGHTING` (the names of :func:`ridecore.iso2631.weighting`;
:func:`ridecore.timedomain.weighted_record` applies them to raw records).

- Mean comfort (clause 6): r.m.s. over consecutive 5 s blocks, their 95th (or
  50th) percentile over each 5 min period (60 blocks), then
  N_MV = 6·√(a_XP95² + a_YP95² + a_ZP95²) (the formula of
  :func:`ridecore.iso2631.mean_comfort_nmv`), N_VA (seated) and N_VD (standing).
- Continuous comfort C_Cx, C_Cy, C_Cz: the 5 s running r.m.s. (its history and
  its 95th percentile).
- Comfort on curve transitions P_CT and on discrete events P_DE, % of passengers
  declaring discomfort, from the quantities the standard defines;
  :func:`curve_transition_signals` forms P_CT's inputs from records (the low-pass
  filter of the lateral acceleration and the roll velocity, and the jerk over 1 s).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .._lazy import signal
from .._validation import ParameterError, as_float_array, check_choice, check_positive
from ._indices import mean_comfort_nmv
from ._running import _record, running_rms

__all__ = [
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
]

#: Weighting of each EN 12299:2009 measurement (6.5.3): floor and seat pan x, y
#: Wd; floor and seat pan z Wb (the EN 12299 Wb, [V] two public implementations,
#: see ridecore.iso2631._weighting); backrest x Wc.
EN12299_WEIGHTING = MappingProxyType({
    "floor_x": "Wd", "floor_y": "Wd", "floor_z": "Wb_en12299",
    "seat_y": "Wd", "seat_z": "Wb_en12299", "backrest_x": "Wc",
})
#: r.m.s. interval of the mean comfort, s ([R] EN 12299:2009 6.6.2; [V] credwood/ride_comfort).
BLOCK_S = 5.0
#: evaluation period of one mean comfort value: 60 blocks of 5 s ([R] EN 12299:2009 6.6.3).
PERIOD_S = 300.0
#: running r.m.s. window of the continuous comfort, s ([R] EN 12299:2009 6.7.1; comfpy's 5 s).
CC_WINDOW_S = 5.0

# N_VA = 4 a_ZP95^Wb + 2 √(a_YA95^Wd² + a_ZA95^Wb²) + 4 a_XD95^Wc
# [V] credwood/ride_comfort analysis/metrics.py (compute_nva); [R] EN 12299:2009 6.7.3.
_NVA_FLOOR_Z, _NVA_SEAT, _NVA_BACK_X = 4.0, 2.0, 4.0
# N_VD = 3 √(16 a_XP50² + 4 a_YP50² + a_ZP50²) + 5 a_YP95
# [V] credwood/ride_comfort analysis/metrics.py (compute_nvd); [R] EN 12299:2009 6.7.3.
_NVD_ROOT, _NVD_X2, _NVD_Y2, _NVD_Z2, _NVD_Y95 = 3.0, 16.0, 4.0, 1.0, 5.0

#: P_CT = max(A ÿ + B y⃛ − C, 0) + D φ̇^E in %, ÿ in m/s², y⃛ in m/s³, φ̇ in °/s:
#: [R] EN 12299:2009 7.7 (from ERRI B 153 / the tilting-train tests), recalled,
#: not checked against the standard; A in %/(m/s²), B in %/(m/s³), C in %,
#: D in %/(°/s)^E, E dimensionless.
PCT_CONSTANTS = MappingProxyType({
    "standing": MappingProxyType({"A": 28.54, "B": 20.69, "C": 11.1, "D": 0.185, "E": 2.283}),
    "seated": MappingProxyType({"A": 8.97, "B": 9.68, "C": 5.9, "D": 0.120, "E": 1.626}),
})
#: P_DE = max(a ÿ_p + b |ÿ_m| − c, 0) in %, standing passengers only: [R] EN 12299:2009
#: 8.7, recalled, not checked; a, b in %/(m/s²), c in %.
PDE_CONSTANTS = MappingProxyType({"a": 16.62, "b": 27.01, "c": 37.0})
_POSTURES = tuple(PCT_CONSTANTS)
#: P_CT's low-pass of the lateral acceleration and the roll velocity: cut-off, Hz, and
#: Butterworth order, applied forward and backward (zero phase: |H|², -6 dB at the
#: cut-off, no lag against the chainage).  **Assumption [R]**: EN 12299:2009 7.x
#: specifies a low-pass whose order and cut-off could not be confirmed from a public
#: source; 0.3 Hz is the value commonly cited for curving comfort (CEN/TR and prEN
#: 12299 texts, the ERRI B 153 tests), the order and the zero-phase use are ours
#: (docs/STANDARDS.md 3.3)
PCT_LOWPASS_HZ = 0.3
PCT_LOWPASS_ORDER = 2
#: interval of the jerk: the change of the filtered acceleration over 1 s, centred, s ([R])
PCT_JERK_S = 1.0


def block_rms(a_w, fs_hz: float, *, block_s: float = BLOCK_S, name: str = "a_w") -> np.ndarray:
    """r.m.s. of consecutive, non-overlapping blocks of block_s (the 5 s values).

    a_w (..., N) weighted, m/s²; returns (..., N // n) with n = round(block_s fs),
    m/s²; a trailing partial block is dropped (the standard uses whole blocks);
    a record shorter than one block is refused.
    """
    a, fs = _record(a_w, fs_hz, name)
    n = round(check_positive(block_s, "block_s", "s") * fs)
    k = a.shape[-1] // n if n > 0 else 0
    if k == 0:
        raise ParameterError(
            f"{name}: expected a record of at least one {block_s:g} s block, got "
            f"{a.shape[-1] / fs:g} s ({a.shape[-1]} samples at {fs:g} Hz)"
        )
    blocks = a[..., : k * n].reshape(a.shape[:-1] + (k, n))
    return np.sqrt(np.mean(np.square(blocks), axis=-1))


def period_percentile(values, q: float, *, per_period: int = round(PERIOD_S / BLOCK_S),
                      name: str = "values") -> np.ndarray:
    """q-th percentile (0-100) of each whole period of ``per_period`` consecutive
    values (..., n) -> (..., n // per_period), same unit; a partial period is
    dropped, fewer than ``per_period`` values are refused. Linear interpolation
    between order statistics (numpy's default; the standard's choice is [R])."""
    v = as_float_array(values, name, "m/s²")
    k = v.shape[-1] // per_period
    if k == 0:
        raise ParameterError(
            f"{name}: expected at least {per_period} block values (one {PERIOD_S:g} s period of "
            f"{BLOCK_S:g} s blocks), got {v.shape[-1]} (a record of {v.shape[-1] * BLOCK_S:g} s)"
        )
    p = v[..., : k * per_period].reshape(v.shape[:-1] + (k, per_period))
    return np.percentile(p, q, axis=-1)


def _p(a_w, fs_hz: float, q: float, name: str) -> np.ndarray:
    """q-th percentile per 5 min period of the 5 s r.m.s. values of a_w, m/s²."""
    return period_percentile(block_rms(a_w, fs_hz, name=name), q, name=name)


@dataclass(frozen=True)
class MeanComfort:
    """One EN 12299 mean comfort index per whole 5 min period.

    method: "N_MV" (standard), "N_VA" (complete, seated) or "N_VD" (complete,
    standing); index: (..., n_periods), dimensionless; percentiles: the
    intermediate a_…95 / a_…50 values, each (..., n_periods), m/s², named as in
    the standard (a_XP95: floor x 95th percentile, A: seat pan, D: backrest);
    period_s, block_s: s.
    """

    method: str
    index: np.ndarray
    percentiles: dict
    period_s: float = PERIOD_S
    block_s: float = BLOCK_S

    def to_dict(self) -> dict:
        return {"method": self.method, "index": np.asarray(self.index).tolist(),
                "percentiles": {k: np.asarray(v).tolist() for k, v in self.percentiles.items()},
                "period_s": self.period_s, "block_s": self.block_s}


def mean_comfort_standard(a_xp, a_yp, a_zp, fs_hz: float) -> MeanComfort:
    """N_MV, the mean comfort standard method at the floor (EN 12299:2009 6.7.2).

    a_xp, a_yp : array_like, (..., N)  floor x, y weighted with Wd, m/s²
    a_zp : array_like, (..., N)        floor z weighted with Wb (EN 12299), m/s²
    fs_hz : float                      sample rate, Hz

    Returns N_MV = 6 √(a_XP95² + a_YP95² + a_ZP95²) per 5 min period, from the
    95th percentiles of the 60 consecutive 5 s r.m.s. values of each period.
    """
    p = {"a_XP95": _p(a_xp, fs_hz, 95, "a_xp"), "a_YP95": _p(a_yp, fs_hz, 95, "a_yp"),
         "a_ZP95": _p(a_zp, fs_hz, 95, "a_zp")}
    return MeanComfort("N_MV", np.asarray(mean_comfort_nmv(*p.values())), p)


def mean_comfort_seated(a_zp, a_ya, a_za, a_xd, fs_hz: float) -> MeanComfort:
    """N_VA, the complete method for a seated passenger (EN 12299:2009 6.7.3).

    a_zp (..., N): floor z, Wb; a_ya, a_za: seat pan y (Wd) and z (Wb);
    a_xd: backrest x (Wc); m/s², at fs_hz (Hz). Returns, per 5 min period,
    N_VA = 4 a_ZP95 + 2 √(a_YA95² + a_ZA95²) + 4 a_XD95.
    """
    p = {"a_ZP95": _p(a_zp, fs_hz, 95, "a_zp"), "a_YA95": _p(a_ya, fs_hz, 95, "a_ya"),
         "a_ZA95": _p(a_za, fs_hz, 95, "a_za"), "a_XD95": _p(a_xd, fs_hz, 95, "a_xd")}
    n = (_NVA_FLOOR_Z * p["a_ZP95"] + _NVA_SEAT * np.hypot(p["a_YA95"], p["a_ZA95"])
         + _NVA_BACK_X * p["a_XD95"])
    return MeanComfort("N_VA", n, p)


def standing_comfort_index(a_xp50, a_yp50, a_zp50, a_yp95):
    """N_VD = 3 √(16 a_XP50² + 4 a_YP50² + a_ZP50²) + 5 a_YP95 (EN 12299:2009 6.7.3) from
    the floor percentiles (m/s², any broadcastable shapes): the one owner of the formula,
    for records (:func:`mean_comfort_standing`) and spectra (ridecore.evaluate)."""
    root = np.sqrt(_NVD_X2 * np.square(a_xp50) + _NVD_Y2 * np.square(a_yp50) + _NVD_Z2 * np.square(a_zp50))
    return _NVD_ROOT * root + _NVD_Y95 * np.asarray(a_yp95)


def mean_comfort_standing(a_xp, a_yp, a_zp, fs_hz: float) -> MeanComfort:
    """N_VD, the complete method for a standing passenger (EN 12299:2009 6.7.3).

    a_xp, a_yp (..., N): floor x, y, Wd; a_zp: floor z, Wb; m/s², at fs_hz (Hz).
    Returns, per 5 min period,
    N_VD = 3 √(16 a_XP50² + 4 a_YP50² + a_ZP50²) + 5 a_YP95.
    """
    p = {"a_XP50": _p(a_xp, fs_hz, 50, "a_xp"), "a_YP50": _p(a_yp, fs_hz, 50, "a_yp"),
         "a_ZP50": _p(a_zp, fs_hz, 50, "a_zp"), "a_YP95": _p(a_yp, fs_hz, 95, "a_yp")}
    return MeanComfort("N_VD", standing_comfort_index(p["a_XP50"], p["a_YP50"], p["a_ZP50"], p["a_YP95"]), p)


@dataclass(frozen=True)
class ContinuousComfort:
    """EN 12299 continuous comfort C_C of one axis.

    t_s (n,): time of each value (end of its window), s; c_c (..., n): the 5 s
    running r.m.s. sampled every step_s, m/s²; c_c95 (...): its 95th
    percentile over the whole record, m/s²; window_s, step_s: s.
    """

    t_s: np.ndarray
    c_c: np.ndarray
    c_c95: np.ndarray | float
    window_s: float
    step_s: float

    def to_dict(self) -> dict:
        return {"t_s": self.t_s.tolist(), "c_c": self.c_c.tolist(),
                "c_c95": np.asarray(self.c_c95).tolist(), "window_s": self.window_s,
                "step_s": self.step_s}


def continuous_comfort(a_w, fs_hz: float, *, window_s: float = CC_WINDOW_S,
                       step_s: float = 1.0) -> ContinuousComfort:
    """Continuous comfort C_C: the running r.m.s. over window_s (5 s) of a
    weighted floor acceleration (x, y: Wd; z: Wb), EN 12299:2009 6.7.1.

    a_w (..., N), m/s², at fs_hz (Hz); step_s: spacing of the returned history,
    s (the running r.m.s. is computed at every sample, then every
    round(step_s fs)-th value is kept; the 95th percentile uses every sample).
    """
    r = running_rms(a_w, fs_hz, tau_s=window_s)
    fs = float(fs_hz)
    n_win = round(window_s * fs)
    step = max(1, round(check_positive(step_s, "step_s", "s") * fs))
    idx = np.arange(0, r.shape[-1], step)
    p95 = np.percentile(r, 95, axis=-1)
    return ContinuousComfort(
        t_s=(idx + n_win) / fs, c_c=r[..., idx],
        c_c95=float(p95) if np.ndim(p95) == 0 else p95,
        window_s=n_win / fs, step_s=step / fs,
    )


def _nonneg(x, name: str, unit: str) -> np.ndarray:
    a = as_float_array(x, name, unit)
    if np.any(a < 0):
        raise ParameterError(
            f"{name}: expected a non-negative maximum of an absolute value in {unit}, got "
            f"{float(a.min()):g} {unit}"
        )
    return a


def curve_transition_comfort(lat_acc_max_m_s2, lat_jerk_max_m_s3, roll_rate_max_rad_s,
                             posture: str = "standing"):
    """Comfort on curve transitions P_CT, % of passengers declaring discomfort.

    Parameters
    ----------
    lat_acc_max_m_s2 : array_like
        ÿ_max, the largest absolute lateral carbody acceleration over the
        transition, m/s² (in the standard: low-pass filtered, [R]).
    lat_jerk_max_m_s3 : array_like
        y⃛_max, the largest absolute lateral jerk over the transition, m/s³.
    roll_rate_max_rad_s : array_like
        φ̇_max, the largest absolute carbody roll velocity, rad/s (SI; converted
        to the standard's °/s, the unit of D and E).
    posture : {"standing", "seated"}
        Which constants of :data:`PCT_CONSTANTS`.

    Returns
    -------
    float or ndarray, broadcast shape
        P_CT = max(A ÿ + B y⃛ − C, 0) + D φ̇^E, % ([R] EN 12299:2009 7.7).
    """
    posture = check_choice(posture, "posture", _POSTURES)
    c = PCT_CONSTANTS[posture]
    acc = _nonneg(lat_acc_max_m_s2, "lat_acc_max_m_s2", "m/s²")
    jerk = _nonneg(lat_jerk_max_m_s3, "lat_jerk_max_m_s3", "m/s³")
    roll_deg_s = np.degrees(_nonneg(roll_rate_max_rad_s, "roll_rate_max_rad_s", "rad/s"))
    p = np.maximum(c["A"] * acc + c["B"] * jerk - c["C"], 0.0) + c["D"] * roll_deg_s ** c["E"]
    return p[()] if p.ndim == 0 else p


def discrete_event_comfort(lat_acc_p2p_m_s2, lat_acc_mean_m_s2):
    """Comfort on discrete events P_DE, % of standing passengers declaring discomfort.

    lat_acc_p2p_m_s2 : ÿ_p, peak-to-peak lateral carbody acceleration over the
    event, m/s² (≥ 0); lat_acc_mean_m_s2 : ÿ_m, the mean (quasi-static)
    lateral acceleration around it, m/s² (its absolute value is used).
    Returns P_DE = max(a ÿ_p + b |ÿ_m| − c, 0), % ([R] EN 12299:2009 8.7;
    the standard defines it for standing passengers only).
    """
    c = PDE_CONSTANTS
    p2p = _nonneg(lat_acc_p2p_m_s2, "lat_acc_p2p_m_s2", "m/s²")
    mean = np.abs(as_float_array(lat_acc_mean_m_s2, "lat_acc_mean_m_s2", "m/s²"))
    p = np.maximum(c["a"] * p2p + c["b"] * mean - c["c"], 0.0)
    return p[()] if p.ndim == 0 else p



def pct_lowpass(x, fs_hz: float, *, cutoff_hz: float = PCT_LOWPASS_HZ,
                order: int = PCT_LOWPASS_ORDER, name: str = "x") -> np.ndarray:
    """P_CT's low-pass (the one owner of that filter): a Butterworth of ``order`` at
    ``cutoff_hz`` (Hz) applied forward and backward along the last axis (zero phase,
    DC gain 1; ``scipy.signal.sosfiltfilt``, odd extension at the ends).  x (..., N)
    in any unit, at fs_hz (Hz); returns (..., N) in that unit."""
    a, fs = _record(x, fs_hz, name)
    fc = check_positive(cutoff_hz, "cutoff_hz", "Hz")
    if fc >= fs / 2:
        raise ParameterError(f"cutoff_hz: expected below half the sample rate {fs / 2:g} Hz, got {fc:g} Hz")
    sos = signal.butter(int(order), fc, btype="low", output="sos", fs=fs)
    pad = 3 * (2 * len(sos) + 1)  # sosfiltfilt's default edge padding
    if a.shape[-1] <= pad:
        raise ParameterError(f"{name}: expected a record of more than {pad} samples for the P_CT low-pass, "
                             f"got {a.shape[-1]} at {fs:g} Hz")
    return signal.sosfiltfilt(sos, a, axis=-1)


@dataclass(frozen=True)
class CurveTransitionSignals:
    """P_CT's input signals (..., N) at fs_hz: lat_acc_m_s2 the low-passed lateral
    acceleration (m/s²), lat_jerk_m_s3 its change over jerk_s (m/s³), roll_rate_rad_s
    the low-passed roll velocity (rad/s); cutoff_hz (Hz), order, jerk_s (s)."""

    lat_acc_m_s2: np.ndarray
    lat_jerk_m_s3: np.ndarray
    roll_rate_rad_s: np.ndarray
    fs_hz: float
    cutoff_hz: float
    order: int
    jerk_s: float


def curve_transition_signals(lat_acc_m_s2, roll_rate_rad_s, fs_hz: float, *,
                             cutoff_hz: float = PCT_LOWPASS_HZ, order: int = PCT_LOWPASS_ORDER,
                             jerk_s: float = PCT_JERK_S) -> CurveTransitionSignals:
    """The signals P_CT reads, from records of the carbody (floor) lateral acceleration
    (m/s²) and roll velocity (rad/s), (..., N) at fs_hz (Hz): both low-passed by
    :func:`pct_lowpass`, and the jerk y⃛(t) = [ÿ(t + τ/2) − ÿ(t − τ/2)]/τ of the filtered
    acceleration over τ = jerk_s (s), the difference one-sided (over what is there) at
    the record's ends.  Their maxima over a transition are P_CT's inputs
    (:func:`curve_transition_comfort`)."""
    acc = pct_lowpass(lat_acc_m_s2, fs_hz, cutoff_hz=cutoff_hz, order=order, name="lat_acc_m_s2")
    roll = pct_lowpass(roll_rate_rad_s, fs_hz, cutoff_hz=cutoff_hz, order=order, name="roll_rate_rad_s")
    fs = float(fs_hz)
    n = max(1, round(check_positive(jerk_s, "jerk_s", "s") * fs))
    N = acc.shape[-1]
    k = np.arange(N)
    hi = np.minimum(k + (n - n // 2), N - 1)
    lo = np.maximum(k - n // 2, 0)
    jerk = (acc[..., hi] - acc[..., lo]) / ((hi - lo) / fs)
    return CurveTransitionSignals(acc, jerk, roll, fs, float(cutoff_hz), int(order), n / fs)
