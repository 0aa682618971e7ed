"""Issue 25's start-up target: each quick ``ride`` command's wall time as a ratio to
``python -c "import numpy"``, measured in the same run.

Run:  python benchmarks/startup.py [--repeat 7] [--before OTHER_VENV/bin/python]

Each command is a fresh process started by the installed ``ride`` script next to the
interpreter (what a user types), stdout discarded, wall time from start to exit
(subprocess, ``time.perf_counter``).  Repeats are interleaved over the commands (the
machine's speed drifts) and the median of ``--repeat`` is reported, in seconds and as
a ratio to the median of ``python -c "import numpy"`` from the same interpreter in the
same rounds.  Targets: ``--version``, ``--help`` and ``list designs`` at most 0.3 s and
at most 2x import numpy; ``run paper --no-figures`` at most 1.5 s.

Bytecode: every command runs with a fresh ``PYTHONPYCACHEPREFIX`` (a temporary folder
per interpreter) and ``PYTHONDONTWRITEBYTECODE`` unset, after one untimed warm-up
round, so the times are those of an installation whose bytecode is cached (as pip
leaves a normal install) whatever the caller's environment, and the source tree is
not written to.  ``--before`` times a second interpreter (e.g. a virtual environment
with the commit before issue 25 installed) in the same rounds, for before/after pairs
from the same machine and run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGET_S = {"--version": 0.3, "--help": 0.3, "list designs": 0.3, "run paper --no-figures": 1.5}
TARGET_RATIO = {"--version": 2.0, "--help": 2.0, "list designs": 2.0}


def _commands(python: Path, out: Path) -> dict[str, list[str]]:
    ride = str(python.parent / "ride")
    return {
        "import numpy": [str(python), "-c", "import numpy"],
        "--version": [ride, "--version"],
        "--help": [ride, "--help"],
        "list designs": [ride, "list", "designs"],
        "run paper --no-figures": [ride, "run", "paper", "--no-figures", "--out", str(out)],
    }


def _wall_s(cmd: list[str], env: dict[str, str], cwd: Path) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, cwd=cwd, check=True)
    return time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="timed rounds (default 7)")
    ap.add_argument("--python", type=Path, default=Path(sys.executable),
                    help="the interpreter whose ride is timed (default: this one)")
    ap.add_argument("--before", type=Path, default=None,
                    help="a second interpreter timed in the same rounds (before/after)")
    args = ap.parse_args(argv)
    labels = {"after": args.python} if args.before is None else {"before": args.before, "after": args.python}
    with tempfile.TemporaryDirectory(prefix="ride-startup-") as tmp:
        tmp = Path(tmp)
        runs, envs = {}, {}
        for label, python in labels.items():
            (tmp / label / "out").mkdir(parents=True)
            runs[label] = _commands(python.absolute(), tmp / label / "out")
            env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
            env["PYTHONPYCACHEPREFIX"] = str(tmp / label / "pycache")
            envs[label] = env
        times = {label: {name: [] for name in cmds} for label, cmds in runs.items()}
        for rnd in range(args.repeat + 1):  # round 0 warms the bytecode cache, untimed
            for label, cmds in runs.items():
                for name, cmd in cmds.items():
                    t = _wall_s(cmd, envs[label], tmp)
                    if rnd:
                        times[label][name].append(t)
    print(f"wall time, median of {args.repeat} interleaved rounds; ratio to python -c 'import numpy' "
          f"from the same interpreter")
    for label, by_name in times.items():
        numpy_s = statistics.median(by_name["import numpy"])
        print(f"\n{label}: {labels[label]}")
        for name, ts in by_name.items():
            s = statistics.median(ts)
            target = []
            if name in TARGET_S:
                target.append(f"<= {TARGET_S[name]} s")
            if name in TARGET_RATIO:
                target.append(f"<= {TARGET_RATIO[name]}x")
            print(f"  {name:24s} {s:6.3f} s  {s / numpy_s:5.2f}x  (min {min(ts):.3f} s)"
                  + (f"  target {', '.join(target)}" if target else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
