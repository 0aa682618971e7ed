"""``track_frf`` and ``ride frf`` (issue 17): the response of an output per unit named
track irregularity, wheelset lags applied.

Physics: quasi-static limits of the paper coach (it follows the track; conical
wheels drop under gauge widening and roll with their lateral offset on a canted
track), left/right symmetry checked by a direct solve, and the helper equal to a
brute-force direct FRF of all 16 rail inputs combined by hand with the lag factors
and the input's rail vector.  CLI: files, strict JSON, one-line errors, no folder
for a refused command."""

from __future__ import annotations

import csv
import json
import re

import numpy as np
import pytest

from ridecore import UnstableSystemError, build_model, frf, load_design
from ridecore._track_frf import FRF_INPUTS, FRF_MAX_N_FREQ, TrackFRF, track_frf, track_frfs
from ridecore.cli._frf import main

#: very low frequency for the quasi-static limits: the lag phase 2 pi f tau_4 is
#: 4e-5 rad there (tau_4 = 17.7 m / 27.8 m/s = 0.64 s at 100 km/h) and the dynamic
#: terms (f / 0.5 Hz)^2 are 4e-10, so the limits hold to ~4e-5
F_STATIC = np.array([1e-5, 2e-5])
#: the first-order lag phase above (4e-5) with a margin of 2.5
STATIC_TOL = 1e-4


@pytest.fixture(scope="module")
def paper():
    return load_design("paper")


def _static(paper, outputs, inp):
    return {t.output: t.H[0] for t in track_frfs(paper, outputs, inp, None, F_STATIC)}


def test_vertical_and_lateral_profiles_are_followed_quasi_statically(paper):
    # a rigid-body translation of the whole coach with the track stretches no spring:
    # at f -> 0 every body moves by the irregularity (m/m = 1), in phase
    z = _static(paper, ["carbody.z", "bogie_2.z", "wheelset_4.z", "seat_z", "head_z", "floor_z"], "vertical")
    y = _static(paper, ["carbody.y", "bogie_2.y", "wheelset_4.y", "seat_y"], "lateral")
    for name, h in {**z, **y}.items():
        assert abs(h - 1.0) < STATIC_TOL, (name, h)


def test_gauge_widening_lowers_the_coach_by_half_the_conicity(paper):
    # rolling radius r = r_0 + s lambda_e (y_w - y_rail) (docs/MODEL.md): y_L = +1/2,
    # y_R = -1/2 m shrink both radii by lambda_e / 2, and the coach follows its wheelsets
    lam = paper.parameters["lambda_e"].value
    h = _static(paper, ["wheelset_1.z", "wheelset_3.z", "carbody.z", "seat_z"], "gauge")
    for name, v in h.items():
        assert abs(v - (-lam / 2)) < STATIC_TOL * lam, (name, v)


def test_cross_level_rolls_the_wheelsets_by_the_contact_geometry(paper):
    # a wheelset on rails z_L - z_R = 1 m, offset y_w to the left: its wheel radii
    # differ by 2 lambda_e y_w, so roll = (1 + 2 lambda_e y_w) / (2 b_0) rad/m.
    # Wheelsets 2-4 (rails rigid under the contact springs in the paper's track
    # configuration); rtol 1e-4: the Hertz springs compress under the weight shifted
    # to the low rail (2.8e-5 of the roll on this coach)
    lam, b0 = paper.parameters["lambda_e"].value, paper.parameters["b_0"].value
    names = [f"wheelset_{w}.{c}" for w in (2, 3, 4) for c in ("roll", "y")]
    h = _static(paper, names, "cross-level")
    for w in (2, 3, 4):
        y_w = h[f"wheelset_{w}.y"].real
        assert y_w != 0.0  # the canted coach drifts sideways: the term is exercised
        expected = (1.0 + 2.0 * lam * y_w) / (2.0 * b0)
        assert h[f"wheelset_{w}.roll"] == pytest.approx(expected, rel=1e-4)


