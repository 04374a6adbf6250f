"""The alma_recover MDP: observation groups, reward terms, disabled actuators, the horizon, instability."""

import math
from types import SimpleNamespace

import pytest
import torch

from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.envs.curriculum import FadingCurriculum
from legged_fall.envs.fall_recovery_env import FallRecoveryEnv
from legged_fall.envs.fall_replay import HardFallPool
from legged_fall.envs.observations import compute_observations
from resources.robots import alma


def make_env(num_envs=4, **changes):
    cfg = AlmaRecoverCfg()
    cfg.env.num_envs = num_envs
    cfg.sim.nthread = 1
    cfg.curriculum.steps = 0  # the paper's task unless a test asks for the curriculum
    for path, value in changes.items():
        node = cfg
        *parents, leaf = path.split("__")
        for p in parents:
            node = getattr(node, p)
        setattr(node, leaf, value)
    return FallRecoveryEnv(cfg, seed=0)


def place(env, qpos_base_z=0.6, quat=(1.0, 0.0, 0.0, 0.0), joint_pos=None):
    """Put every env into one hand-built still state."""
    n = env.num_envs
    qpos = torch.zeros(n, 7 + 18, dtype=torch.float64)
    qpos[:, 2] = qpos_base_z
    qpos[:, 3:7] = torch.tensor(quat, dtype=torch.float64)
    qpos[:, 7:] = torch.as_tensor(alma.default_joint_pos() if joint_pos is None else joint_pos, dtype=torch.float64)
    env.sim.reset(qpos=qpos, qvel=torch.zeros(n, 24, dtype=torch.float64))
    env._refresh_state()
    env.damage.reset(torch.arange(n))


def test_observation_groups_shapes_and_contents():
    env = make_env(num_envs=3, observations__noise__enabled=False)
    obs = env.get_observations()
    assert {k: tuple(v.shape) for k, v in obs.items()} == {
        "policy": (3, 60), "state": (3, 60), "privileged": (3, 24), "mdp": (3, 3), "episode_progress": (3, 1)}
    # rolled 90 deg about x: gravity points along -y of the base... (0, -1, 0)
    place(env, quat=(math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0))
    env.episode_length_buf[:] = 0
    env.disabled_steps[:] = 10
    obs = compute_observations(env)
    torch.testing.assert_close(obs["state"][:, 0:3], torch.tensor([[0.0, -1.0, 0.0]] * 3), atol=1e-6, rtol=0)
    assert torch.allclose(obs["state"][:, 6:24], torch.zeros(3, 18), atol=1e-6)  # at the default stance
    assert torch.equal(obs["policy"], obs["state"])  # noise off
    assert torch.allclose(obs["privileged"][:, -1], torch.full((3,), 0.6))  # base height
    torch.testing.assert_close(obs["mdp"][0], torch.tensor([1.0, 0.0, 0.1]))  # time left, disabled, 0.1 s left


def test_actor_noise_is_gaussian_with_configured_std():
    env = make_env(num_envs=256)
    obs = compute_observations(env)
    diff = obs["policy"] - obs["state"]
    assert diff[:, 3:6].std().item() == pytest.approx(0.2, rel=0.1)  # base angular velocity noise
    assert diff[:, 6:24].std().item() == pytest.approx(0.01, rel=0.1)
    assert torch.equal(diff[:, 42:60], torch.zeros(256, 18))  # no noise on the last action


def _task_terms(env):
    return {k: float(env.rewards.episode_sums[k][0]) for k in env.rewards.window_terms}


def _task_terms_at_step(env, step: int) -> dict[str, float]:
    """The task terms of one reward computation for a still, placed robot at episode step `step`."""
    env.episode_length_buf[:] = step
    for sums in env.rewards.episode_sums.values():
        sums.zero_()
    env.rewards.compute()
    return _task_terms(env)


def test_upright_stance_in_the_last_two_seconds_gives_the_task_maximum():
    env = make_env(num_envs=2)
    place(env)
    env.disabled_steps[:] = 0
    env.episode_length_buf[:] = env.max_episode_length - 10  # inside the 2 s window
    for sums in env.rewards.episode_sums.values():
        sums.zero_()
    env.rewards.compute()
    terms = _task_terms(env)
    scales, unit = AlmaRecoverCfg.rewards.scales, env.dt * AlmaRecoverCfg.rewards.return_scale
    assert terms["stand_joint_position"] == pytest.approx(scales.stand_joint_position * unit, rel=1e-5)
    assert terms["base_height"] == pytest.approx(scales.base_height * unit, rel=1e-5)
    assert terms["base_orientation"] == pytest.approx(scales.base_orientation * unit, rel=1e-5)
    # lower, tilted and off the stance earns less of each
    joints = torch.tensor(alma.default_joint_pos()) + 0.3
    place(env, qpos_base_z=0.3, quat=(math.cos(0.3), math.sin(0.3), 0.0, 0.0), joint_pos=joints)
    for sums in env.rewards.episode_sums.values():
        sums.zero_()
    env.rewards.compute()
    worse = _task_terms(env)
    assert all(worse[k] < terms[k] * 0.95 for k in terms)


