"""Evaluation metrics on cases with known answers, the baselines' behaviour, and evaluate.py end to end."""

import json
import math

import mujoco
import numpy as np
import pytest
import torch

from legged_fall.envs.joint_turns import match_joints
from legged_fall.evaluation import landing
from legged_fall.evaluation.controllers import Controller, DampController, FreezeController, ZeroActionController
from legged_fall.evaluation.metrics import EpisodeBatch, summarize
from legged_fall.evaluation.run import evaluate_controller
from legged_fall.scripts import evaluate
from legged_fall.sim.model import _contact_force_sensor, build_spec, sensor_layout
from resources.robots import alma
from tests.test_env import make_env

LEGS = alma.SPEC.columns("legs")


def test_box_drop_impulse_equals_momentum_change_and_acc_peaks_at_landing():
    spec = mujoco.MjSpec.from_string("""<mujoco><option timestep="0.005" integrator="implicitfast"/>
      <worldbody><geom name="ground" type="plane" size="5 5 .1"/>
      <body name="box" pos="0 0 1.0"><freejoint/><geom type="box" size=".2 .2 .1" mass="20"/></body>
      </worldbody></mujoco>""")
    _contact_force_sensor(spec, "f", (mujoco.mjtObj.mjOBJ_GEOM, "ground"), (mujoco.mjtObj.mjOBJ_BODY, "box"))
    spec.add_sensor(name="a", type=mujoco.mjtSensor.mjSENS_FRAMELINACC, objtype=mujoco.mjtObj.mjOBJ_BODY, objname="box")
    m = spec.compile()
    d = mujoco.MjData(m)
    force, acc, vz = [], [], []
    for _ in range(200):
        mujoco.mj_step(m, d)
        force.append(d.sensordata[2])
        acc.append(np.linalg.norm(d.sensordata[3:6] + m.opt.gravity))
        vz.append(d.qvel[2])
    force, acc, vz = np.array(force), np.array(acc), np.array(vz)
    touch = int(np.argmax(force > 0))
    settle = touch + 20  # landed and at rest
    impulse = force[touch:settle].sum() * m.opt.timestep
    # contact impulse = momentum change + what gravity took over the contact interval
    expected = 20.0 * (vz[settle - 1] - vz[touch - 1]) + 20.0 * 9.81 * (settle - touch) * m.opt.timestep
    assert impulse == pytest.approx(expected, rel=0.03)
    assert impulse > 20.0 * 4.0  # fell ~0.9 m: hit at ~4.2 m/s
    assert touch - 1 <= int(np.argmax(acc)) <= touch + 3  # the acceleration peak is the landing


def test_joint_internal_force_of_a_hanging_robot_equals_the_supported_weight():
    spec = build_spec()
    base = spec.body("base")
    for joint in list(base.joints):
        spec.delete(joint)  # the base is welded to the world, 2 m up: the legs and arm hang from it
    base.pos = [0.0, 0.0, 2.0]
    # welded to the world, the base would collide with its own hips (MuJoCo filters parent-child pairs
    # only for moving parents); nothing here touches anything anyway
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    for joint in spec.joints:
        joint.damping = [2.0, 0.0, 0.0]  # so that the limp limbs stop swinging
    model = spec.compile()
    data = mujoco.MjData(model)
    for _ in range(2000):  # limp legs swing down and come to rest
        mujoco.mj_step(model, data)
    lay = sensor_layout()
    start = lay.joint_force[0]
    force = torch.from_numpy(data.sensordata[start: start + 3 * 18].reshape(18, 3)).norm(dim=-1)
    for leg in alma.LEGS:
        i = alma.JOINT_NAMES.index(f"{leg}_HAA")
        subtree = sum(model.body(f"{leg}_{p}").mass[0] for p in ("hip", "thigh", "shank"))
        assert float(force[i]) == pytest.approx(subtree * 9.81, rel=0.01)
        k = alma.JOINT_NAMES.index(f"{leg}_KFE")
        assert float(force[k]) == pytest.approx(model.body(f"{leg}_shank").mass[0] * 9.81, rel=0.01)


