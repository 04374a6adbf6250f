"""Drive test rig: each joint of an actuator moves a one-DoF link with inertia, a gravity-like load and friction."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from legged_fall.actuators.base import Actuator

# link integration steps per actuator step; the actuator's torque is held over them
LINK_SUBSTEPS = 5


@dataclass
class Links:
    """(J,) float64 link parameters, one link per actuator joint."""

    inertia: torch.Tensor  # kg m^2
    gravity: torch.Tensor  # Nm, m g l of the load: torque gravity * sin(q + gravity_phase) pulls the link
    gravity_phase: torch.Tensor  # rad
    damping: torch.Tensor  # Nm s/rad
    locked: torch.Tensor  # bool: the link is held still (a leg in stance against the ground)

    @classmethod
    def free(cls, inertia: float, num: int = 1) -> Links:
        """num identical free links without load or friction."""
        zero = torch.zeros(num, dtype=torch.float64)
        return cls(torch.full((num,), inertia, dtype=torch.float64), zero, zero, zero,
                   torch.zeros(num, dtype=torch.bool))


def run_rig(actuator: Actuator, links: Links, targets: torch.Tensor,
            loads: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(q, qd, torque), each (T, J), of env 0 driven through (T, J) targets with (T, J) external link torques.

    q and qd at step k are the state the actuator saw; torque is what it returned and held over step k,
    as MuJoCo holds a torque over a physics step.
    """
    num_steps, num_joints = targets.shape
    if actuator.num_envs != 1 or actuator.num_joints != num_joints:
        raise ValueError(f"the rig drives env 0 of a 1-env actuator with {num_joints} joints; got "
                         f"{actuator.num_envs} envs x {actuator.num_joints} joints")
    loads = torch.zeros_like(targets) if loads is None else loads
    h = actuator.dt / LINK_SUBSTEPS
    q = torch.zeros(num_joints, dtype=torch.float64)
    qd = torch.zeros_like(q)
    out = torch.empty((3, num_steps, num_joints), dtype=torch.float64)
    actuator.reset(torch.tensor([0]))
    for k in range(num_steps):
        out[0, k], out[1, k] = q, qd
        tau = actuator.compute(targets[k][None], q[None], qd[None])[0].double()
        out[2, k] = tau
        for _ in range(LINK_SUBSTEPS):
            gravity = links.gravity * torch.sin(q + links.gravity_phase)
            accel = (tau - gravity - links.damping * qd + loads[k]) / links.inertia
            qd = torch.where(links.locked, 0.0, qd + h * accel)
            q = q + h * qd
    return out[0], out[1], out[2]