def test_same_state_before_the_window_gives_no_task_reward():
    env = make_env(num_envs=2)
    place(env)
    env.disabled_steps[:] = 0
    before_window = env.max_episode_length - env.rewards.task_window_steps
    assert all(v == 0.0 for v in _task_terms_at_step(env, before_window).values())


def test_upright_gated_terms_pay_in_proportion_to_uprightness():
    env = make_env(num_envs=2, rewards__upright_gated_terms=["stand_joint_position"])
    env.disabled_steps[:] = 0
    in_window = env.max_episode_length - 10
    place(env)  # upright: the gate is 1
    upright = _task_terms_at_step(env, in_window)
    place(env, quat=(math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0))  # rolled 90 deg onto its side
    side = _task_terms_at_step(env, in_window)
    place(env, quat=(math.cos(math.pi / 6), math.sin(math.pi / 6), 0.0, 0.0))  # rolled 60 deg: gate cos 60 = 0.5
    tilted = _task_terms_at_step(env, in_window)
    scales, unit = AlmaRecoverCfg.rewards.scales, env.dt * AlmaRecoverCfg.rewards.return_scale
    assert upright["stand_joint_position"] == pytest.approx(scales.stand_joint_position * unit, rel=1e-5)
    assert side["stand_joint_position"] < 1e-6 * upright["stand_joint_position"]
    assert tilted["stand_joint_position"] == pytest.approx(0.5 * upright["stand_joint_position"], rel=1e-4)
    assert side["base_height"] > 0.0  # an ungated term still pays on the side


def test_curriculum_sums_its_fades_each_from_its_start_at_full_value_to_zero_at_its_end():
    second = SimpleNamespace(start=400, steps=600, assist_force=0.5, righting_torque=100.0)
    cfg = SimpleNamespace(steps=300, fade_start=0, assist_force=0.6, righting_torque=0.0, standup_fade=second)
    curriculum = FadingCurriculum(cfg)

    def at(steps: int, name: str = "assist_force") -> float:
        curriculum.load_state_dict({"steps": steps})
        return curriculum.value(name)

    assert [at(n) for n in (0, 150, 300, 399, 400, 500, 600, 700)] == pytest.approx(
        [0.6, 0.3, 0.0, 0.0, 0.5, 0.25, 0.0, 0.0])
    assert [at(n, "righting_torque") for n in (350, 450)] == pytest.approx([0.0, 75.0])
    cfg.fade_start = 100  # a first fade that starts late: off before, full at its start
    assert [at(n) for n in (50, 100, 200)] == pytest.approx([0.0, 0.6, 0.3])
    cfg.steps = 0  # the paper's task: every aid off, the second fade's too
    assert at(0) == 0.0 and at(450) == 0.0


def test_the_fade_gate_holds_the_fades_once_the_mean_final_height_falls_back_and_not_the_penalties():
    gate = SimpleNamespace(min_final_base_height=0.5, episodes=4)
    light = SimpleNamespace(until=3, weight=0.1, terms=["joint_velocity"])
    cfg = SimpleNamespace(steps=10, fade_start=0, righting_torque=100.0, fade_gate=gate, light_penalties=light)
    curriculum = FadingCurriculum(cfg)
    curriculum.observe_episode_ends(torch.tensor([0.9]))
    curriculum.step()  # above the threshold, but over 1 of the mean's 4 episodes: not armed
    curriculum.observe_episode_ends(torch.tensor([0.3, 0.3]))
    curriculum.step()  # the plain mean of 3 episodes, 0.5: still short of the horizon
    assert curriculum.gate_height == pytest.approx(0.5) and not curriculum.gate_armed
    assert curriculum.fade_steps == 2
    # past the horizon the mean is exponential: two episodes at 0.8 m move it 1 - (3/4)^2 = 0.4375 of the way
    curriculum.observe_episode_ends(torch.tensor([0.8, 0.8]))
    assert curriculum.gate_height == pytest.approx(0.63125) and curriculum.gate_armed
    curriculum.step()
    curriculum.observe_episode_ends(torch.tensor([0.1, 0.1]))  # back below: 0.63125 - 0.4375 * 0.53125
    for _ in range(3):
        curriculum.step()
    assert curriculum.steps == 6 and curriculum.fade_steps == 3
    assert curriculum.value("righting_torque") == pytest.approx(70.0)
    assert curriculum.term_scale("joint_velocity", 1.0) == 1.0  # the light penalties count every step
    resumed = FadingCurriculum(cfg)
    resumed.load_state_dict(curriculum.state_dict())
    assert (resumed.steps, resumed.fade_steps, resumed.gate_episodes, resumed.gate_armed) == (6, 3, 7, True)
    assert resumed.gate_height == pytest.approx(0.63125 - 0.4375 * 0.53125)
    resumed.load_state_dict({"steps": 6, "held_steps": 3, "gate_height": 0.4})  # a gate from before the count
    assert resumed.gate_episodes == 4  # its mean was exponential already
    curriculum.load_state_dict({"steps": 10})  # a checkpoint from before the gate: never held, mean unknown
    assert curriculum.gate_height is None and not curriculum.gate_armed
    curriculum.observe_episode_ends(torch.tensor([0.6]))
    curriculum.observe_episode_ends(torch.tensor([0.0] * 8))
    curriculum.step()  # armed and below, but the fade is over: nothing left to hold
    assert curriculum.fade_steps == 11
    gate.min_final_base_height = 0.0  # off: the steps alone
    curriculum.load_state_dict({"steps": 0})
    curriculum.observe_episode_ends(torch.tensor([0.1]))
    curriculum.step()
    assert curriculum.fade_steps == 1 and curriculum.gate_height is None


