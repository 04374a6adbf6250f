"""Learned leg drive: the actuator network fed per-env (position error, velocity) histories."""

from __future__ import annotations

from pathlib import Path

import torch

from legged_fall import ROOT_DIR
from legged_fall.actuators.base import Actuator, torque_speed_limits
from legged_fall.actuators.net_model import HISTORY_S, load_network, stack_inputs


def resolve_network_path(path: str | Path) -> Path:
    """An absolute network path; a relative one is taken from the repository root."""
    path = Path(path)
    return path if path.is_absolute() else ROOT_DIR / path


class ActuatorNet(Actuator):
    """Torque from the TorchScript actuator network, one batched call for all envs and joints per step."""

    in_flight = ("_errors", "_velocities", "_ptr")

    def __init__(self, num_envs: int, joint_names: tuple[str, ...], dt: float, device: torch.device | str,
                 network: torch.jit.ScriptModule, torque_limit: float, velocity_limit: float,
                 stall_torque: float | None, joint_friction: float = 0.0) -> None:
        super().__init__(num_envs, joint_names, dt, device)
        lags = [round(age / dt) for age in HISTORY_S]
        if any(abs(lag * dt - age) > 1e-9 for lag, age in zip(lags, HISTORY_S)):
            raise ValueError(f"physics dt {dt} s does not divide the network's history ages {HISTORY_S} s; "
                             f"use a dt that does (0.005 s or 0.0025 s)")
        self.network = network
        self.torque_limit = torque_limit
        self.velocity_limit = velocity_limit
        self.stall_torque = stall_torque
        self.joint_friction = joint_friction
        self._depth = lags[-1] + 1
        self._lags = torch.tensor(lags, device=self.device)
        # ring buffers (depth, N, J) of the last samples; _ptr is where the newest one is
        self._errors = torch.zeros((self._depth, num_envs, self.num_joints), device=self.device)
        self._velocities = torch.zeros_like(self._errors)
        self._ptr = 0

    @classmethod
    def from_config(cls, cfg, joint_names: tuple[str, ...], num_envs: int, dt: float, device,
                    generator: torch.Generator | None = None) -> ActuatorNet:
        """The network at cfg.network_path (relative paths from the repo root), cfg's envelope and joint friction."""
        network = load_network(resolve_network_path(cfg.network_path), device, dt)
        return cls(num_envs, joint_names, dt, device, network, cfg.torque_limit, cfg.velocity_limit,
                   getattr(cfg, "stall_torque", None), getattr(cfg, "joint_friction", 0.0))

    def reset(self, env_ids: torch.Tensor) -> None:
        self._errors[:, env_ids] = 0.0
        self._velocities[:, env_ids] = 0.0

    def compute(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        self._ptr = (self._ptr + 1) % self._depth
        self._errors[self._ptr] = q_target - q
        self._velocities[self._ptr] = qd
        rows = (self._ptr - self._lags) % self._depth
        # (3, N, J) -> (N * J, 6): every env and joint in one network call
        errors = self._errors[rows].permute(1, 2, 0).reshape(-1, len(HISTORY_S))
        velocities = self._velocities[rows].permute(1, 2, 0).reshape(-1, len(HISTORY_S))
        with torch.no_grad():
            tau = self.network(stack_inputs(errors, velocities)).reshape(q.shape).to(q.dtype)
        lower, upper = torque_speed_limits(qd, self.torque_limit, self.velocity_limit, self.stall_torque)
        return torch.clamp(tau, lower, upper)
