"""Drives in closed loop: held at a target the joints come to rest, the robot stands still; data cover light links."""

from __future__ import annotations

import math

import pytest
import torch

from legged_fall.actuator_training.drive_rig import Links, run_rig
from legged_fall.actuator_training.drive_stability import spectral_radius
from legged_fall.actuators.actuator_net import ActuatorNet, resolve_network_path
from legged_fall.actuators.arm_drive import DelayedFrictionPD
from legged_fall.actuators.net_model import HISTORY_S, NUM_INPUTS, TORQUE_HOLD_S, load_network
from legged_fall.evaluation.closed_loop import STANDING_START, hold_rollout
from legged_fall.registry import make_cfgs, make_env
from legged_fall.scripts.generate_drive_data import Excitation, generate_with_links
from resources.robots import alma

DT = 0.005
SHIPPED_NET = "resources/actuator_nets/anydrive_sea_net.pt"
AT_REST = 0.01  # rad/s, the paper's success threshold on every joint
FREE_SHANK = 0.026  # kg m^2, a free shank and foot about the knee with the drive's armature
LEG_IN_AIR = 0.3  # kg m^2, about a leg in the air about its hip


def network() -> torch.jit.ScriptModule:
    """The shipped leg network, checked for the env's 5 ms step."""
    return load_network(resolve_network_path(SHIPPED_NET), dt=DT)


def free_links(*inertias: float) -> Links:
    """Free links of the given inertias (kg m^2) without load, damping or friction."""
    zero = torch.zeros(len(inertias), dtype=torch.float64)
    return Links(torch.tensor(inertias, dtype=torch.float64), zero, zero, zero, torch.zeros(len(inertias), dtype=bool))


def speeds_after_step(actuator, links: Links, step: float = 0.3, duration_s: float = 1.5) -> torch.Tensor:
    """(T, J) |qd| of every joint's free link after a target step at t = 0, one row per physics step."""
    steps = round(duration_s / actuator.dt)
    # float32 targets, as the env gives them
    targets = torch.full((steps, len(links.inertia)), step, dtype=torch.float32)
    q, qd, _ = run_rig(actuator, links, targets)
    assert (q[-1] - step).abs().max() < 0.02, q[-1]  # it went to the target, not just stopped
    return qd.abs()


def test_network_holds_a_free_leg_still_within_1s():
    net = ActuatorNet(1, ("knee", "hip"), DT, "cpu", network(), alma.LEG_TORQUE_LIMIT, alma.LEG_VELOCITY_LIMIT,
                      alma.LEG_ENVELOPE_STALL_TORQUE)
    speed = speeds_after_step(net, free_links(FREE_SHANK, LEG_IN_AIR))
    # the previous network rang at 21 Hz (14 rad/s) on the free shank and never came to rest
    assert speed[round(1.0 / DT):, 0].max() < AT_REST, speed[round(1.0 / DT):, 0].max()
    # about the hip the network damps less than the SEA's 4.7 Nm s/rad: 1.06 s to 0.01 rad/s after 0.3 rad
    assert speed[round(1.25 / DT):, 1].max() < AT_REST, speed[round(1.25 / DT):, 1].max()


def test_arm_at_the_largest_delay_comes_to_rest_within_1s():
    # the wrist and forearm joints about their axes with their 0.03 kg m^2 armature (0.030-0.041), and a
    # lighter one; no friction to help them stop. Delaying the whole PD torque 2-3 steps instead made the
    # 0.02-0.04 kg m^2 links ring at 8-11 rad/s.
    kp, kd = alma.ARM_PD_GAINS
    arm = DelayedFrictionPD(1, ("a", "b", "c"), DT, "cpu", kp, kd, alma.ARM_TORQUE_LIMIT, alma.ARM_VELOCITY_LIMIT,
                            delay_steps_range=(3, 3))
    speed = speeds_after_step(arm, free_links(0.02, 0.03, 0.04))[round(1.0 / DT):].max(dim=0).values
    assert (speed < AT_REST).all(), speed


def standing_env(n: int, arm_friction: float):
    """n quiet standing robots, no observation noise or curriculum, the arm's friction fixed and its delay 0."""
    env_cfg, _ = make_cfgs("alma_recover", [f"env.env.num_envs={n}", "env.observations.noise.enabled=false",
                                            "env.curriculum.steps=0", *STANDING_START,
                                            f"env.actuators.arm.friction_range=[{arm_friction}, {arm_friction}]",
                                            "env.actuators.arm.delay_steps_range=[0, 0]"])
    return make_env("alma_recover", env_cfg, seed=0)


def test_kicked_arm_with_friction_comes_to_rest_on_a_standing_robot():
    # The arm's friction as a torque f sign(qd) computed once a physics step made the last wrist joint chatter
    # for good after a kick: qd +-0.073 rad/s every other step, its angle still, in all 8 envs.
    n = 8
    env = standing_env(n, arm_friction=0.5)
    actions = torch.zeros(n, env.num_actions)
    cols = env.robot.columns("arm")
    arm = list(range(cols.start, cols.stop))
    peak = torch.zeros(n, len(arm))
    with torch.inference_mode():
        env.reset()
        for k in range(200):
            if k == 50:
                qpos, qvel = env.sim.state_arrays()
                qvel[:, 6 + cols.start:6 + cols.stop] = torch.linspace(-0.3, 0.3, n).unsqueeze(-1).numpy()
                env.sim.reset(None, qpos, qvel)
            env.step(actions)
            if k == 60:  # the friction acts at the solver, at its drawn value, while the drives are on
                dof_friction = env.sim.batch.expanded("dof_frictionloss")[:, [6 + j for j in arm]]
                assert dof_friction == pytest.approx(env.actuators["arm"].joint_friction.numpy())
            if k >= 150:
                peak = torch.maximum(peak, env.joint_vel[:, arm].abs())
    assert (peak < AT_REST).all(), peak