@pytest.mark.parametrize("threshold, armed, fade_steps", [(5.0, True, 10), (5.0, False, 30), (0.01, False, 30)])
def test_the_env_feeds_the_gate_the_final_heights_of_its_episodes(threshold, armed, fade_steps):
    env = make_env(num_envs=2, env__episode_length_s=0.1, curriculum__steps=1000,
                   curriculum__fade_gate__min_final_base_height=threshold)
    env.curriculum.gate_armed = armed  # as if the mean had reached the threshold earlier in training
    ends = []
    for _ in range(30):  # three episodes of 10 steps in each env
        _, _, done, extras = env.step(torch.zeros(2, 18))
        if done.any():
            ends.append((extras["episode_end"]["final_base_height"], extras["log"]))
    # 5 m is never reached: an armed gate holds the fade from the first episode's end, an unarmed one never arms
    assert env.curriculum.steps == 30 and env.curriculum.fade_steps == fade_steps
    assert len(ends) == 3 and all(len(heights) == 2 for heights, _ in ends)
    assert float(ends[0][1]["Curriculum/gate_base_height"]) == pytest.approx(float(ends[0][0].mean()))
    assert float(ends[-1][1]["Curriculum/fade_progress"]) == pytest.approx(fade_steps / 1000)


def test_the_second_fade_holds_every_aid_of_the_first_and_adds_to_it():
    cfg = AlmaRecoverCfg().curriculum
    aids = ("standing_fraction", "dense_task_weight", "assist_force", "righting_torque")
    second = cfg.standup_fade
    assert all(hasattr(second, name) for name in aids)  # so that --override can set each on the second fade
    cfg.steps, second.start, second.steps, second.standing_fraction = 100, 0, 200, 0.2
    curriculum = FadingCurriculum(cfg)
    curriculum.load_state_dict({"steps": 50})
    assert curriculum.value("standing_fraction") == pytest.approx(0.5 * cfg.standing_fraction + 0.75 * 0.2)


def test_light_penalties_weigh_their_terms_until_their_step_and_never_in_the_paper_task():
    light = SimpleNamespace(until=200, weight=0.1, terms=["joint_velocity"])
    cfg = SimpleNamespace(steps=300, fade_start=0, light_penalties=light)
    curriculum = FadingCurriculum(cfg)

    def at(steps: int, name: str = "joint_velocity") -> float:
        curriculum.load_state_dict({"steps": steps})
        return curriculum.term_scale(name, 1.0)

    assert [at(n) for n in (0, 199, 200, 500)] == [0.1, 0.1, 1.0, 1.0]
    assert at(0, "action_rate") == 1.0  # not one of its terms
    cfg.steps = 0  # the paper's task: full penalties from the first step
    assert at(0) == 1.0


def test_damage_ramp_takes_its_terms_from_the_task_scale_to_its_own_and_never_in_the_paper_task():
    ramp = SimpleNamespace(start=100, until=300, scales={"momentum_change": -0.15, "base_acceleration": -30.0})
    cfg = SimpleNamespace(steps=50, fade_start=0, damage_ramp=ramp)
    curriculum = FadingCurriculum(cfg)

    def at(steps: int, name: str, scale: float) -> float:
        curriculum.load_state_dict({"steps": steps})
        return curriculum.term_scale(name, scale)

    assert [at(n, "momentum_change", -0.05) for n in (0, 100, 200, 300, 900)] == pytest.approx(
        [-0.05, -0.05, -0.1, -0.15, -0.15])
    assert at(200, "base_acceleration", 0.0) == pytest.approx(-15.0)  # a term off in the task
    assert at(900, "body_yank", -0.05) == -0.05  # not one of its terms
    cfg.steps = 0  # the paper's task: the task scales
    assert at(900, "momentum_change", -0.05) == -0.05


