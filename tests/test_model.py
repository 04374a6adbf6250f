"""The ALMA model against the facts sheet, and its basic physical behaviour."""

import itertools

import mujoco
import numpy as np
import pytest
import torch

from legged_fall.actuators import IdealPD
from legged_fall.sim.batched import BatchedSim
from legged_fall.sim.model import ModelLoadError, compile_model
from resources.robots import alma


def test_mass_joints_and_actuators(model):
    total = model.body_subtreemass[model.body("base").id]
    assert 55.0 <= total <= 64.0
    assert total == pytest.approx(61.294, abs=0.01)
    names = tuple(model.joint(i).name for i in range(1, model.njnt))
    assert names == alma.JOINT_NAMES
    assert model.nu == 18 and model.nv == 24
    assert model.opt.timestep == pytest.approx(0.005)
    for i, j in enumerate(alma.JOINT_NAMES):
        assert model.actuator(i).trnid[0] == model.joint(j).id
        assert model.actuator_ctrlrange[i, 1] == pytest.approx(alma.TORQUE_LIMITS[j])


def test_lf_foot_position_at_zero(model):
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    data.qpos[7:] = 0.0
    mujoco.mj_kinematics(model, data)
    foot = data.site("LF_foot").xpos - data.body("base").xpos  # lowest point of the foot sphere
    np.testing.assert_allclose(foot, [0.448, 0.301, -0.623], atol=0.01)


def test_damage_bodies_exist(model):
    for name in alma.DAMAGE_BODIES + alma.ROBOT_BODIES:
        assert model.body(name).id > 0
    assert set(alma.DAMAGE_BODIES) >= {"base", "LF_thigh", "RH_shank", "flange"}


def test_bad_model_file_raises_clear_error(tmp_path):
    bad = tmp_path / "broken.xml"
    bad.write_text("<mujoco><worldbody><body></mujoco>")
    with pytest.raises(ModelLoadError, match="broken.xml"):
        compile_model(scene_xml=bad)
    with pytest.raises(ModelLoadError, match="could not load"):
        compile_model(scene_xml=tmp_path / "missing.xml")


def _stand_state(model, height=0.62):
    qpos = model.qpos0.copy()
    qpos[2] = height
    qpos[7:] = alma.default_joint_pos()
    return torch.from_numpy(qpos)[None]


def test_default_stance_held_by_pd_stays_up(model):
    sim = BatchedSim(1, nthread=1, model=model)
    sim.reset(qpos=_stand_state(model))
    pd = IdealPD(1, alma.JOINT_NAMES, sim.dt, "cpu", kp=80.0, kd=2.0, torque_limit=80.0, velocity_limit=7.5)
    target = torch.tensor(alma.default_joint_pos(), dtype=torch.float64)[None]
    heights = []
    for _ in range(400):  # 2 s
        assert not sim.step(pd.compute(target, sim.state.joint_pos, sim.state.joint_vel)).any()
        heights.append(float(sim.state.base_pos[0, 2]))
    assert min(heights[200:]) > 0.5 and max(heights[200:]) < 0.6


def test_hfe_and_kfe_stop_at_three_pi(model):
    """A limp leg joint thrown past the facts sheet's +-3 pi stops there (falls wound knees to 6 pi without it)."""
    for name in (n for n in alma.JOINT_NAMES if n.endswith(("HFE", "KFE"))):
        assert tuple(model.jnt_range[model.joint(name).id]) == pytest.approx((-3 * np.pi, 3 * np.pi), abs=1e-4)
    sim = BatchedSim(1, nthread=1, model=model)
    qpos = _stand_state(model, height=2.0)
    col = 7 + alma.JOINT_NAMES.index("LH_KFE")
    qpos[0, col] = 3 * np.pi - 0.3
    qvel = torch.zeros(1, model.nv, dtype=torch.float64)
    qvel[0, col - 1] = 10.0  # rad/s toward the stop
    sim.reset(qpos=qpos, qvel=qvel)
    peak = 0.0
    for _ in range(40):  # 0.2 s, in the air
        sim.step(torch.zeros(1, 18))
        peak = max(peak, float(sim.state.joint_pos[0, col - 7]))
    assert 3 * np.pi - 0.05 < peak < 3 * np.pi + 0.05