def test_freeze_holds_the_pose_captured_when_the_actuators_come_back():
    env = make_env(num_envs=4, curriculum__steps=0, init_state__actuators_disabled_s=[0.2, 0.6],
                   actuators__legs__model="sea")
    ctrl = FreezeController(80.0, 2.0, 60.0, 5.0)
    env.reset()
    ctrl.start(env)
    targets, poses = [], []
    for _ in range(150):
        poses.append(env.joint_pos.clone())
        env.step(ctrl.act(env, env.get_observations()))
        targets.append(env.joint_targets.clone())
    for e in range(4):
        onset = int(env.disabled_steps[e])
        held = torch.stack([t[e] for t in targets[onset:]])
        assert torch.allclose(held, held[0].expand_as(held))  # one constant target from the onset on
        torch.testing.assert_close(held[0], poses[onset][e])  # = the joint angles when the drives came back
        assert not torch.allclose(held[0], env.default_joint_pos, atol=0.05)  # the fall's pose, not the stance
    error = (env.joint_pos - env.joint_targets).abs()
    # most joints stay within a few hundredths of a radian under the robot's weight; a joint the robot
    # lies on is pushed further, so the median, not the max
    assert float(error.median()) < 0.15
    legs = env.actuators["legs"]
    assert (legs.kp, legs.kd) == (80.0, 2.0)  # the SEA's outer loop runs at the freeze gains


def test_damp_applies_no_stiffness():
    env = make_env(num_envs=2, curriculum__steps=0, init_state__actuators_disabled_s=[0.04, 0.04],
                   actuators__legs__model="ideal_pd",
                   actuators__arm__model="ideal_pd")
    ctrl = DampController(5.0, 5.0)
    env.reset()
    ctrl.start(env)
    for _ in range(20):
        env.step(ctrl.act(env, env.get_observations()) + 3.0)  # even a large target offset must do nothing
    qd_before = env.joint_vel.clone()
    tau = env.actuators.compute(env.default_joint_pos.expand(2, -1) + 1.0, env.joint_pos, qd_before)
    torch.testing.assert_close(tau, -5.0 * qd_before, rtol=1e-5, atol=1e-5)


def test_controllers_see_the_same_falls():
    env = make_env(num_envs=3, curriculum__steps=0, env__episode_length_s=0.2, actuators__legs__model="sea")
    a = evaluate_controller(env, DampController(5.0, 5.0), 3, seed=7)
    env2 = make_env(num_envs=3, curriculum__steps=0, env__episode_length_s=0.2, actuators__legs__model="sea")
    b = evaluate_controller(env2, FreezeController(80.0, 2.0, 60.0, 5.0), 3, seed=7)
    # identical until the actuators come back (at least 0.04 s)
    np.testing.assert_allclose(a.base_height[:, :4], b.base_height[:, :4], atol=1e-6)
    assert a.base_height.shape == (3, 20)


def test_the_disabled_phase_is_the_same_under_every_drive_model():
    # the network's legs leave their drive friction to MuJoCo's solver, the SEA's is inside its torque: both off
    # while the drives are, so the policy (network) and the baselines (SEA) meet the same first impact
    kw = dict(num_envs=3, curriculum__steps=0, env__episode_length_s=0.4, init_state__actuators_disabled_s=[0.3, 0.3])
    net = evaluate_controller(make_env(**kw), ZeroActionController(), 3, seed=7)
    sea = evaluate_controller(make_env(**kw, actuators__legs__model="sea"), DampController(5.0, 5.0), 3, seed=7)
    np.testing.assert_allclose(net.base_height[:, :30], sea.base_height[:, :30], rtol=0, atol=1e-9)
    assert np.abs(net.base_height[:, 30:] - sea.base_height[:, 30:]).max() > 1e-4  # then the controllers differ


