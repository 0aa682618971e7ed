"""Where one ``ridecore.evaluate`` spends its time (cProfile, grouped by stage).

Run:  python benchmarks/profile_evaluate.py [--n 200]
Prints the share of: eigen-decompositions, the other linear algebra of the modal
factors, the response products (lag-factorised S_yy), model assembly, design
overrides (validation), and the metrics.  Figures go in docs/PERFORMANCE.md.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import warnings

import ridecore

warnings.simplefilter("ignore")

# (label, (file fragment, function name)) -- cumulative times, nested stages subtracted below
STAGES = {
    "evaluate": ("_evaluate.py", "analyse"),
    "spectra": ("_evaluate.py", "ride_spectra"),
    "response": ("_response.py", "lagged_response"),
    "modal factors": ("_frf.py", "modal_factors"),
    "eig": ("_linalg.py", "eig"),
    "assembly": ("_model.py", "build_model"),
    "overrides": ("_design.py", "with_overrides"),
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200, help="evaluations to profile")
    args = ap.parse_args(argv)
    d = ridecore.load_design("paper")
    ridecore.evaluate(d)
    prof = cProfile.Profile()
    prof.enable()
    for i in range(args.n):
        ridecore.evaluate(d.with_overrides({"k_56_z": 5.3e5 + i}))
    prof.disable()
    st = pstats.Stats(prof)
    cum = {}
    for (file, _line, func), (_cc, _nc, _tt, ct, _callers) in st.stats.items():
        for label, (frag, name) in STAGES.items():
            if file.endswith(frag) and func == name:
                cum[label] = cum.get(label, 0.0) + ct
    total = cum["evaluate"] + cum["overrides"]
    parts = {
        "eigen-decompositions (numpy.linalg.eig)": cum["eig"],
        "other modal linear algebra (solves, conditioning)": cum["modal factors"] - cum["eig"],
        "response products (wheelset sum, outputs, S_yy)": cum["response"] - cum["modal factors"],
        "model assembly (basis recombination)": cum["assembly"],
        "spectra bookkeeping (PSD diagonals, inputs)": cum["spectra"] - cum["response"] - cum["assembly"],
        "metrics (weighting, bands, exposure, indices, peaks)": cum["evaluate"] - cum["spectra"],
        "design overrides (validation)": cum["overrides"],
    }
    print(f"{args.n} evaluations, {total / args.n * 1e3:.2f} ms each under cProfile")
    for k, v in parts.items():
        print(f"  {k:55s} {v / args.n * 1e3:7.2f} ms  {v / total:6.1%}")


if __name__ == "__main__":
    main()
