"""A pool of the training falls the policy rose from late or not at all, replayed as a share of the new falls."""

from __future__ import annotations

import torch

from legged_fall.envs.resets import FallStates


class HardFallPool:
    """Ring buffer of initial fall states (qpos, qvel, actuator-off steps); the oldest give way to the newest."""

    def __init__(self, capacity: int, nq: int, nv: int, device: torch.device) -> None:
        if capacity < 1:
            raise ValueError(f"curriculum.hard_falls.capacity={capacity} must be at least 1")
        self.capacity = capacity
        self.qpos = torch.zeros(capacity, nq, device=device)
        self.qvel = torch.zeros(capacity, nv, device=device)
        self.disabled_steps = torch.zeros(capacity, dtype=torch.long, device=device)
        self.size = 0
        self.next = 0

    def add(self, qpos: torch.Tensor, qvel: torch.Tensor, disabled_steps: torch.Tensor) -> None:
        """Store n falls, overwriting the oldest once full."""
        n = min(len(qpos), self.capacity)
        slots = (self.next + torch.arange(n, device=self.qpos.device)) % self.capacity
        self.qpos[slots] = qpos[-n:]
        self.qvel[slots] = qvel[-n:]
        self.disabled_steps[slots] = disabled_steps[-n:]
        self.next = int((self.next + n) % self.capacity)
        self.size = min(self.size + n, self.capacity)

    def replay(self, falls: FallStates, share: float, generator: torch.Generator) -> torch.Tensor:
        """Overwrite a share of `falls` with stored ones, drawn uniformly; returns the (n,) mask replayed.

        While the pool fills the share is scaled by its fill, so its first few falls are not replayed over and over.
        """
        n = len(falls.disabled_steps)
        device = self.qpos.device
        chance = share * self.size / self.capacity
        mask = torch.rand(n, generator=generator, device=device) < chance
        picks = torch.randint(0, max(self.size, 1), (int(mask.sum()),), generator=generator, device=device)
        falls.qpos[mask] = self.qpos[picks]
        falls.qvel[mask] = self.qvel[picks]
        falls.disabled_steps[mask] = self.disabled_steps[picks]
        return mask

    def state_dict(self) -> dict:
        return {"qpos": self.qpos[:self.size].clone(), "qvel": self.qvel[:self.size].clone(),
                "disabled_steps": self.disabled_steps[:self.size].clone(), "next": self.next}

    def load_state_dict(self, state: dict) -> None:
        size = len(state["qpos"])
        if size > self.capacity:
            raise ValueError(f"the checkpoint's hard-fall pool holds {size} falls, more than curriculum.hard_falls."
                             f"capacity={self.capacity}; resume with a capacity of {size} or more")
        self.qpos[:size] = state["qpos"].to(self.qpos.device)
        self.qvel[:size] = state["qvel"].to(self.qvel.device)
        self.disabled_steps[:size] = state["disabled_steps"].to(self.disabled_steps.device)
        self.size = size
        self.next = int(state["next"]) % self.capacity