def test_evaluate_script_writes_the_results_folder(tmp_path, capsys):
    out = tmp_path / "results"
    evaluate.main(["--controllers", "freeze,damp", "--episodes", "6", "--num_envs", "3", "--out", str(out),
                   "--override", "env.env.episode_length_s=0.3", "--override", "env.sim.nthread=1",
                   "--override", "env.init_state.actuators_disabled_s=[0.04,0.1]"])
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["controllers"]) == {"freeze", "damp"}
    assert summary["controllers"]["damp"]["episodes"] == 6
    assert len(summary["controllers"]["freeze"]["mean_abs_torque_Nm"]) == 18
    for name in ("base_impulse_hist", "base_acc", "joint_force", "recovery_profile", "mean_torque"):
        assert (out / "plots" / f"{name}.png").stat().st_size > 5000
    assert np.load(out / "episodes_damp.npz")["base_height"].shape == (6, 30)
    md = (out / "summary.md").read_text()
    assert "| recovery success rate |" in md
    assert "## Damage over the whole episode" in md and "## Damage over the controlled part" in md
    assert "## Damage over the fall (the first 1 s after the actuators come back" in md
    assert "## Success per landing class" in md and "| side |" in md
    assert "## Base acceleration by time after the actuators come back" in md and "| 0-0.5 s |" in md
    for name in ("freeze", "damp"):
        s = summary["controllers"][name]
        whole, controlled = s["whole_episode"], s["controlled_part"]
        assert whole["steps"] == 6 * 30 and 0 < controlled["steps"] < whole["steps"]
        # 0.2-0.26 s of the 0.3 s episodes are controlled: all in the first window
        assert [w["steps"] for w in s["base_acc_by_window"]] == [controlled["steps"], 0, 0, 0, 0]
        assert controlled["base_impulse_sum_mean_Ns"] <= whole["base_impulse_sum_mean_Ns"]
        assert 0 < whole["peak_leg_joint_force_mean_N"] <= whole["peak_joint_force_mean_N"]
        assert sum(c["episodes"] for c in s["landing"].values()) == 6
    landings = {n: {c: v["episodes"] for c, v in s["landing"].items()} for n, s in summary["controllers"].items()}
    assert landings["freeze"] == landings["damp"]  # the same falls: the same landings
    assert (out / "plots" / "landing_success.png").stat().st_size > 5000
    with pytest.raises(ValueError, match="unknown controller"):
        evaluate.main(["--controllers", "policy,stiff", "--out", str(tmp_path / "x")])


def _batch(active, impulse, acc, force, landing_gz, success, final_gz=None, leg_force=None):
    impulse = np.array(impulse, float)
    final_gz = np.full(len(impulse), -1.0) if final_gz is None else np.array(final_gz, float)
    leg_force = np.array(force if leg_force is None else leg_force, float)
    return EpisodeBatch(base_impulse=impulse, base_acc=np.array(acc, float), joint_force=np.array(force, float),
                        leg_joint_force=leg_force,
                        base_height=np.full(impulse.shape, 0.5), active=np.array(active, bool),
                        mean_abs_torque=np.ones((len(impulse), 18)), episode_return=np.zeros(len(impulse)),
                        success=np.array(success, bool), landing_gravity_z=np.array(landing_gz, float),
                        landing=landing.classify(np.array(landing_gz, float)), final_gravity_z=final_gz)


