"""What one machine can be asked for: the work limits every batch consumer states
before it starts (studies, sweeps, fronts, uncertainty runs).

One owner for the figures, so a study and a Pareto front refuse the same work
with the same numbers.
"""

from __future__ import annotations

import math
import os

from .._validation import ParameterError, check_int

__all__ = ["MAX_EVALUATIONS", "SECONDS_PER_EVALUATION", "physical_memory_bytes", "MEMORY_SHARE",
           "n_freq_cost", "check_n_freq", "MIN_N_FREQ"]

#: evaluations a run may start without an explicit --max-evaluations: 100 000 at
#: SECONDS_PER_EVALUATION is ~28 min on one worker, the most a run should take
#: unasked
MAX_EVALUATIONS = 100_000
#: wall time of one evaluation on one worker, s: the slowest rate measured through the
#: engine, 67.6-72 evaluations/s on one worker of a loaded 2-core machine (the ``all``
#: study preset, 5632 rows in 78.2 s; 113.5/s in a quieter run); docs/PERFORMANCE.md
#: gives 300-480/s on 2 idle cores, while 25/s was seen with the cores shared by a
#: test run: the ETA is an order of magnitude, not a promise
SECONDS_PER_EVALUATION = 1.0 / 60.0


def physical_memory_bytes() -> float:
    """This machine's physical memory, bytes (os.sysconf; inf where unknown)."""
    try:
        return float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return math.inf


#: the share of the machine's memory one evaluation may plan to use (as a coupled
#: car may: ridecore._passengers)
MEMORY_SHARE = 0.5
#: the fewest frequencies of the comfort grid (ridecore._evaluate._grid)
MIN_N_FREQ = 50
#: peak memory of one evaluation against the grid size n, bytes: N_FREQ_BYTES_SQ n^2
#: (three dense n x n float arrays of the band quadrature above its precomputed
#: range) plus N_FREQ_BYTES_ROW n per design of the batch (its response spectra).
#: Measured with ru_maxrss over the imported process (paper design, 2-core VM):
#: n = 2000: +100 MB, n = 8000: +1533 MB (24.0 n^2), 16 rows at n = 8000: +145 MB
#: more than one (1.1 kB per frequency and row); n = 32000 (24.6 GB estimated) was
#: killed by the kernel on a 23 GB machine
N_FREQ_BYTES_SQ = 24.0
N_FREQ_BYTES_ROW = 1.3e3
#: wall time of one evaluation against n, s: N_FREQ_SECONDS_SQ n^2 (0.67 s at 2000,
#: 9.3 s at 8000 on one core of the loaded 2-core VM; 300 frequencies, the default,
#: are the ~15 ms of SECONDS_PER_EVALUATION)
N_FREQ_SECONDS_SQ = 1.45e-7
#: the longest one evaluation may be planned to take, s (MAX_EVALUATIONS' ~28 min)
MAX_EVALUATION_S = MAX_EVALUATIONS * SECONDS_PER_EVALUATION


def n_freq_cost(n_freq: int, rows: int = 1) -> tuple[float, float]:
    """(peak bytes, seconds) estimated for an evaluation of ``rows`` designs on a grid
    of ``n_freq`` frequencies (the measured costs above)."""
    n = float(n_freq)
    return N_FREQ_BYTES_SQ * n * n + N_FREQ_BYTES_ROW * n * rows, N_FREQ_SECONDS_SQ * n * n


def check_n_freq(n_freq, rows: int = 1, name: str = "n_freq") -> int:
    """``n_freq`` as an int if it is an integer of at least MIN_N_FREQ whose
    evaluation fits in MEMORY_SHARE of this machine's memory and MAX_EVALUATION_S,
    else ParameterError with the estimate and the limit (before anything is allocated)."""
    n = check_int(n_freq, name, MIN_N_FREQ, what="frequencies")
    need, secs = n_freq_cost(n, rows)
    have = MEMORY_SHARE * physical_memory_bytes()
    if need > have or secs > MAX_EVALUATION_S:
        raise ParameterError(
            f"{name}: expected a grid whose evaluation fits in {have / 1e9:.1f} GB (half this machine's "
            f"memory) and {MAX_EVALUATION_S / 60:.0f} min, got {n} frequencies: an estimated "
            f"{need / 1e9:.3g} GB and {secs / 60:.3g} min (the default is 300)")
    return n
