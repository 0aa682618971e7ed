"""Mode shapes (``ride modes``, ridecore._modeshapes; issue 26): the drawn displacement is
the eigenvector at the drawn nodes, the eigenvector solves the quadratic eigenproblem,
and the command writes its table, JSON, figures and animation."""

from __future__ import annotations

import json

import numpy as np
import pytest

import ridecore
from ridecore._modes import mode_shapes
from ridecore._modeshapes import body_outlines, mode_figure
from ridecore.cli import main


@pytest.fixture(scope="module")
def paper_modes(paper):
    model = ridecore.build_model(paper)
    eig, shapes = mode_shapes(model)
    return paper, model, eig, shapes


def test_each_shape_solves_the_eigenproblem_and_is_normalised(paper_modes):
    """(lambda^2 M + lambda C + K) phi = 0 to round-off of the state-space solve (1e-8 of
    the terms' size), with lambda = -zeta w_n + i w_d; the dominant component real and 1."""
    _, model, eig, shapes = paper_modes
    assert len(shapes) == len(eig.modes)
    for md, phi in zip(eig.modes[:8], shapes[:8]):
        w = 2 * np.pi * md.f_hz
        lam = complex(-md.zeta * w, 2 * np.pi * md.f_damped_hz)
        r = (lam * lam * model.M + lam * model.C + model.K) @ phi
        size = np.abs(lam * lam * model.M @ phi).max() + np.abs(model.K @ phi).max()
        assert np.abs(r).max() < 1e-8 * size, md.label
        assert phi[model.dofs.index(md.dof)] == 1.0


def test_the_drawn_displacement_is_the_eigenvector_at_the_nodes(paper_modes):
    """In the plan view of the yaw mode the carbody's drawn nodes sit at y = scale x
    Re(phi_y + phi_yaw x) and a bogie frame's at y = scale x Re(phi_y + phi_yaw (x - x_b)):
    rigid kinematics on the eigenvector, to round-off."""
    paper, model, eig, shapes = paper_modes
    k = next(i for i, m in enumerate(eig.modes) if m.dof == "carbody.yaw")
    phi = shapes[k]
    fig = mode_figure(None, paper, model, eig.modes[k], phi)
    a = fig.mode_scale
    idx = {d: i for i, d in enumerate(model.dofs)}
    lines = {ln.get_label(): ln for ax in fig.axes for ln in ax.get_lines()}
    x, y = (np.asarray(v) for v in lines["carbody (plan)"].get_data())
    want = a * (phi[idx["carbody.y"]] + phi[idx["carbody.yaw"]] * x).real
    np.testing.assert_allclose(y, want, rtol=0, atol=1e-12)
    frame = next(o for o in body_outlines(paper, model) if o.name == "bogie_1")
    x, y = (np.asarray(v) for v in lines["bogie_1 (plan)"].get_data())
    want = a * (phi[idx["bogie_1.y"]] + phi[idx["bogie_1.yaw"]] * (x - frame.x0)).real
    np.testing.assert_allclose(y, want, rtol=0, atol=1e-12)
    # the side view of the bounce mode: the carbody's nodes at z = scale x Re(phi_z - phi_pitch x)
    k = next(i for i, m in enumerate(eig.modes) if m.dof == "carbody.z")
    fig = mode_figure(None, paper, model, eig.modes[k], shapes[k])
    x, z = (np.asarray(v) for v in {ln.get_label(): ln for ax in fig.axes for ln in ax.get_lines()}[
        "carbody (side)"].get_data())
    phi = shapes[k]
    np.testing.assert_allclose(z, fig.mode_scale * (phi[idx["carbody.z"]] - phi[idx["carbody.pitch"]] * x).real,
                               rtol=0, atol=1e-12)
    # the largest drawn displacement is the stated share of the half length
    assert fig.mode_scale * np.abs(shapes[k][idx["carbody.z"]]) <= 0.12 * (paper["x_34"] + 2.5) + 1e-9


def test_ride_modes_writes_the_table_shapes_and_an_animation(tmp_path, capsys):
    assert main(["modes", "paper", "--figures", "2", "--animate", "1", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "carbody sway" in out and "critically damped" in out
    (folder,) = tmp_path.iterdir()
    doc = json.loads((folder / "modes.json").read_text(), parse_constant=pytest.fail)
    first = doc["modes"][0]
    assert first["dof"] == "carbody.y" and first["shape"]["carbody.y"] == [1.0, 0.0]
    assert (folder / "mode-01.png").read_bytes()[:4] == b"\x89PNG"
    assert (folder / "mode-01.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert not (folder / "mode-03.png").exists()


@pytest.mark.parametrize("argv, words", [(["--animate", "0"], "--animate"), (["--animate", "x"], "--animate"),
                                         (["--figures", "-1"], "--figures"), (["--modes", "0"], "--modes")])
def test_bad_options_are_refused_before_a_folder(argv, words, tmp_path, capsys):
    assert main(["modes", "paper", "--out", str(tmp_path)] + argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("ride: error:") and words in err and "\n" not in err
    assert not any(tmp_path.iterdir())
