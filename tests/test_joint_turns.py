"""Joint references that follow whole turns (control.turning_joints): the hysteresis, the stops, the loop."""

import math

import numpy as np
import pytest
import torch

from legged_fall import ROOT_DIR
from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.configs.base_config import to_dict
from legged_fall.envs.joint_turns import JointTurns, match_joints
from legged_fall.envs.symmetry import joint_mirror
from legged_fall.playback import env_cfg_from_checkpoint
from legged_fall.scripts import train
from resources.robots import alma
from rsl_rl_ext.checkpoint import read_checkpoint
from tests.test_env import make_env, place
from tests.test_training import SHORT

LEG_TURNS = [".*_HFE", ".*_KFE"]
STOPS = torch.tensor([[-3 * math.pi, 3 * math.pi]] * alma.NUM_JOINTS)


def _turns(hysteresis: float = 0.5, num_envs: int = 1) -> JointTurns:
    default = torch.tensor(alma.default_joint_pos())
    return JointTurns(default, STOPS, match_joints(LEG_TURNS, alma.JOINT_NAMES), hysteresis, num_envs)


def test_a_turn_switches_only_past_pi_plus_the_hysteresis_in_both_directions():
    turns = _turns(hysteresis=0.5)
    j = alma.JOINT_NAMES.index("LH_KFE")
    d = float(turns.default[j])
    k = []
    for offset in (math.pi + 0.3, math.pi + 0.6, math.pi - 0.3, math.pi - 0.6, -math.pi - 0.6):
        q = turns.default.clone()[None]
        q[0, j] = d + offset
        turns.update(q)
        k.append(float(turns.turns[0, j]))
    assert k == [0.0, 1.0, 1.0, 0.0, -1.0]
    assert float(turns.reference[0, j]) == pytest.approx(d - 2 * math.pi)
    assert torch.count_nonzero(turns.turns) == 1  # the other joints stay about their default


def test_a_turn_keeps_its_reference_inside_the_stops_and_joints_outside_the_patterns_never_turn():
    turns = _turns()
    q = turns.default.clone()[None] + 3 * math.pi - 0.05  # every joint near its upper stop
    turns.update(q)
    turning = match_joints(LEG_TURNS, alma.JOINT_NAMES)
    assert torch.all(turns.reference[0, turning] <= 3 * math.pi)
    assert torch.all(turns.turns[0, turning] == torch.floor((3 * math.pi - turns.default[turning]) / (2 * math.pi)))
    assert torch.all(turns.turns[0, ~turning] == 0.0)  # the HAA and arm joints
    turns.reset(torch.tensor([0]))
    assert torch.equal(turns.reference[0], turns.default)


def test_mirrored_joint_angles_take_mirrored_turns():
    mirror = joint_mirror()
    q = np.asarray(alma.default_joint_pos()) + np.random.default_rng(3).uniform(-9.0, 9.0, (64, alma.NUM_JOINTS))
    q = np.clip(q, -3 * math.pi, 3 * math.pi)
    turns, mirrored = _turns(num_envs=64), _turns(num_envs=64)
    turns.update(torch.tensor(q, dtype=torch.float))
    mirrored.update(torch.tensor(mirror.apply(q), dtype=torch.float))
    assert torch.count_nonzero(turns.turns) > 100
    np.testing.assert_array_equal(mirrored.turns.numpy(), mirror.apply(turns.turns.numpy()) + 0.0)


def test_bad_turning_config_names_the_key():
    with pytest.raises(ValueError, match="turning_joints patterns \\['.\\*_KNEE'\\] match no joint"):
        match_joints([".*_KNEE"], alma.JOINT_NAMES)
    with pytest.raises(ValueError, match="turn_hysteresis"):
        _turns(hysteresis=4.0)


@pytest.mark.parametrize("turning", [LEG_TURNS, []])
def test_a_standing_robot_with_a_knee_wound_a_turn_holds_it_only_when_the_knee_turns(turning):
    env = make_env(num_envs=2, control__turning_joints=turning, observations__noise__enabled=False)
    j = alma.JOINT_NAMES.index("LH_KFE")
    wound = torch.tensor(alma.default_joint_pos())
    wound[j] += 2 * math.pi  # the same leg geometry as the default stance
    place(env, qpos_base_z=0.62, joint_pos=wound)
    env.episode_length_buf[:] = 0
    env.disabled_steps[:] = 0
    knee = []
    for _ in range(50):
        obs, *_ = env.step(torch.zeros(2, env.num_actions))
        knee.append(float(env.joint_pos[0, j] - wound[j]))
    observed = float(obs["state"][0, 6 + j])
    if turning:  # the drive holds the wound knee, which the policy sees at its default
        assert max(abs(x) for x in knee) < 0.3
        assert abs(observed - float(env.joint_pos[0, j] - wound[j])) < 1e-5
        assert float(env.base_height[0]) > 0.45
    else:  # the drive winds the knee back a turn through the body, and the policy sees it a turn away
        assert min(knee) < -1.0
        assert abs(observed) > 1.0


def test_a_checkpoint_older_than_the_turns_replays_without_them_and_a_newer_one_with_them():
    # the policy shipped until session 31, trained before the field existed
    older = read_checkpoint(ROOT_DIR / "resources/policies/alma_recover/in_training/kl02cap07fade2500/model_3700.pt",
                            expected_task="alma_recover")
    assert "turning_joints" not in older["infos"]["env_cfg"]["control"]
    assert env_cfg_from_checkpoint("alma_recover", older["infos"]).control.turning_joints == []
    newer = {"env_cfg": to_dict(AlmaRecoverCfg())}
    assert AlmaRecoverCfg.control.turning_joints == LEG_TURNS
    assert env_cfg_from_checkpoint("alma_recover", newer).control.turning_joints == LEG_TURNS


def test_a_resumed_checkpoint_older_than_the_turns_trains_on_without_them_unless_an_override_sets_them(tmp_path):
    args = ["--task=alma_recover", "--logs_dir", str(tmp_path), *[a for o in SHORT for a in ("--override", o)]]
    old = tmp_path / "old.pt"
    data = torch.load(f"{train.main([*args, '--max_iterations', '1'])}/model_0.pt", weights_only=False)
    del data["infos"]["env_cfg"]["control"]["turning_joints"]  # as saved before the field existed
    torch.save(data, old)

    def resumed_turns(*extra: str) -> list[str]:
        run = train.main([*args, "--max_iterations", "1", "--resume", "--checkpoint", str(old), *extra])
        return read_checkpoint(f"{run}/model_1.pt")["infos"]["env_cfg"]["control"]["turning_joints"]

    assert resumed_turns() == []
    assert resumed_turns("--override", "env.control.turning_joints=['.*_KFE']") == [".*_KFE"]
