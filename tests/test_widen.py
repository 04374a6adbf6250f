"""A checkpoint's actor and critic widened: the same actions and values at first, and a run that trains on from it."""

import pytest
import torch

from legged_fall.playback import load_policy
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint
from rsl_rl_ext.widen import widen
from tests.checkpoint_runs import STEPS_AFTER_RESUME, adam_steps, resume_small, train_small

WIDE = [96, 48, 40]  # the task's default is [256, 128, 64]: the test trains it narrower to stay small
NARROW = ["--override", "train.actor.hidden_dims=[64, 32, 16]", "--override", "train.critic.hidden_dims=[64, 32, 16]"]


@pytest.fixture(scope="module")
def widened(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    original = train_small(logs, *NARROW)
    path = logs / "model_1_widened.pt"
    torch.save(widen(read_checkpoint(original), WIDE, WIDE), path)
    return logs, original, path


def _actions_and_values(path):
    """Mean actions and values of the policy in its first observations."""
    loaded = load_policy("alma_recover", path, num_envs=4)
    obs = loaded.env.get_observations()
    with torch.no_grad():
        return loaded.runner.alg.get_policy()(obs), loaded.runner.alg.critic(obs)


def test_the_widened_networks_compute_the_same_actions_and_values(widened):
    _, original, path = widened
    mean, value = _actions_and_values(original)
    new_mean, new_value = _actions_and_values(path)
    assert torch.allclose(new_mean, mean, atol=1e-5)
    assert torch.allclose(new_value, value, atol=1e-5)
    cfg = read_checkpoint(path)["infos"]["train_cfg"]
    assert cfg["actor"]["hidden_dims"] == WIDE and cfg["critic"]["hidden_dims"] == WIDE


def test_a_run_resumes_from_the_widened_checkpoint_and_trains_the_new_units(widened):
    logs, _, path = widened
    trained = resume_small(logs, path)
    out = trained["actor_state_dict"]["mlp.6.weight"]
    assert out.shape == (18, 40)
    assert float(out[:, 16:].abs().max()) > 0  # the outputs have learnt to read the new units
    assert trained["critic_state_dict"]["mlp.0.weight"].shape[0] == 96
    assert adam_steps(trained) == {STEPS_AFTER_RESUME}  # the step counts came over from the checkpoint


def test_widening_refuses_narrower_or_other_depths(widened):
    _, original, _ = widened
    checkpoint = read_checkpoint(original)
    with pytest.raises(CheckpointError, match="cannot hold the trained"):
        widen(checkpoint, [32, 32, 16], WIDE)
    with pytest.raises(CheckpointError, match="as many layers"):
        widen(checkpoint, [96, 48], WIDE)