def test_damage_ramp_switches_on_a_term_the_task_leaves_off():
    assert AlmaRecoverCfg.rewards.scales.base_acceleration == 0.0  # so that the ramp alone turns it on
    env = make_env(num_envs=2, curriculum__steps=100, curriculum__damage_ramp__until=40,
                   curriculum__damage_ramp__scales={"base_acceleration": -30.0})
    place(env)
    env.disabled_steps[:] = 0
    env.episode_length_buf[:] = 10

    def paid(steps: int) -> float:
        env.curriculum.steps = steps
        env.damage.net_force.zero_()
        env.damage.net_force[:, 0, 2] = 8.0 * env.damage.masses[:, 0]  # 8 m/s^2: 5 over the threshold
        env.rewards.episode_sums["base_acceleration"].zero_()
        env.rewards.compute()
        return float(env.rewards.episode_sums["base_acceleration"][0])

    unit = env.dt * AlmaRecoverCfg.rewards.return_scale
    assert [paid(n) for n in (0, 20, 40)] == pytest.approx([0.0, -15.0 * 5.0 * unit, -30.0 * 5.0 * unit], rel=1e-5)
    with pytest.raises(ValueError, match="damage_ramp.scales"):
        make_env(num_envs=2, curriculum__steps=100, curriculum__damage_ramp__scales={"no_such_term": -1.0})


def test_light_penalties_scale_the_reward_the_env_pays():
    env = make_env(num_envs=2, curriculum__steps=100)
    env.cfg.curriculum.light_penalties.until = 50
    place(env)
    env.disabled_steps[:] = 0
    env.episode_length_buf[:] = 10
    env.joint_vel[:] = 0.5  # a moving robot: the joint-velocity penalty is non-zero

    def joint_velocity_reward() -> float:
        env.rewards.episode_sums["joint_velocity"].zero_()
        env.rewards.compute()
        return float(env.rewards.episode_sums["joint_velocity"][0])

    light = joint_velocity_reward()
    env.curriculum.steps = 50  # its step: the task's scale
    full = joint_velocity_reward()
    assert full == pytest.approx(AlmaRecoverCfg.rewards.scales.joint_velocity * env.dt
                                 * AlmaRecoverCfg.rewards.return_scale * 18 * 0.25, rel=1e-5)
    assert light == pytest.approx(0.1 * full, rel=1e-5)


def test_dense_curriculum_pays_the_task_terms_before_the_window_and_fades():
    env = make_env(num_envs=2, curriculum__steps=100, curriculum__dense_task_weight=0.5)
    place(env)
    env.disabled_steps[:] = 0
    scales, unit = AlmaRecoverCfg.rewards.scales, env.dt * AlmaRecoverCfg.rewards.return_scale
    early = _task_terms_at_step(env, 10)  # long before the window
    assert early["base_orientation"] == pytest.approx(0.5 * scales.base_orientation * unit, rel=1e-4)
    env.curriculum.steps = 100  # the fade is over: the paper's window only
    assert all(v == 0.0 for v in _task_terms_at_step(env, 10).values())


def test_standing_curriculum_starts_upright_on_the_feet_with_the_drives_on():
    env = make_env(num_envs=16, curriculum__steps=100, curriculum__standing_fraction=1.0)
    env.reset()
    assert (env.disabled_steps == 0).all()
    assert (-env.projected_gravity[:, 2] > 0.999).all()
    assert torch.allclose(env.joint_pos, env.default_joint_pos.expand(16, -1), atol=1e-5)
    for _ in range(30):  # lifted clear of the ground, it drops onto its feet
        env.step(torch.zeros(16, env.num_actions))
    assert (env.base_height > 0.5).all() and (env.sim.state.foot_force.norm(dim=-1) > 1.0).all()


def test_assistance_pulls_the_base_up_with_a_share_of_the_weight_while_the_drives_act_and_fades():
    env = make_env(num_envs=2, curriculum__steps=100, curriculum__assist_force=0.5, curriculum__standing_fraction=0.0,
                   init_state__actuators_disabled_s=[0.05, 0.05])  # 5 policy steps
    base = env.sim._base_id
    env.step(torch.zeros(2, 18))
    assert (env.sim._xfrc_applied[:, base, 2] == 0.0).all()  # the fall itself is not assisted
    for _ in range(5):
        env.step(torch.zeros(2, 18))
    pull = torch.from_numpy(env.sim._xfrc_applied[:, base, 2]).float()
    weight = env.sim.masses().float().sum(-1) * 9.81
    fade = 1.0 - 5 / 100  # the pull of step 6 was set before the curriculum's 6th step
    assert torch.allclose(pull, 0.5 * fade * weight, rtol=1e-4)
    env.curriculum.steps = 100
    env.step(torch.zeros(2, 18))
    assert (env.sim._xfrc_applied[:, base, 2] == 0.0).all()


