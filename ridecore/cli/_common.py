"""Arguments shared by ridecore's own subcommands: one design."""

from __future__ import annotations

__all__ = ["add_design_arguments"]


def add_design_arguments(p) -> None:
    """DESIGN (positional, default paper), --speed KMH and --track NAME."""
    p.add_argument("design", nargs="?", default="paper",
                   help="shipped design name, design TOML or optimisation folder (default: paper)")
    p.add_argument("--speed", type=float, default=None, metavar="KMH",
                   help="speed in km/h (default: the design's)")
    p.add_argument("--track", default=None, metavar="NAME",
                   help="track spectrum (default: the design's), e.g. paper, fra4, ore-high")
