"""Failed-fall replay: restart a share of the resets from the states in which fresh falls were handed to the policy
and then failed, so that training meets the hard falls more often than the task's distribution draws them."""

from __future__ import annotations

import torch


class FailedFallReplay:
    """A ring buffer of (qpos, qvel, disabled_steps) at the step the drives came back, of fresh falls that failed.

    A replayed episode starts at that step of its clock (its remaining time is the fall's own) with the drives on;
    only fresh falls enter the pool, so one fall the policy cannot solve is not copied over the whole pool.
    """

    def __init__(self, capacity: int, nq: int, nv: int, device: torch.device) -> None:
        self.capacity = capacity
        self.qpos = torch.zeros(capacity, nq, dtype=torch.float64, device=device)
        self.qvel = torch.zeros(capacity, nv, dtype=torch.float64, device=device)
        self.disabled_steps = torch.zeros(capacity, dtype=torch.long, device=device)
        self.size = 0
        self.head = 0  # next slot to write

    def push(self, qpos: torch.Tensor, qvel: torch.Tensor, disabled_steps: torch.Tensor) -> None:
        """Add n states, overwriting the oldest once the pool is full."""
        n = min(len(qpos), self.capacity)
        slots = (self.head + torch.arange(n, device=self.qpos.device)) % self.capacity
        self.qpos[slots] = qpos[-n:].to(self.qpos)
        self.qvel[slots] = qvel[-n:].to(self.qvel)
        self.disabled_steps[slots] = disabled_steps[-n:].to(self.disabled_steps)
        self.head = int((self.head + n) % self.capacity)
        self.size = min(self.size + n, self.capacity)

    def sample(self, n: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """n states drawn uniformly, with replacement, from the pool (which must not be empty)."""
        idx = torch.randint(0, self.size, (n,), generator=generator, device=self.qpos.device)
        return self.qpos[idx], self.qvel[idx], self.disabled_steps[idx]

    def state_dict(self) -> dict:
        return {"qpos": self.qpos[:self.size].clone(), "qvel": self.qvel[:self.size].clone(),
                "disabled_steps": self.disabled_steps[:self.size].clone(), "head": self.head}

    def load_state_dict(self, state: dict) -> None:
        self.size = min(len(state["qpos"]), self.capacity)
        self.qpos[:self.size] = state["qpos"][:self.size].to(self.qpos)
        self.qvel[:self.size] = state["qvel"][:self.size].to(self.qvel)
        self.disabled_steps[:self.size] = state["disabled_steps"][:self.size].to(self.disabled_steps)
        self.head = int(state["head"]) % self.capacity
