"""rsl_rl's PPO, extended to report the paper's value error of the critic."""

from __future__ import annotations

import torch
from rsl_rl.algorithms import PPO
from tensordict import TensorDict

from rsl_rl_ext.value_error import EpisodeValueError


class ValueErrorPPO(PPO):
    """PPO whose env steps also feed an EpisodeValueError; the error is logged as Value/error."""

    value_error: EpisodeValueError | None = None

    def process_env_step(
        self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor, extras: dict
    ) -> None:
        if self.value_error is None:
            self.value_error = EpisodeValueError(rewards.shape[0], self.gamma, self.device)
        values = self.transition.values.squeeze(-1)
        truncated = extras.get("time_outs")
        error = self.value_error.add(values, rewards, dones, None if truncated is None else truncated.to(self.device))
        if error is not None:
            extras.setdefault("log", {})["Value/error"] = error
        super().process_env_step(obs, rewards, dones, extras)
