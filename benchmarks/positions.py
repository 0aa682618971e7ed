"""Issue 14's map target: a 20-position comfort map against one evaluation, in one process.

Run:  python benchmarks/positions.py [--repeat 7] [--basis paper]

For each shipped coach (paper, intercity-flex): ``ridecore.evaluate`` of the design
(one modal solve, the full RideMetrics at the reference seat) against
``ridecore.position_metrics`` at the 20 points of ``ridecore.map_positions`` (one
modal solve of the carbody DoF the floor rows touch, then the one-way seat of every
position; what ``ride map`` computes).  Both warm (the assembly's parametric
matrices and the grids cached, as in a study or a second call), one BLAS thread,
repeats interleaved (the VM's speed drifts), process time, median of --repeat.
Each repeat moves k_45_z by 1e-9 relative so that no per-design cache serves it.
Prints ms per call and the ratio map / evaluation (target <= 1.5).  --basis: the
evaluation basis of both (default the designs' own, ISO 2631-1 comfort with EN 12299's
percentile N_MV, whose per-position percentiles dominate the map; ``paper``: the
r.m.s. N_MV, where the modal solve and the kernel's other work dominate).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

import ridecore


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--points", type=int, default=20)
    ap.add_argument("--basis", default=None, help="evaluation basis of both (default: the design's)")
    args = ap.parse_args(argv)
    with threadpool_limits(limits=1):
        for name in ("paper", "intercity-flex"):
            base = ridecore.load_design(name)
            if args.basis:
                base = base.with_settings(basis=args.basis)
            pos = ridecore.map_positions(base, args.points, 0.0)
            ridecore.evaluate(base)
            ridecore.position_metrics(base, pos)
            te, tm = [], []
            for r in range(args.repeat):
                d = base.with_overrides({"k_45_z": base["k_45_z"] * (1 + 1e-9 * (r + 1))})
                t = time.process_time()
                ridecore.evaluate(d)
                te.append(time.process_time() - t)
                t = time.process_time()
                ridecore.position_metrics(d, pos)
                tm.append(time.process_time() - t)
            ratio = float(np.median(np.array(tm) / np.array(te)))
            print(f"{name} ({base.settings.evaluation_basis.name}): evaluate {np.median(te) * 1e3:.1f} ms, "
                  f"{len(pos)}-position map "
                  f"{np.median(tm) * 1e3:.1f} ms, map / evaluation {ratio:.2f} (target <= 1.5)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