def test_controlled_part_figures_of_a_hand_built_batch():
    # two episodes of 4 steps: the first impact (10 and 6 N s) with the actuators still off
    b = _batch(active=[[0, 0, 1, 1], [0, 1, 1, 1]],
               impulse=[[0.0, 10.0, 2.0, 0.01], [6.0, 1.0, 0.0, 3.0]],
               acc=[[0.0, 100.0, 20.0, 1.0], [50.0, 5.0, 1.0, 2.0]],
               force=[[100.0, 900.0, 300.0, 200.0], [800.0, 400.0, 100.0, 100.0]],
               leg_force=[[100.0, 900.0, 150.0, 200.0], [800.0, 400.0, 100.0, 50.0]],
               landing_gz=[0.9, -0.9], success=[False, True], final_gz=[-0.6, 0.2])
    s = summarize(b, LEGS, policy_dt=0.2, min_base_height=0.4)
    assert s["failed_standing_rate"] == 0.5  # the failed episode ends with its base at 0.5 m
    assert summarize(b, LEGS, policy_dt=0.2, min_base_height=0.6)["failed_standing_rate"] == 0.0
    whole, part = s["whole_episode"], s["controlled_part"]
    assert (whole["steps"], part["steps"]) == (8, 5)
    assert whole["base_impulse_sum_mean_Ns"] == pytest.approx((12.01 + 10.0) / 2)
    assert part["base_impulse_sum_mean_Ns"] == pytest.approx((2.01 + 4.0) / 2)
    assert (whole["base_impulse_steps_over_floor"], part["base_impulse_steps_over_floor"]) == (5, 3)
    assert whole["peak_base_impulse_mean_Ns"] == pytest.approx(8.0)
    assert part["peak_base_impulse_mean_Ns"] == pytest.approx(2.5)
    assert part["peak_base_acc_mean_ms2"] == pytest.approx(12.5)  # (20 + 5) / 2
    assert part["peak_base_acc_max_ms2"] == pytest.approx(20.0)
    assert part["base_acc_mean_ms2"] == pytest.approx((20.0 + 1.0 + 5.0 + 1.0 + 2.0) / 5)
    assert part["base_acc_p95_ms2"] == pytest.approx(np.percentile([20.0, 1.0, 5.0, 1.0, 2.0], 95))
    assert whole["peak_joint_force_mean_N"] == pytest.approx(850.0)
    assert part["peak_joint_force_mean_N"] == pytest.approx(350.0)  # (300 + 400) / 2
    assert part["peak_leg_joint_force_mean_N"] == pytest.approx(300.0)  # (200 + 400) / 2: the arm's 300 N apart
    for key in ("base_impulse_sum_mean_Ns", "peak_base_impulse_mean_Ns", "base_acc_p95_ms2", "peak_joint_force_mean_N"):
        assert part[key] < whole[key]
    assert s["fall_part"] == part  # 1 s after the drives come back covers the 2-3 controlled steps of 0.2 s
    # at 1 s a step the fall part is each episode's first controlled step: impulse 2 and 1 N s, force 300 and 400 N
    fall = summarize(b, LEGS, policy_dt=1.0, min_base_height=0.4)["fall_part"]
    assert fall["steps"] == 2 and fall["base_impulse_sum_mean_Ns"] == pytest.approx(1.5)
    assert fall["peak_joint_force_mean_N"] == pytest.approx(350.0) and fall["peak_base_acc_max_ms2"] == 20.0
    # windows after the drives come back at 0.25 s a step: (0, 2] and (2, 4] controlled steps, the rest empty
    windows = summarize(b, LEGS, policy_dt=0.25, min_base_height=0.4)["base_acc_by_window"]
    assert [(w["from_s"], w["to_s"], w["steps"]) for w in windows] == [
        (0.0, 0.5, 4), (0.5, 1.0, 1), (1.0, 2.0, 0), (2.0, 3.0, 0), (3.0, None, 0)]
    assert windows[0]["mean_ms2"] == pytest.approx((20.0 + 1.0 + 5.0 + 1.0) / 4)
    assert windows[1]["p95_ms2"] == pytest.approx(2.0) and windows[2]["p95_ms2"] is None
    # the back landing ends righted (gz -0.6), the belly landing ends on its side (gz 0.2)
    assert s["landing"] == {"belly": {"episodes": 1, "share": 0.5, "successes": 1, "success_rate": 1.0,
                                      "upright": 0, "upright_rate": 0.0},
                            "side": {"episodes": 0, "share": 0.0, "successes": 0, "success_rate": None,
                                     "upright": 0, "upright_rate": None},
                            "back": {"episodes": 1, "share": 0.5, "successes": 0, "success_rate": 0.0,
                                     "upright": 1, "upright_rate": 1.0}}
    # the drives came back after 2 steps (0.4 s, failed) and after 1 (0.2 s, succeeded)
    assert s["disabled_period"] == [
        {"from_s": 0.0, "to_s": 0.3, "episodes": 1, "successes": 1, "success_rate": 1.0},
        {"from_s": 0.3, "to_s": 0.6, "episodes": 1, "successes": 0, "success_rate": 0.0}]
    # an episode whose actuators never came back: no controlled step, landing "none", no disabled period
    s = summarize(_batch(active=[[0, 0]], impulse=[[5.0, 1.0]], acc=[[1.0, 1.0]], force=[[1.0, 1.0]],
                         landing_gz=[np.nan], success=[False]), LEGS, policy_dt=0.01,
                  min_base_height=0.5)
    assert s["controlled_part"]["steps"] == 0 and s["controlled_part"]["base_impulse_sum_mean_Ns"] == 0.0
    assert s["controlled_part"]["peak_joint_force_mean_N"] is None
    assert s["landing"]["none"]["episodes"] == 1 and s["disabled_period"] == []


