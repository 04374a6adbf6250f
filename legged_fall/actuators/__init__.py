"""Actuator models behind one interface, chosen per joint group (legs, arm) from the env config."""

from __future__ import annotations

import torch

from legged_fall.actuators.actuator_net import ActuatorNet
from legged_fall.actuators.arm_drive import DelayedFrictionPD
from legged_fall.actuators.base import Actuator, torque_speed_limits
from legged_fall.actuators.ideal_pd import IdealPD
from legged_fall.actuators.sea import SEADrive, SEAParams

# config name -> class with from_config(cfg, joint_names, num_envs, dt, device, generator)
ACTUATOR_MODELS: dict[str, type[Actuator]] = {
    "ideal_pd": IdealPD,
    "delayed_friction_pd": DelayedFrictionPD,
    "sea": SEADrive,
    "actuator_net": ActuatorNet,
}


def make_actuator(cfg, joint_names: tuple[str, ...], num_envs: int, dt: float, device,
                  generator: torch.Generator | None = None) -> Actuator:
    """The actuator named by cfg.model for the given joints, drawing its per-episode parameters from generator."""
    if cfg.model not in ACTUATOR_MODELS:
        raise ValueError(
            f"unknown actuator model {cfg.model!r} for joints {joint_names[0]}..; choose one of "
            f"{sorted(ACTUATOR_MODELS)}"
        )
    return ACTUATOR_MODELS[cfg.model].from_config(cfg, joint_names, num_envs, dt, device, generator)


class JointActuators:
    """The robot's drives: one Actuator per named joint group, assembled into the full (N, J) torque."""

    def __init__(self, groups: dict[str, tuple[slice, Actuator]]) -> None:
        self.groups = groups  # group name -> (its joints' columns, its actuator)

    def __getitem__(self, group: str) -> Actuator:
        if group not in self.groups:
            raise KeyError(f"no actuator group {group!r}; the robot's groups are {sorted(self.groups)}")
        return self.groups[group][1]

    def compute(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        tau = torch.empty_like(q)
        for joints, actuator in self.groups.values():
            tau[:, joints] = actuator.compute(q_target[:, joints], q[:, joints], qd[:, joints])
        return tau

    def reset(self, env_ids: torch.Tensor) -> None:
        for _, actuator in self.groups.values():
            actuator.reset(env_ids)

    def in_flight_state(self) -> dict:
        return {name: actuator.in_flight_state() for name, (_, actuator) in self.groups.items()}

    def load_in_flight_state(self, state: dict) -> None:
        for name, (_, actuator) in self.groups.items():
            actuator.load_in_flight_state(state[name])


__all__ = ["ACTUATOR_MODELS", "Actuator", "ActuatorNet", "DelayedFrictionPD", "IdealPD", "JointActuators", "SEADrive",
           "SEAParams", "make_actuator", "torque_speed_limits"]
