"""Issue 25: what one optimiser candidate costs, in engine evaluations, in one process.

Run:  python benchmarks/candidate_cost.py --run [--rounds 2]     # the issue's figure
      python benchmarks/candidate_cost.py [--n 24] [--repeat 3] [--history DIR/history.csv]

--run: ``ride optimise suspension --budget 150 --jobs 2 --seed 0`` in this process,
the engine's time per candidate (every ``RideFunction`` call of the run, process
time, which the run spends in this process: the trust region's batches are one
chunk) divided by one engine evaluation: the per-design time of the batch engine's
chunk of 16 rows (``evaluate_rows`` of the preset's objective metrics, fresh random
designs), measured before and after each run and averaged.  Prints the ratio per
round, the run's optimum a_v and the reported hunting speeds.

One candidate is what the trust region sends: ``Problem.model_function()`` of the
``suspension`` preset on one row (the objective's metrics, the design checks
``check.*`` and the hunting constraint).  The unit is one engine evaluation (below);
``ridecore.evaluate`` (one call of the same design, the full RideMetrics with the
EN 12299 period law) is timed too.  Both on one BLAS thread, process time,
interleaved candidate by candidate (the VM's speed drifts; only ratios taken in this
process are meaningful), best of --repeat per candidate, then summed; the unit, one
engine evaluation, is the per-design time of a 16-row chunk of fresh random designs
(``evaluate_rows``, the batch engine's rate, as --run).  Also timed,
the same way, the pieces of a candidate: the metrics alone, the checks alone
(``check_arrays``), and the hunting column alone with the candidates' search and with
ride run's whole search to the problem's window end (the search before issue 25).

Candidates: --n uniform points in the preset's unit box (seed 1), or the rows of an
optimiser history (``ride optimise ... ; history.csv``), the candidates a real run
visits (most of them near the optimum, stable to well above the constraint speed).
"""

from __future__ import annotations

import argparse
import csv
import time
import warnings

import numpy as np


