"""A checkpoint's action std turned state-dependent: the same policy at first, and a run that trains on from it."""

import pytest
import torch

from legged_fall.playback import load_policy
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint
from rsl_rl_ext.state_dependent_std import HETEROSCEDASTIC, to_state_dependent_std
from tests.checkpoint_runs import STEPS_AFTER_RESUME, adam_steps, resume_small, train_small


@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    original = read_checkpoint(train_small(logs, "--override",
                                           "train.algorithm.action_std_cap={max: 0.7, from_iteration: 0}"))
    with torch.no_grad():  # one action's std above the cap, so the conversion must take the capped value
        original["actor_state_dict"]["distribution.std_param"][3] = 0.9
    path = logs / "model_1_state_dependent_std.pt"
    torch.save(to_state_dependent_std(original), path)
    return logs, original, path


def _actions(path_or_data, tmp_path):
    """Mean and std of the actions the policy samples from in its first observations."""
    if isinstance(path_or_data, dict):
        torch.save(path_or_data, tmp_path / "original.pt")
        path_or_data = tmp_path / "original.pt"
    loaded = load_policy("alma_recover", path_or_data, num_envs=4)
    actor = loaded.runner.alg.get_policy()
    with torch.no_grad():
        mean = actor(loaded.env.get_observations())
        actor(loaded.env.get_observations(), stochastic_output=True)
    return mean, actor.output_std


def test_the_converted_policy_gives_the_same_means_and_capped_std_in_every_state(converted, tmp_path):
    _, original, path = converted
    mean, std = _actions(original, tmp_path)
    new_mean, new_std = _actions(path, tmp_path)
    assert torch.allclose(new_mean, mean, atol=1e-6)
    assert torch.allclose(new_std, std, atol=1e-6)
    assert float(new_std[:, 3].max()) == pytest.approx(0.7)  # the cap, not the parameter's 0.9
    assert float(new_std[:, 0].max()) < 0.6  # the others keep their own std (0.5 at first)
    assert read_checkpoint(path)["infos"]["train_cfg"]["actor"]["distribution_cfg"]["class_name"] == HETEROSCEDASTIC


def test_a_run_resumes_from_the_converted_checkpoint_with_its_optimiser_and_learns_a_std_per_state(converted):
    logs, _, path = converted
    trained = resume_small(logs, path)
    weight = trained["actor_state_dict"]["mlp.6.weight"]
    assert weight.shape == (36, 64)
    assert float(weight[18:].abs().max()) > 0  # the std head has learnt to depend on the state
    assert adam_steps(trained) == {STEPS_AFTER_RESUME}  # the step counts came over from the checkpoint


def test_only_a_scalar_gaussian_std_converts(converted):
    _, original, path = converted
    with pytest.raises(CheckpointError, match="only a GaussianDistribution"):
        to_state_dependent_std(read_checkpoint(path))