def test_late_falls_draw_their_share_with_the_actuators_off_longer_and_not_in_the_paper_task():
    late = dict(curriculum__steps=100, curriculum__standing_fraction=0.0, curriculum__late_falls__share=0.5,
                curriculum__late_falls__from_s=1.2)
    env = make_env(num_envs=64, **late)
    disabled_s = env.disabled_steps.float() * env.dt
    assert disabled_s.min() >= 0.04 - 1e-6 and disabled_s.max() <= 1.5 + 1e-6
    # uniform draws leave (1.5 - 1.2) / 1.46 = 0.21 of the falls at 1.2 s or more; the share adds half the rest
    assert 0.45 < float((disabled_s >= 1.2 - 1e-6).float().mean()) < 0.8
    paper = make_env(num_envs=64, **{**late, "curriculum__steps": 0}).disabled_steps.float() * env.dt
    assert float((paper >= 1.2 - 1e-6).float().mean()) < 0.4
    # a late fall stays within the task's own range: self-righting's actuators are off for 2 s in every fall
    fixed = make_env(num_envs=16, **{**late, "curriculum__late_falls__share": 1.0,
                                     "init_state__actuators_disabled_s": [2.0, 2.0]})
    assert torch.all(fixed.disabled_steps == round(2.0 / env.dt))


def test_hard_falls_pool_the_falls_risen_late_and_replay_their_share_but_not_in_the_paper_task():
    hard = dict(curriculum__steps=10_000, curriculum__standing_fraction=0.0, curriculum__hard_falls__share=1.0,
                curriculum__hard_falls__capacity=24, curriculum__hard_falls__rose_after_s=0.05,
                env__episode_length_s=0.1, success__min_base_height=2.0)
    env = make_env(num_envs=16, **hard)
    env.disabled_steps[:] = 10  # the actuators off to the 10-step horizon; below 2 m the base counts as low throughout
    first = env.fall_qpos.clone()
    for _ in range(10):
        env.step(torch.zeros(env.num_envs, env.num_actions))
    assert env.hard_falls.size == 16
    assert torch.equal(env.hard_falls.qpos[:16], first)
    # full share, pool 16/24 full: about two thirds of the new falls are replayed, each one of the pooled falls
    env.reset()
    pooled = (env.fall_qpos[:, None] == first[None]).all(-1).any(-1)
    assert 5 <= int(pooled.sum()) <= 15
    # a fall risen before rose_after_s is not pooled, nor one whose episode the runner started part-way
    env.hard_falls.size, env.hard_falls.next = 0, 0
    env.steps_since_reset[:] = 10
    env.last_low_step[:] = 4
    env.last_low_step[:2] = 10
    env.steps_since_reset[0] = 9
    env._remember_hard_falls(torch.arange(env.num_envs))
    assert env.hard_falls.size == 1 and torch.equal(env.hard_falls.qpos[0], env.fall_qpos[1])
    # resume restores the pool
    env.hard_falls.size, env.hard_falls.next = 0, 0
    env.hard_falls.add(first, env.fall_qvel, env.disabled_steps)
    resumed = make_env(num_envs=16, **hard)
    resumed.load_training_state(env.training_state())
    assert resumed.hard_falls.size == 16 and torch.equal(resumed.hard_falls.qpos[:16], first)
    # the paper's task neither pools nor replays
    paper = make_env(num_envs=16, **{**hard, "curriculum__steps": 0})
    paper.hard_falls.add(first, env.fall_qvel, env.disabled_steps)
    paper.reset()
    assert not (paper.fall_qpos[:, None] == first[None]).all(-1).any()
    paper.last_low_step[:] = 10
    paper.steps_since_reset[:] = 10
    paper._remember_hard_falls(torch.arange(16))
    assert paper.hard_falls.size == 16


def test_hard_fall_pool_keeps_the_newest_falls_and_resumes_where_its_ring_stood():
    pool = HardFallPool(3, nq=2, nv=1, device=torch.device("cpu"))
    for i in range(5):
        pool.add(torch.full((1, 2), float(i)), torch.zeros(1, 1), torch.tensor([i]))
    assert pool.size == 3 and sorted(pool.disabled_steps.tolist()) == [2, 3, 4]
    resumed = HardFallPool(3, nq=2, nv=1, device=torch.device("cpu"))
    resumed.load_state_dict(pool.state_dict())
    for p in (pool, resumed):
        p.add(torch.full((1, 2), 5.0), torch.zeros(1, 1), torch.tensor([5]))
    assert torch.equal(resumed.disabled_steps, pool.disabled_steps)
    assert sorted(pool.disabled_steps.tolist()) == [3, 4, 5]
    with pytest.raises(ValueError, match="capacity"):
        HardFallPool(2, nq=2, nv=1, device=torch.device("cpu")).load_state_dict(pool.state_dict())


def test_righting_torque_turns_the_base_upright_and_vanishes_when_upright():
    env = make_env(num_envs=2, curriculum__steps=100, curriculum__righting_torque=200.0)
    env.disabled_steps[:] = 0
    base = env.sim._base_id
    place(env, quat=(math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0))  # rolled +90 deg about x
    env._apply_assistance()
    torque = torch.from_numpy(env.sim._xfrc_applied[:, base, 3:]).float()
    # on its side the full torque, about -x: back toward upright
    assert torch.allclose(torque, torch.tensor([-200.0, 0.0, 0.0]).expand(2, 3), atol=1e-3), torque
    place(env)
    env._apply_assistance()
    assert torch.from_numpy(env.sim._xfrc_applied[:, base, 3:]).abs().max() < 1e-6
    place(env, quat=(0.0, 1.0, 0.0, 0.0))  # upside down: the full torque about the base's x-axis
    env._apply_assistance()
    assert torch.from_numpy(env.sim._xfrc_applied[:, base, 3:]).norm(dim=-1).sub(200.0).abs().max() < 1e-3
    env.curriculum.steps = 100  # faded out: no torque
    env._apply_assistance()
    assert torch.from_numpy(env.sim._xfrc_applied[:, base, 3:]).abs().max() == 0.0


