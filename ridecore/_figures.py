"""Figures: the one helper every command draws through, and the paper's Figs
6-7, 10-13 (matplotlib).

Drawn with the object API (``matplotlib.figure.Figure`` on its own Agg canvas,
:func:`new_figure`): no pyplot and no ``matplotlib.use``, so neither the user's
backend nor pyplot's figure registry changes.  :func:`save_figure` writes a
figure in the format and resolution of a :class:`FigureOptions` (the commands'
``--figure-format png|svg|pdf`` and ``--dpi N``, :func:`add_figure_arguments`),
never through a symlink planted at the path."""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import iso2631
from ._outputs import write_bytes
from ._validation import ParameterError, check_choice

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["FIGURE_FORMATS", "DPI_RANGE", "FigureOptions", "new_figure", "save_figure",
           "add_figure_arguments", "add_axis_factors_argument", "apply_basis_arguments", "check_axis_factors",
           "figure_options",
           "seat_psd_figure", "band_figure", "transmissibility_figure"]

#: the file formats a figure can be written in (matplotlib's Agg, SVG and PDF backends)
FIGURE_FORMATS = ("png", "svg", "pdf")
#: dots per inch a figure may be rasterised at: below 50 the axis text is
#: illegible at the default sizes; above 1200 (print quality is 300-600) a
#: 10 x 8 in figure is 115 Mpixel, about 0.5 GB of RGBA to rasterise
DPI_RANGE = (50, 1200)


@dataclass(frozen=True)
class FigureOptions:
    """How figures are written: format (``FIGURE_FORMATS``) and dpi (dots per
    inch, ``DPI_RANGE``; for SVG and PDF it sets the resolution of raster parts).
    Checked at construction: ParameterError naming the option and the value."""

    format: str = "png"
    dpi: int = 110

    def __post_init__(self) -> None:
        check_choice(self.format, "--figure-format", FIGURE_FORMATS)
        lo, hi = DPI_RANGE
        if isinstance(self.dpi, bool) or not isinstance(self.dpi, int | np.integer) or not lo <= self.dpi <= hi:
            raise ParameterError(f"--dpi: expected an integer from {lo} to {hi} dots per inch "
                                 f"(legible to print quality), got {self.dpi!r}")

    def path(self, path: str | Path) -> Path:
        """``path`` with this format's suffix (``seat_psd.png`` -> ``seat_psd.svg``)."""
        return Path(path).with_suffix(f".{self.format}")


