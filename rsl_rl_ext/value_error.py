"""The paper's value error: MSE between the critic's value and the discounted return actually obtained."""

from __future__ import annotations

import torch


def discount_matrix(size: int, gamma: float, device: torch.device | str = "cpu") -> torch.Tensor:
    """D[k, t] = gamma^(k - t) for k >= t, else 0: D^T @ rewards (T, ...) gives each step's discounted return."""
    k = torch.arange(size, device=device)
    power = (k[:, None] - k[None, :]).float()
    return torch.where(power >= 0, gamma**power, torch.zeros((), device=device))


class EpisodeValueError:
    """Keeps each env's values and rewards for its running episode; scores an episode when it ends."""

    def __init__(self, num_envs: int, gamma: float, device: torch.device | str, capacity: int = 256) -> None:
        self.gamma = gamma
        self.device = torch.device(device)
        self.values = torch.zeros(capacity, num_envs, device=self.device)
        self.rewards = torch.zeros(capacity, num_envs, device=self.device)
        self.length = torch.zeros(num_envs, dtype=torch.long, device=self.device)
        self._discount = discount_matrix(capacity, gamma, self.device)

    def _grow(self) -> None:
        cap = self.values.shape[0]
        pad = torch.zeros_like(self.values)
        self.values = torch.cat([self.values, pad])
        self.rewards = torch.cat([self.rewards, pad.clone()])
        self._discount = discount_matrix(2 * cap, self.gamma, self.device)

    def add(self, values: torch.Tensor, rewards: torch.Tensor, dones: torch.Tensor,
            truncated: torch.Tensor | None = None) -> torch.Tensor | None:
        """Record one step; return the mean squared value error over the steps of episodes that ended here.

        Truncated episodes (time-outs) are dropped: they have no observed return to the end.
        """
        if int(self.length.max()) >= self.values.shape[0]:
            self._grow()
        envs = torch.arange(values.shape[0], device=self.device)
        self.values[self.length, envs] = values
        self.rewards[self.length, envs] = rewards
        self.length += 1
        ended = dones.bool()
        scored = ended if truncated is None else ended & ~truncated.bool()
        error = None
        if scored.any():
            ids = scored.nonzero(as_tuple=False).flatten()
            horizon = int(self.length[ids].max())
            rewards = self.rewards[:horizon, ids]  # zero beyond each episode's end
            returns = self._discount[:horizon, :horizon].T @ rewards
            valid = torch.arange(horizon, device=self.device)[:, None] < self.length[ids][None, :]
            sq = (self.values[:horizon, ids] - returns) ** 2
            error = (sq * valid).sum() / valid.sum()
        if ended.any():
            ids = ended.nonzero(as_tuple=False).flatten()
            self.values[:, ids] = 0.0
            self.rewards[:, ids] = 0.0
            self.length[ids] = 0
        return error
