"""A report to hand on: one self-contained HTML file of a run folder (``ride report``).

The report holds, from the folder's own files: the provenance (run.json: the command,
the design's name and content hash, the versions), the evaluation basis of its numbers,
every warning and flag the run wrote, the design's sourced values (where the folder's
design can be identified by its hash), every JSON document as tables, every figure
(PNG, SVG, GIF embedded), and interactive figures (plotly, its JavaScript embedded so
the file opens offline) of what a reader explores: a Pareto front (hover a point: its
objectives, its variables and its design file), a comfort map along the car, a sweep,
sensitivity indices and the response spectra (zoom).  Nothing is computed again: the
report shows what the run wrote.
"""

from __future__ import annotations

import base64
import csv
import html
import json
from collections.abc import Iterable, Mapping
from pathlib import Path

from ._validation import ParameterError

__all__ = ["REPORT_NAME", "build_report", "write_report"]

#: the report's file name in its run folder (report-2.html, ... where one exists)
REPORT_NAME = "report.html"
#: rows of one table shown at most (the JSON keeps them all)
MAX_TABLE_ROWS = 300
#: figures embedded at most, and their size limit each (a report stays a few MB)
MAX_FIGURES, MAX_FIGURE_BYTES = 40, 8 << 20
#: the keys whose string lists are the run's warnings and flags
_WARNING_KEYS = ("warnings", "check_flags", "flags", "adjustments", "notes")

_CSS = """body{font-family:sans-serif;margin:1.5em;max-width:1200px;color:#222}
h1{font-size:1.4em}h2{font-size:1.15em;border-bottom:1px solid #ccc;margin-top:1.6em}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}td,th{border:1px solid #ddd;padding:2px 6px;
text-align:left;vertical-align:top}th{background:#f3f3f3}.warn{color:#a40}.fig{margin:0.8em 0}
img{max-width:100%}.plot{width:100%;height:460px}code{background:#f6f6f6}"""


def _esc(v) -> str:
    return html.escape(str(v))


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return _esc(v)


def _flatten(doc, prefix: str = "") -> Iterable[tuple[str, object]]:
    """(dotted key, scalar) of a JSON document; lists of scalars joined, long lists cut."""
    if isinstance(doc, Mapping):
        for k, v in doc.items():
            yield from _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(doc, list):
        if all(not isinstance(x, (dict, list)) for x in doc):
            shown = ", ".join(_fmt(x) for x in doc[:12]) + (f", ... ({len(doc)} values)" if len(doc) > 12 else "")
            yield prefix, shown
        # lists of tables are shown as tables of their own (_record_tables)
    else:
        yield prefix, doc


def _record_tables(doc, prefix: str = "") -> Iterable[tuple[str, list[dict]]]:
    """(dotted key, rows) of every list of flat-ish tables in a document (front points,
    sweep rows, modes, positions)."""
    if isinstance(doc, Mapping):
        for k, v in doc.items():
            yield from _record_tables(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(doc, list) and doc and all(isinstance(x, Mapping) for x in doc):
        yield prefix, [dict(_flatten(x)) for x in doc]


def _table(rows: list[tuple[str, object]], head=("key", "value")) -> str:
    body = "".join(f"<tr><td><code>{_esc(k)}</code></td><td>{_fmt(v)}</td></tr>" for k, v in rows[:MAX_TABLE_ROWS])
    more = f"<p>({len(rows) - MAX_TABLE_ROWS} more rows in the file)</p>" if len(rows) > MAX_TABLE_ROWS else ""
    return f"<table><tr><th>{head[0]}</th><th>{head[1]}</th></tr>{body}</table>{more}"


def _grid(rows: list[dict]) -> str:
    cols = list(dict.fromkeys(k for r in rows for k in r))[:40]
    head = "".join(f"<th>{_esc(c)}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{_fmt(r.get(c, ''))}</td>" for c in cols) + "</tr>"
                   for r in rows[:MAX_TABLE_ROWS])
    return f"<table><tr>{head}</tr>{body}</table>"


def _warnings(docs: Mapping[str, object]) -> list[str]:
    out: list[str] = []

    def walk(d):
        if isinstance(d, Mapping):
            for k, v in d.items():
                if k in _WARNING_KEYS and isinstance(v, list):
                    for x in v:
                        if isinstance(x, str):
                            out.append(x)
                        elif isinstance(x, list):
                            out.extend(str(y) for y in x)
                else:
                    walk(v)
        elif isinstance(d, list):
            for x in d:
                walk(x)

    for doc in docs.values():
        walk(doc)
    return list(dict.fromkeys(out))


def _basis(docs: Mapping[str, object]) -> dict | None:
    for doc in docs.values():
        stack = [doc]
        while stack:
            d = stack.pop()
            if isinstance(d, Mapping):
                if isinstance(d.get("basis"), Mapping) and "band_limiting" in d["basis"]:
                    return dict(d["basis"])
                stack += list(d.values())
    return None


