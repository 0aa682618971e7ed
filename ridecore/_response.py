"""Response spectral matrices under lagged track input, without forming S_qq H^H.

Every wheelset sees the same rail profile delayed by tau_w, so the input
spectral matrix (see ridecore.track) factorises per frequency as

    S_qq = (p p^H) kron B,     p_w = exp(-i w tau_w),   B = blockdiag(B_z, B_y)

with B (4, 4) the left/right spectra of one wheelset.  Then

    S_yy = H S_qq H^H = H_e B H_e^H,    H_e = sum_w p_w H[:, :, inputs of w]   (n_out, 4)

and in modal form H_e(w) = L diag(1/(iw - lam)) sum_w p_w (Rk + iw Rc)_w, so
the n_in = 16 input columns collapse to 4 before the output product: the cost
falls by the number of wheelsets.  Equal to the general H S_qq H^H to round-off
(tests/test_response.py).
"""

from __future__ import annotations

import numpy as np

from ._frf import _direct, coupling_blocks, modal_factors

__all__ = ["lagged_response", "lagged_response_spectra", "lagged_psd", "lag_factors"]


def _per_wheelset(R: np.ndarray, n_w: int) -> np.ndarray:
    """(..., 2n, n_w*4) input columns ordered (wheelset, rail input) -> (..., 2n*4, n_w)."""
    lead, two_n = R.shape[:-2], R.shape[-2]
    return np.swapaxes(R.reshape(lead + (two_n, n_w, 4)), -1, -2).reshape(lead + (two_n * 4, n_w))


def lag_factors(inputs) -> tuple[np.ndarray, np.ndarray, list[list[str]]]:
    """(p (n_freq, n_w), B (n_freq, 4, 4), names per wheelset) of an InputPSD."""
    f = inputs.f_hz
    w = 2 * np.pi * f
    p = np.exp(-1j * w[:, None] * np.asarray(inputs.lags_s)[None, :])
    t = inputs.track
    nf = f.size
    B = np.zeros((nf, 4, 4))
    B[:, 0, 0] = B[:, 1, 1] = t.vertical
    B[:, 0, 1] = B[:, 1, 0] = t.vertical_cross
    B[:, 2, 2] = B[:, 3, 3] = t.lateral
    B[:, 2, 3] = B[:, 3, 2] = t.lateral_cross
    n_w = p.shape[1]
    names = [list(inputs.names[4 * k : 4 * k + 4]) for k in range(n_w)]
    return p, B, names


def lagged_response_spectra(model, f_hz, outputs, inputs) -> np.ndarray:
    """Displacement spectral matrix S_yy (n_freq, n_out, n_out), m^2/Hz one-sided.

    model: an unbatched Model; f_hz must equal inputs.f_hz; outputs: names or
    rows; inputs: a ridecore.track.InputPSD (its names order the columns).
    """
    He, B = lagged_response(model, f_hz, outputs, inputs)
    return He @ B @ np.conj(np.swapaxes(He, -1, -2))


