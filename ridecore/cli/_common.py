"""Arguments shared by the subcommands: one design, and the parallel workers."""

from __future__ import annotations

from .._batch import BACKENDS
from .._validation import ParameterError, check_choice

__all__ = ["add_design_arguments", "resolve_backend"]


def add_design_arguments(p) -> None:
    """DESIGN (positional, default paper), --speed KMH and --track NAME."""
    p.add_argument("design", nargs="?", default="paper",
                   help="shipped design name, design TOML or optimisation folder (default: paper)")
    p.add_argument("--speed", type=float, default=None, metavar="KMH",
                   help="speed in km/h (default: the design's)")
    p.add_argument("--track", default=None, metavar="NAME",
                   help="track spectrum (default: the design's), e.g. paper, fra4, ore-high")


def resolve_backend(args) -> str:
    """The batch backend of --backend, --scheduler and --jobs: --backend if given,
    else dask when a --scheduler is given, else loky; a --scheduler needs dask and
    --jobs at least one worker (checked before any run folder is made)."""
    backend = args.backend or ("dask" if args.scheduler else "loky")
    check_choice(backend, "backend", BACKENDS)
    if args.scheduler and backend != "dask":
        raise ParameterError(f"--scheduler: expected --backend dask, got --backend {backend}")
    if args.jobs < 1:
        raise ParameterError(f"--jobs: expected at least 1 worker, got {args.jobs}")
    return backend
