"""Input spectral matrix of the wheel-rail irregularities of a multi-wheelset vehicle.

Input vector, per wheelset i = 1 … n_w (leading first), all in m:

    q = [w1_z_L, w1_z_R, w1_y_L, w1_y_R, w2_z_L, …]

(vertical unevenness left/right, lateral alignment left/right). Wheelset i at
longitudinal position x_i (m, positive forward) sees the profile of the leading
wheelset delayed by τ_i = (x_1 − x_i)/V: q_i(t) = q_1(t − τ_i).

Sign convention of the spectral matrix: with harmonic inputs q(t) = Q e^{iωt}
(the paper's eq. 8), Q_i = Q_1 e^{−iωτ_i}, and

    S_ij(ω) = E[Q_i Q_j*] (one-sided, per Hz) = S⁰_ab(f) · exp(−iω(τ_i − τ_j)),

where S⁰_ab is the real single-wheelset auto/cross PSD of the two rails/directions
involved (vertical ⟂ lateral). S is Hermitian, and for a response y = H q (H of
shape (n_out, n_in)) the output PSD is S_yy = H S Hᴴ (the paper's eq. 14 with the
transpose read as the conjugate transpose). Note that scipy.signal.csd(x, y)
estimates E[X* Y], i.e. S_yx in this convention.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .._validation import (
    ParameterError,
    SpectrumError,
    as_float_array,
    check_choice,
    check_finite,
    check_name,
    check_positive,
)
from ._spectra import (
    TWO_PI,
    PaperPowerLaw,
    TrackPSD,
    TrackSpectrum,
    as_spectrum,
    check_frequencies,
    temporal_psd,
)

__all__ = [
    "CROSS_OPTIONS",
    "InputPSD",
    "input_spectral_matrix",
    "wheelset_lags",
    "input_names",
    "check_coherence",
]

#: resolutions for a left/right cross-PSD, see :func:`input_spectral_matrix`
CROSS_OPTIONS = ("as-given", "coherence-limit", "swap", "uncorrelated")

_HERMITIAN_RTOL = 1e-12  # relative asymmetry allowed: a few ulps of the largest entry
_COHERENCE_RTOL = 1e-9  # |S_ij|² ≤ S_ii S_jj (1 + 1e-9): exact coherence 1 must pass
_EIG_RTOL = 1e-9  # smallest eigenvalue ≥ −1e-9·largest: rank-deficient (coherent) is PSD


def wheelset_lags(wheelset_x_m, speed_m_s: float) -> np.ndarray:
    """Time lags τ_i = (x_1 − x_i)/V of each wheelset behind the leading one, s.

    ``wheelset_x_m`` (n_w,) longitudinal positions in m, positive forward, leading
    wheelset first (strictly decreasing); ``speed_m_s`` V > 0 in m/s. Returns
    (n_w,) lags in s, τ_1 = 0 and τ_i > 0 for trailing wheelsets, so that
    q_i(t) = q_1(t − τ_i).
    """
    x = as_float_array(wheelset_x_m, "wheelset_x_m", "m", ndim=1)
    V = check_positive(speed_m_s, "speed_m_s", "m/s")
    if x.size == 0:
        raise ParameterError("wheelset_x_m: expected at least one wheelset position in m, got none")
    if x.size > 1 and not np.all(np.diff(x) < 0.0):
        raise ParameterError(
            "wheelset_x_m: expected strictly decreasing positions in m (leading wheelset "
            f"first, positive forward), got {np.array2string(x, precision=4)} m"
        )
    return (x[0] - x) / V


def input_names(n_wheelsets: int) -> tuple[str, ...]:
    """Names (4·n_w,) of the inputs: ``w{i}_z_L, w{i}_z_R, w{i}_y_L, w{i}_y_R``, i = 1…n_w."""
    return tuple(
        f"w{i + 1}_{d}_{s}" for i in range(int(n_wheelsets)) for d in ("z", "y") for s in "LR"
    )


_NAME_RE = re.compile(r"^w(\d+)_([zy])_([LR])$")
_DIRECTION = {"z": "vertical", "y": "lateral"}
_SIDE = {"L": "left", "R": "right"}


def _describe_pair(a: str, b: str) -> str:
    """Human words for an input pair, e.g. "lateral left/right" for w1_y_L, w1_y_R."""
    ma, mb = _NAME_RE.match(a), _NAME_RE.match(b)
    if ma and mb:
        if ma[1] == mb[1] and ma[2] == mb[2]:
            return f"{_DIRECTION[ma[2]]} {_SIDE[ma[3]]}/{_SIDE[mb[3]]}"
        return (f"wheelset {ma[1]} {_DIRECTION[ma[2]]} {_SIDE[ma[3]]} / "
                f"wheelset {mb[1]} {_DIRECTION[mb[2]]} {_SIDE[mb[3]]}")
    return f"{a}/{b}"


def _where(f_hz, k: int, unit: str = "Hz") -> str:
    return f"{f_hz[k]:.3g} {unit}" if f_hz is not None else f"frequency index {k}"


def check_coherence(S, f_hz=None, names=None, *, hint: str | None = None,
                    f_unit: str = "Hz") -> None:
    """Raise SpectrumError unless S is a valid input spectral matrix at every frequency.

    ``S`` (n_freq, n, n), complex or real, a one-sided PSD matrix (e.g. m²/Hz);
    ``f_hz`` (n_freq,) in Hz and ``names`` (n,) only word the message; ``hint`` is
    appended to it (e.g. which model parameter causes the violation); ``f_unit``
    names the unit of ``f_hz`` in messages (e.g. "cycle/m" for a spatial axis).

    Checks, in order, at every frequency (vectorised over the frequency axis):

    1. finite entries;
    2. Hermitian, |S − Sᴴ| ≤ 1e-12·max|S| (relative);
    3. real non-negative auto-PSDs S_ii ≥ 0;
    4. pairwise coherence γ²_ij = |S_ij|²/(S_ii S_jj) ≤ 1, i.e.
       |S_ij|² ≤ S_ii·S_jj·(1 + 1e-9) — the Cauchy–Schwarz bound of E[Q_i Q_j*]
       (Bendat & Piersol, coherence function); the message names the pair, the
       frequency of the largest γ² and its value;
    5. positive semi-definite, λ_min ≥ −1e-9·λ_max (pairwise bounds alone are not
       sufficient for three or more inputs).
    """
    S = np.asarray(S)
    if S.ndim != 3 or S.shape[1] != S.shape[2]:
        raise ParameterError(f"S: expected an array of shape (n_freq, n, n), got shape {S.shape}")
    nf, n, _ = S.shape
    if f_hz is not None:
        f_hz = np.asarray(f_hz, dtype=float)
        if f_hz.shape != (nf,):
            raise ParameterError(
                f"f_hz: expected shape ({nf},) to match S, got shape {f_hz.shape}"
            )
    if names is None:
        names = tuple(f"input {i}" for i in range(n))
    elif len(names) != n:
        raise ParameterError(f"names: expected {n} input names to match S, got {len(names)}")
    suffix = f"; {hint}" if hint else ""

    if not np.all(np.isfinite(S)):
        k = int(np.argmax(~np.all(np.isfinite(S), axis=(1, 2))))
        raise SpectrumError(
            f"input spectral matrix: expected finite entries, got non-finite values at "
            f"{_where(f_hz, k, f_unit)}{suffix}"
        )
    scale = np.max(np.abs(S), axis=(1, 2))  # (n_freq,)
    asym = np.max(np.abs(S - np.conj(np.swapaxes(S, 1, 2))), axis=(1, 2))
    bad = asym > _HERMITIAN_RTOL * scale
    if np.any(bad):
        k = int(np.argmax(np.where(bad, asym / np.where(scale > 0, scale, 1.0), -1.0)))
        D = np.abs(S[k] - np.conj(S[k].T))
        i, j = np.unravel_index(int(np.argmax(D)), D.shape)
        raise SpectrumError(
            f"input spectral matrix: expected Hermitian S = S^H to {_HERMITIAN_RTOL:g} relative, "
            f"got relative asymmetry {asym[k] / scale[k]:.3g} at {_where(f_hz, k, f_unit)} "
            f"(inputs {names[i]!r}, {names[j]!r}){suffix}"
        )
    d = np.real(np.diagonal(S, axis1=1, axis2=2))  # (n_freq, n)
    if np.any(d < 0.0):
        k, i = np.unravel_index(int(np.argmin(d)), d.shape)
        raise SpectrumError(
            f"auto-PSD of input {names[i]!r}: expected >= 0, got {d[k, i]:.3g} at "
            f"{_where(f_hz, k, f_unit)}{suffix}"
        )
    mag2 = np.abs(S) ** 2
    bound = d[:, :, None] * d[:, None, :]  # S_ii S_jj, (n_freq, n, n)
    excess = mag2 > bound * (1.0 + _COHERENCE_RTOL)
    if np.any(excess):
        with np.errstate(divide="ignore", invalid="ignore"):
            coh = np.where(excess, mag2 / bound, 0.0)  # inf where an auto-PSD is 0
        k, i, j = np.unravel_index(int(np.argmax(coh)), coh.shape)
        i, j = min(i, j), max(i, j)
        count = int(np.count_nonzero(excess[:, i, j]))
        span = ""
        if f_hz is not None:
            fk = f_hz[excess[:, i, j]]
            span = f", {fk.min():.3g}-{fk.max():.3g} {f_unit}"
        raise SpectrumError(
            f"{_describe_pair(names[i], names[j])} coherence {coh[k, i, j]:.3g} at "
            f"{_where(f_hz, k, f_unit)} exceeds 1 (inputs {names[i]!r}, {names[j]!r}: expected "
            f"|S_ij|^2 <= S_ii*S_jj, got coherence > 1 at {count} of {nf} frequencies{span})"
            f"{suffix}"
        )
    # Pairwise bounds do not guarantee a PSD matrix for n ≥ 3; the eigenvalues do.
    lam = np.linalg.eigvalsh(0.5 * (S + np.conj(np.swapaxes(S, 1, 2))))  # (n_freq, n)
    lam_max = np.max(np.abs(lam), axis=1)
    neg = lam[:, 0] < -_EIG_RTOL * lam_max
    if np.any(neg):
        k = int(np.argmin(lam[:, 0] / np.where(lam_max > 0, lam_max, 1.0)))
        raise SpectrumError(
            "input spectral matrix: expected positive semi-definite, got smallest eigenvalue "
            f"{lam[k, 0]:.3g} (largest {lam_max[k]:.3g}) at {_where(f_hz, k, f_unit)}{suffix}"
        )


def _check_gamma_max(gamma_max: float) -> float:
    g = check_finite(gamma_max, "gamma_max", "1 (coherence magnitude)")
    if not 0.0 <= g <= 1.0:
        raise ParameterError(
            f"gamma_max: expected a coherence magnitude in [0, 1], got {g:g}"
        )
    return g


def resolve_spectrum(spectrum, vertical_cross: str, lateral_cross: str) -> TrackSpectrum:
    """Apply the "swap" resolutions to a spectrum (other options act on arrays).

    "swap" exchanges the auto and cross (C, n) rows of a :class:`PaperPowerLaw`
    (see :meth:`PaperPowerLaw.swapped`); other models have no such reading.
    """
    spec = as_spectrum(spectrum)
    check_choice(vertical_cross, "vertical_cross", CROSS_OPTIONS)
    check_choice(lateral_cross, "lateral_cross", CROSS_OPTIONS)
    for direction, option in (("vertical", vertical_cross), ("lateral", lateral_cross)):
        if option == "swap":
            if not isinstance(spec, PaperPowerLaw):
                raise ParameterError(
                    f"{direction}_cross: expected 'swap' only for a PaperPowerLaw spectrum "
                    f"(auto/cross table rows), got spectrum {spec.name!r}"
                )
            spec = spec.swapped(direction)
    return spec


def limit_cross(auto, cross, option: str, gamma_max: float):
    """Resolve a real L/R cross-PSD against its auto-PSD (same units, any shape).

    "as-given" and "swap" (already applied to the spectrum) return ``cross``
    unchanged; "uncorrelated" returns zeros; "coherence-limit" clips
    |cross| ≤ gamma_max·sqrt(S_LL·S_RR) = gamma_max·auto (S_LL = S_RR), keeping the
    sign. Returns (cross, clipped) with ``clipped`` a bool array of the shape of
    ``auto`` (True where the value was changed by the clip).
    """
    auto = np.asarray(auto, dtype=float)
    cross = np.asarray(cross, dtype=float)
    clipped = np.zeros(auto.shape, dtype=bool)
    if option == "uncorrelated":
        return np.zeros_like(cross), clipped
    if option == "coherence-limit":
        limit = gamma_max * auto
        clipped = np.abs(cross) > limit
        return np.where(clipped, np.sign(cross) * limit, cross), clipped
    return cross, clipped


def _readonly(a: np.ndarray) -> np.ndarray:
    """``a`` made read-only in place: for arrays this module has just created."""
    a.setflags(write=False)
    return a


def _readonly_copy(a: np.ndarray) -> np.ndarray:
    """``a`` if already read-only (e.g. ridecore's cached frequency grid), else a
    read-only copy: for arrays that may be the caller's own, whose flags must not
    change and whose later edits must not reach the result."""
    return a if not a.flags.writeable else _readonly(a.copy())


@dataclass(frozen=True, eq=False)
class InputPSD:
    """Input spectral matrix of a vehicle's wheel-rail irregularities.

    Frozen, and every array in it (those of :attr:`track` too) is read-only:
    ridecore caches one InputPSD per track, speed and grid and hands the same
    object to every design of a study.

    Attributes
    ----------
    S : complex array (n_freq, n_in, n_in), m²/Hz, one-sided;
        S_ij = E[Q_i Q_j*] = S⁰_ab(f)·exp(−iω(τ_i − τ_j)) (module docstring).
    names : tuple (n_in,), ``w{i}_z_L, w{i}_z_R, w{i}_y_L, w{i}_y_R`` per wheelset.
    f_hz : (n_freq,) Hz.
    speed_m_s : V, m/s.
    wheelset_x_m : (n_w,) m, positive forward, leading first.
    lags_s : (n_w,) τ_i = (x_1 − x_i)/V, s.
    track : :class:`TrackPSD` of one wheelset after the cross-PSD resolutions.
    clipped_vertical, clipped_lateral : bool (n_freq,), where "coherence-limit" clipped.
    adjustments : tuple of str, one line per resolution that changed the spectrum.
    """

    S: np.ndarray
    names: tuple[str, ...]
    f_hz: np.ndarray
    speed_m_s: float
    wheelset_x_m: np.ndarray
    lags_s: np.ndarray
    track: TrackPSD
    clipped_vertical: np.ndarray
    clipped_lateral: np.ndarray
    adjustments: tuple[str, ...]

    def index(self, name: str) -> int:
        """Position of input ``name`` along the last two axes of :attr:`S`."""
        return self.names.index(check_name(name, self.names, what="input"))


def _clip_note(direction: str, clipped: np.ndarray, f: np.ndarray, V: float,
               gamma_max: float) -> str | None:
    if not np.any(clipped):
        return None
    fk = f[clipped]
    om_c = fk / V  # spatial frequency in cycle/m = f/V
    return (
        f"{direction}_cross clipped to coherence magnitude {gamma_max:g} at "
        f"{int(clipped.sum())} of {f.size} frequencies, {fk.min():.3g}-{fk.max():.3g} Hz "
        f"(Omega {om_c.min():.3g}-{om_c.max():.3g} cycle/m)"
    )


def input_spectral_matrix(
    spectrum: str | TrackSpectrum,
    f_hz,
    speed_m_s: float,
    wheelset_x_m,
    *,
    lateral_cross: str = "as-given",
    vertical_cross: str = "as-given",
    gamma_max: float = 1.0,
) -> InputPSD:
    """Input spectral matrix S (n_freq, 4·n_w, 4·n_w), m²/Hz, of an n_w-wheelset vehicle.

    Governing relations: per-rail temporal PSDs G(f) = S(2πf/V)·2π/V
    (:func:`temporal_psd`), block per wheelset pair

        S_(i,j) = exp(−iω(τ_i − τ_j)) · blockdiag([[G_v, G_vx], [G_vx, G_v]],
                                                  [[G_l, G_lx], [G_lx, G_l]])

    with ω = 2πf, τ_i = (x_1 − x_i)/V and S_ij = E[Q_i Q_j*] for q = Q e^{iωt}
    (module docstring; the paper's eqs. 5, 8 and 14 and Table 6 for the default
    track). Vertical and lateral irregularities are uncorrelated.

    Parameters
    ----------
    spectrum : TrackSpectrum or registry name (:data:`TRACK_SPECTRA`).
    f_hz : (n_freq,) positive, strictly increasing, Hz.
    speed_m_s : V > 0, m/s.
    wheelset_x_m : (n_w,) wheelset positions, m, positive forward, leading first.
    lateral_cross, vertical_cross : how to treat the left/right cross-PSD —
        "as-given" use it as the model gives it (raises SpectrumError where the
        coherence exceeds 1, e.g. the paper's lateral row); "coherence-limit" clip
        |S_LR| to gamma_max·sqrt(S_LL·S_RR) and report where (:attr:`InputPSD.adjustments`);
        "swap" read a :class:`PaperPowerLaw`'s auto and cross rows swapped;
        "uncorrelated" set S_LR = 0.
    gamma_max : coherence magnitude bound in [0, 1] for "coherence-limit"; 1.0 means
        fully coherent rails where the model asks for more.

    Returns
    -------
    :class:`InputPSD`; :func:`check_coherence` has passed on its S.
    """
    spec = resolve_spectrum(spectrum, vertical_cross, lateral_cross)
    g = _check_gamma_max(gamma_max)
    f = check_frequencies(f_hz)
    V = check_positive(speed_m_s, "speed_m_s", "m/s")
    tau = wheelset_lags(wheelset_x_m, V)
    x = np.asarray(wheelset_x_m, dtype=float)
    tp = temporal_psd(spec, f, V)

    vx, clip_v = limit_cross(tp.vertical, tp.vertical_cross, vertical_cross, g)
    lx, clip_l = limit_cross(tp.lateral, tp.lateral_cross, lateral_cross, g)
    # read-only from here on (the result may be cached and shared, see InputPSD);
    # f and x may be the caller's arrays: read-only copies, their flags untouched
    f, x = _readonly_copy(f), _readonly_copy(x)
    for a in (tau, tp.vertical, tp.lateral, vx, lx, clip_v, clip_l):
        _readonly(a)
    track = TrackPSD(f_hz=f, speed_m_s=V, vertical=tp.vertical, vertical_cross=vx,
                     lateral=tp.lateral, lateral_cross=lx, spectrum=spec)
    notes = [n for n in (_clip_note("vertical", clip_v, f, V, g),
                         _clip_note("lateral", clip_l, f, V, g)) if n]
    for direction, option in (("vertical", vertical_cross), ("lateral", lateral_cross)):
        if option in ("swap", "uncorrelated"):
            notes.append(f"{direction}_cross: {option}")

    # Single-wheelset 4x4 block B (n_freq, 4, 4): [z_L, z_R, y_L, y_R], real.
    nf = f.size
    B = np.zeros((nf, 4, 4))
    B[:, 0, 0] = B[:, 1, 1] = tp.vertical
    B[:, 0, 1] = B[:, 1, 0] = vx
    B[:, 2, 2] = B[:, 3, 3] = tp.lateral
    B[:, 2, 3] = B[:, 3, 2] = lx
    # Phase P_ij = exp(−iω(τ_i − τ_j)) (n_freq, n_w, n_w); S = kron(P, B) per frequency,
    # written as one broadcast product so there is no loop over frequencies.
    omega = TWO_PI * f
    P = np.exp(-1j * omega[:, None, None] * (tau[None, :, None] - tau[None, None, :]))
    nw = tau.size
    S = (P[:, :, None, :, None] * B[:, None, :, None, :]).reshape(nf, 4 * nw, 4 * nw)
    names = input_names(nw)

    # Check each direction of the leading wheelset first so that a violation names
    # the model rows that cause it; then the whole matrix (delays keep |S_ij|).
    for direction, option, sl in (("vertical", vertical_cross, slice(0, 2)),
                                  ("lateral", lateral_cross, slice(2, 4))):
        check_coherence(S[:, sl, sl], f, names[sl],
                        hint=_coherence_hint(spec, direction, option))
    check_coherence(S, f, names)
    _readonly(S)
    return InputPSD(S=S, names=names, f_hz=f, speed_m_s=V, wheelset_x_m=x, lags_s=tau,
                    track=track, clipped_vertical=clip_v, clipped_lateral=clip_l,
                    adjustments=tuple(notes))


def _coherence_hint(spec: TrackSpectrum, direction: str, option: str) -> str:
    """Text saying which parameters make the coherence exceed 1 and what to choose."""
    if isinstance(spec, PaperPowerLaw):
        cause = spec.describe(direction)
    else:
        cause = f"the {direction} cross-PSD of spectrum {spec.name!r} exceeds its auto-PSD"
    fixes = [o for o in CROSS_OPTIONS if o not in (option, "as-given")]
    if not isinstance(spec, PaperPowerLaw):
        fixes = [o for o in fixes if o != "swap"]
    listed = ", ".join(repr(o) for o in fixes[:-1])
    listed = f"{listed} or {fixes[-1]!r}" if listed else repr(fixes[-1])
    return f"{cause}; instead of {direction}_cross={option!r} use {listed}"