def lagged_response(model, f_hz, outputs, inputs) -> tuple[np.ndarray, np.ndarray]:
    """(H_e (..., n_freq, n_out, 4), B (n_freq, 4, 4)) with S_yy = H_e B H_e^H.

    H_e is the displacement response (m/m) to the leading wheelset's four rail
    inputs with every trailing wheelset seeing them delayed; B their one-sided
    spectral matrix, m^2/Hz.  The model may be batched (leading axes of M, C, K,
    Kq, Cq): H_e then carries the same leading axes.
    """
    f = np.asarray(f_hz, dtype=float)
    if f.shape != inputs.f_hz.shape or not np.array_equal(f, inputs.f_hz):
        raise ValueError("f_hz must be the grid of the input spectral matrix")
    w = 2 * np.pi * f
    p, B, per_w = lag_factors(inputs)
    n_w = p.shape[1]
    cols = np.array([[model.inputs.index(n) for n in names] for names in per_w])  # (n_w, 4)
    S = model.output_rows(outputs)
    Bk = model.Kq[..., :, cols.ravel()]
    Bc = model.Cq[..., :, cols.ravel()]
    batch = model.M.shape[:-2]
    n_out = S.shape[0]
    # frequency-last layout inside the loop so every product is one contiguous GEMM
    He = np.zeros(batch + (n_out, 4, f.size), dtype=complex)
    pT = np.ascontiguousarray(p.T)  # (n_w, n_freq)
    for idx in coupling_blocks(model.M, model.C, model.K, np.concatenate([Bk, Bc], -1), S):
        sub = np.ix_(idx, idx)
        Mb, Cb, Kb = model.M[..., sub[0], sub[1]], model.C[..., sub[0], sub[1]], model.K[..., sub[0], sub[1]]
        Bkb, Bcb, Sb = Bk[..., idx, :], Bc[..., idx, :], S[:, idx]
        factors = modal_factors(Mb, Cb, Kb, Bkb, Bcb, Sb, model.speed_m_s)
        if factors is None:  # ill-conditioned eigenvectors: direct solve of this block
            Hb = _direct(Mb, Cb, Kb, Bkb, Bcb, Sb, w).reshape(batch + (f.size, n_out, n_w, 4))
            He += np.einsum("fw,...fowk->...okf", p, Hb, optimize=True)
            continue
        lam, L, Rk, Rc = factors
        two_n = lam.shape[-1]
        # sum over wheelsets as one GEMM: (2n*4, n_w) @ (n_w, n_freq) -> (2n, 4, n_freq)
        # pT is shared by every design: one 2-D GEMM over the flattened batch
        shape = batch + (two_n, 4, f.size)
        Reff = (_per_wheelset(Rk, n_w).reshape(-1, n_w) @ pT).reshape(shape)
        if np.any(Bcb):
            Reff = Reff + (1j * w) * (_per_wheelset(Rc, n_w).reshape(-1, n_w) @ pT).reshape(shape)
        g = 1.0 / ((1j * w) - lam[..., :, None])  # (..., 2n, n_freq)
        X = (Reff * g[..., :, None, :]).reshape(batch + (two_n, 4 * f.size))
        # output product as one GEMM per design: (n_out, 2n) @ (2n, 4 * n_freq)
        He += (L @ X).reshape(batch + (n_out, 4, f.size))
    # public layout: frequency first, matrix axes last (a view, no copy)
    return np.moveaxis(He, -1, -3), B


def lagged_psd(He: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Diagonal of S_yy = He B He^H: PSDs (..., n_freq, n_out), m^2/Hz.

    With B of the form built by :func:`lag_factors` (left/right pairs with equal
    auto-spectra, vertical and lateral uncorrelated) the quadratic form is summed
    in closed form, S_oo = B_zz(|h_0|^2 + |h_1|^2) + 2 B_zz'(Re h_0 h_1*) + (same
    for the lateral pair), elementwise; otherwise by the general product.
    """
    structured = (
        np.array_equal(B[:, 0, 0], B[:, 1, 1]) and np.array_equal(B[:, 2, 2], B[:, 3, 3])
        and not np.any(B[:, :2, 2:]) and not np.any(B[:, 2:, :2])
        and np.array_equal(B[:, 0, 1], B[:, 1, 0]) and np.array_equal(B[:, 2, 3], B[:, 3, 2])
    )
    if not structured:
        return np.einsum("...fok,fkl,...fol->...fo", He, B, np.conj(He)).real
    h = He
    a2 = h.real**2 + h.imag**2  # |h_k|^2, (..., n_freq, n_out, 4)

    def re_cross(i, j):
        return h[..., i].real * h[..., j].real + h[..., i].imag * h[..., j].imag

    return (
        B[:, None, 0, 0] * (a2[..., 0] + a2[..., 1]) + 2.0 * B[:, None, 0, 1] * re_cross(0, 1)
        + B[:, None, 2, 2] * (a2[..., 2] + a2[..., 3]) + 2.0 * B[:, None, 2, 3] * re_cross(2, 3)
    )