def test_joint_internal_force_term_counts_the_capped_excess_over_the_threshold():
    env = make_env(num_envs=2, rewards__scales__joint_internal_force=-100.0)
    env.damage.peak_joint_force.zero_()
    env.damage.peak_joint_force[0, 0] = 1500.0  # 0.5 kN over the 1 kN threshold
    env.damage.peak_joint_force[0, 3] = 9000.0  # 8 kN over, counted as the 5 kN cap
    env.damage.peak_joint_force[1] = 900.0
    assert env.rewards._reward_joint_internal_force().tolist() == pytest.approx([5.5, 0.0])


def test_base_acceleration_term_counts_the_capped_excess_over_the_threshold():
    env = make_env(num_envs=3, rewards__scales__base_acceleration=-30.0)
    mass = env.damage.masses[:, 0]
    env.damage.net_force.zero_()
    env.damage.net_force[0, 0, 0] = 5.0 * mass[0]  # 2 m/s^2 over the 3 m/s^2 threshold
    env.damage.net_force[1, 0, 2] = 100.0 * mass[1]  # 97 over, counted as the 50 m/s^2 cap
    env.damage.net_force[2, 0, 1] = 2.0 * mass[2]
    env.damage.net_force[2, 1, 1] = 1e4  # another body of B: not the base
    assert env.rewards._reward_base_acceleration().tolist() == pytest.approx([2.0, 50.0, 0.0], rel=1e-5)


def test_damage_hinges_leave_a_robot_standing_on_its_drives_free():
    env = make_env(num_envs=4, curriculum__steps=100, curriculum__standing_fraction=1.0,
                   rewards__scales__joint_internal_force=-100.0, rewards__scales__base_acceleration=-30.0)
    env.reset()
    for _ in range(60):  # dropped onto its feet, it comes to rest
        env.step(torch.zeros(4, env.num_actions))
    for sums in env.rewards.episode_sums.values():
        sums.zero_()
    for _ in range(20):
        env.step(torch.zeros(4, env.num_actions))
        assert 100.0 < float(env.damage.peak_joint_force.max()) < AlmaRecoverCfg.rewards.joint_force_threshold
        assert 0.0 < float(env.damage.base_acceleration.max()) < AlmaRecoverCfg.rewards.base_acc_threshold
    assert torch.equal(env.rewards.episode_sums["joint_internal_force"], torch.zeros(4))
    assert torch.equal(env.rewards.episode_sums["base_acceleration"], torch.zeros(4))


def test_all_rewards_are_zero_while_actuators_are_disabled():
    env = make_env(num_envs=2, init_state__actuators_disabled_s=[1.0, 1.0])
    _, reward, _, _ = env.step(torch.ones(2, 18) * 3.0)
    assert torch.equal(reward, torch.zeros(2))


def test_disabled_actuators_apply_zero_torque_then_the_policy_drives():
    env = make_env(num_envs=2, init_state__actuators_disabled_s=[0.1, 0.1])  # 10 policy steps
    actions = torch.ones(2, 18)
    for _ in range(10):
        env.step(actions)
        assert torch.equal(env.torques, torch.zeros(2, 18))
        assert float(env.sim._ctrl.__abs__().max()) == 0.0
    env.step(actions)
    assert float(env.torques.abs().max()) > 1.0


def test_horizon_is_a_terminal_not_a_time_out():
    env = make_env(num_envs=3, env__episode_length_s=0.1)
    for step in range(1, 11):
        _, _, done, extras = env.step(torch.zeros(3, 18))
        assert torch.equal(extras["time_outs"], torch.zeros(3))
        if step < 10:
            assert not done.any()
    assert done.all()
    assert "Episode/success_rate" in extras["log"]
    assert int(env.episode_length_buf.max()) == 0  # reset for the next episode


def test_unstable_env_is_reset_counted_and_bootstrapped():
    env = make_env(num_envs=3)
    env.sim._qvel[1, 10] = float("nan")
    _, _, done, extras = env.step(torch.zeros(3, 18))
    assert done.tolist() == [0.0, 1.0, 0.0]
    assert extras["time_outs"].tolist() == [0.0, 1.0, 0.0]
    assert env.unstable_resets == 1
    assert float(extras["log"]["Episode/unstable_resets_total"]) == 1.0
    assert torch.isfinite(env.joint_vel).all()


def test_success_criterion():
    env = make_env(num_envs=2)
    place(env, qpos_base_z=0.55)
    assert env.success().all()
    place(env, qpos_base_z=0.45)
    assert not env.success().any()
    place(env, qpos_base_z=0.55)
    env.joint_vel[0, 3] = 0.02
    assert env.success().tolist() == [False, True]


