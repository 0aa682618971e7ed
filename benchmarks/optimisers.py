"""Benchmark of the optimisers shipped in ``optimise``: the three methods on presets
with equal budgets (docs/OPTIMISATION.md).

Run from the repository root (ridecore installed, e.g. ``pip install -e .``):

    python benchmarks/optimisers.py --budget 150 --jobs 2 --seed 0 [--problems seat suspension]

Prints a Markdown table per problem: best objective reached, evaluations to get
within 1 % and 0.1 % of the best of all methods (and within 1 % of the method's
own best), wall time; writes compare.json (with the optimum variables and
constraint margins) into a new run folder.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from optimise import METHODS, load_problem, optimise
from ridecore import new_run_dir, write_json


def compare(problems, budget: int, seed: int, n_jobs: int, rel: float = 0.01):
    """{problem: {method: row}} with row = best, evaluations, within-rel counts, time, x."""
    out = {}
    for name in problems:
        p = load_problem(name)
        runs = {}
        for method in METHODS:
            t0 = time.perf_counter()
            r = optimise(p, method, budget=budget, seed=seed, n_jobs=n_jobs, progress=True)
            runs[method] = (r, time.perf_counter() - t0)
        best = min(r.objective for r, _ in runs.values())
        out[name] = {
            m: {
                "baseline": r.baseline_objective,
                "best": r.objective,
                "feasible": r.feasible,
                "evaluations": r.evaluations,
                "to_within_best_of_all": r.evaluations_to_within(rel, best),
                "to_within_own_best": r.evaluations_to_within(rel),
                "to_within_tenth_of_rel": r.evaluations_to_within(rel / 10, best),
                "wall_s": t,
                "x": r.x,
                "at_bound": {v.name: v.at_bound for v in r.variables if v.at_bound},
                "constraints": {c.name: [c.value, c.limit, c.margin] for c in r.constraints},
                "message": r.message,
            }
            for m, (r, t) in runs.items()
        }
    return out


def markdown(results, budget: int, rel: float = 0.01) -> str:
    lines = []
    for name, rows in results.items():
        base = next(iter(rows.values()))["baseline"]
        lines += [f"### `{name}` (budget {budget}, baseline a_v = {base:.4f} m/s²)", "",
                  f"| method | best a_v (m/s²) | change | evaluations used | to within {rel:.0%} of "
                  f"the best of all | to within {rel / 10:.1%} of it | to within {rel:.0%} of its "
                  "own best | wall time (s) |",
                  "|---|---|---|---|---|---|---|---|"]
        for m, r in rows.items():
            lines.append(
                f"| {m} | {r['best']:.4f} | {100 * (r['best'] / r['baseline'] - 1):+.1f} % | "
                f"{r['evaluations']} | {r['to_within_best_of_all'] or 'not reached'} | "
                f"{r['to_within_tenth_of_rel'] or 'not reached'} | {r['to_within_own_best']} | "
                f"{r['wall_s']:.0f} |")
        lines.append("")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python benchmarks/optimisers.py", description=__doc__)
    ap.add_argument("--problems", nargs="+", default=["seat", "suspension"])
    ap.add_argument("--budget", type=int, default=150)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    res = compare(a.problems, a.budget, a.seed, a.jobs)
    folder = new_run_dir(a.out, "optimise-compare", f"budget{a.budget}")
    write_json(folder / "compare.json", res)
    print(markdown(res, a.budget))
    print(json.dumps(res, indent=1, default=str), file=sys.stderr)
    print(f"written: {folder}/compare.json", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
