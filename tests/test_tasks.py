"""Tasks own their MDP pieces: reward terms and task window, target pose, success rule, start sampler."""

import pytest
import torch

import legged_fall.tasks  # noqa: F401
from legged_fall.envs.fall_recovery_env import target_pose
from legged_fall.registry import make_cfgs, make_env
from legged_fall.tasks.crouch import CROUCH_POSE, CrouchRewards
from resources.robots import alma
from tests.test_env import place

SMALL = ["env.env.num_envs=2", "env.sim.nthread=1", "env.curriculum.steps=0"]


def test_a_target_pose_is_a_named_pose_or_joint_angles_on_top_of_the_stance():
    assert target_pose(alma.SPEC, "rest") == alma.pose("rest")
    pose = target_pose(alma.SPEC, {"LF_KFE": -1.0})
    stance = alma.default_joint_pos()
    assert pose[alma.JOINT_NAMES.index("LF_KFE")] == -1.0
    assert [q for j, q in zip(alma.JOINT_NAMES, pose) if j != "LF_KFE"] == \
        [q for j, q in zip(alma.JOINT_NAMES, stance) if j != "LF_KFE"]
    with pytest.raises(KeyError, match="LF_KNEE"):
        target_pose(alma.SPEC, {"LF_KNEE": 1.0})


def test_a_task_window_term_without_a_scale_is_an_error_naming_the_scales():
    env_cfg, _ = make_cfgs("alma_recover", [*SMALL, "env.rewards.task_window_terms=[base_height, base_hight]"])
    with pytest.raises(ValueError, match="base_hight"):
        make_env("alma_recover", env_cfg)


def test_the_crouch_task_brings_its_own_term_pose_and_success_bounds():
    env_cfg, _ = make_cfgs("alma_crouch", SMALL)
    env = make_env("alma_crouch", env_cfg)
    assert isinstance(env.rewards, CrouchRewards)
    assert env.rewards.window_terms == {"stand_joint_position", "crouch_height", "base_orientation"}
    assert "base_height" not in env.rewards.scales  # scale 0: the paper's height term is off
    knee = alma.JOINT_NAMES.index("LF_KFE")
    assert float(env.target_joint_pos[knee]) == CROUCH_POSE["LF_KFE"]
    # the crouch height term peaks at the crouch height and falls off above it, where the paper's term saturates
    place(env, qpos_base_z=0.47)
    at_target = env.rewards._reward_crouch_height().clone()
    place(env, qpos_base_z=0.57)
    assert torch.allclose(at_target, torch.ones(2)) and (env.rewards._reward_crouch_height() < 0.2).all()
    # standing still at 0.57 m succeeds in the paper's task but is no crouch
    assert not env.success().any()
    place(env, qpos_base_z=0.47)
    assert env.success().all()


def test_the_start_states_come_from_the_configured_sampler():
    calls = []

    def upright_sampler(cfg, n, default_joint_pos, joint_limits, policy_dt, generator):
        from legged_fall.envs.resets import sample_fall_states
        calls.append(n)
        falls = sample_fall_states(cfg, n, default_joint_pos, joint_limits, policy_dt, generator)
        falls.stand(torch.ones(n, dtype=torch.bool), default_joint_pos)
        return falls

    env_cfg, _ = make_cfgs("alma_recover", SMALL)
    env_cfg.init_state.sampler = upright_sampler
    env = make_env("alma_recover", env_cfg)
    assert calls and (-env.projected_gravity[:, 2] > 0.999).all()


def test_the_arm_less_anymal_is_a_spec_and_a_config():
    from legged_fall.evaluation.controllers import FreezeController
    from legged_fall.evaluation.run import evaluate_controller

    env_cfg, train_cfg = make_cfgs("anymal_recover", [*SMALL, "env.env.episode_length_s=0.2",
                                                      "env.actuators.legs.model=sea"])  # the baselines' drives
    env = make_env("anymal_recover", env_cfg)
    model = env.sim.model
    assert env.num_joints == env.num_actions == model.nu == 12
    assert all(model.body(i).name not in alma.ARM_BODIES for i in range(model.nbody))
    assert float(model.body_mass[1:].sum()) == pytest.approx(52.13, abs=0.01)  # ANYmal C without the arm's 9.16 kg
    assert list(env.actuators.groups) == ["legs"]
    assert env.obs["policy"].shape[-1] == 3 + 3 + 12 + 12 + 12
    assert env.obs["privileged"].shape[-1] == 4 + 9 + 3 + 1  # feet, B without the arm, base velocity, height
    assert train_cfg.algorithm.symmetry_cfg is None
    # the deployed freeze baseline runs on it: only the legs' gains exist
    batch = evaluate_controller(env, FreezeController(80.0, 2.0, 60.0, 5.0), 2, seed=0)
    assert batch.mean_abs_torque.shape == (2, 12)
