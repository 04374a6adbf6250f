"""A checkpoint's actor and critic widened: the same actions and values at first, and a run that trains on from it."""

import pytest
import torch

from legged_fall.playback import load_policy
from legged_fall.scripts import train
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint
from rsl_rl_ext.widen import widen

SMALL = ["--num_envs", "8", "--override", "env.sim.nthread=1", "--override", "train.runner.num_steps_per_env=8",
         "--override", "train.runner.eval_episodes=0"]
WIDE = [96, 48, 40]  # the task's default is [256, 128, 64]: the test trains it narrower to stay small
NARROW = ["--override", "train.actor.hidden_dims=[64, 32, 16]", "--override", "train.critic.hidden_dims=[64, 32, 16]"]


@pytest.fixture(scope="module")
def widened(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    run = train.main(["--task=alma_recover", "--max_iterations", "2", "--logs_dir", str(logs), "--seed", "3",
                      *SMALL, *NARROW])
    original = read_checkpoint(f"{run}/model_1.pt")
    path = logs / "model_1_widened.pt"
    torch.save(widen(original, WIDE, WIDE), path)
    return logs, f"{run}/model_1.pt", path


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
    run = train.main(["--task=alma_recover", "--max_iterations", "2", "--logs_dir", str(logs), "--resume",
                      "--checkpoint", str(path), *SMALL[:2]])
    trained = read_checkpoint(f"{run}/model_3.pt")
    out = trained["actor_state_dict"]["mlp.6.weight"]
    assert out.shape == (18, 40)
    assert float(out[:, 16:].abs().max()) > 0  # the outputs have learnt to read the new units
    assert trained["critic_state_dict"]["mlp.0.weight"].shape[0] == 96
    # Adam's step counts came over from the checkpoint: 2 iterations before it and 2 after, 5 epochs x 4 minibatches
    steps = {float(s["step"]) for s in trained["optimizer_state_dict"]["state"].values()}
    assert steps == {4 * 5 * 4}


def test_widening_refuses_narrower_or_other_depths(widened):
    _, original, _ = widened
    checkpoint = read_checkpoint(original)
    with pytest.raises(CheckpointError, match="cannot hold the trained"):
        widen(checkpoint, [32, 32, 16], WIDE)
    with pytest.raises(CheckpointError, match="as many layers"):
        widen(checkpoint, [96, 48], WIDE)