def test_standing_on_the_feet_is_no_body_collision():
    env = make_env(num_envs=1, init_state__actuators_disabled_s=[0.0, 0.0], domain_rand__added_base_mass_range=None,
                   domain_rand__friction_range=None)  # at friction 0.5 the sagging PD stance splays
    place(env, qpos_base_z=0.56)
    env.episode_length_buf[:] = 0
    for _ in range(200):  # the joint PD holds the default stance
        env.step(torch.zeros(1, 18))
    weight = float(env.sim.masses().sum()) * 9.81
    assert float(env.sim.state.foot_force[0, :, 2].sum()) == pytest.approx(weight, rel=0.05)
    legs = [alma.DAMAGE_BODIES.index(b) for b in alma.THIGH_BODIES + alma.SHANK_BODIES]
    assert float(env.damage.contact_impulse[:, legs].abs().max()) < 1e-6  # the shanks' foot spheres are not in B
    assert float(env.rewards.episode_sums["body_collision"][0]) == 0.0  # the tucked arm on the base is self-contact


def test_a_limp_fall_onto_the_base_is_a_body_collision():
    env = make_env(num_envs=1, init_state__actuators_disabled_s=[1.0, 1.0])
    place(env, qpos_base_z=0.7, quat=(0.7071, 0.0, 0.7071, 0.0))  # pitched nose-down: the front face lands first
    peak = 0.0
    for _ in range(80):
        env.step(torch.zeros(1, 18))
        peak = max(peak, float(env.damage.base_impulse[0]))
    assert peak > 1.0  # N s in one policy step: the base hits the ground


def test_smoothness_and_damage_terms_on_hand_built_values():
    env = make_env(num_envs=2)
    r = env.rewards
    env.actions = torch.tensor([[1.0] * 18, [0.0] * 18])
    env.last_actions = torch.zeros(2, 18)
    assert r._reward_action_rate().tolist() == [18.0, 0.0]
    env.joint_vel = torch.full((2, 18), 2.0)
    assert r._reward_joint_velocity().tolist() == [72.0, 72.0]
    env.torques = torch.full((2, 18), 10.0)
    assert r._reward_torques().tolist() == [1800.0, 1800.0]
    env.joint_acc = torch.full((2, 18), 100.0)
    assert r._reward_joint_acceleration().tolist() == [180000.0, 180000.0]
    nb = len(alma.DAMAGE_BODIES)
    damage = env.damage
    damage.contact_impulse = torch.zeros(2, nb, 3)
    damage.contact_impulse[0, 0] = torch.tensor([0.0, 3.0, 4.0])  # 5 N s on the base
    assert r._reward_body_collision().tolist() == [25.0, 0.0]
    damage.net_force = torch.zeros(2, nb, 3)
    damage.net_force[1, 2] = torch.tensor([6.0, 8.0, 0.0])
    assert r._reward_momentum_change().tolist() == [0.0, 10.0]
    damage.net_impulse = torch.ones(2, nb, 3)
    damage.last_net_impulse = torch.zeros(2, nb, 3)
    assert r._reward_body_yank().tolist() == [3.0 * nb, 3.0 * nb]


def test_stop_pressing_counts_the_hip_targets_past_their_stops_in_the_task_window_only():
    env = make_env(num_envs=3, rewards__scales__stop_pressing=-100.0)
    names = env.robot.joint_names
    lf_haa, rh_haa, lf_kfe = (names.index(n) for n in ("LF_HAA", "RH_HAA", "LF_KFE"))
    low, high = env.joint_limits[:, 0], env.joint_limits[:, 1]
    env.joint_targets = env.default_joint_pos.repeat(3, 1)
    env.joint_targets[0, lf_haa] = high[lf_haa] + 0.3
    env.joint_targets[0, rh_haa] = low[rh_haa] - 0.2
    env.joint_targets[1, lf_kfe] = high[lf_kfe] + 1.0  # not a hip abduction: not counted
    env.episode_length_buf[:] = env.max_episode_length - 1  # in the task window
    assert env.rewards._reward_stop_pressing().tolist() == pytest.approx([0.5, 0.0, 0.0], abs=1e-6)
    place(env)
    pressing = env.rewards.compute()
    env.joint_targets[0] = env.default_joint_pos
    released = env.rewards.compute()
    assert float(pressing[0] - released[0]) == pytest.approx(-100.0 * 0.5 * env.dt * env.cfg.rewards.return_scale)
    env.episode_length_buf[:] = 100  # before the window: the hold costs nothing, even under the dense curriculum
    env.curriculum.cfg.steps, env.curriculum.cfg.dense_task_weight = 10**6, 1.0
    released = env.rewards.compute()
    env.joint_targets[0, lf_haa] = high[lf_haa] + 0.3
    assert float(env.rewards.compute()[0]) == pytest.approx(float(released[0]), abs=1e-7)
    with pytest.raises(ValueError, match="rewards.stop_pressing_joints"):
        make_env(num_envs=1, rewards__scales__stop_pressing=-1.0, rewards__stop_pressing_joints=["NO_SUCH"])


