"""Benchmark: wall time and evaluations/s of a Sobol' study for 1 and 2 workers.

    python benchmarks/study.py                     # suspension preset, N = 256
    python benchmarks/study.py --n 1024 --jobs 1 2
    python benchmarks/study.py --preset seat --n 16 --backend loky

Prints a table (workers, evaluations, wall s, evaluation-only s, evaluations/s,
speed-up over the first worker count, parallel efficiency = speed-up x first
count / workers) and checks that every worker count gave
bit-identical outputs.  The wall time covers sampling, evaluation and the
SALib analysis with convergence checkpoints; the worker start-up (a warm-up
batch of 2 rows per worker, untimed in "wall s") is shown as "start s".
"""

from __future__ import annotations

import argparse
import platform
import sys
import time

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="suspension", help="study preset (default suspension)")
    ap.add_argument("--n", type=int, default=256, help="Sobol' base rows N (default 256)")
    ap.add_argument("--method", default="sobol", help="method (default sobol)")
    ap.add_argument("--jobs", type=int, nargs="+", default=[1, 2], help="worker counts")
    ap.add_argument("--backend", default="loky", choices=("loky", "dask", "sequential"))
    args = ap.parse_args(argv)

    from studies import load_study, run_study

    study = load_study(args.preset).with_changes(method=args.method, n=args.n)
    rows = []
    ref_Y = None
    from ridecore.engine import evaluate_batch
    from studies import model_function

    for j in args.jobs:
        # warm-up: start the workers (loky keeps them for the next call) and import
        # the model there, so that the timed run measures the study, not the start
        t0 = time.perf_counter()
        x0 = np.array([[p.nominal for p in study.parameters]] * (2 * j))
        evaluate_batch(model_function(study), x0, n_jobs=j, backend=args.backend, chunk_size=1,
                       progress=False)
        start = time.perf_counter() - t0
        t0 = time.perf_counter()
        res = run_study(study, n_jobs=j, backend=args.backend, progress=False)
        wall = time.perf_counter() - t0
        if ref_Y is None:
            ref_Y = res.Y
        same = bool(np.array_equal(res.Y, ref_Y, equal_nan=True))
        rows.append((j, res.n_evaluations, wall, res.batch.elapsed_s, same, res.n_failed, start))

    j0, wall0 = rows[0][0], rows[0][2]  # speed-up relative to the first worker count
    print(f"study {study.name}: {study.method.name}, N = {study.method.n}, D = "
          f"{len(study.parameters)}, outputs {', '.join(study.outputs)}; backend {args.backend}")
    print(f"python {platform.python_version()}, {platform.machine()}, "
          f"{_cpus()} CPUs visible")
    print(f"{'workers':>7} {'start s':>8} {'evals':>7} {'wall s':>8} {'eval s':>8} "
          f"{'evals/s':>9} {'speed-up':>9} {'efficiency':>10} {'failed':>6} {'same Y':>6}")
    for j, n, wall, ev, same, failed, start in rows:
        speedup = wall0 / wall
        print(f"{j:>7} {start:>8.2f} {n:>7} {wall:>8.2f} {ev:>8.2f} {n / wall:>9.1f} "
              f"{speedup:>9.2f} "
              f"{speedup * j0 / j:>10.2f} {failed:>6} {str(same):>6}")
    return 0 if all(r[4] for r in rows) else 1


def _cpus() -> int:
    import os

    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


if __name__ == "__main__":
    sys.exit(main())