def _brute_force(model, f, outputs, speed_kmh):
    """H (n_freq, n_out, 4) to the leading wheelset's rail inputs (z_L, z_R, y_L, y_R),
    from a direct solve of all 16 rail inputs and the lag factors exp(-i w tau_w),
    tau_w = (x_1 - x_w) / V, written out here independently of ridecore._response."""
    H = frf(model, f, outputs, inputs=model.inputs, method="direct").H
    x = np.asarray(model.wheelset_x_m)
    tau = (x[0] - x) / (speed_kmh / 3.6)
    p = np.exp(-2j * np.pi * f[:, None] * tau[None, :])  # (n_freq, n_w)
    per_w = H.reshape(H.shape[:2] + (x.size, 4))  # inputs ordered (wheelset, z_L z_R y_L y_R)
    return np.einsum("fown,fw->fon", per_w, p)


@pytest.mark.parametrize("speed_kmh", [60.0, 160.0])
def test_every_input_equals_a_direct_brute_force(paper, speed_kmh):
    f = np.geomspace(0.5, 80.0, 40)
    model = build_model(paper, speed_kmh)
    # spring elongations too: a lateral one between carbody and bogie 2 (right side),
    # whatever its stage is called
    spring_y = next(n for n in model.selectors if n.endswith("_y_b2_R"))
    outputs = ["seat_z", "head_z", "carbody.roll", "seat_y", "primary_z_w1_L", "wheelset_3.y", spring_y]
    ref = _brute_force(model, f, outputs, speed_kmh)
    # each output's scale: its largest response to any single rail input
    scale = np.abs(ref).max(axis=(0, 2))
    for name, inp in FRF_INPUTS.items():
        expected = ref @ np.asarray(inp.rails)
        got = np.stack([t.H for t in track_frfs(paper, outputs, name, speed_kmh, f)], axis=1)
        # 1e-10: the modal route keeps eigenvector condition numbers below 1e6
        # (ridecore._frf.MAX_EIGVEC_COND), within ~1e-10 of the direct solve
        assert np.all(np.abs(got - expected) <= 1e-10 * scale), name


def test_symmetric_outputs_get_no_antisymmetric_input(paper):
    # the paper coach is left/right symmetric (seat on the centre line, y_23 = 0):
    # a direct solve shows the centre-line vertical outputs untouched by cross-level
    # and alignment, and sway and roll untouched by the vertical profile and gauge, to
    # round-off (1e-12 of the output's response to its own inputs); the helper gives
    # exact zeros there (ridecore._response drops the unreached directions)
    assert paper.parameters["y_23"].value == 0.0
    f = np.geomspace(0.5, 80.0, 30)
    model = build_model(paper)
    vertical_out, lateral_out = ["carbody.z", "seat_z", "head_z", "floor_z"], ["carbody.y", "carbody.roll", "seat_y"]
    ref = _brute_force(model, f, vertical_out + lateral_out, paper.settings.speed_kmh)
    rails = {k: np.asarray(v.rails) for k, v in FRF_INPUTS.items()}
    for outs, zero, own in ((vertical_out, ("cross-level", "lateral"), ("vertical", "gauge")),
                            (lateral_out, ("vertical", "gauge"), ("cross-level", "lateral"))):
        rows = [(vertical_out + lateral_out).index(o) for o in outs]
        size = max(np.abs(ref[:, rows] @ rails[k]).max() for k in own)
        for k in zero:
            assert np.abs(ref[:, rows] @ rails[k]).max() <= 1e-12 * size, (outs, k)
            assert not any(t.reached for t in track_frfs(paper, outs, k, None, f)), (outs, k)
        assert all(t.reached for t in track_frfs(paper, outs, own[0], None, f))


