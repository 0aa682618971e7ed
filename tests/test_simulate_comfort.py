"""`ride simulate` reports the record's ISO 2631-1 beyond-basic-method and EN 12299
indices (issue 15): the JSON's ``comfort`` block is ridecore.timedomain.record_comfort of
the simulated record, strict JSON, internally consistent with the standards' definitions;
the terminal table shows them within 100 columns, and a record shorter than one 5 min
period says that it has no mean comfort instead of printing one."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import ridecore
from ridecore import iso2631
from ridecore.cli import main
from ridecore.timedomain import compare_routes, record_comfort

#: 8.4 km at 100 km/h: 302 s, one whole EN 12299 5 min period; 250 Hz resolves the
#: weightings' 80 Hz band edge (Nyquist 125 Hz) at a quarter of the default cost
LONG = ["--length", "8400", "--fs", "250", "--seed", "3"]
#: 2 km: 72 s, shorter than one period
SHORT = ["--length", "2000", "--fs", "250", "--seed", "4"]
WIDTH = 100
CHANNELS = {"seat_z", "seat_y", "floor_z", "floor_y"}


def _strict(text: str) -> dict:
    def refuse(name):
        raise AssertionError(f"non-strict JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def long_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["simulate", "paper", *LONG, "--json", "--no-figures", "--out", str(out)]) == 0
    return _strict(buf.getvalue())


def test_the_comfort_block_is_record_comfort_of_the_record(long_run):
    c = long_run["comfort"]
    assert set(c["iso2631"]) == CHANNELS
    assert set(c["en12299"]) == {"N_MV", "N_VA", "N_VD", "C_Cy", "C_Cz"}
    # the same seed and settings give the same record: the block is its record_comfort,
    # through strict JSON (floats round-trip exactly)
    cmp = compare_routes(ridecore.load_design("paper"), 100.0, None, length_m=8400.0, seed=3, fs_hz=250.0)
    assert json.loads(json.dumps(record_comfort(cmp.response).to_dict())) == c


def test_the_indices_follow_their_definitions(long_run):
    c = long_run["comfort"]
    T = c["record_s"]
    for ch, b in c["iso2631"].items():
        # ISO 2631-1:1997 6.2.1 and 6.3: crest factor = peak / r.m.s., VDV ratio = VDV / (a_w T^1/4)
        # (1e-12: one division of stored floats)
        assert b["crest_factor"] == pytest.approx(b["peak"] / b["a_w"], rel=1e-12), ch
        assert b["vdv_ratio"] == pytest.approx(b["vdv"] / (b["a_w"] * T ** 0.25), rel=1e-12), ch
        assert b["mtvv_ratio"] == pytest.approx(b["mtvv"] / b["a_w"], rel=1e-12), ch
        # MTVV is a maximum of 1 s r.m.s. values: at least the overall r.m.s. (a record of
        # stationary random track) and at most the peak
        assert b["a_w"] <= b["mtvv"] <= b["peak"], ch
        exceeded = (b["crest_factor"] > iso2631.CREST_FACTOR_LIMIT or b["mtvv_ratio"] > iso2631.MTVV_RATIO_LIMIT
                    or b["vdv_ratio"] > iso2631.VDV_RATIO_LIMIT)
        assert b["basic_method_sufficient"] is (not exceeded), ch
    n_mv = c["en12299"]["N_MV"]
    assert len(n_mv["index"]) == math.floor(T / iso2631.PERIOD_S) == 1
    p = n_mv["percentiles"]
    # EN 12299:2009 6.7.2: N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2) (1e-12: round-off)
    want = 6.0 * math.sqrt(p["a_XP95"][0] ** 2 + p["a_YP95"][0] ** 2 + p["a_ZP95"][0] ** 2)
    assert n_mv["index"][0] == pytest.approx(want, rel=1e-12)
    assert c["msdv_z"] > 0.0
    assert any("floor_x" in a for a in c["assumptions"])  # no longitudinal DoF, said so


def test_the_table_shows_the_indices_within_100_columns(tmp_path, capsys):
    assert main(["simulate", "paper", *LONG, "--no-figures", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    block = text[text.index("ISO 2631-1 beyond the basic method"):]
    for ch in CHANNELS:
        assert any(ln.split()[:1] == [ch] for ln in block.splitlines()), ch
    assert "basic method" in block and "MSDV_z" in block and "C_C P95" in block
    assert "N_MV per 300 s period" in block and "N_VA" in block and "N_VD" in block
    assert max(len(ln) for ln in block.splitlines() if str(tmp_path) not in ln) <= WIDTH


def test_a_record_shorter_than_a_period_has_no_mean_comfort(tmp_path, capsys):
    assert main(["simulate", "paper", *SHORT, "--json", "--no-figures", "--out", str(tmp_path / "j")]) == 0
    c = _strict(capsys.readouterr().out)["comfort"]
    assert c["en12299"]["N_MV"] is None and c["en12299"]["N_VA"] is None and c["en12299"]["N_VD"] is None
    assert any("shorter than one" in a for a in c["assumptions"])
    assert set(c["iso2631"]) == CHANNELS  # the ISO indices need no period
    assert main(["simulate", "paper", *SHORT, "--no-figures", "--out", str(tmp_path / "t")]) == 0
    text = capsys.readouterr().out
    assert "N_MV per" not in text and "shorter than one" in text


def test_the_time_history_names_every_trace_and_shows_the_worst_window(tmp_path):
    """time_history.png (issue 26): every deflection trace in a legend by its element's
    place, short y labels that do not overlap, and the window around the largest vertical
    seat acceleration (not the first 20 s)."""
    import warnings as _w

    import ridecore
    from ridecore.cli._simulate import _history_figure, history_window
    from ridecore.timedomain import compare_routes

    with _w.catch_warnings():
        _w.simplefilter("ignore")
        cmp = compare_routes(ridecore.load_design("paper"), length_m=2000.0, seed=3, fs_hz=400.0)
    win = history_window(cmp.response)
    peak = int(np.argmax(np.abs(cmp.response.signal("seat_z"))))
    assert win.start <= peak < win.stop
    fig = _history_figure(tmp_path / "h.png", cmp, "t", None)
    for ax in fig.axes[1:]:
        traces = [ln for ln in ax.get_lines() if ln.get_linestyle() == "-"]
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert len(traces) >= 2 and all(ln.get_label() in labels for ln in traces)
    fig.canvas.draw()
    rend = fig.canvas.get_renderer()
    boxes = [ax.yaxis.label.get_window_extent(rend) for ax in fig.axes]
    for a, b in zip(boxes, boxes[1:]):
        assert a.y0 >= b.y1 or b.y0 >= a.y1  # stacked panels' y labels apart
