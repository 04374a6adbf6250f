"""Per-episode randomisation events: added base mass and ground friction, applied at reset."""

from __future__ import annotations

import torch

from legged_fall.sim.batched import BatchedSim
from legged_fall.utils.math import uniform


class DomainRandomization:
    """Resamples the randomised model parameters of the environments being reset."""

    def __init__(self, cfg, sim: BatchedSim, generator: torch.Generator) -> None:
        self.cfg = cfg
        self.sim = sim
        self.generator = generator
        self.base_id = sim.model.body(sim.robot.base_body).id
        self.default_base_mass = float(sim.model.body_mass[self.base_id])

    def apply(self, env_ids: torch.Tensor) -> None:
        ids = env_ids.cpu()
        n = len(ids)
        if n == 0:
            return
        if self.cfg.added_base_mass_range is not None:
            added = uniform(self.cfg.added_base_mass_range, n, self.generator)
            self.sim.body_mass()[ids.numpy(), self.base_id] = self.default_base_mass + added.numpy()
            self.sim.set_const(ids)
        if self.cfg.friction_range is not None:
            # MuJoCo takes the larger friction of the two geoms: setting every geom makes the sample exact
            friction = uniform(self.cfg.friction_range, n, self.generator)
            self.sim.geom_friction()[ids.numpy(), :, 0] = friction.numpy()[:, None]