def test_acceleration_is_minus_omega_squared_displacement(paper):
    f = np.geomspace(1.0, 20.0, 12)
    d = track_frf(paper, "carbody.roll", "cross-level", None, f)
    a = track_frf(paper, "carbody.roll", "cross-level", None, f, quantity="acceleration")
    assert (d.unit, a.unit) == ("rad/m", "(rad/s^2)/m")
    # the same modal result scaled: equal to round-off
    np.testing.assert_allclose(a.H, -((2 * np.pi * f) ** 2) * d.H, rtol=1e-13)
    assert track_frf(paper, "seat_z", "vertical", None, f, quantity="acceleration").unit == "(m/s^2)/m"


def test_default_grid_peaks_and_dict(paper):
    t = track_frf(paper, "seat_z")
    s = paper.settings
    assert isinstance(t, TrackFRF) and t.unit == "m/m" and t.speed_kmh == s.speed_kmh
    assert t.f_hz[0] == pytest.approx(s.f_min_hz) and t.f_hz[-1] == pytest.approx(s.f_max_hz)
    peaks = t.peaks()
    # the largest peak is the grid maximum of |H| (an interior one for the paper coach)
    assert max(p["abs"] for p in peaks) == t.magnitude.max()
    d = t.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["abs"] == pytest.approx(list(t.magnitude)) and d["input"] == "vertical"


@pytest.mark.parametrize("kwargs, err, match", [
    ({"output": "seat_zz"}, "param", r"unknown output 'seat_zz'; did you mean 'seat_z'"),
    ({"input": "alignment"}, "param", r"input: expected one of 'vertical', .*got 'alignment'"),
    ({"quantity": "velocity"}, "param", r"quantity: expected one of 'displacement', 'acceleration'"),
    ({"speed_kmh": 0.0}, "param", r"speed_kmh: expected a positive value in km/h, got 0 km/h"),
    ({"speed_kmh": 601.0}, "param", r"speed_kmh: expected a value in \[1, 600\] km/h .*got 601 km/h"),
    ({"speed_kmh": 400.0}, "unstable", r"unstable system at 400.0 km/h"),
    ({"f_hz": [5.0, 2.0]}, "param", r"f_hz: expected strictly increasing frequencies in Hz, got 5 Hz followed by 2 Hz"),
    ({"f_hz": [0.0, 2.0]}, "param", r"f_hz: expected positive frequencies in Hz, got 0 Hz"),
    ({"f_hz": [1.0, 500.0]}, "param", r"f_hz: expected a value in \[1e-06, 400\] Hz .*got 500 Hz"),
    ({"f_hz": [1.0]}, "param", r"n_freq: expected an integer number of frequencies from 2 to 20000"),
])
def test_bad_arguments_are_refused_naming_the_value(paper, kwargs, err, match):
    from ridecore import ParameterError

    kw = {"output": "seat_z", **kwargs}
    with pytest.raises(UnstableSystemError if err == "unstable" else ParameterError, match=match):
        track_frf(paper, **kw)


# --- the CLI ----------------------------------------------------------------------------

def _strict(text: str):
    """json.loads that refuses NaN and Infinity (which are not JSON)."""
    def refuse(token):
        raise ValueError(f"non-standard JSON constant {token}")
    return json.loads(text, parse_constant=refuse)


