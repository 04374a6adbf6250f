"""Per-episode randomisation events: added base mass and ground friction, applied at reset."""

from __future__ import annotations

import torch

from legged_fall.sim.batched import BatchedSim
from resources.robots import alma


class DomainRandomization:
    """Resamples the randomised model parameters of the environments being reset."""

    def __init__(self, cfg, sim: BatchedSim, generator: torch.Generator) -> None:
        self.cfg = cfg
        self.sim = sim
        self.generator = generator
        self.base_id = sim.model.body(alma.BASE_BODY).id
        self.default_base_mass = float(sim.model.body_mass[self.base_id])
        self.added_base_mass = torch.zeros(sim.num_envs)
        self.friction = torch.ones(sim.num_envs)

    def _uniform(self, bounds, n: int) -> torch.Tensor:
        lo, hi = bounds
        return lo + (hi - lo) * torch.rand(n, generator=self.generator)

    def apply(self, env_ids: torch.Tensor) -> None:
        ids = env_ids.cpu()
        n = len(ids)
        if n == 0:
            return
        if self.cfg.added_base_mass_range is not None:
            self.added_base_mass[ids] = self._uniform(self.cfg.added_base_mass_range, n)
            self.sim.body_mass()[ids.numpy(), self.base_id] = self.default_base_mass + self.added_base_mass[ids].numpy()
            self.sim.set_const(ids)
        if self.cfg.friction_range is not None:
            # MuJoCo takes the larger friction of the two geoms: setting every geom makes the sample exact
            self.friction[ids] = self._uniform(self.cfg.friction_range, n)
            self.sim.geom_friction()[ids.numpy(), :, 0] = self.friction[ids].numpy()[:, None]
