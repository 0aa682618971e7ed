"""Re-run the shipped optimisation presets on both bases, with and without the design
checks' constraints (issue 23: how much of each earlier gain survives), and print the
table of docs/OPTIMISATION.md "Where the metric does not look".

    python docs/restate_gains.py [--jobs N]

Each run: the trust-region surrogate, seed 0, the preset's documented budget; the
baseline and the optimum evaluated on the standard's basis as well, so every gain is
stated on one basis.  Takes minutes (12 optimisations).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import warnings

import optimise
import ridecore
import ridecore.engine

BUDGETS = {"seat": 150, "suspension": 150, "along-car": 60}


def run(preset: str, basis: str, checks: bool, jobs: int) -> dict:
    p = optimise.load_problem(preset)
    p = dataclasses.replace(p, base=p.base.with_settings(basis=basis))
    if not checks:
        p = dataclasses.replace(p, curving=None, modes=None)
    r = optimise.optimise(p, "surrogate", budget=BUDGETS[preset], seed=0, n_jobs=jobs)
    best = optimise.optimum_design(p, r)
    metric = p.objective.metric
    std = {}
    for name, d in (("baseline", p.base), ("optimum", best)):
        d = d.with_settings(basis="iso2631-1-comfort")
        if metric == "a_v":
            std[name] = ridecore.evaluate(d).a_v
        else:  # a per-position output (a_v@worst)
            std[name] = float(ridecore.engine.RideFunction(d, (), (metric,))([[]]).Y[0, 0])
    flags = ridecore.design_checks(best, cant_deficiency_m=p.cant_deficiency_m, limits=p.check_limits()).flags
    return {"preset": preset, "basis": basis, "checks": checks, "objective": metric,
            "baseline": float(r.baseline.objective), "optimum": float(r.objective),
            "gain_pct": 100.0 * (r.objective / r.baseline.objective - 1.0),
            "standard_baseline": std["baseline"], "standard_optimum": std["optimum"],
            "standard_gain_pct": 100.0 * (std["optimum"] / std["baseline"] - 1.0),
            "x": {k: float(v) for k, v in dict(r.x).items()}, "flags": list(flags), "feasible": bool(r.feasible)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n", 1)[0])
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", default=None, help="also write the rows as JSON here")
    args = ap.parse_args(argv)
    rows = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ridecore.WorkingSpaceWarning)
        for preset in BUDGETS:
            for basis in ("paper", "iso2631-1-comfort"):
                for checks in (False, True):
                    rows.append(run(preset, basis, checks, args.jobs))
                    print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    print("| preset | basis | checks as constraints | objective: baseline -> optimum | gain | "
          "on the standard's basis | flags of the optimum |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['preset']} | {r['basis']} | {'yes' if r['checks'] else 'no'} | {r['objective']} "
              f"{r['baseline']:.4f} -> {r['optimum']:.4f} m/s² | {r['gain_pct']:+.1f} % | "
              f"{r['standard_baseline']:.4f} -> {r['standard_optimum']:.4f} ({r['standard_gain_pct']:+.1f} %) | "
              f"{'; '.join(r['flags']) or 'none'} |")
    if args.out:
        with open(args.out, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