def test_arm_pressed_on_the_robot_comes_to_rest():
    # The tucked arm driven into the base and into itself (targets up to 0.3 rad past the tuck, 54 poses) on a
    # standing robot. With MuJoCo's default soft impedance on link-on-link contacts the pressed links slipped
    # (0.011 rad/s at 3.5 s; a standing policy's forearm at 0.011 at 6 s); rigid at damping ratio 1 six of these
    # poses chattered at up to 1.4 rad/s.
    grid = torch.cartesian_prod(torch.tensor([0.0, -0.3, -0.6]), torch.tensor([0.0, 0.3, 0.6]),
                                torch.tensor([0.0, 0.5, -0.5]), torch.tensor([0.0, 0.6]))
    n = len(grid)
    env = standing_env(n, arm_friction=0.0)
    cols = env.robot.columns("arm")
    actions = torch.zeros(n, env.num_actions)
    actions[:, cols.start + 1:cols.start + 5] = grid  # SH_FLE, EL_FLE, FA_ROT, WR_FLE; action scale 0.5 rad
    peak = torch.zeros(n)
    with torch.inference_mode():
        env.reset()
        for k in range(350):
            env.step(actions)
            if k >= 300:
                peak = torch.maximum(peak, env.joint_vel[:, cols.start:cols.stop].abs().max(dim=-1).values)
    assert (peak < AT_REST).all(), peak


def test_falls_held_by_the_network_come_to_rest():
    result = hold_rollout("alma_recover", [], num_envs=16, duration_s=6.0, seed=0)
    assert not result.oscillating.any(), result.window_rms_speed.max(dim=-1).values
    assert float(result.final_max_speed.median()) < AT_REST, result.final_max_speed


def test_stands_still_above_0p5m_at_lowest_friction_and_highest_mass():
    corner = ["env.domain_rand.added_base_mass_range=[5.0, 5.0]", "env.domain_rand.friction_range=[0.5, 0.5]",
              "env.actuators.arm.delay_steps_range=[3, 3]", "env.actuators.arm.friction_range=[0.0, 0.0]"]
    # the issue's target: every joint below 0.01 rad/s from 2 s on. Without the legs' joint friction the
    # network's stance swayed at ~0.6 Hz, 0.026 rad/s over 2-3 s, and came below 0.01 only after 4-5 s.
    duration = 3.0
    result = hold_rollout("alma_recover", [*STANDING_START, *corner], num_envs=1, duration_s=duration, seed=0,
                          record_s=(2.0,), peak_from_s=2.0)
    assert float(result.base_height_at[2.0].min()) > 0.5 and float(result.final_base_height.min()) > 0.5, \
        result.final_base_height
    assert float(result.peak_speed.max()) < AT_REST, result.peak_speed
    assert float(result.final_max_speed.max()) < AT_REST


def test_drive_data_cover_light_links_with_their_light_loads():
    log, links = generate_with_links(200_000, 0)
    ex = Excitation()
    assert len(links.inertia) == log.num_joints
    assert float(links.inertia.min()) >= ex.link_inertia[0] and float(links.inertia.max()) <= ex.link_inertia[1]
    light = links.inertia <= FREE_SHANK
    # log-uniform over 0.01-2 kg m^2 puts ln(2.6) / ln(200) = 18 % of the drives at or below a free shank
    assert light.float().mean() >= 0.1, links.inertia
    assert float(links.inertia.min()) <= 0.015
    # their gravity load is scaled with the inertia: a free shank's is ~0.6 Nm, not up to 30
    assert (links.gravity <= ex.gravity_torque * torch.clamp(links.inertia / ex.full_load_inertia, max=1.0)
            + 1e-9).all()
    assert (links.gravity[light] <= ex.gravity_torque * FREE_SHANK / ex.full_load_inertia).all()
    # and the log has them moving freely: free light drives are in it and are driven
    free_light = (light & ~links.locked).numpy()
    assert free_light.sum() >= 3
    assert (torch.from_numpy(log.qd[:, free_light]).square().mean(0).sqrt() > 0.1).all()


def test_shipped_network_is_stable_in_closed_loop_from_0p02_to_1_kgm2():
    inertias = torch.logspace(math.log10(0.02), 0.0, 12, dtype=torch.float64)
    lags = tuple(round(age / TORQUE_HOLD_S) for age in HISTORY_S)
    radius = spectral_radius(network(), torch.zeros(1, NUM_INPUTS), inertias, lags, TORQUE_HOLD_S)[0]
    assert (radius < 1.0).all(), dict(zip(inertias.tolist(), radius.tolist()))
