"""Shared fixtures: the shipped paper design, its default model, and a helper that
wraps a hand-built :class:`~ridecore._assembly.Assembly` as a Model for ``frf``."""

from __future__ import annotations

import numpy as np
import pytest

from ridecore._design import load_design
from ridecore._model import Model, build_model


@pytest.fixture(scope="session")
def paper():
    """The paper design on the paper's evaluation basis (k_y = 1.4, 1-80 Hz between band
    edges): the basis the numbers of docs/VALIDATION.md and the older tests are formed
    on.  Tests of the shipped default basis load ``load_design("paper")`` themselves."""
    return load_design("paper").with_settings(basis="paper")


@pytest.fixture(scope="session")
def paper_model(paper):
    return build_model(paper)


def assembly_model(asm, values, speed_m_s=1.0) -> Model:
    """Model of an Assembly at parameter ``values``; one selector per DoF."""
    pm = asm.build()
    mats = pm.evaluate(values, speed_m_s)
    eye = np.eye(len(pm.dofs))
    return Model(
        M=mats["M"], C=mats["C"], K=mats["K"], Kq=mats["Kq"], Cq=mats["Cq"],
        dofs=pm.dofs, inputs=pm.inputs,
        selectors={d: eye[i] for i, d in enumerate(pm.dofs)},
        dof_counts={"track": 0, "vehicle": len(pm.dofs), "human": 0},
        wheelset_x_m=(), speed_m_s=speed_m_s,
    )


@pytest.fixture(scope="session")
def as_model():
    """The :func:`assembly_model` helper, as a fixture."""
    return assembly_model