def _fall(roll, disabled_s, height=0.3, seconds=0.1, controller=None, pitch=0.0):
    """Two identical falls from a still base at roll and pitch, actuators off for disabled_s."""
    env = make_env(num_envs=2, curriculum__steps=0, env__episode_length_s=seconds, actuators__legs__model="sea",
                   init_state__roll_range=[roll, roll], init_state__pitch_range=[pitch, pitch],
                   init_state__base_height_range=[height, height], init_state__base_lin_vel_range=[0.0, 0.0],
                   init_state__base_ang_vel_range=[0.0, 0.0], init_state__actuators_disabled_s=disabled_s)
    return evaluate_controller(env, controller or ZeroActionController(), 2, seed=3)


def test_landing_class_is_the_base_orientation_when_the_actuators_come_back():
    back = _fall(math.pi, [0.04, 0.04])
    assert back.active[:, :4].sum() == 0 and back.active[:, 4:].all()  # 0.04 s: 4 steps off
    assert list(back.landing) == [landing.BACK] * 2 and (back.landing_gravity_z > 0.9).all()
    assert (back.final_gravity_z > 0.9).all()  # still on its back at the horizon
    belly = _fall(0.0, [0.04, 0.04])
    assert list(belly.landing) == [landing.BELLY] * 2 and (belly.landing_gravity_z < -0.9).all()
    side = _fall(math.pi / 2, [0.04, 0.04])
    assert list(side.landing) == [landing.SIDE] * 2
    # drives on from the first step: the landing is the start state
    start = _fall(math.pi, [0.0, 0.0])
    assert start.active.all() and list(start.landing) == [landing.BACK] * 2
    assert start.landing_gravity_z == pytest.approx([1.0, 1.0], abs=1e-5)
    # drives off for the whole episode: no landing
    never = _fall(math.pi, [0.2, 0.2])
    assert not never.active.any() and list(never.landing) == [landing.NONE] * 2