def _design_table(folder: Path, meta: Mapping) -> str:
    """The design's sourced values: the folder's optimised.toml, or the shipped design of
    run.json's name whose content hash matches; else a sentence saying why none."""
    from ._design import load_design
    from ._outputs import design_hash

    want = meta.get("design_hash")
    candidates = [folder / "optimised.toml"] if (folder / "optimised.toml").is_file() else []
    if meta.get("design"):
        candidates.append(meta["design"])
    for ref in candidates:
        try:
            d = load_design(ref)
        except Exception:  # noqa: BLE001 - a report shows what it can; the reason is stated below
            continue
        if want is None or design_hash(d) == want:
            rows = "".join(f"<tr><td><code>{_esc(p.name)}</code></td><td>{_fmt(p.value)}</td><td>{_esc(p.unit)}</td>"
                           f"<td>{_esc(p.source)}</td></tr>" for p in d.parameters.values())
            st = "".join(f"<tr><td><code>{_esc(k)}</code></td><td>{_fmt(getattr(d.settings, k))}</td><td></td>"
                         f"<td>{_esc(d.settings.sources.get(k, ''))}</td></tr>"
                         for k in ("speed_kmh", "track", "basis", "f_min_hz", "f_max_hz", "axis_factors"))
            return (f"<p>design <b>{_esc(d.name)}</b> (content hash {_esc(design_hash(d))}): {_esc(d.description)}</p>"
                    f"<table><tr><th>name</th><th>value (SI)</th><th>unit</th><th>source</th></tr>{st}{rows}</table>")
    return ("<p>The design's values are not in this folder and no shipped design has its content hash "
            f"({_esc(want)}): load the design file the run used.</p>")


def _plot(div: str, traces: list[dict], layout: dict) -> str:
    return (f'<div id="{div}" class="plot"></div><script>Plotly.newPlot("{div}", {json.dumps(traces)}, '
            f'{json.dumps(layout)}, {{"responsive": true}});</script>')


def _interactive(folder: Path, docs: Mapping[str, object]) -> list[str]:
    """The interactive figures of the documents the folder holds."""
    out = []
    front = docs.get("front.json")
    if isinstance(front, Mapping) and front.get("front"):
        objs = [o["name"] for o in front.get("objectives", [])][:2]
        units = {o["name"]: o.get("unit", "") for o in front.get("objectives", [])}
        files = front.get("design_files", [])
        pts = front["front"]
        text = []
        for i, p in enumerate(pts):
            var = "<br>".join(f"{k} = {v:.5g}" for k, v in p.get("variables", {}).items())
            ob = "<br>".join(f"{k} = {v:.5g}" for k, v in p.get("objectives", {}).items())
            f = files[i] if i < len(files) else ""
            text.append(f"point {i}<br>{ob}<br>{var}<br>design file: {f}")
        if len(objs) == 2:
            out.append(_plot("front", [{
                "x": [p["objectives"][objs[0]] for p in pts], "y": [p["objectives"][objs[1]] for p in pts],
                "mode": "markers", "type": "scatter", "name": "front", "text": text, "hoverinfo": "text",
                "marker": {"size": 9}}],
                {"title": "Pareto front (hover a point: its parameters and design file)",
                 "xaxis": {"title": f"{objs[0]} ({units[objs[0]]})"},
                 "yaxis": {"title": f"{objs[1]} ({units[objs[1]]})"}, "hovermode": "closest"}))
    mp = docs.get("map.json")
    if isinstance(mp, Mapping) and isinstance(mp.get("map"), Mapping):
        rows = mp["map"].get("positions", [])
        if rows:
            out.append(_plot("map", [{"x": [r["x_m"] for r in rows], "y": [r[k] for r in rows], "name": k,
                                      "type": "scatter", "mode": "lines+markers"} for k in ("a_wz", "a_wy", "a_v")],
                             {"title": f"along the car (basis {mp['map'].get('basis', {}).get('name', '?')})",
                              "xaxis": {"title": "x (m)"}, "yaxis": {"title": "m/s²"}}))
    sw = docs.get("sweep.json")
    if isinstance(sw, Mapping) and sw.get("rows"):
        rows = [r for r in sw["rows"] if isinstance(r, Mapping)]
        outs = [o for o in sw.get("outputs", []) if all(isinstance(r.get("outputs", {}).get(o), (int, float))
                                                        for r in rows)]
        out.append(_plot("sweep", [{"x": [r.get("value") for r in rows], "y": [r["outputs"][o] for r in rows],
                                    "name": o, "type": "scatter", "mode": "lines+markers"} for o in outs],
                         {"title": f"sweep of {sw.get('parameter')}", "xaxis": {"title": f"{sw.get('parameter')} "
                                                                                        f"({sw.get('unit', '')})"}}))
    ix = docs.get("indices.json")
    if isinstance(ix, Mapping) and isinstance(ix.get("indices"), Mapping):
        traces = []
        for o, r in ix["indices"].items():
            ps = r.get("parameters", []) if isinstance(r, Mapping) else []
            vals = [p.get("ST", p.get("mu_star", p.get("S1"))) for p in ps if isinstance(p, Mapping)]
            if ps and all(isinstance(v, (int, float)) for v in vals):
                traces.append({"x": [p.get("name", p.get("parameter")) for p in ps], "y": vals, "name": o,
                               "type": "bar"})
        if traces:
            out.append(_plot("indices", traces, {"title": "sensitivity (ST, or mu* for Morris)", "barmode": "group"}))
    psd = folder / "psd.csv"
    if psd.is_file():
        with psd.open(newline="") as fh:
            rows = list(csv.DictReader(fh))
        if rows:
            f = [float(r["f_hz"]) for r in rows]
            traces = [{"x": f, "y": [float(r[c]) for r in rows], "name": c, "type": "scatter", "mode": "lines"}
                      for c in rows[0] if c.endswith("_m2s4_hz")]
            out.append(_plot("psd", traces, {"title": "acceleration PSDs (zoom: drag a box)",
                                             "xaxis": {"title": "frequency (Hz)", "type": "log"},
                                             "yaxis": {"title": "(m/s²)²/Hz", "type": "log"}}))
    return out


