"""The fast kernels behind issue 13's engine-against-the-eigen-floor target give the
numbers of the plain formulas, and the engine's workers run on one BLAS thread
(the floor is measured on one thread: a worker with more would not be comparable
and would oversubscribe the cores).

The kernels are reached through public seams: ``ridecore.track_frf`` (the modal
FRF against a direct solve), ``ridecore.evaluate`` against ``evaluate_batch`` of a
``RideFunction`` (the batched chunk against one design at a time) and the spectra
of ``ridecore.analyse`` (the PSDs against |H_e|^2 s summed by hand)."""

from __future__ import annotations

import os

import numpy as np
import pytest

import ridecore
from ridecore.engine import RideFunction, RowResults, evaluate_batch


@pytest.fixture(scope="module")
def paper():
    return ridecore.load_design("paper")


def test_modal_frf_equals_a_direct_solve(paper):
    """The modal route (real-basis projection of the conjugate-pair eigenvectors,
    modal response in real arithmetic) against a stacked solve of the dynamic
    stiffness at every frequency, for a vertical and a lateral output."""
    m = ridecore.build_model(paper)
    for out in ("seat_z", "seat_y", "primary_z_w1_L"):
        modal = ridecore.frf(m, np.linspace(0.5, 40.0, 97), [out], method="modal")
        direct = ridecore.frf(m, np.linspace(0.5, 40.0, 97), [out], method="direct")
        # 1e-11 of the largest entry: the modal route loses log10(cond V) ~ 4.5 digits
        # (cond ~3e4 on the paper coach) of the 16 the direct solve keeps
        assert np.abs(modal.H - direct.H).max() <= 1e-11 * np.abs(direct.H).max(), out


def test_psd_is_the_sum_of_squared_moduli(paper):
    """P = Σ_m s_m |H_e,m|^2 along the input directions, as the kernel returns it."""
    sp = ridecore.analyse(paper).spectra
    s = np.diagonal(sp.B, axis1=-2, axis2=-1)  # (n_freq, 4) direction spectra, m^2/Hz
    ref = np.einsum("fom,fm->fo", np.abs(sp.He) ** 2, s)
    # 1e-13 of the largest PSD: the same four products summed, |h|^2 as re^2 + im^2
    # against numpy's hypot squared (1 ulp apart)
    assert np.abs(sp.P_disp - ref).max() <= 1e-13 * np.abs(ref).max()
    assert sp.P_disp.min() >= 0.0


def test_engine_chunk_equals_one_design_at_a_time(paper):
    """A chunk of designs through the batched kernel gives each design's own
    evaluate(): the batch axis changes no number beyond round-off."""
    names = ("k_56_z", "c_56_z", "k_23_z")
    base = np.array([paper[n] for n in names])
    X = base * np.array([[0.9, 1.0, 1.0], [1.0, 1.2, 0.9], [1.1, 0.8, 1.1], [0.95, 1.1, 1.2]])
    outputs = ("a_v", "a_wz", "a_wy", "working_space.primary_z")
    res = evaluate_batch(RideFunction(paper, names, outputs=outputs), X, n_jobs=1, progress=False)
    assert res.ok.all()
    for row, y in zip(X, res.Y):
        m = ridecore.evaluate(paper.with_overrides(dict(zip(names, row))))
        # 1e-11: a stacked eigen-decomposition and the batched products round
        # differently from one design's; measured up to 1.3e-12 on a_wz here, the
        # same before the fast kernels (tests/test_regression.py: 1e-12..1e-11)
        np.testing.assert_allclose(y[:3], [m.a_v, m.a_wz, m.a_wy], rtol=1e-11)


class _Threads:
    """A model callable reporting, per row, the threads of every BLAS/OpenMP pool the
    worker's process has while it evaluates (threadpoolctl)."""

    outputs = ("threads", "pid")

    def __call__(self, X):
        from threadpoolctl import threadpool_info

        n = max((p["num_threads"] for p in threadpool_info()), default=1)
        return RowResults(np.tile([float(n), float(os.getpid())], (len(X), 1)), (None,) * len(X))


def test_every_worker_runs_one_blas_thread():
    """loky workers (and the sequential path) evaluate their chunks on one thread,
    whatever the caller's BLAS runs (two threads here, so that the check holds where
    the test process itself runs one: a pytest-xdist worker, tests/conftest.py)."""
    from threadpoolctl import threadpool_limits

    X = np.zeros((8, 1))
    for backend, jobs in (("loky", 2), ("sequential", 1)):
        with threadpool_limits(limits=2):
            res = evaluate_batch(_Threads(), X, n_jobs=jobs, backend=backend, chunk_size=2, progress=False)
        assert res.ok.all(), backend
        assert np.all(res.Y[:, 0] == 1.0), (backend, res.Y[:, 0])
        if backend == "loky":  # the chunks ran in worker processes, not in this one
            assert os.getpid() not in set(res.Y[:, 1].astype(int))
