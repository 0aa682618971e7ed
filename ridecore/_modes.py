"""Natural frequencies, damping ratios and the hunting critical speed.

Eigenvalues lam of the state matrix A (see ``ridecore._frf.state_matrix``):
undamped-equivalent natural frequency f_n = |lam|/(2 pi) and damping ratio
zeta = -Re(lam)/|lam| (Meirovitch, Fundamentals of Vibrations (2001), 7.14).
Each mode is labelled by the DoF that holds most of its modal kinetic energy
(|phi_j|^2 M_jj).  The hunting critical speed is the lowest speed at which an
eigenvalue crosses into the right half plane (Wickens 2003, ch. 5), found by a
speed sweep and bisection on the eigenvalues of the decoupled blocks (no
eigenvectors but at the end).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ._frf import instability_threshold, state_matrix

__all__ = ["Mode", "modes", "hunting_speed", "HuntingResult", "dof_label"]

_COORD_WORDS = {
    "z": "bounce",
    "y": "sway",
    "roll": "roll",
    "pitch": "pitch",
    "yaw": "yaw",
    "x": "longitudinal",
}
_BODY_WORDS = {
    "carbody": "carbody",
    "seat": "seat",
    "backrest": "seat back",
    "head": "head",
    "torso": "upper torso",
    "viscera": "viscera",
    "pelvis": "pelvis",
    "thigh": "upper leg",
}


def dof_label(dof: str) -> str:
    """Readable name of a DoF: 'carbody.z' -> 'carbody bounce', 'bogie_1.yaw' -> 'bogie 1 yaw'."""
    body, coord = dof.split(".")
    base, _, num = body.partition("_")
    word = _BODY_WORDS.get(body, base)
    if num:
        word = f"{base} {num}"
    cw = _COORD_WORDS[coord]
    if body in ("seat", "backrest", "head", "torso", "viscera", "pelvis", "thigh"):
        cw = {"z": "vertical", "y": "lateral", "x": "longitudinal"}[coord]
    return f"{word} {cw}"


@dataclass(frozen=True)
class Mode:
    """One mode: f_hz natural frequency (Hz), zeta damping ratio (1),
    dof dominant DoF, label its readable name, share its kinetic-energy share."""

    f_hz: float
    zeta: float
    dof: str
    label: str
    share: float

    def to_dict(self) -> dict:
        return asdict(self)


def modes(model, *, min_hz: float = 1e-6) -> list[Mode]:
    """All modes of an (unbatched) model, sorted by frequency.

    Real (over-damped) eigenvalues are listed once with zeta >= 1; complex pairs
    once (positive imaginary part).  Eigenvalues with |lam|/2pi below min_hz
    (free coordinates such as the head's longitudinal DoF) are skipped.
    """
    A = state_matrix(model.M, model.C, model.K)
    lam, V = np.linalg.eig(A)
    n = model.n_dof
    Mdiag = np.diag(model.M)
    out = []
    for k in range(lam.size):
        lk = lam[k]
        if lk.imag < 0 or abs(lk) / (2 * np.pi) < min_hz:
            continue
        phi = V[:n, k]
        # kinetic-energy share: velocity amplitude |lam phi| weighted by the mass
        e = np.abs(phi) ** 2 * Mdiag
        j = int(np.argmax(e))
        out.append(
            Mode(
                f_hz=float(abs(lk) / (2 * np.pi)),
                zeta=float(-lk.real / abs(lk)),
                dof=model.dofs[j],
                label=dof_label(model.dofs[j]),
                share=float(e[j] / e.sum()),
            )
        )
    out.sort(key=lambda m: m.f_hz)
    return out


@dataclass(frozen=True)
class HuntingResult:
    """speed_kmh: hunting critical speed (km/h), None if stable up to v_max_kmh;
    f_hz: frequency of the mode that goes unstable (Hz); mode: its dominant DoF."""

    speed_kmh: float | None
    f_hz: float | None
    mode: str | None
    v_max_kmh: float

    def to_dict(self) -> dict:
        return asdict(self)


def _block_eigenvalues(m, seen: dict | None = None) -> list[tuple[np.ndarray, np.ndarray]]:
    """[(DoF indices, eigenvalues of the block's state matrix)] for every block of
    the coupling graph of M, C, K: their union is the spectrum of the whole state
    matrix (a block-diagonal matrix up to a permutation), at the cost of a few
    small eigenvalue problems without eigenvectors instead of one large one.

    seen: {state matrix bytes: eigenvalues} of earlier calls; a block whose state
    matrix is bitwise equal to one seen before (in a speed search, every block that
    no speed-dependent term touches: the vertical-pitch block) is not solved again.
    """
    labels = m.coupling_labels
    out = []
    for c in range(int(labels.max()) + 1):
        idx = np.flatnonzero(labels == c)
        sub = np.ix_(idx, idx)
        A = state_matrix(m.M[sub], m.C[sub], m.K[sub])
        key = (A.shape, A.tobytes()) if seen is not None else None
        lam = None if key is None else seen.get(key)
        if lam is None:
            lam = np.linalg.eigvals(A)
            if key is not None:
                seen[key] = lam
        out.append((idx, lam))
    return out


def _max_real(design, speed_kmh: float, *, mode: bool = False,
              seen: dict | None = None) -> tuple[float, complex, str | None]:
    """(stability margin 1/s, the eigenvalue of largest real part, its dominant DoF
    if ``mode`` else None) at speed_kmh; margin > 0 is unstable (check_stability's
    tolerance).  seen: the block eigenvalues of this search so far
    (_block_eigenvalues)."""
    from ._model import build_model

    m = build_model(design, speed_kmh)
    blocks = _block_eigenvalues(m, seen)
    scale = max(float(np.abs(lam).max()) for _, lam in blocks)
    b = max(range(len(blocks)), key=lambda i: blocks[i][1].real.max())
    idx, lam_b = blocks[b]
    k = int(np.argmax(lam_b.real))
    # growth rate relative to the tolerance used by the stability check
    margin = lam_b.real[k] - float(instability_threshold(scale))
    if not mode:
        return float(margin), lam_b[k], None
    # the mode's dominant DoF: kinetic-energy share of its eigenvector, within its block
    sub = np.ix_(idx, idx)
    lam_v, V = np.linalg.eig(state_matrix(m.M[sub], m.C[sub], m.K[sub]))
    kv = int(np.argmin(np.abs(lam_v - lam_b[k])))
    n = idx.size
    j = int(np.argmax(np.abs(V[:n, kv]) ** 2 * np.diag(m.M)[idx]))
    return float(margin), lam_b[k], m.dofs[idx[j]]


def hunting_speed(
    design,
    *,
    v_min_kmh: float = 20.0,
    v_max_kmh: float = 500.0,
    step_kmh: float = 20.0,
    tol_kmh: float = 0.5,
) -> HuntingResult:
    """Lowest speed (km/h) at which the model becomes unstable (linear hunting).

    Sweeps v_min..v_max in steps of step_kmh, then bisects the first unstable
    interval to tol_kmh.
    """
    speeds = np.arange(v_min_kmh, v_max_kmh + step_kmh / 2, step_kmh)
    seen: dict = {}  # block eigenvalues of this search: the speed-independent blocks solve once
    lo = None
    for v in speeds:
        margin, lam, _ = _max_real(design, float(v), seen=seen)
        if margin > 0:
            if lo is None:
                _, lam, dof = _max_real(design, float(v), mode=True, seen=seen)
                return HuntingResult(float(v), abs(lam.imag) / (2 * np.pi), dof, v_max_kmh)
            hi = float(v)
            break
        lo = float(v)
    else:
        return HuntingResult(None, None, None, v_max_kmh)
    while hi - lo > tol_kmh:
        mid = 0.5 * (lo + hi)
        if _max_real(design, mid, seen=seen)[0] > 0:
            hi = mid
        else:
            lo = mid
    _, lam, dof = _max_real(design, hi, mode=True, seen=seen)
    return HuntingResult(round(hi, 2), float(abs(lam.imag) / (2 * np.pi)), dof, v_max_kmh)