def _figures(folder: Path) -> list[str]:
    out = []
    for p in sorted(folder.iterdir()):
        if p.suffix.lower() not in (".png", ".svg", ".gif") or not p.is_file() or p.is_symlink():
            continue
        if len(out) >= MAX_FIGURES or p.stat().st_size > MAX_FIGURE_BYTES:
            out.append(f"<p>{_esc(p.name)}: not embedded (more than {MAX_FIGURES} figures or over "
                       f"{MAX_FIGURE_BYTES >> 20} MB)</p>")
            continue
        mime = {".png": "image/png", ".svg": "image/svg+xml", ".gif": "image/gif"}[p.suffix.lower()]
        data = base64.b64encode(p.read_bytes()).decode("ascii")
        out.append(f'<div class="fig"><p>{_esc(p.name)}</p><img alt="{_esc(p.name)}" '
                   f'src="data:{mime};base64,{data}"></div>')
    return out


def build_report(run_dir: str | Path) -> str:
    """The HTML text of the report of ``run_dir`` (module docstring)."""
    folder = Path(run_dir)
    if not folder.is_dir() or folder.is_symlink():
        raise ParameterError(f"run folder {folder}: expected a folder a ride command wrote, got "
                             f"{'a link' if folder.is_symlink() else 'no folder'}")
    meta_path = folder / "run.json"
    if not meta_path.is_file():
        raise ParameterError(f"run folder {folder}: expected its run.json (every ride run folder has one), got none")
    docs: dict[str, object] = {}
    for p in sorted(folder.glob("*.json")):
        if p.is_symlink() or not p.is_file():
            continue
        try:
            docs[p.name] = json.loads(p.read_text(encoding="utf-8"))
        except (ValueError, UnicodeDecodeError) as err:
            raise ParameterError(f"{p}: expected the strict JSON a ride command writes, got {err}") from None
    meta = docs.pop("run.json")
    from plotly.offline import get_plotlyjs  # the one place plotly is needed

    parts = [f"<h1>ride report: {_esc(folder.name)}</h1>",
             "<h2>Provenance</h2>", _table(list(_flatten(meta)))]
    basis = _basis(docs)
    parts.append("<h2>Evaluation basis</h2>")
    parts.append(_table(list(_flatten(basis))) if basis else "<p>No comfort numbers with a basis in this run.</p>")
    warn = _warnings(docs)
    parts.append("<h2>Warnings and flags</h2>")
    parts.append("<ul>" + "".join(f'<li class="warn">{_esc(w)}</li>' for w in warn) + "</ul>" if warn
                 else "<p>None.</p>")
    parts.append("<h2>Interactive figures</h2>")
    inter = _interactive(folder, docs)
    parts += inter or ["<p>None for this kind of run.</p>"]
    parts.append("<h2>Figures</h2>")
    parts += _figures(folder) or ["<p>None (the run was made with --no-figures).</p>"]
    for name, doc in docs.items():
        parts.append(f"<h2>{_esc(name)}</h2>")
        parts.append(_table(list(_flatten(doc))))
        for key, rows in _record_tables(doc):
            parts.append(f"<p><b>{_esc(key)}</b></p>" + _grid(rows))
    parts.append("<h2>The design</h2>")
    parts.append(_design_table(folder, meta))
    return ("<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>ride report "
            f"{_esc(folder.name)}</title><style>{_CSS}</style><script>{get_plotlyjs()}</script></head><body>"
            + "\n".join(parts) + "</body></html>")


def write_report(run_dir: str | Path) -> Path:
    """Write the report of ``run_dir`` into it (REPORT_NAME, or report-2.html, ... where
    one exists: an earlier report is never overwritten), never through a link; return
    its path."""
    from ._outputs import write_text

    folder = Path(run_dir)
    text = build_report(folder)
    path, k = folder / REPORT_NAME, 2
    while path.exists() or path.is_symlink():
        path, k = folder / f"report-{k}.html", k + 1
    write_text(path, text)
    return path