def new_figure(figsize, layout: str | None = "constrained") -> Figure:
    """A (constrained-layout) Figure on its own Agg canvas, outside pyplot;
    figsize (width, height) in inches."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout=layout)
    FigureCanvasAgg(fig)
    return fig


# the figures' historic name inside ridecore (ridecore._compare)
_figure = new_figure


def save_figure(fig: Figure, path: str | Path, options: FigureOptions | None = None) -> Path:
    """Write ``fig`` to ``path`` with the suffix of ``options.format``, at
    ``options.dpi`` (default FigureOptions(): PNG, 110 dpi); returns the path
    written."""
    options = options or FigureOptions()
    buf = io.BytesIO()
    fig.savefig(buf, format=options.format, dpi=options.dpi)
    return write_bytes(options.path(path), buf.getvalue())


def add_figure_arguments(p, *, default_dpi: int = 110) -> None:
    """--no-figures, --figure-format png|svg|pdf and --dpi N on an argparse parser
    (checked by :func:`figure_options`, before anything is computed)."""
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument("--figure-format", default="png", metavar="|".join(FIGURE_FORMATS),
                   help="file format of the figures (default png)")
    p.add_argument("--dpi", type=int, default=default_dpi, metavar="N",
                   help=f"figure resolution in dots per inch, {DPI_RANGE[0]} to {DPI_RANGE[1]} "
                        f"(default {default_dpi})")
    # a command that writes figures hands on its run folder as one HTML file too
    p.add_argument("--report", action="store_true",
                   help="also write report.html into the run folder: tables, figures, interactive plots, "
                        "provenance (ride report RUN_DIR later does the same)")


def figure_options(args) -> FigureOptions | None:
    """The FigureOptions of parsed arguments, None with --no-figures (the options
    are checked either way, so a bad value is an error, not silently unused)."""
    opts = FigureOptions(args.figure_format, args.dpi)
    return None if args.no_figures else opts


def add_axis_factors_argument(p) -> None:
    """--basis NAME (the evaluation basis, ridecore._basis.BASES; default: the
    design's) and --axis-factors NAME (the ISO 2631-1 axis-factor set of a_v,
    :data:`ridecore.iso2631.AXIS_FACTORS`; default: the basis's)."""
    from ._basis import BASES

    p.add_argument("--basis", default=None, metavar="|".join(BASES),
                   help="evaluation basis: how the comfort numbers are formed (default: the design's "
                        "[evaluation] basis, iso2631-1-comfort unless the file names another); "
                        "'paper' reproduces the paper's numbers")
    p.add_argument("--axis-factors", default=None, metavar="|".join(iso2631.AXIS_FACTORS),
                   help="ISO 2631-1 axis factors k_x, k_y, k_z of a_v (default: the basis's); a "
                        "set other than the basis's makes a variant basis, named in every result")


def apply_basis_arguments(design, args):
    """``design`` with the --basis and --axis-factors of ``args`` applied (in that
    order: a basis brings its own axis factors); ParameterError naming the option."""
    basis = getattr(args, "basis", None)
    if basis is not None:
        from ._basis import BASES

        design = design.with_settings(basis=check_choice(basis, "--basis", BASES))
    factors = check_axis_factors(getattr(args, "axis_factors", None))
    if factors is not None:
        design = design.with_settings(axis_factors=factors)
    return design


def check_axis_factors(name: str | None) -> str | None:
    """``name`` if it is a set of :data:`ridecore.iso2631.AXIS_FACTORS` (or None), else
    ParameterError naming --axis-factors, the value and the choices."""
    return None if name is None else check_choice(name, "--axis-factors", iso2631.AXIS_FACTORS)


def seat_psd_figure(path: Path, f_hz, psd_z, psd_y, f_min_hz, f_max_hz, title: str,
                    options: FigureOptions | None = None) -> Path:
    """Vertical and lateral seat acceleration PSD,
    (m/s^2)^2/Hz, against frequency (Hz) (paper Figs 6-7)."""
    fig = new_figure((10, 4))
    axes = fig.subplots(1, 2)
    sel = (f_hz >= f_min_hz * 0.89) & (f_hz <= f_max_hz * 1.12)
    for ax, psd, name in zip(axes, (psd_z, psd_y), ("vertical", "lateral")):
        ax.loglog(f_hz[sel], psd[sel])
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("acceleration PSD ((m/s²)²/Hz)")
        ax.set_title(f"{name} PSD at the seat")
        ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(title)
    return save_figure(fig, path, options)


def band_figure(path: Path, bands, weighted_z, weighted_y, boundary: str, title: str,
                options: FigureOptions | None = None) -> Path:
    """Weighted 1/3-octave band r.m.s. (m/s^2)
    against the ISO 2631:1985 exposure boundaries for 1, 2.5, 4 and 8 h (paper
    Figs 10-11)."""
    fn = {"fdp": iso2631.fdp_boundary, "reduced-comfort": iso2631.reduced_comfort_boundary}[boundary]
    fig = new_figure((10, 4))
    axes = fig.subplots(1, 2)
    f = bands.nominal_hz
    inside = (f >= 1.0) & (f <= 80.0)
    for ax, vals, axis, name in zip(axes, (weighted_z, weighted_y), ("z", "y"), ("vertical", "lateral")):
        ax.loglog(f, vals, "o-", label="weighted band r.m.s.")
        for t in (1, 2.5, 4, 8):
            ax.loglog(f[inside], fn(f[inside], t, axis), "--", lw=1, label=f"{t:g} h {boundary}")
        ax.set_xlabel("1/3-octave band centre (Hz)")
        ax.set_ylabel("r.m.s. acceleration (m/s²)")
        ax.set_title(f"{name} weighted band r.m.s. at the seat")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return save_figure(fig, path, options)


def transmissibility_figure(path: Path, f_hz, vsth, vbth, vsth_rigid, title: str,
                            options: FigureOptions | None = None) -> Path:
    """|VSTH| and |VBTH| (dimensionless) over
    1-20 Hz (paper Figs 12-13)."""
    sel = (f_hz >= 1.0) & (f_hz <= 20.0)
    fig = new_figure((6, 4))
    ax = fig.subplots()
    ax.plot(f_hz[sel], np.abs(vsth[sel]), label="VSTH (in vehicle, H1)")
    ax.plot(f_hz[sel], np.abs(vbth[sel]), label="VBTH (in vehicle, H1)")
    ax.plot(f_hz[sel], np.abs(vsth_rigid[sel]), ":", label="STHT, rigid seat + backrest")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("transmissibility |z_head / z_input| (-)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax.set_title(title)
    return save_figure(fig, path, options)
