"""Fluid media: presets, validation, MuJoCo's drag on the arm, buoyancy and its compensation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tactile_opt.errors import InvalidInputError, UnknownNameError
from tactile_opt.probing import Workspace
from tactile_opt.sim import ArmKinematics, ModelOptions, MujocoProber, arm_mjcf
from tactile_opt.sim.medium import MEDIA, Medium, medium_from_name


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"name": "", "density": 1.0, "viscosity": 0.0}, "non-empty str"),
        ({"name": "x", "density": -1.0, "viscosity": 0.0}, "density must be finite and >= 0"),
        ({"name": "x", "density": math.nan, "viscosity": 0.0}, "density must be finite"),
        ({"name": "x", "density": 1.0, "viscosity": math.inf}, "viscosity must be finite"),
        ({"name": "x", "density": True, "viscosity": 0.0}, "density must be a number"),
        ({"name": "x", "density": "1", "viscosity": 0.0}, "density must be a number"),
    ],
)
def test_medium_rejects_bad_values(kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        Medium(**kwargs)


def test_unknown_medium_lists_the_presets():
    with pytest.raises(UnknownNameError, match="unknown medium 'honey'; valid: air, sucrose"):
        medium_from_name("honey")
    assert medium_from_name("water") is MEDIA["water"]
    custom = Medium("mud", 1500.0, 0.03)
    assert medium_from_name(custom) is custom


def test_presets_are_ordered_by_viscosity():
    mu = [MEDIA[n].viscosity for n in ("vacuum", "air", "water", "sucrose")]
    assert mu == sorted(mu) and mu[0] == 0.0
    assert not MEDIA["vacuum"].active and all(MEDIA[n].active for n in ("air", "water"))


def test_model_options_rejects_a_medium_name():
    with pytest.raises(InvalidInputError, match="medium must be a Medium"):
        ModelOptions(medium="water")  # type: ignore[arg-type]


@pytest.mark.sim
def test_fluid_drag_opposes_motion_and_has_no_buoyancy():
    """MuJoCo's ellipsoid model drags the moving arm (negative power), grows with the
    viscosity, and exerts nothing at rest (hence the simulator's own buoyancy)."""
    import mujoco

    arm = ArmKinematics.from_workspace(Workspace(shoulder=(0.0, 0.0, 0.0)))
    qvel = np.array([0.5, -0.8, 1.1])
    power = {}
    for name in ("vacuum", "water", "sucrose"):
        m = mujoco.MjModel.from_xml_string(
            arm_mjcf(arm, ModelOptions(n_tiles=1, medium=MEDIA[name]))
        )
        assert m.opt.density == pytest.approx(MEDIA[name].density)
        assert m.opt.viscosity == pytest.approx(MEDIA[name].viscosity)
        d = mujoco.MjData(m)
        d.qpos[:] = (0.2, 0.6, 1.0)
        mujoco.mj_forward(m, d)
        np.testing.assert_array_equal(d.qfrc_fluid, 0.0)  # at rest: no buoyancy in MuJoCo
        d.qvel[:] = qvel
        mujoco.mj_forward(m, d)
        power[name] = float(d.qfrc_fluid @ qvel)
    assert power["vacuum"] == 0.0
    assert power["sucrose"] < power["water"] < 0.0


@pytest.mark.sim
@pytest.mark.parametrize("compensate", [True, False])
def test_buoyancy_compensation_keeps_free_motion_free(floor_env, compensate):
    """In the viscous fluid a free motion ends without a touch only when the gravity
    compensation knows the displaced fluid: uncompensated buoyancy (~0.3 N at the tip) pushes
    on the tip like a wall, and the residual-confirmed detector fires."""
    pr = MujocoProber(floor_env, rng=np.random.default_rng(0), medium="sucrose",
                      compensate_buoyancy=compensate)  # fmt: skip
    assert pr.medium is MEDIA["sucrose"]
    lift = np.asarray(pr.data.xfrc_applied[pr._body_ids, 2])
    np.testing.assert_allclose(lift, np.array(pr._displaced_masses()) * 9.81, rtol=1e-12)
    r = pr.move_line([1.0, 0.0, 0.0], max_travel=0.03)
    if compensate:
        assert r.status == "max_travel" and r.touch is None
    else:
        assert r.status == "contact" and pr.evaluations[-1].first_center is None


@pytest.mark.sim
def test_prober_rejects_unknown_medium(floor_env):
    with pytest.raises(UnknownNameError, match="valid: air, sucrose, vacuum, water"):
        MujocoProber(floor_env, rng=np.random.default_rng(0), medium="oil")
