"""Compare designs side by side: one row of ride metrics per design (``ride compare``).

Every design is evaluated with the SAME evaluation settings, those of the
first design (speed and track overridable), so that the rows differ only in the
vehicle and passenger parameters.  Per design (columns, see :data:`COLUMNS`):

- ISO 2631-1:1997 comfort at the seat: a_wz (Wk), a_wy (Wd), the vibration
  total value a_v = sqrt(Σ k_i² a_wi²) (eq. 19 of the paper, with the axis
  factors of the settings), its Annex C label and the longest exposure inside
  the ISO 2631:1985 boundary;
- VSTH / VBTH peak (frequency in Hz and magnitude, paper eqs 20-21),
  Sperling Wz (vertical, lateral) and EN 12299 N_MV at the floor;
- carbody bounce, pitch and roll natural frequencies: the lowest mode whose
  dominant DoF (largest kinetic-energy share) is carbody.z / .pitch / .roll
  (:func:`ridecore.modes`);
- the linear hunting critical speed (:func:`ridecore.hunting_speed`);
- suspension working space: 3-sigma spring deflection as % of the bump-stop
  clearance (:attr:`RideMetrics.working_space` x 100);
- optionally a_v at each of several speeds.

The change against the first design is (v - v_0) / |v_0| x 100 %.  Designs are
evaluated in parallel (joblib loky processes, one BLAS thread each, as
``ridecore._batch``); a design that cannot be evaluated (e.g. unstable above
its hunting speed) keeps its row, with the reason in ``error``.
"""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ._design import _SETTING_NAMES, Design, EvaluationSettings
from ._validation import ParameterError, RideCoreError, check_positive

__all__ = [
    "Column",
    "SpeedValue",
    "CompareRow",
    "CompareTable",
    "compare_designs",
    "COLUMNS",
    "CHART_KEYS",
]


@dataclass(frozen=True)
class Column:
    """One column of the table.

    key: field name (CSV/JSON key); header: short terminal header; unit: unit
    of the value ("" for none); better: "lower", "higher" or None (not ranked,
    e.g. natural frequencies have no better direction); text: True for the
    comfort label (no change %, no ranking).
    """

    key: str
    header: str
    unit: str
    better: str | None
    text: bool = False
    description: str = ""


#: fixed columns, in table order (a_v per speed are added by CompareTable.columns)
COLUMNS: tuple[Column, ...] = (
    Column("a_wz", "a_wz", "m/s²", "lower", description="Wk-weighted r.m.s. at the seat, vertical"),
    Column("a_wy", "a_wy", "m/s²", "lower", description="Wd-weighted r.m.s. at the seat, lateral"),
    Column("a_v", "a_v", "m/s²", "lower", description="vibration total value (axis factors)"),
    Column("comfort", "comfort", "", None, text=True, description="ISO 2631-1 Annex C label"),
    Column("longest_exposure_h", "exposure", "h", "higher",
           description="longest exposure inside the ISO 2631:1985 boundary"),
    Column("vsth_peak_hz", "VSTH f", "Hz", None, description="VSTH peak frequency"),
    Column("vsth_peak", "VSTH", "", "lower", description="VSTH peak magnitude"),
    Column("vbth_peak_hz", "VBTH f", "Hz", None, description="VBTH peak frequency"),
    Column("vbth_peak", "VBTH", "", "lower", description="VBTH peak magnitude"),
    Column("sperling_z", "Wz vert", "", "lower", description="Sperling Wz, vertical, floor"),
    Column("sperling_y", "Wz lat", "", "lower", description="Sperling Wz, lateral, floor"),
    Column("n_mv", "N_MV", "", "lower", description="EN 12299 mean comfort, floor"),
    Column("bounce_hz", "bounce", "Hz", None, description="carbody bounce frequency"),
    Column("pitch_hz", "pitch", "Hz", None, description="carbody pitch frequency"),
    Column("roll_hz", "roll", "Hz", None, description="carbody (lower) roll frequency"),
    Column("hunting_speed_kmh", "v_hunt", "km/h", "higher",
           description="linear hunting critical speed"),
    Column("working_space_primary_pct", "ws prim", "%", "lower",
           description="primary spring 3-sigma deflection, % of bump-stop clearance"),
    Column("working_space_bolster_pct", "ws bolst", "%", "lower",
           description="bolster spring 3-sigma deflection, % of bump-stop clearance"),
)