def test_controlled_part_leaves_out_the_impact_with_the_drives_off():
    # pitched nose-down from 0.6 m, drives off for 0.6 s: the base's front face hits the ground and the robot
    # rocks to rest with the drives off, then lies nearly still under damp for the last 0.2 s
    b = _fall(0.0, [0.6, 0.6], height=0.6, seconds=0.8, controller=DampController(5.0, 5.0), pitch=1.4)
    s = summarize(b, LEGS, policy_dt=0.01, min_base_height=0.5)
    assert [p["episodes"] for p in s["disabled_period"]] == [0, 2]  # 0.6 s off: the (0.3, 0.6] s bin
    whole, part = s["whole_episode"], s["controlled_part"]
    assert (whole["steps"], part["steps"]) == (2 * 80, 2 * 20)
    assert part["base_impulse_sum_mean_Ns"] == pytest.approx(float(b.base_impulse[:, 60:].sum(axis=1).mean()))
    assert whole["base_impulse_sum_mean_Ns"] == pytest.approx(float(b.base_impulse.sum(axis=1).mean()))
    assert part["base_impulse_sum_mean_Ns"] < whole["base_impulse_sum_mean_Ns"]
    impact = b.base_impulse[:, :60].max(axis=1)
    assert (impact > 3.0).all()  # the landing's hit, with the drives off ...
    assert whole["peak_base_impulse_mean_Ns"] == pytest.approx(float(impact.mean()))
    assert part["peak_base_impulse_mean_Ns"] < 0.5 * whole["peak_base_impulse_mean_Ns"]  # ... is left out
    assert part["peak_base_acc_mean_ms2"] < 0.1 * whole["peak_base_acc_mean_ms2"]
    assert part["peak_joint_force_mean_N"] < whole["peak_joint_force_mean_N"]


def test_targets_clamped_inside_the_stops_and_joints_pressed_at_them():
    from benchmarks.failure_modes import TargetsInsideStops, pressed_at_stops

    class Outward(Controller):
        def act(self, env, obs):
            return torch.full((env.num_envs, env.num_actions), 10.0)  # the largest action: targets 5 rad out

    env = make_env(num_envs=2, curriculum__steps=0, init_state__actuators_disabled_s=[0.04, 0.04])
    haa = match_joints([".*_HAA"], env.robot.joint_names, "--clamp_targets")
    assert int(haa.sum()) == 4
    ctrl = TargetsInsideStops(Outward(), haa)
    env.reset()
    ctrl.start(env)
    for _ in range(60):
        env.step(ctrl.act(env, env.get_observations()))
    high = env.joint_limits[:, 1]
    torch.testing.assert_close(env.joint_targets[:, haa], high[haa].expand(2, -1))  # at the stop, not past it
    assert bool((env.joint_targets[:, ~haa] > high[~haa] - 1e-6).any())  # the other joints' targets pass theirs
    pressed = pressed_at_stops(env, margin=0.05)
    assert not pressed[:, haa.numpy()].any()  # a target at the stop does not press
    q = env.joint_pos[:, ~haa]
    # every unclamped joint that reached its upper stop is pressed there, its target past it
    np.testing.assert_array_equal(pressed[:, ~haa.numpy()], (q > high[~haa] - 0.05).numpy())
    assert pressed[:, ~haa.numpy()].any()
    with pytest.raises(ValueError, match=r"--clamp_targets patterns \['XX'\] match no joint"):
        match_joints(["XX"], env.robot.joint_names, "--clamp_targets")


def test_arm_contact_pairs_count_episodes_per_touching_pair():
    from benchmarks.failure_modes import arm_contact_pairs

    env = make_env(num_envs=2, curriculum__steps=0, init_state__actuators_disabled_s=[0.04, 0.04])
    env.reset()
    for _ in range(200):  # zero actions: the robot falls and lies with its arm on itself and the ground
        env.step(torch.zeros(env.num_envs, env.num_actions))
    first, second = (arm_contact_pairs(env, np.array(m)) for m in ([True, False], [False, True]))
    assert all(n == 1 for n in (*first.values(), *second.values()))  # once per episode, however many contacts
    assert arm_contact_pairs(env, np.array([True, True])) == first + second
    assert all(set(alma.ARM_BODIES).intersection(pair.split(" - ")) for pair in first + second)
    assert any("world" in pair for pair in first + second)
    assert arm_contact_pairs(env, np.array([False, False])) == {}
