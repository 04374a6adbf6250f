"""Ideal joint PD drive with torque and torque-speed limits."""

from __future__ import annotations

import torch

from legged_fall.actuators.base import Actuator, torque_speed_limits


class IdealPD(Actuator):
    """tau = Kp (q* - q) - Kd qd, clipped to the drive's torque-speed envelope."""

    def __init__(self, num_envs: int, joint_names: tuple[str, ...], dt: float, device: torch.device | str,
                 kp: float, kd: float, torque_limit: float, velocity_limit: float,
                 stall_torque: float | None = None, generator: torch.Generator | None = None) -> None:
        super().__init__(num_envs, joint_names, dt, device, generator)
        self.kp = torch.full((num_envs, self.num_joints), float(kp), device=self.device)
        self.kd = torch.full((num_envs, self.num_joints), float(kd), device=self.device)
        self.torque_limit = torque_limit
        self.velocity_limit = velocity_limit
        self.stall_torque = stall_torque

    def set_gains(self, kp: float, kd: float) -> None:
        self.kp.fill_(float(kp))
        self.kd.fill_(float(kd))

    def pd_torque(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        return self.kp * (q_target - q) - self.kd * qd

    def clip(self, tau: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        lower, upper = torque_speed_limits(qd, self.torque_limit, self.velocity_limit, self.stall_torque)
        return torch.clamp(tau, lower, upper)

    @classmethod
    def from_config(cls, cfg, joint_names: tuple[str, ...], num_envs: int, dt: float, device,
                    generator: torch.Generator | None = None) -> IdealPD:
        return cls(num_envs, joint_names, dt, device, cfg.kp, cfg.kd, cfg.torque_limit, cfg.velocity_limit,
                   getattr(cfg, "stall_torque", None), generator)

    def compute(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        return self.clip(self.pd_torque(q_target, q, qd), qd)
