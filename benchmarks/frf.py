"""Benchmark: time per design of ``ridecore.frf`` against three baselines, one process.

The paper design, 1000 log-spaced frequencies 0.5-80 Hz, outputs seat_z, seat_y,
backrest_z, head_z and all 16 track inputs (and all 54 DoF as outputs):

  (a) a per-frequency ``numpy.linalg.solve`` loop,
  (b) one stacked solve over all frequencies (``ridecore.frf(method="direct")``),
  (c) ``control.frequency_response`` (python-control, slycot tb05ad where installed)
      on the same state-space system,

printed as ratios to ``ridecore.frf`` (modal, default) together with each method's
maximum error relative to (b).  Run:  python benchmarks/frf.py [--repeat 5]
Needs the ``bench`` extra (control, slycot).  Results go in docs/PERFORMANCE.md.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import ridecore
from ridecore._frf import frf


def _best(fn, repeat):
    best = np.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def loop_solve(model, f, S, cols):
    n_out, n_in = S.shape[0], len(cols)
    H = np.empty((f.size, n_out, n_in), complex)
    Kq, Cq = model.Kq[:, cols], model.Cq[:, cols]
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        D = model.K - w * w * model.M + 1j * w * model.C
        H[k] = S @ np.linalg.solve(D, Kq + 1j * w * Cq)
    return H


def state_space(model, S, cols):
    """(A, B, C, D) with x = (q, q' - M^-1 Cq u): the u' input term disappears."""
    n = model.n_dof
    Kq, Cq = model.Kq[:, cols], model.Cq[:, cols]
    MK = np.linalg.solve(model.M, model.K)
    MC = np.linalg.solve(model.M, model.C)
    MCq = np.linalg.solve(model.M, Cq)
    MKq = np.linalg.solve(model.M, Kq)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-MK, -MC]])
    B = np.vstack([MCq, MKq - MC @ MCq])
    C = np.hstack([S, np.zeros_like(S)])
    D = np.zeros((S.shape[0], len(cols)))
    return A, B, C, D


def control_fr(model, f, S, cols):
    import control

    sys = control.ss(*state_space(model, S, cols))
    resp = control.frequency_response(sys, 2 * np.pi * f)
    # python-control returns (n_out, n_in, n_freq) complex
    return np.moveaxis(np.asarray(resp.complex), -1, 0)


def rel_err(H, ref):
    """Max over (output, input) pairs of max_f |H - ref| / max_f |ref|.  Pairs whose
    reference stays below 1e-9 of that input's largest response are zero by symmetry
    or unreachable (head.x) and hold only direct-solve round-off: they are skipped
    (tests/test_frf.py checks them separately)."""
    scale = np.abs(ref).max(axis=0)
    live = scale > 1e-9 * scale.max(axis=0, keepdims=True)
    err = np.abs(H - ref).max(axis=0) / np.where(live, scale, 1.0)
    return float(err[live].max())


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--n-freq", type=int, default=1000)
    args = ap.parse_args(argv)
    d = ridecore.load_design("paper")
    model = ridecore.build_model(d)
    f = np.geomspace(0.5, 80.0, args.n_freq)
    try:
        import control  # noqa: F401

        have_control = True
    except ImportError:
        have_control = False
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"numpy {np.__version__}")
    for label, outputs in (("4 seat/head outputs", ["seat_z", "seat_y", "backrest_z", "head_z"]),
                           ("all 54 DoF", list(model.dofs))):
        S = model.output_rows(outputs)
        cols = list(range(len(model.inputs)))
        t_modal, H_modal = _best(lambda o=outputs: frf(model, f, o).H, args.repeat)
        t_direct, H_direct = _best(lambda o=outputs: frf(model, f, o, method="direct").H, args.repeat)
        t_loop, H_loop = _best(lambda S=S, c=cols: loop_solve(model, f, S, c), max(1, args.repeat // 2))
        rows = [("ridecore.frf (modal)", t_modal, rel_err(H_modal, H_direct)),
                ("(a) per-frequency solve loop", t_loop, rel_err(H_loop, H_direct)),
                ("(b) stacked solve", t_direct, 0.0)]
        if have_control:
            t_ctl, H_ctl = _best(lambda S=S, c=cols: control_fr(model, f, S, c), max(1, args.repeat // 2))
            rows.append(("(c) control.frequency_response", t_ctl, rel_err(H_ctl, H_direct)))
        print(f"\n{label}, {f.size} frequencies, {len(cols)} inputs, {model.n_dof} DoF")
        print(f"  {'method':34s} {'time (ms)':>10s} {'ratio to modal':>15s} {'max rel err vs (b)':>19s}")
        for name, t, e in rows:
            print(f"  {name:34s} {t * 1e3:10.2f} {t / t_modal:15.1f} {e:19.2e}")
    if not have_control:
        print("\n(c) skipped: python-control not installed (pip install -e '.[bench]')")


if __name__ == "__main__":
    main()
