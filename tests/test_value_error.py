"""The paper's value error against hand-computed discounted returns."""

import pytest
import torch

from rsl_rl_ext.value_error import EpisodeValueError


def _run(tracker, values, rewards, dones, truncated=None):
    errors = []
    for t in range(len(rewards)):
        e = tracker.add(values[t], rewards[t], dones[t], None if truncated is None else truncated[t])
        errors.append(e)
    return errors


def test_exact_values_give_zero_error_and_offsets_give_their_square():
    gamma = 0.9
    rewards = torch.tensor([[1.0], [2.0], [3.0]])
    returns = torch.tensor([[1 + 0.9 * 2 + 0.81 * 3], [2 + 0.9 * 3], [3.0]])
    dones = torch.tensor([[0.0], [0.0], [1.0]])
    errors = _run(EpisodeValueError(1, gamma, "cpu", capacity=2), returns, rewards, dones)
    assert errors[:2] == [None, None]
    assert float(errors[2]) == pytest.approx(0.0, abs=1e-6)
    errors = _run(EpisodeValueError(1, gamma, "cpu"), returns + 0.5, rewards, dones)
    assert float(errors[2]) == pytest.approx(0.25, rel=1e-5)


def test_episodes_of_different_lengths_and_truncations():
    gamma = 0.5
    # env 0: episode of 2 steps; env 1: episode of 3 steps, truncated (time-out): not scored
    rewards = torch.tensor([[1.0, 1.0], [1.0, 1.0], [0.0, 1.0]])
    values = torch.tensor([[1.5 + 1.0, 0.0], [1.0, 0.0], [0.0, 0.0]])  # env 0 overestimates step 0 by 1
    dones = torch.tensor([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    truncated = torch.tensor([[0.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    errors = _run(EpisodeValueError(2, gamma, "cpu"), values, rewards, dones, truncated)
    assert float(errors[1]) == pytest.approx(0.5)  # (1^2 + 0^2) / 2
    assert errors[2] is None
