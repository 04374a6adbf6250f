"""Fall damage over the paper's body set B, accumulated over the physics steps of each policy step.

The damage rewards (body_collision, momentum_change, body_yank) and the evaluation (base contact impulse,
base acceleration, peak joint internal force) read the same numbers from here.
"""

from __future__ import annotations

import torch

from legged_fall.sim.batched import BatchedSim
from legged_fall.utils.in_flight import InFlight


class DamageMeter(InFlight):
    """Per-env damage quantities of the last policy step over the bodies of B, in the units of the rewards."""

    # the rest is cleared or overwritten by each policy step before it is read
    in_flight = ("masses", "last_net_impulse")

    def __init__(self, sim: BatchedSim, decimation: int, device: torch.device) -> None:
        self.sim = sim
        self.device = device
        robot = sim.robot
        # B as indices into the sim's robot bodies, and the shanks' places in B
        self.body_ids = torch.tensor([robot.robot_bodies.index(b) for b in robot.damage_bodies], device=device)
        self.shank_slots = torch.tensor([robot.damage_bodies.index(b) for b in robot.shank_bodies], device=device)
        self.decimation = decimation
        n, nb, nj = sim.num_envs, len(robot.damage_bodies), robot.num_joints
        self.masses = self._masses()  # (N, |B|) with each env's randomised base mass
        self.contact_force = self._contact_force()  # (N, |B|, 3) N, at the last physics step
        self.contact_impulse = torch.zeros(n, nb, 3, device=device)  # N s over the policy step
        self.net_force = torch.zeros(n, nb, 3, device=device)  # N, m_b a_b averaged over the policy step
        self.net_impulse = torch.zeros(n, nb, 3, device=device)  # N s, net_force times the policy step
        self.last_net_impulse = torch.zeros_like(self.net_impulse)  # the policy step before
        self.peak_joint_force = torch.zeros(n, nj, device=device)  # N, largest joint internal force in the step

    def _masses(self) -> torch.Tensor:
        return self.sim.masses().float()[:, self.body_ids.cpu()].to(self.device)

    def _contact_force(self) -> torch.Tensor:
        """Contact force from the ground on the bodies of B, without the foot spheres on the shanks.

        Self-contact is left out: the arm wedged between the base and a hip drive is squeezed by solver forces of
        20-30 kN that cancel inside the robot, 1,000+ N s a step for 25 steps, one step worth 400 of full task reward.
        """
        force = self.sim.state.ground_force.float()[:, self.body_ids]
        force[:, self.shank_slots] -= self.sim.state.foot_force.float()
        return force

    def begin_step(self) -> None:
        """Clear the sums of the coming policy step."""
        self.contact_impulse.zero_()
        self.net_force.zero_()
        self.peak_joint_force.zero_()

    def add_physics_step(self) -> None:
        """Accumulate the physics step just taken."""
        self.contact_force = self._contact_force()
        self.contact_impulse += self.contact_force * self.sim.dt
        acc = self.sim.body_linear_acc().float()[:, self.body_ids]
        self.net_force += self.masses.unsqueeze(-1) * acc / self.decimation
        joint_force = self.sim.state.joint_force.norm(dim=-1).float()
        self.peak_joint_force = torch.maximum(self.peak_joint_force, joint_force)

    def end_step(self) -> None:
        """Close the policy step once its physics steps are in."""
        self.net_impulse = self.net_force * self.sim.dt * self.decimation

    def after_rewards(self) -> None:
        """Keep this step's net impulse as the yank's previous one."""
        self.last_net_impulse = self.net_impulse.clone()

    def reset(self, env_ids: torch.Tensor) -> None:
        """New episodes in env_ids, after the model's randomisation and the new start state."""
        self.masses[env_ids] = self._masses()[env_ids]
        self.net_impulse[env_ids] = 0.0
        self.last_net_impulse[env_ids] = 0.0
        self.contact_force = self._contact_force()

    @property
    def base_impulse(self) -> torch.Tensor:
        """(N,) magnitude of the base's contact impulse over the policy step (N s); B[0] is the base."""
        return self.contact_impulse[:, 0].norm(dim=-1)

    @property
    def base_acceleration(self) -> torch.Tensor:
        """(N,) magnitude of the base's COM acceleration averaged over the policy step (m/s^2)."""
        return self.net_force[:, 0].norm(dim=-1) / self.masses[:, 0]