def test_limp_robot_collapses_and_rests_on_the_floor(model):
    sim = BatchedSim(1, nthread=1, model=model)
    sim.reset(qpos=_stand_state(model))
    zero = torch.zeros(1, 18)
    sim.step(zero, nstep=600)  # 3 s
    assert float(sim.state.base_pos[0, 2]) < 0.3  # collapsed
    data = sim.get_data(0)
    assert data.ncon > 0
    deepest = min(c.dist for c in data.contact[: data.ncon])
    assert deepest > -0.02
    assert float(sim.state.joint_vel.abs().max()) < 0.2  # at rest
    # the floor carries the robot's weight, through the contact sensors
    weight = float(model.body_subtreemass[1] * 9.81)
    assert float(sim.state.ground_force[0, :, 2].sum()) == pytest.approx(weight, rel=0.02)


def test_link_contacts_are_rigid_and_ground_contacts_keep_the_default_impedance(model):
    # a limp robot lying on the floor touches the ground and itself; the ground's priority keeps its contacts on
    # MuJoCo's default parameters while link-on-link contacts take the robot's rigid, overdamped ones
    sim = BatchedSim(1, nthread=1, model=model)
    sim.reset(qpos=_stand_state(model))
    sim.step(torch.zeros(1, 18), nstep=600)
    data = sim.get_data(0)
    contacts = data.contact[: data.ncon]
    ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, alma.GROUND_GEOM)
    on_ground = [c for c in contacts if ground in (c.geom1, c.geom2)]
    link_on_link = [c for c in contacts if ground not in (c.geom1, c.geom2)]
    assert on_ground and link_on_link
    for c in on_ground:
        assert tuple(c.solref) == pytest.approx((0.02, 1.0)) and c.solimp[1] == pytest.approx(0.95)
    for c in link_on_link:
        assert tuple(c.solref) == pytest.approx((0.02, 4.0)) and c.solimp[1] == pytest.approx(0.999)


def test_upper_arm_never_touches_the_arm_base_over_sh_fle_range(model):
    # The primitive shapes overlap from SH_FLE +-92 deg to the +-107.2 deg limit (the capsule's root sinks 19.5 mm
    # into the arm-base cylinder), which a real arm's links do not; that contact turned shoulder torque into
    # 4-10 kN joint forces, so the pair is excluded.
    data = mujoco.MjData(model)
    pair = {model.body("arm_base").id, model.body("upper_arm").id}
    joint = model.joint("SH_FLE")
    low, high = model.jnt_range[joint.id]
    stand = _stand_state(model, height=2.0)[0].numpy()  # clear of the ground
    touching = []
    for angle in np.linspace(low, high, 200):
        data.qpos[:] = stand
        data.qpos[joint.qposadr[0]] = angle
        mujoco.mj_forward(model, data)
        if any({model.geom_bodyid[c.geom1], model.geom_bodyid[c.geom2]} == pair for c in data.contact[:data.ncon]):
            touching.append(round(float(angle), 3))
    assert low < -1.8 and high > 1.8
    assert not touching, touching


def test_folded_forearm_keeps_the_wrist_off_the_shoulder(model):
    # The wrist capsule and the shoulder cylinder (radii 0.095 m together) pass 0.092 m apart with the forearm
    # folded flat: past EL_FLE ~3.1 they touch, and the elbow drive pressing them together let the shoulder creep
    # above the success test's 0.01 rad/s. The elbow stops at 3.0, where they stay 2-5 cm apart over the shoulder's
    # range with the wrist up to 0.3 rad past its tucked 0.5 (flexed further it meets the shoulder, as a real one).
    data = mujoco.MjData(model)
    stand = _stand_state(model, height=2.0)[0].numpy()
    el, wrist, shoulder = model.joint("EL_FLE"), model.geom("wrist").id, model.geom("shoulder").id
    assert model.jnt_range[el.id][1] == pytest.approx(3.0)
    assert alma.ARM_TUCKED["EL_FLE"] <= model.jnt_range[el.id][1]  # the tuck is a pose the arm can reach
    gaps = []
    for sh_fle, wr_fle in itertools.product(np.linspace(-1.871, 1.871, 31), np.linspace(-1.57, 0.8, 7)):
        data.qpos[:] = stand
        for name, angle in (("EL_FLE", model.jnt_range[el.id][1]), ("SH_FLE", sh_fle), ("WR_FLE", wr_fle)):
            data.qpos[model.joint(name).qposadr[0]] = angle
        mujoco.mj_kinematics(model, data)
        gaps.append(mujoco.mj_geomDistance(model, data, wrist, shoulder, 0.5, None))
    assert min(gaps) > 0.02, min(gaps)