def run(rounds: int) -> None:
    """The optimise run's engine time per candidate, in engine evaluations (module doc)."""
    import glob
    import json
    import tempfile

    from threadpoolctl import threadpool_limits

    import optimise
    from ridecore.cli import main as ride
    from ridecore.engine import RideFunction

    p = optimise.load_problem("suspension")
    unit_fn = RideFunction(p.base, p.names, ("a_v",))
    rng = np.random.default_rng(7)
    acc = {"t": 0.0, "rows": 0}
    call = RideFunction.__call__
    import optimise._cli as ocli

    opt = ocli.optimise

    def timed_opt(*a, **k):
        t0 = time.process_time()
        try:
            return opt(*a, **k)
        finally:
            acc["opt"] = time.process_time() - t0

    def timed(self, X):
        t0 = time.process_time()
        try:
            return call(self, X)
        finally:
            acc["t"] += time.process_time() - t0
            acc["rows"] += np.atleast_2d(X).shape[0]

    def unit() -> float:
        best = np.inf
        with threadpool_limits(limits=1), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for _ in range(5):
                X = p.to_x(rng.random((16, p.dim)))
                t0 = time.process_time()
                unit_fn(X)
                best = min(best, (time.process_time() - t0) / 16)
        return best

    unit()
    for r in range(rounds):
        u0 = unit()
        acc.update(t=0.0, rows=0)
        RideFunction.__call__ = timed
        ocli.optimise = timed_opt
        try:
            with tempfile.TemporaryDirectory() as out:
                ride(["optimise", "suspension", "--budget", "150", "--jobs", "2", "--seed", "0", "--out", out,
                      "--no-figures", "--json"])
                res = json.load(open(glob.glob(f"{out}/*/result.json")[0]))
        finally:
            RideFunction.__call__ = call
            ocli.optimise = opt
        u1 = unit()
        u = 0.5 * (u0 + u1)
        per = acc["t"] / acc["rows"]
        h = {k: v["hunting_speed_kmh"] for k, v in res["hunting"].items()}
        print(f"round {r + 1}: engine {acc['t']:.2f} s for {acc['rows']} rows, {per * 1e3:.2f} ms/candidate; "
              f"one evaluation (16-row chunk) {u * 1e3:.2f} ms ({u0 * 1e3:.2f}/{u1 * 1e3:.2f}); "
              f"engine per candidate = {per / u:.2f} evaluations; the optimiser's whole compute "
              f"{acc['opt']:.2f} s = {acc['opt'] / acc['rows'] / u:.2f} evaluations per candidate; "
              f"optimum a_v {res['optimum']['a_v']:.6f}, "
              f"reported hunting {h}", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=24)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--history", default=None, help="history.csv of a ride optimise run")
    ap.add_argument("--run", action="store_true", help="the optimise run's engine time per candidate")
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args(argv)
    if args.run:
        run(args.rounds)
        return 0
    from dataclasses import replace

    from threadpoolctl import threadpool_limits

    import optimise
    import ridecore
    from ridecore._checks import check_arrays
    from ridecore.engine import HuntingSearch, RideFunction

    p = optimise.load_problem("suspension")
    if args.history:
        with open(args.history) as f:
            X = np.array([[float(r[n]) for n in p.names] for r in csv.DictReader(f)])
    else:
        X = p.to_x(np.random.default_rng(1).random((args.n, p.dim)))
    fn = p.model_function()
    old = HuntingSearch(*(getattr(fn.hunting, k) for k in ("v_min_kmh", "v_max_kmh", "step_kmh", "tol_kmh")))
    metrics = replace(fn, outputs=tuple(o for o in fn.outputs if o != "hunting_speed_kmh"
                                        and not o.startswith("check.")), speed_policy="mean")
    hunt_new = replace(fn, outputs=("hunting_speed_kmh",), speed_policy="mean")
    hunt_old = replace(hunt_new, hunting=old)
    speed = (p.objective.speeds_kmh or (p.base.settings.speed_kmh,))[0]

    def design(x):
        return p.base.with_overrides(dict(zip(p.names, map(float, x))))

    unit_fn = RideFunction(p.base, p.names, ("a_v",))
    chunks = p.to_x(np.random.default_rng(7).random((16 * len(X) * args.repeat + 16, p.dim)))
    pos = {"k": 0}

    def chunk(_x):  # one engine evaluation: a fresh 16-row chunk, timed whole (divided below)
        k = pos["k"] = (pos["k"] + 16) % (chunks.shape[0] - 16)
        unit_fn(chunks[k:k + 16])

    parts = {
        "evaluation (16-row chunk, per design)": chunk,
        "ridecore.evaluate (one call, the default basis)": lambda x: ridecore.evaluate(design(x), speed_kmh=speed),
        "candidate (model_function, one row)": lambda x: fn(x[None]),
        "  metrics alone": lambda x: metrics(x[None]),
        "  checks alone (check_arrays)": lambda x: check_arrays(design(x), None, speed,
                                                                 cant_deficiency_m=p.cant_deficiency_m),
        "  hunting column, candidates' search": lambda x: hunt_new(x[None]),
        "  hunting column, whole search to the window end (before)": lambda x: hunt_old(x[None]),
    }
    t = {k: 0.0 for k in parts}
    with threadpool_limits(limits=1), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for f in parts.values():  # warm: caches, imports
            f(X[0])
        for x in X:
            best = {k: np.inf for k in parts}
            for _ in range(args.repeat):
                for k, f in parts.items():
                    t0 = time.process_time()
                    f(x)
                    best[k] = min(best[k], time.process_time() - t0)
            for k in parts:
                t[k] += best[k]
    t["evaluation (16-row chunk, per design)"] /= 16
    e = t["evaluation (16-row chunk, per design)"]
    src = args.history or f"{len(X)} uniform points in the box"
    print(f"suspension preset, candidates: {src}; one BLAS thread, process time, best of {args.repeat}, interleaved")
    print(f"hunting search: candidates {fn.hunting}; before {old}")
    for k, v in t.items():
        print(f"{k:60s} {v / len(X) * 1e3:7.2f} ms  {v / e:5.2f} evaluations")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