#: metrics of the grouped bar chart
CHART_KEYS = (
    "a_wz", "a_wy", "a_v", "sperling_z", "sperling_y", "n_mv", "vsth_peak", "bounce_hz",
    "hunting_speed_kmh", "working_space_primary_pct",
)

#: relative tolerance for "equal to the best value" (ties are all marked); far
#: above round-off (~1e-15) and far below any difference worth reporting
_TIE_REL = 1e-9

_FORMATS = {
    "a_wz": ".4f", "a_wy": ".4f", "a_v": ".4f", "longest_exposure_h": "g",
    "vsth_peak_hz": ".2f", "vsth_peak": ".3f", "vbth_peak_hz": ".2f", "vbth_peak": ".3f",
    "sperling_z": ".3f", "sperling_y": ".3f", "n_mv": ".3f", "bounce_hz": ".3f",
    "pitch_hz": ".3f", "roll_hz": ".3f", "hunting_speed_kmh": ".1f",
    "working_space_primary_pct": ".1f", "working_space_bolster_pct": ".1f",
}

#: RideMetrics working-space stage -> CompareRow field
_WS_FIELDS = {"primary_z": "working_space_primary_pct", "bolster_z": "working_space_bolster_pct"}
#: CompareRow mode field -> dominant carbody DoF
_MODE_DOFS = {"bounce_hz": "carbody.z", "pitch_hz": "carbody.pitch", "roll_hz": "carbody.roll"}


def speed_key(speed_kmh: float) -> str:
    """Column key of a_v at one speed: 60 -> 'a_v_60kmh'."""
    return f"a_v_{speed_kmh:g}kmh".replace(".", "p")


@dataclass(frozen=True)
class SpeedValue:
    """a_v (m/s², NaN if it failed) of one design at speed_kmh; error: why it failed."""

    speed_kmh: float
    a_v: float
    error: str | None = None


@dataclass(frozen=True)
class CompareRow:
    """One design's row.  Metrics in the units of :data:`COLUMNS` (NaN where not
    available); hunting_speed_kmh None when stable up to the sweep's v_max.

    design: the design's name; source: the reference it was loaded from (name,
    TOML path or folder).  a_v_speeds: a_v per extra speed.  change_pct:
    {column key: change against the table's first row in %, or None}.
    error: why the ride metrics could not be evaluated (None when they were);
    notes: further remarks (working-space exceedance, own settings replaced,
    failed modes or hunting search).
    """

    design: str
    source: str
    a_wz: float = math.nan
    a_wy: float = math.nan
    a_v: float = math.nan
    comfort: str | None = None
    longest_exposure_h: float = math.nan
    vsth_peak_hz: float = math.nan
    vsth_peak: float = math.nan
    vbth_peak_hz: float = math.nan
    vbth_peak: float = math.nan
    sperling_z: float = math.nan
    sperling_y: float = math.nan
    n_mv: float = math.nan
    bounce_hz: float = math.nan
    pitch_hz: float = math.nan
    roll_hz: float = math.nan
    hunting_speed_kmh: float | None = math.nan
    working_space_primary_pct: float = math.nan
    working_space_bolster_pct: float = math.nan
    a_v_speeds: tuple[SpeedValue, ...] = ()
    change_pct: Mapping[str, float | None] = field(default_factory=dict)
    error: str | None = None
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return self.error is None

    def value(self, key: str):
        """Value of column ``key`` (a :data:`COLUMNS` key or ``speed_key(v)``)."""
        for sv in self.a_v_speeds:
            if speed_key(sv.speed_kmh) == key:
                return sv.a_v
        return getattr(self, key)


