"""The actuator interface: position targets and joint state in, applied joint torque out, every physics step."""

from __future__ import annotations

from abc import ABC, abstractmethod

import torch

from legged_fall.utils.in_flight import InFlight


class Actuator(InFlight, ABC):
    """Torque model for one joint group (legs or arm) of every environment, with per-env state (in_flight)."""

    # Dry friction (Nm) that the simulator's constraint solver applies at these joints (MuJoCo frictionloss), one
    # value or (N, J) per env: stiction that a model's torque cannot hold, as a torque computed once per step
    # chatters around v = 0.
    joint_friction: float | torch.Tensor = 0.0

    def __init__(self, num_envs: int, joint_names: tuple[str, ...], dt: float, device: torch.device | str,
                 generator: torch.Generator | None = None) -> None:
        self.num_envs = num_envs
        self.joint_names = joint_names
        self.num_joints = len(joint_names)
        self.dt = dt
        self.device = torch.device(device)
        # the stream of per-episode random parameters: the env's, so that a seed fixes them
        self.generator = generator

    @abstractmethod
    def compute(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        """(N, J) torque for (N, J) position targets, joint positions and velocities; advances internal state."""

    def reset(self, env_ids: torch.Tensor) -> None:
        """Clear the per-environment state (histories, delays) and resample per-episode parameters."""

    def set_gains(self, kp: float, kd: float) -> None:
        """Replace the joint PD gains (the freeze and damp baselines); a model without explicit gains refuses."""
        raise NotImplementedError(
            f"the '{type(self).__name__}' actuator model has no joint PD gains to set; run the freeze and damp "
            f"baselines with a model that has them (ideal_pd, sea), e.g. --override env.actuators.legs.model=sea"
        )


def torque_speed_limits(
    qd: torch.Tensor, peak: float, max_vel: float, stall: float | None = None
) -> tuple[torch.Tensor, torch.Tensor]:
    """(lower, upper) torque a drive gives at joint speed qd.

    Along the motion the motor's line stall (1 - |v| / v_max) caps it (clipped to the peak torque);
    against the motion (braking) the peak torque is available. Without a stall figure the drive has
    a flat peak torque up to v_max and none along the motion beyond it.
    """
    if stall is None:
        upper = torch.where(qd < max_vel, peak, 0.0)
        lower = torch.where(qd > -max_vel, -peak, 0.0)
    else:
        upper = (stall * (1.0 - qd / max_vel)).clamp(0.0, peak)
        lower = -(stall * (1.0 + qd / max_vel)).clamp(0.0, peak)
    return lower, upper
