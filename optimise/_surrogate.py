"""Trust-region sequential convex optimisation with cvxpy.

Around the current centre c (unit cube) with trust-region half-width Delta:

1. **Model.**  Take the evaluated points within ``FIT_RADIUS * Delta`` of c
   (adding axis points ``c +- Delta e_i`` as one batch when there are fewer than
   2D + 1 or they do not span all D directions) and fit, in scaled coordinates
   d = (u - c) / Delta,

       f(c + Delta d) - f(c)  ~  g.d + 1/2 d^T H d,   H >= 0 (PSD),

   by least squares plus a small ridge ``LAMBDA ||H||_F^2`` -- a semidefinite
   programme (an SDP: the PSD cone), solved with CLARABEL or SCS.  The model
   is convex by construction, so its minimisation is a convex QP.  Each
   constraint margin gets a linear model a_j + b_j.d (least squares) through
   its value at c: the linearised constraints (constraints known in closed
   form -- static deflection, linear -- are linearised exactly instead).
2. **Step.**  Minimise the model subject to the bounds, ``|d|_inf <= 1`` and
   the linearised constraints made elastic (slack t >= 0 priced at the penalty
   weight ``MU`` of the merit function, so the QP is always feasible).  The QP
   is compiled once (cvxpy Parameters for g, H = L L^T, a, B, the step box and
   the penalty weight; DPP) and re-solved every iteration.
3. **Accept / resize.**  Evaluate the step; with the exact-penalty merit
   phi = f / |f(c0)| + MU sum max(0, -g_j), compute rho = actual / predicted
   decrease of phi; accept if rho > ETA; double Delta if rho > 0.75 on the
   trust-region edge, halve it if rho < 0.25 or the model predicts no
   decrease.  Stop when Delta < DELTA_MIN or the budget is used.

This is the derivative-free trust-region scheme of Conn, Scheinberg & Vicente,
*Introduction to Derivative-Free Optimization* (SIAM 2009), ch. 10, with a
convexified (PSD) quadratic model and an l1 exact penalty for the constraints
(Nocedal & Wright, *Numerical Optimization*, 2nd ed., sec. 17.2 and 18.5).
One evaluation per iteration plus occasional geometry batches.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from ._evaluator import BudgetExhausted, Evaluator
from ._problem import FEAS_TOL, _conic_solver

__all__ = ["run_surrogate", "DELTA0", "DELTA_MIN", "MU"]

#: initial trust-region half-width in the unit cube (10 % of every range)
DELTA0 = 0.1
DELTA_MAX = 0.5
#: converged when the trust region is smaller than this (1e-6 of every range)
DELTA_MIN = 1e-6
#: points within FIT_RADIUS * Delta of the centre enter the model
FIT_RADIUS = 2.0
#: l1 penalty weight per unit of normalised constraint violation, in units of
#: the baseline objective: a constraint 1 % past its limit costs as much as an
#: objective 100 % worse, far above any Lagrange multiplier of these problems,
#: so the penalty is exact (its minimiser is the constrained one)
MU = 100.0
#: ridge on the Hessian in scaled coordinates (relative to the scaled data)
LAMBDA = 1e-6
ETA = 0.05


#: cutting planes the QP can hold for the closed-form constraints (see _stay_inside)
N_CUTS = 8


class _StepQP:
    """min g.d + 1/2 |L^T d|^2 + w sum t  s.t.  lo <= d <= hi,  a + B d + t >= 0, t >= 0,
    and N_CUTS hard cutting planes ac + Bc d >= 0 (unused ones: 1 + 0 d >= 0).

    Compiled once (DPP); ``solve`` sets the parameters and re-solves.
    """

    def __init__(self, dim: int, m: int, solver: str):
        import cvxpy as cp

        self.d = cp.Variable(dim)
        self.g = cp.Parameter(dim)
        self.L = cp.Parameter((dim, dim))
        self.lo = cp.Parameter(dim)
        self.hi = cp.Parameter(dim)
        self.w = cp.Parameter(nonneg=True)
        obj = self.g @ self.d + 0.5 * cp.sum_squares(self.L.T @ self.d)
        cons = [self.d >= self.lo, self.d <= self.hi]
        self.m = m
        if m:
            self.t = cp.Variable(m, nonneg=True)
            self.a = cp.Parameter(m)
            self.B = cp.Parameter((m, dim))
            obj = obj + self.w * cp.sum(self.t)
            cons.append(self.a + self.B @ self.d + self.t >= 0)
        self.ac = cp.Parameter(N_CUTS)
        self.Bc = cp.Parameter((N_CUTS, dim))
        cons.append(self.ac + self.Bc @ self.d >= 0)
        self.prob = cp.Problem(cp.Minimize(obj), cons)
        assert self.prob.is_dpp()
        self.solver = solver

    def solve(self, g, H, lo, hi, a, B, w, cuts=()) -> np.ndarray | None:
        """cuts: up to N_CUTS (a_k, b_k (D,)) rows a_k + b_k.d >= 0."""
        ac = np.ones(N_CUTS)
        Bc = np.zeros((N_CUTS, self.d.shape[0]))
        for k, (ak, bk) in enumerate(list(cuts)[-N_CUTS:]):
            ac[k], Bc[k] = ak, bk
        self.ac.value = ac
        self.Bc.value = Bc
        lam, V = np.linalg.eigh(0.5 * (H + H.T))
        self.g.value = g
        self.L.value = V * np.sqrt(np.maximum(lam, 0.0))
        self.lo.value = lo
        self.hi.value = hi
        self.w.value = float(w)
        if self.m:
            self.a.value = a
            self.B.value = B
        try:
            with warnings.catch_warnings():
                # "optimal_inaccurate" is accepted below; the step is checked by evaluation
                warnings.simplefilter("ignore", UserWarning)
                self.prob.solve(solver=self.solver)
        except Exception:  # noqa: BLE001 - a solver failure only ends this step
            return None
        if self.d.value is None or self.prob.status not in ("optimal", "optimal_inaccurate"):
            return None
        return np.clip(np.asarray(self.d.value, dtype=float), lo, hi)


def fit_convex_quadratic(d: np.ndarray, y: np.ndarray, solver: str) -> tuple[np.ndarray, np.ndarray]:
    """g (D,), H (D, D) PSD minimising sum (g.d_i + 1/2 d_i^T H d_i - y_i)^2 + LAMBDA |H|_F^2.

    d: (N, D) scaled displacements; y: (N,) objective differences.  The data
    are normalised by max |y| inside, so LAMBDA is relative.
    """
    import cvxpy as cp

    N, D = d.shape
    ys = float(np.max(np.abs(y))) or 1.0
    Q = np.einsum("ni,nj->nij", d, d).reshape(N, D * D)
    gv = cp.Variable(D)
    Hv = cp.Variable((D, D), PSD=True)
    resid = d @ gv + 0.5 * (Q @ cp.vec(Hv, order="F")) - y / ys
    prob = cp.Problem(cp.Minimize(cp.sum_squares(resid) + LAMBDA * cp.sum_squares(cp.vec(Hv, order="F"))))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            prob.solve(solver=solver)
    except Exception:  # noqa: BLE001 - fall back to the linear model below
        pass
    if gv.value is None:
        g = np.linalg.lstsq(d, y / ys, rcond=None)[0]
        return g * ys, np.zeros((D, D))
    H = 0.5 * (Hv.value + Hv.value.T)
    lam, V = np.linalg.eigh(H)
    H = (V * np.maximum(lam, 0.0)) @ V.T  # remove the solver's tiny negative eigenvalues
    return np.asarray(gv.value) * ys, H * ys


def run_surrogate(ev: Evaluator, seed: int | None) -> str:
    """Trust-region SCO from the baseline; returns the termination message.

    seed is unused (the method is deterministic) but accepted for a uniform API.
    """
    p = ev.problem
    D, m = p.dim, len(p.constraints)
    solver = _conic_solver()
    qp = _StepQP(D, m, solver)
    try:
        F0, G0 = ev.evaluate(p.u_base[None, :])
    except BudgetExhausted:
        return "trust region: no budget"
    f_scale = abs(F0[0]) if math.isfinite(F0[0]) and F0[0] != 0 else 1.0

    def merit(F, G):
        F = np.atleast_1d(F)
        G = np.atleast_2d(G).reshape(F.size, m)
        return np.where(np.isfinite(F), F / f_scale + MU * np.maximum(0.0, -G).sum(axis=1), np.inf)

    mf = p.model_free
    c = p.u_base.copy()
    phi_c = float(merit(F0, G0)[0])
    if not math.isfinite(phi_c):
        c, phi_c = _restart_point(ev, merit, seed)
        if c is None:
            return "trust region: the model failed at the baseline and every start point"
    delta = DELTA0
    n_iter = n_acc = 0
    reason = "budget used"
    try:
        while True:
            if delta < DELTA_MIN:
                reason = f"converged (trust region {delta:.1e} < {DELTA_MIN:g})"
                break
            if ev.remaining <= 0:
                break
            U, F, G = _fit_set(ev, c, delta)
            if U.shape[0] < D + 1 or np.linalg.matrix_rank(U - c) < D:
                _add_geometry(ev, c, delta, U)
                U, F, G = _fit_set(ev, c, delta)
                if U.shape[0] < D + 1 or np.linalg.matrix_rank(U - c) < D:
                    delta *= 0.5  # failed or clipped points: try a smaller region
                    continue
            elif U.shape[0] < 2 * D + 1:
                _add_geometry(ev, c, delta, U)
                U, F, G = _fit_set(ev, c, delta)
            i_c = int(np.argmin(np.max(np.abs(U - c), axis=1)))
            Fc, Gc = F[i_c], G[i_c]
            others = np.arange(U.shape[0]) != i_c
            dd = (U[others] - c) / delta
            g, H = fit_convex_quadratic(dd, (F[others] - Fc) / f_scale, solver)
            if m:
                B = np.linalg.lstsq(dd, G[others] - Gc[None, :], rcond=None)[0].T  # (m, D)
                if mf.any():  # exact linearisation of the model-free constraints
                    B[mf] = _model_free_jacobian(p, c, mf) * delta
            else:
                B = np.zeros((0, D))
            lo = np.maximum(-1.0, -c / delta)
            hi = np.minimum(1.0, (1.0 - c) / delta)
            # the QP sees an O(1) objective: near convergence g and H are tiny and
            # the solver's absolute tolerances (~1e-8) would swamp them
            sc = max(float(np.abs(g).max()), float(np.abs(H).max()), 1e-300)
            step = qp.solve(g / sc, H / sc, lo, hi, Gc, B, min(MU / sc, 1e9))
            n_iter += 1
            if step is None:
                delta *= 0.5
                continue
            model_c = MU * np.maximum(0.0, -Gc).sum()
            model_s = (g @ step + 0.5 * step @ H @ step
                       + MU * np.maximum(0.0, -(Gc + B @ step)).sum())
            pred = model_c - model_s
            if pred <= 1e-12 * max(1.0, abs(phi_c)) or np.max(np.abs(step)) * delta < 1e-15:
                delta *= 0.5
                continue
            if mf.any():
                step = _stay_inside(p, qp, c, delta, step, g / sc, H / sc, lo, hi, Gc, B,
                                    min(MU / sc, 1e9), mf)
                model_s = (g @ step + 0.5 * step @ H @ step
                           + MU * np.maximum(0.0, -(Gc + B @ step)).sum())
                pred = model_c - model_s
                if pred <= 1e-12 * max(1.0, abs(phi_c)):
                    delta *= 0.5
                    continue
            u_new = np.clip(c + delta * step, 0.0, 1.0)
            Fn, Gn = ev.evaluate(u_new[None, :])
            phi_n = float(merit(Fn, Gn)[0])
            rho = (phi_c - phi_n) / pred if math.isfinite(phi_n) else -math.inf
            if rho > ETA and phi_n < phi_c:
                c, phi_c = u_new, phi_n
                n_acc += 1
            if rho > 0.75 and np.max(np.abs(step)) > 0.8:
                delta = min(2.0 * delta, DELTA_MAX)
            elif rho < 0.25:
                delta *= 0.5
    except BudgetExhausted:
        reason = "budget used"
    return f"trust region: {reason} after {n_iter} iterations ({n_acc} accepted steps)"


def _model_free_jacobian(p, c: np.ndarray, mf: np.ndarray) -> np.ndarray:
    """d(margin)/du (k, D) of the model-free constraints at c: central differences
    of closed-form functions, free (no model evaluation), h = 1e-7."""
    h = 1e-7
    D = c.size
    U = np.vstack([np.clip(c + h * e, 0, 1) for e in np.eye(D)]
                  + [np.clip(c - h * e, 0, 1) for e in np.eye(D)])
    M = p.model_free_margins(p.to_x(U))[:, mf]
    du = (U[:D] - U[D:]).diagonal()
    return ((M[:D] - M[D:]) / du[:, None]).T


def _stay_inside(p, qp, c, delta, step, g, H, lo, hi, Gc, B, w, mf):
    """Keep the step inside the closed-form constraints, at no model cost.

    While c + delta step violates one, add the linearisation there as a hard
    cutting plane and re-solve the QP (Kelley's cutting planes: a violated
    closed-form margin that is concave in u -- the static deflection limit
    for stiffnesses searched in log, a linear constraint on a log variable with
    a negative coefficient -- lies below its linearisation, so the cut keeps
    the feasible set and removes the point; a convex margin's linearisation
    is conservative and needs no cut).  A step along an active boundary
    then slides along it instead of being cut back to c.  If still outside
    after N_CUTS cuts, shorten the step to the boundary by bisection.
    Only used when c satisfies the closed-form constraints.
    """
    if not np.all(p.model_free_margins(p.to_x(c))[0, mf] >= -FEAS_TOL):
        return step
    cuts = []
    for _ in range(N_CUTS):
        u = np.clip(c + delta * step, 0.0, 1.0)
        M = p.model_free_margins(p.to_x(u))[0, mf]
        if np.all(M >= 0):
            return step
        J = _model_free_jacobian(p, u, mf) * delta  # per unit of d
        for k in np.flatnonzero(M < 0):
            # M_k + J_k (d - step) >= 0, relaxed by FEAS_TOL (c itself may sit at -FEAS_TOL)
            cuts.append((M[k] - J[k] @ step + FEAS_TOL, J[k]))
        new = qp.solve(g, H, lo, hi, Gc, B, w, cuts)
        if new is None:
            break
        step = new
    return _feasible_fraction(p, c, delta * step, mf) * step


def _feasible_fraction(p, c: np.ndarray, s: np.ndarray, mf: np.ndarray) -> float:
    """Largest t in [0, 1] with the model-free margins >= 0 at c + t s (bisection;
    1 if c itself violates them: then the penalty has to pull it back)."""
    def ok(t):
        return bool(np.all(p.model_free_margins(p.to_x(np.clip(c + t * s, 0, 1)))[0, mf] >= 0))

    if ok(1.0) or not ok(0.0):
        return 1.0
    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def _fit_set(ev: Evaluator, c: np.ndarray, delta: float):
    """Evaluated points (finite objective) within FIT_RADIUS * delta of c, nearest first,
    at most (D+1)(D+2)/2 + D of them (a full quadratic's worth plus slack)."""
    U = ev.points_u()
    F = ev.objective_array()
    G = ev.margins_array()
    dist = np.max(np.abs(U - c), axis=1)
    sel = np.isfinite(F) & (dist <= FIT_RADIUS * delta * (1 + 1e-12))
    idx = np.flatnonzero(sel)
    D = c.size
    idx = idx[np.argsort(dist[idx], kind="stable")][: (D + 1) * (D + 2) // 2 + D]
    return U[idx], F[idx], G[idx]


def _add_geometry(ev: Evaluator, c: np.ndarray, delta: float, U: np.ndarray) -> None:
    """Evaluate axis points c + delta e_i, then c - delta e_i, skipping those that a
    bound clips onto c or that lie within delta/4 of a point already in the set,
    until the set has 2D + 1 points spanning every direction (one batch)."""
    D = c.size
    have = [u for u in U]
    new = []
    for sgn in (1.0, -1.0):
        for i in range(D):
            q = c.copy()
            q[i] = np.clip(c[i] + sgn * delta, 0.0, 1.0)
            if abs(q[i] - c[i]) < 0.25 * delta:
                continue
            if any(np.max(np.abs(q - h)) < 0.25 * delta for h in have + new):
                continue
            new.append(q)
            pts = np.array(have + new)
            if len(pts) >= 2 * D + 1 and np.linalg.matrix_rank(pts - c) == D:
                break
        else:
            continue
        break
    new = new[: ev.remaining]
    if new:
        ev.evaluate(np.array(new))


def _restart_point(ev: Evaluator, merit, seed):
    """Best of a seeded Latin hypercube of 2D + 1 points (baseline failed)."""
    from scipy.stats import qmc

    D = ev.problem.dim
    n = min(2 * D + 1, ev.remaining)
    if n <= 0:
        return None, math.inf
    U = qmc.LatinHypercube(d=D, rng=np.random.default_rng(seed)).random(n)
    F, G = ev.evaluate(U)
    phi = merit(F, G)
    j = int(np.argmin(phi))
    return (U[j], float(phi[j])) if math.isfinite(phi[j]) else (None, math.inf)
