"""The trust-region method after its speed work (issue 13): the same optimum of the
suspension preset, and the solver data written out by hand checked against cvxpy."""

from __future__ import annotations

import numpy as np
import pytest

import optimise
from optimise._surrogate import _StepQP, fit_convex_quadratic

#: ride optimise suspension --budget 150 --seed 0 (docs/OPTIMISATION.md: the standard's basis and
#: the design checks' constraints since issue 23; 0.157276 on the paper's basis without them), m/s^2
SUSPENSION_A_V = 0.187015


def test_suspension_surrogate_reaches_the_same_optimum():
    r = optimise.optimise(optimise.load_problem("suspension"), "surrogate", budget=150, seed=0)
    assert r.feasible and r.evaluations == 150
    # at 150 evaluations the trust region is still moving along the active static-
    # deflection limit, so solver round-off (~1e-9 in a step) moves the last point:
    # variants of the solvers gave 0.157274-0.157277; 1e-4 relative is the brief's
    # line between the same optimum and another one (a different basin differs by %)
    assert r.objective == pytest.approx(SUSPENSION_A_V, rel=1e-4)
    # the static deflection limit is active at the optimum (docs/OPTIMISATION.md)
    sd = next(c for c in r.constraints if c.name == "static_deflection")
    assert sd.margin == pytest.approx(0.0, abs=1e-6)  # 1e-6 of 150 mm: 0.15 um, far below any physics


def _cvxpy_step(g, H, lo, hi, a, B, w, cuts):
    """The step QP written in cvxpy (the independent reference)."""
    import cvxpy as cp

    D, m = g.size, a.size
    d, t = cp.Variable(D), cp.Variable(m, nonneg=True)
    cons = [d >= lo, d <= hi, a + B @ d + t >= 0] + [ak + bk @ d >= 0 for ak, bk in cuts]
    cp.Problem(cp.Minimize(g @ d + 0.5 * cp.quad_form(d, cp.psd_wrap(H)) + w * cp.sum(t)),
               cons).solve(solver="CLARABEL")
    return d.value


@pytest.mark.parametrize("seed", range(4))
def test_step_qp_matches_cvxpy(seed):
    rng = np.random.default_rng(seed)
    D, m = 5, 3
    R = rng.standard_normal((D, D - 1))  # a singular PSD Hessian, as clipped fits give
    H = R @ R.T
    g, a, B = rng.standard_normal(D), rng.standard_normal(m), rng.standard_normal((m, D))
    lo, hi = -np.ones(D), np.ones(D)
    lo[0] = -0.3  # a bound cut short, as at the edge of the unit cube
    cuts = [(0.2, rng.standard_normal(D)) for _ in range(2)]
    got = _StepQP(D, m).solve(g, H, lo, hi, a, B, 10.0, cuts)
    ref = _cvxpy_step(g, H, lo, hi, a, B, 10.0, cuts)
    # both interior-point solutions to CLARABEL's default tolerances (1e-8): 1e-5
    # leaves room for a weakly determined direction of the singular H
    np.testing.assert_allclose(got, ref, atol=1e-5)
    assert np.all(got >= lo) and np.all(got <= hi)
    for ak, bk in cuts:
        assert ak + bk @ got >= -1e-7  # the hard cuts hold to the solver's feasibility tolerance


def test_fit_least_squares_shortcut_is_the_sdp_optimum():
    """Data from a strictly convex quadratic: the unconstrained fit is PSD, returned
    without the SDP, and equals what the SDP gives for the same data."""
    rng = np.random.default_rng(3)
    D = 3
    R = rng.standard_normal((D, D))
    H_true, g_true = R @ R.T + np.eye(D), rng.standard_normal(D)
    d = rng.uniform(-1, 1, (12, D))
    y = d @ g_true + 0.5 * np.einsum("ni,ij,nj->n", d, H_true, d)
    g, H = fit_convex_quadratic(d, y)
    # 12 points determine the 9 coefficients exactly; only the ridge (1e-6 of the data,
    # divided by the smallest squared singular value of the design, ~0.1 for 12 points
    # in the cube: measured 1.6e-5) biases them, far below 1e-3 of the largest entry
    big = np.abs(H_true).max()
    np.testing.assert_allclose(g, g_true, atol=1e-3 * big)
    np.testing.assert_allclose(H, H_true, atol=1e-3 * big)

    from optimise._surrogate import _ConvexQuadraticFit

    sdp = _ConvexQuadraticFit(D, d.shape[0])
    ys = float(np.max(np.abs(y)))
    Q = np.einsum("ni,nj->nij", d, d).reshape(d.shape[0], D * D)
    g_sdp, H_sdp = sdp(d, Q, y / ys)
    # the SDP solved to CLARABEL's tolerances (1e-8 on O(1) data) against the exact solve
    np.testing.assert_allclose(g_sdp * ys, g, atol=1e-5)
    np.testing.assert_allclose(H_sdp * ys, H, atol=1e-5)


def test_fit_of_a_saddle_is_convex():
    rng = np.random.default_rng(4)
    D = 3
    d = rng.uniform(-1, 1, (10, D))
    y = d[:, 0] ** 2 - d[:, 1] ** 2 + 0.1 * d[:, 2]  # indefinite: the SDP path
    g, H = fit_convex_quadratic(d, y)
    assert np.linalg.eigvalsh(H).min() >= -1e-12 * np.abs(H).max()  # PSD up to round-off
    assert H[0, 0] > 0.5  # the convex direction is kept (exact curvature 2)