@dataclass(frozen=True)
class CompareTable:
    """The comparison: rows (first = reference) and the common settings.

    speed_kmh: speed of the main columns, km/h; speeds_kmh: extra a_v speeds;
    settings: the evaluation settings used for every design (those of
    ``settings_from``, the first design, with speed/track overridden);
    hunting_v_max_kmh: upper end of the hunting search (a stable design shows
    ">v_max").
    """

    rows: tuple[CompareRow, ...]
    settings: EvaluationSettings
    settings_from: str
    axis_factors: Mapping[str, float]
    speeds_kmh: tuple[float, ...] = ()
    hunting_v_max_kmh: float = 500.0

    @property
    def speed_kmh(self) -> float:
        return self.settings.speed_kmh

    @property
    def reference(self) -> str:
        return self.rows[0].design

    def columns(self) -> tuple[Column, ...]:
        extra = tuple(
            Column(speed_key(v), f"a_v@{v:g}", "m/s²", "lower",
                   description=f"vibration total value at {v:g} km/h")
            for v in self.speeds_kmh
        )
        return COLUMNS + extra

    def factor_text(self) -> str:
        k = ", ".join(f"k_{a}={v:g}" for a, v in sorted(self.axis_factors.items()))
        return f"{self.settings.axis_factors}: {k}"

    # -- ranking --------------------------------------------------------------
    def best_rows(self, key: str) -> set[int]:
        """Indices of the rows holding the best value of column ``key`` (ties all
        marked); empty for unranked columns or fewer than two comparable rows."""
        col = next(c for c in self.columns() if c.key == key)
        if col.better is None or col.text:
            return set()
        vals = [_rank_value(r.value(key), key, self.hunting_v_max_kmh) for r in self.rows]
        finite = [(i, v) for i, v in enumerate(vals) if math.isfinite(v)]
        if len(finite) < 2:
            return set()
        pick = min if col.better == "lower" else max
        best = pick(v for _, v in finite)
        tol = _TIE_REL * max(abs(best), 1e-300)
        hits = {i for i, v in finite if abs(v - best) <= tol}
        return set() if len(hits) == len(finite) else hits  # all equal: nothing is best

    # -- serialisation --------------------------------------------------------
    def row_dict(self, row: CompareRow) -> dict:
        """A row as plain JSON-able data: design, every column, change_pct, error, notes."""
        d: dict = {"design": row.design, "source": row.source}
        for c in self.columns():
            d[c.key] = _json_number(row.value(c.key))
        d["change_pct"] = {k: _json_number(v) for k, v in row.change_pct.items()}
        d["error"] = row.error
        d["notes"] = list(row.notes)
        return d

    def to_dict(self) -> dict:
        s = self.settings
        return {
            "reference": self.reference,
            "settings_from": self.settings_from,
            "settings": {k: getattr(s, k) for k in _SETTING_NAMES},
            "axis_factors": dict(self.axis_factors),
            "speeds_kmh": list(self.speeds_kmh),
            "hunting_v_max_kmh": self.hunting_v_max_kmh,
            "columns": [
                {"key": c.key, "header": c.header, "unit": c.unit, "better": c.better,
                 "description": c.description}
                for c in self.columns()
            ],
            "rows": [self.row_dict(r) for r in self.rows],
        }

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2) + "\n"

    def csv_header(self) -> list[str]:
        cols = self.columns()
        return (["design", "source"] + [c.key for c in cols]
                + [f"{c.key}_change_pct" for c in cols if not c.text] + ["error", "notes"])

    def csv_rows(self) -> list[list]:
        cols = self.columns()
        out = []
        for r in self.rows:
            line = [r.design, r.source]
            line += [_csv_cell(r.value(c.key)) for c in cols]
            line += [_csv_cell(r.change_pct.get(c.key)) for c in cols if not c.text]
            line += [r.error or "", "; ".join(r.notes)]
            out.append(line)
        return out

    def to_csv(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(self.csv_header())
        w.writerows(self.csv_rows())
        return buf.getvalue()

    def to_markdown(self) -> str:
        """GitHub Markdown table; best values in bold, change vs the first row in ()."""
        cols = self.columns()
        best = {c.key: self.best_rows(c.key) for c in cols}
        head = ["design"] + [_md_header(c, self) for c in cols] + ["note"]
        lines = [
            f"Compared at {self.speed_kmh:g} km/h on track {self.settings.track!r} "
            f"(settings of {self.settings_from}); a_v with axis factors {self.factor_text()}; "
            f"change in % against {self.reference}; **bold** = best in column.",
            "",
            "| " + " | ".join(head) + " |",
            "|" + "|".join(["---"] + ["---:" if not c.text else "---" for c in cols] + ["---"]) + "|",
        ]
        for i, r in enumerate(self.rows):
            cells = [_md_escape(r.design)]
            for c in cols:
                txt = self._cell(r, c)
                if i in best[c.key]:
                    txt = f"**{txt}**"
                ch = r.change_pct.get(c.key)
                if i > 0 and not c.text and ch is not None:
                    txt += f" ({_fmt_change(ch)})"
                cells.append(txt)
            cells.append(_md_escape("; ".join(([r.error] if r.error else []) + list(r.notes))))
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"

    def to_text(self) -> str:
        """Terminal table: one row per design, under it its change against the first
        design in %; ``*`` marks the best value of each ranked column."""
        cols = self.columns()
        best = {c.key: self.best_rows(c.key) for c in cols}
        name_w = max(10, *(len(r.design) for r in self.rows), len("  change %"))
        grid = []  # rows of cells (without the design column)
        for i, r in enumerate(self.rows):
            grid.append([self._cell(r, c) + ("*" if i in best[c.key] else "") for c in cols])
        widths = [
            max(len(c.header), len(c.unit), *(len(g[j]) for g in grid),
                *(len(_fmt_change(r.change_pct.get(c.key))) for r in self.rows[1:]))
            for j, c in enumerate(cols)
        ]

        def line(first, cells):
            return "  ".join([f"{first:<{name_w}}"] + [
                f"{x:<{w}}" if c.text else f"{x:>{w}}" for x, w, c in zip(cells, widths, cols)
            ]).rstrip()

        out = [
            f"ride compare at {self.speed_kmh:g} km/h, track {self.settings.track} "
            f"(settings of {self.settings_from}, "
            f"{self.settings.f_min_hz:g}-{self.settings.f_max_hz:g} Hz); "
            f"a_v axis factors {self.factor_text()}",
            "",
            line("design", [c.header for c in cols]),
            line("", [c.unit for c in cols]),
        ]
        for i, (r, cells) in enumerate(zip(self.rows, grid)):
            out.append(line(r.design, cells))
            if i > 0:
                out.append(line("  change %", [
                    "" if c.text else _fmt_change(r.change_pct.get(c.key)) for c in cols
                ]))
            if r.error:
                out.append(f"  error: {r.error}")
            for n in r.notes:
                out.append(f"  note: {n}")
        out.append("")
        out.append(
            f"* best in column; change % against {self.reference}; VSTH/VBTH: seat/backrest "
            "to head transmissibility peak (1-20 Hz); Wz: Sperling at the floor; bounce/pitch/"
            "roll: carbody natural frequencies; v_hunt: linear hunting speed; ws: 3-sigma "
            "deflection, % of bump-stop clearance"
        )
        return "\n".join(out) + "\n"

    def _cell(self, r: CompareRow, c: Column) -> str:
        v = r.value(c.key)
        if c.text:
            return "-" if v is None else str(v)
        if c.key == "hunting_speed_kmh" and v is None:
            return f">{self.hunting_v_max_kmh:g}"
        if v is None or not math.isfinite(v):
            return "-"
        return format(v, _FORMATS.get(c.key, ".4f"))

    # -- files ----------------------------------------------------------------
    def write(self, out_dir: str | Path) -> dict[str, Path]:
        """Write compare.csv, compare.md, compare.json and compare.png into out_dir."""
        out_dir = Path(out_dir)
        paths = {
            "csv": out_dir / "compare.csv",
            "md": out_dir / "compare.md",
            "json": out_dir / "compare.json",
            "png": out_dir / "compare.png",
        }
        paths["csv"].write_text(self.to_csv())
        paths["md"].write_text(self.to_markdown())
        paths["json"].write_text(self.to_json())
        bar_chart(self, paths["png"])
        return paths


def _rank_value(v, key: str, v_max: float) -> float:
    if v is None:
        # hunting: None = stable over the whole sweep, better than any found speed
        return v_max * 1.0001 if key == "hunting_speed_kmh" else math.nan
    return float(v)


def _json_number(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _csv_cell(v):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    return repr(v) if isinstance(v, float) else v


def _fmt_change(ch: float | None) -> str:
    if ch is None:
        return "-"
    return f"{0.0 if abs(ch) < 0.05 else ch:+.1f} %"  # no "-0.0 %" for round-off changes


def _md_header(c: Column, table: CompareTable) -> str:
    name = c.header
    if c.key == "a_v":
        name = f"a_v ({table.factor_text()})"
    return f"{name} ({c.unit})" if c.unit else name


def _md_escape(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


# ---------------------------------------------------------------------------
# evaluation
# ---------------------------------------------------------------------------


def _err(err: Exception) -> str:
    return f"{type(err).__name__}: {err}"


#: failures of one design that must not stop the table: bad physics or values
#: (RideCoreError) and a singular matrix from an extreme design
_ROW_ERRORS = (RideCoreError, np.linalg.LinAlgError)


def _evaluate_row(
    design: Design,
    source: str,
    speeds_kmh: tuple[float, ...],
    hunting: bool,
    notes: tuple[str, ...],
) -> CompareRow:
    """Every column of one design (runs in a worker, one BLAS thread).

    ``design`` already carries the common settings.
    """
    from threadpoolctl import threadpool_limits

    from ._evaluate import WorkingSpaceWarning, evaluate
    from ._model import build_model
    from ._modes import hunting_speed, modes

    values: dict = {}
    notes_l = list(notes)
    error = None
    speed = design.settings.speed_kmh
    with threadpool_limits(limits=1), warnings.catch_warnings():
        warnings.simplefilter("ignore", WorkingSpaceWarning)  # listed in m.warnings
        try:
            m = evaluate(design)
        except _ROW_ERRORS as err:
            m, error = None, _err(err)
        if m is not None:
            for c in COLUMNS:
                if hasattr(m, c.key):
                    values[c.key] = getattr(m, c.key)
            for stage, key in _WS_FIELDS.items():
                values[key] = 100.0 * float(m.working_space.get(stage, math.nan))
            notes_l += list(m.warnings)
        avs = []
        for v in speeds_kmh:
            if m is not None and v == speed:
                avs.append(SpeedValue(v, m.a_v))
                continue
            try:
                avs.append(SpeedValue(v, evaluate(design, speed_kmh=v).a_v))
            except _ROW_ERRORS as err:
                avs.append(SpeedValue(v, math.nan, _err(err)))
                notes_l.append(f"a_v at {v:g} km/h: {_err(err)}")
        try:
            mode_list = modes(build_model(design, speed))
            for key, dof in _MODE_DOFS.items():
                values[key] = next((md.f_hz for md in mode_list if md.dof == dof), math.nan)
        except _ROW_ERRORS as err:
            notes_l.append(f"modes: {_err(err)}")
        if hunting:
            try:
                hunt = hunting_speed(design)
                values["hunting_speed_kmh"] = hunt.speed_kmh
                if hunt.speed_kmh is None:
                    notes_l.append(f"hunting: linearly stable up to {hunt.v_max_kmh:g} km/h")
            except _ROW_ERRORS as err:
                notes_l.append(f"hunting speed: {_err(err)}")
    return CompareRow(design=design.name, source=source, a_v_speeds=tuple(avs), error=error,
                      notes=tuple(notes_l), **values)


def _change_pct(row: CompareRow, ref: CompareRow, columns: Sequence[Column]) -> dict:
    out = {}
    for c in columns:
        if c.text:
            continue
        v, v0 = row.value(c.key), ref.value(c.key)
        if v is None or v0 is None or not (math.isfinite(v) and math.isfinite(v0)) or v0 == 0:
            out[c.key] = None
        else:
            out[c.key] = 100.0 * (v - v0) / abs(v0)
    return out


def _settings_notes(
    own: EvaluationSettings, first: EvaluationSettings, ref: str, overridden: Sequence[str]
) -> tuple[str, ...]:
    """A note when a design's own [evaluation] differs from the first design's in a
    setting the caller did not override for all (speed, track)."""
    diff = [
        f"{k} {getattr(own, k)!r} -> {getattr(first, k)!r}"
        for k in _SETTING_NAMES
        if k not in overridden and getattr(own, k) != getattr(first, k)
    ]
    if not diff:
        return ()
    return (f"own [evaluation] differs, compared with the settings of {ref}: " + ", ".join(diff),)


def compare_designs(
    designs: Sequence[Design],
    *,
    sources: Sequence[str] | None = None,
    speed_kmh: float | None = None,
    speeds_kmh: Sequence[float] | None = None,
    track: str | None = None,
    n_jobs: int = 2,
    hunting: bool = True,
    progress: bool = False,
) -> CompareTable:
    """Evaluate ``designs`` with common settings and tabulate them (first = reference).

    designs: loaded Designs; sources: how each was given (default: its name).
    speed_kmh, track: override the first design's settings for all (km/h, a
    track spectrum name).  speeds_kmh: also a_v at each of these speeds (km/h).
    n_jobs: worker processes (identical designs are evaluated once).
    hunting: compute the hunting speed (the slowest column, a speed sweep).
    Returns a CompareTable; rows that cannot be evaluated hold the reason in
    ``error`` instead of raising.
    """
    from . import iso2631
    from .engine import Progress
    from .track import get_spectrum

    designs = list(designs)
    if not designs:
        raise ParameterError("designs: expected at least one design, got none")
    sources = [d.name for d in designs] if sources is None else list(sources)
    if len(sources) != len(designs):
        raise ParameterError(
            f"sources: expected one per design ({len(designs)}), got {len(sources)}"
        )
    if int(n_jobs) < 1:
        raise ParameterError(f"jobs: expected at least 1 worker, got {n_jobs}")
    speeds = tuple(check_positive(v, "speeds_kmh", "km/h") for v in (speeds_kmh or ()))
    changes: dict = {}
    if speed_kmh is not None:
        changes["speed_kmh"] = check_positive(speed_kmh, "speed_kmh", "km/h")
    if track is not None:
        get_spectrum(track)  # one clear error here instead of the same one in every row
        changes["track"] = track
    common = designs[0].settings.replace(**changes) if changes else designs[0].settings
    get_spectrum(common.track)
    factors = dict(iso2631.AXIS_FACTORS[common.axis_factors])

    # identical designs (same parameters) are evaluated once
    tasks: list[tuple] = []
    index: dict[tuple, int] = {}
    which: list[int] = []
    for d in designs:
        key = tuple(d.values().items())
        if key not in index:
            index[key] = len(tasks)
            tasks.append(dataclasses.replace(d, settings=common))
        which.append(index[key])

    bar = Progress(len(tasks), label="designs", enabled=progress)
    n_workers = min(int(n_jobs), len(tasks))
    if n_workers == 1:
        results = []
        for d in tasks:
            results.append(_evaluate_row(d, d.name, speeds, hunting, ()))
            bar.update(1)
    else:
        from joblib import Parallel, delayed, parallel_config

        results = []
        with parallel_config(backend="loky", n_jobs=n_workers, inner_max_num_threads=1):
            gen = Parallel(return_as="generator")(
                delayed(_evaluate_row)(d, d.name, speeds, hunting, ()) for d in tasks
            )
            for r in gen:
                results.append(r)
                bar.update(1)

    rows = []
    for d, src, k in zip(designs, sources, which):
        r = results[k]
        notes = _settings_notes(d.settings, designs[0].settings, designs[0].name, tuple(changes))
        notes += r.notes
        rows.append(dataclasses.replace(r, design=d.name, source=str(src), notes=notes))
    table = CompareTable(
        rows=tuple(rows), settings=common, settings_from=designs[0].name,
        axis_factors=factors, speeds_kmh=speeds,
    )
    cols = table.columns()
    rows = [dataclasses.replace(r, change_pct=_change_pct(r, rows[0], cols)) for r in rows]
    return dataclasses.replace(table, rows=tuple(rows))


# ---------------------------------------------------------------------------
# figure
# ---------------------------------------------------------------------------


def bar_chart(table: CompareTable, path: str | Path) -> Path:
    """Grouped bar chart of the main metrics (:data:`CHART_KEYS`), each relative to
    the first evaluable design (= 100 %), since the metrics have different units."""
    from ._figures import _plt

    plt = _plt()
    ref = next((r for r in table.rows if r.ok), table.rows[0])
    keys = list(CHART_KEYS)
    labels = [next(c for c in COLUMNS if c.key == k).header for k in keys]
    n = len(table.rows)
    width = 0.8 / max(n, 1)
    x = np.arange(len(keys))
    fig, ax = plt.subplots(figsize=(max(8.0, 1.0 * len(keys) + 0.3 * n), 4.5),
                           constrained_layout=True)
    for i, r in enumerate(table.rows):
        rel = []
        for k in keys:
            v = _rank_value(r.value(k), k, table.hunting_v_max_kmh)
            v0 = _rank_value(ref.value(k), k, table.hunting_v_max_kmh)
            ok = math.isfinite(v) and math.isfinite(v0) and v0 != 0
            rel.append(100.0 * v / v0 if ok else math.nan)
        label = r.design if r.ok else f"{r.design} (ride metrics not evaluated)"
        ax.bar(x + (i - (n - 1) / 2) * width, rel, width, label=label)
    ax.axhline(100.0, color="k", lw=0.8)
    ax.set_xticks(x, labels, rotation=30, ha="right")
    ax.set_ylabel(f"% of {ref.design}")
    ax.set_title(f"ride compare, {table.speed_kmh:g} km/h, track {table.settings.track}")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
