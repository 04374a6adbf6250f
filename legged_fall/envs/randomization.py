"""Per-episode randomisation events: added base mass and ground friction, applied at reset."""

from __future__ import annotations

import torch

from legged_fall.sim.batched import BatchedSim
from legged_fall.utils.in_flight import InFlight
from legged_fall.utils.math import uniform


class DomainRandomization(InFlight):
    """Resamples the randomised model parameters of the environments being reset."""

    in_flight = ("added_base_mass", "friction")

    def __init__(self, cfg, sim: BatchedSim, generator: torch.Generator) -> None:
        self.cfg = cfg
        self.sim = sim
        self.generator = generator
        self.base_id = sim.model.body(sim.robot.base_body).id
        self.default_base_mass = float(sim.model.body_mass[self.base_id])
        # each env's draws (kg, friction coefficient), kept so that a resumed run can write them into its model
        self.added_base_mass = torch.zeros(sim.num_envs)
        self.friction = torch.zeros(sim.num_envs)

    def apply(self, env_ids: torch.Tensor) -> None:
        ids = env_ids.cpu()
        n = len(ids)
        if n == 0:
            return
        if self.cfg.added_base_mass_range is not None:
            self.added_base_mass[ids] = uniform(self.cfg.added_base_mass_range, n, self.generator)
        if self.cfg.friction_range is not None:
            self.friction[ids] = uniform(self.cfg.friction_range, n, self.generator)
        self._write(ids)

    def _write(self, ids: torch.Tensor) -> None:
        """Put the draws of the envs ids into the simulator's per-env model."""
        rows = ids.numpy()
        if self.cfg.added_base_mass_range is not None:
            self.sim.body_mass()[rows, self.base_id] = self.default_base_mass + self.added_base_mass[ids].numpy()
            self.sim.set_const(ids)
        if self.cfg.friction_range is not None:
            # MuJoCo takes the larger friction of the two geoms: setting every geom makes the sample exact
            self.sim.geom_friction()[rows, :, 0] = self.friction[ids].numpy()[:, None]

    def load_in_flight_state(self, state: dict) -> None:
        super().load_in_flight_state(state)
        self._write(torch.arange(self.sim.num_envs))