def test_cli_writes_csv_json_and_bode_figure(tmp_path, capsys, paper):
    rc = main(["paper", "--output", "seat_z,head_z", "--output", "carbody.roll", "--input", "vertical",
               "--f-min", "0.5", "--f-max", "40", "--points", "120", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0
    (folder,) = tmp_path.glob("frf-paper-*")
    assert {p.name for p in folder.iterdir()} == {"frf.csv", "frf.json", "frf.png", "run.json"}
    assert (folder / "frf.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    res = _strict((folder / "frf.json").read_text())
    assert [o["output"] for o in res["outputs"]] == ["seat_z", "head_z", "carbody.roll"]
    assert res["ridecore_run"]["design"] == "paper" and res["n_freq"] == 120
    ref = track_frf(paper, "head_z", "vertical", None, np.geomspace(0.5, 40.0, 120))
    with open(folder / "frf.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    head = rows[0]
    assert head[0] == "f_hz" and "head_z_abs_m_per_m" in head and "carbody.roll_phase_deg" in head
    col = np.array([float(r[head.index("head_z_abs_m_per_m")]) for r in rows[1:]])
    # CSV numbers are repr round-trips; 1e-12: the CLI forms head_z beside other outputs
    # (other GEMM shapes), the same physics to round-off
    np.testing.assert_allclose(col, ref.magnitude, rtol=1e-12)
    # the peak table: the largest peak of head_z, and the unreached roll said so
    top = max(ref.peaks(), key=lambda p: p["abs"])
    assert f"{top['f_hz']:11.3f}" in out
    assert re.search(r"carbody.roll\s+rad/m\s+zero: the vertical input does not reach it", out)


def test_cli_json_on_stdout_is_strict_and_no_figures_skips_the_png(tmp_path, capsys):
    rc = main(["paper", "--output", "primary_z_w1_L", "--input", "z_L", "--quantity", "acceleration",
               "--points", "50", "--json", "--no-figures", "--out", str(tmp_path)])
    assert rc == 0
    res = _strict(capsys.readouterr().out)
    (o,) = res["outputs"]
    assert o["unit"] == "(m/s^2)/m" and len(o["abs"]) == 50 and res["quantity"] == "acceleration"
    (folder,) = tmp_path.glob("frf-paper-*")
    assert not (folder / "frf.png").exists() and res["output_dir"] == str(folder)


@pytest.mark.parametrize("args, match", [
    (["--output", "seat_zz"], r"--output: unknown output 'seat_zz'; did you mean 'seat_z'"),
    (["--input", "verticl"], r"--input: expected one of 'vertical', .*got 'verticl'; did you mean 'vertical'"),
    (["--speed", "-3"], r"--speed: expected a positive value in km/h, got -3 km/h"),
    (["--speed", "nan"], r"--speed: expected a finite value in km/h, got nan"),
    (["--speed", "700"], r"--speed: expected a value in \[1, 600\] km/h"),
    (["--speed", "400"], r"unstable system at 400.0 km/h"),
    (["--f-min", "10", "--f-max", "5"], r"frequency range: expected --f-min < --f-max, got \[10, 5\] Hz"),
    (["--f-max", "1000"], r"--f-max: expected a value in \[1e-06, 400\] Hz .*got 1000 Hz"),
    (["--f-min", "0"], r"--f-min: expected a positive value in Hz, got 0 Hz"),
    (["--points", str(FRF_MAX_N_FREQ + 1)], rf"--points: expected an integer .* from 2 to {FRF_MAX_N_FREQ}"),
    (["--quantity", "vel"], r"--quantity: expected one of 'displacement', 'acceleration', got 'vel'"),
])
def test_cli_bad_input_is_one_line_and_leaves_no_folder(tmp_path, capsys, args, match):
    rc = main(["paper", *args, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("ride: error: ") and "Traceback" not in err
    assert re.search(match, err), err
    assert not list(tmp_path.glob("frf-*"))


def test_cli_module_serves_ride_as_a_subcommand(tmp_path, capsys, monkeypatch):
    # the NAME / HELP / add_arguments / run interface that ridecore.cli registers
    # (OWN_MODULES gets "ridecore.cli._frf"; stubbed here until it does)
    from ridecore import cli

    monkeypatch.setattr(cli, "subcommand_modules",
                        lambda: tuple(dict.fromkeys((*cli.OWN_MODULES, "ridecore.cli._frf"))))
    rc = cli.main(["frf", "paper", "--output", "seat_z", "--points", "40", "--no-figures",
                   "--out", str(tmp_path)])
    assert rc == 0 and "seat_z" in capsys.readouterr().out
    assert cli.main(["frf", "--output", "seat_zz", "--out", str(tmp_path)]) == 2
    assert capsys.readouterr().err.startswith("ride: error: --output: unknown output 'seat_zz'")