def test_joint_stillness_pays_each_still_joint_only_above_the_success_height():
    env = make_env(num_envs=3)
    env.base_height = torch.tensor([0.55, 0.55, 0.3])  # the third lies below the 0.5 m success height
    env.joint_vel = torch.zeros(3, 18)
    env.joint_vel[1, -1] = 1.4  # the wrist's chatter: its joint earns exp(-1.96)
    still = env.rewards._reward_joint_stillness().tolist()
    assert still == pytest.approx([1.0, (17 + math.exp(-1.96)) / 18, 0.0], abs=1e-4)


def test_arm_tucked_variant_holds_the_arm_and_drives_the_legs():
    from legged_fall.configs.variants import AlmaRecoverArmTuckedCfg

    cfg = AlmaRecoverArmTuckedCfg()
    cfg.env.num_envs = 2
    cfg.sim.nthread = 1
    cfg.init_state.actuators_disabled_s = [0.04, 0.04]
    env = FallRecoveryEnv(cfg)
    assert env.num_actions == 12
    obs, *_ = env.step(torch.ones(2, 12))
    assert obs["policy"].shape == (2, 54)  # the last action has 12 entries
    default = torch.tensor(alma.default_joint_pos())
    torch.testing.assert_close(env.joint_targets[:, :12], (default[:12] + 0.5).expand(2, -1))
    torch.testing.assert_close(env.joint_targets[:, 12:], default[12:].expand(2, -1))  # the tucked arm


_SAME_SEED_SCRIPT = """
import sys, torch
import legged_fall.tasks
from legged_fall.registry import make_cfgs, make_env
cfg, _ = make_cfgs("alma_recover", ["env.env.num_envs=4", "env.sim.nthread=1"])
torch.rand(int(sys.argv[2]))  # other users of torch's global stream must not move the env's numbers
env = make_env("alma_recover", cfg, seed=int(sys.argv[1]))
actions = torch.Generator().manual_seed(0)
with torch.inference_mode():
    for _ in range(20):
        obs, reward, _, _ = env.step(torch.rand(4, env.num_actions, generator=actions) - 0.5)
print(repr([round(v, 6) for v in obs["policy"].flatten().tolist() + reward.tolist()
            + env.actuators["arm"].friction.flatten().tolist()]))
"""


def test_the_same_seed_gives_the_same_numbers_in_two_processes():
    import subprocess
    import sys

    def run(seed: int, global_draws: int) -> str:
        return subprocess.run([sys.executable, "-c", _SAME_SEED_SCRIPT, str(seed), str(global_draws)], check=True,
                              capture_output=True, text=True).stdout

    first = run(5, 0)
    assert first == run(5, 3)  # falls, randomisation, actuator draws and observation noise
    assert first != run(6, 0)


def test_an_env_loaded_with_the_episodes_in_flight_steps_as_the_env_they_came_from():
    # the curriculum's pull and righting torque on, randomised masses and friction, episodes past their resets
    changes = {"curriculum__steps": 1000, "env__episode_length_s": 0.3}
    env, other = make_env(num_envs=4, **changes), make_env(num_envs=4, **changes)
    other.reseed(7)
    other.reset()
    actions = torch.Generator().manual_seed(0)
    with torch.inference_mode():
        for _ in range(40):
            env.step(torch.rand(4, env.num_actions, generator=actions) - 0.5)
    assert env._assisting and (env.episode_length_buf != other.episode_length_buf).any()
    other.load_in_flight_state(env.in_flight_state())
    other.load_training_state(env.training_state())
    assert torch.equal(other.obs["policy"], env.obs["policy"])
    with torch.inference_mode():
        for _ in range(40):  # through resets: the next falls are drawn from the same streams
            action = torch.rand(4, env.num_actions, generator=actions) - 0.5
            obs, reward, _, _ = env.step(action)
            other_obs, other_reward, _, _ = other.step(action)
            assert torch.equal(other_obs["privileged"], obs["privileged"]) and torch.equal(other_reward, reward)


def test_episodes_that_do_not_fit_the_env_raise_and_leave_it_as_it_was():
    from legged_fall.utils.in_flight import InFlightMismatch

    env, smaller = make_env(num_envs=4), make_env(num_envs=2)
    before = env.in_flight_state()
    with pytest.raises(InFlightMismatch, match="of 2 envs and this env has 4"):
        env.load_in_flight_state(smaller.in_flight_state())
    sea = make_env(num_envs=4, actuators__legs__model="sea")  # the same envs, other drive models
    with pytest.raises(InFlightMismatch, match="actuators.legs holds"):
        env.load_in_flight_state(sea.in_flight_state())
    assert torch.equal(env.sim.in_flight_state()["qpos"], before["sim"]["qpos"])
    assert torch.equal(env.actuators["legs"]._errors, before["actuators"]["legs"]["_errors"])
