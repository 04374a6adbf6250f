"""Controllers behind one interface: the learned policy and the deployed freeze and damp baselines."""

from __future__ import annotations

from abc import ABC, abstractmethod

import torch
from tensordict import TensorDict


def set_robot_gains(env, gains: dict[str, tuple[float, float]]) -> None:
    """Set the baselines' (kp, kd) of the drive groups the env's robot has (ANYmal C has no arm)."""
    env.set_pd_gains({group: kd for group, kd in gains.items() if group in env.robot.joint_groups})


class Controller(ABC):
    """Turns observations into actions for env.step; may set the drives' gains before an episode batch."""

    name: str

    def start(self, env) -> None:
        """Prepare env for a batch of episodes that all start now."""

    @abstractmethod
    def act(self, env, obs: TensorDict) -> torch.Tensor:
        """Actions for the coming policy step."""


class PolicyController(Controller):
    name = "policy"

    def __init__(self, policy: torch.nn.Module) -> None:
        self.policy = policy

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        return self.policy(obs)


class FreezeController(Controller):
    """Holds the joint positions captured at the step the actuators come back, with stiff joint PD."""

    name = "freeze"

    def __init__(self, leg_kp: float, leg_kd: float, arm_kp: float, arm_kd: float) -> None:
        self.gains = {"legs": (leg_kp, leg_kd), "arm": (arm_kp, arm_kd)}

    def start(self, env) -> None:
        set_robot_gains(env, self.gains)
        self.captured = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
        self.hold = env.joint_pos.clone()

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        capture = env.actuators_enabled & ~self.captured
        self.hold[capture] = env.joint_pos[capture]
        self.captured |= capture
        return env.actions_holding(self.hold)


class DampController(Controller):
    """Zero stiffness and pure joint damping: tau = -Kd qdot."""

    name = "damp"

    def __init__(self, leg_kd: float, arm_kd: float) -> None:
        self.leg_kd, self.arm_kd = leg_kd, arm_kd

    def start(self, env) -> None:
        set_robot_gains(env, {"legs": (0.0, self.leg_kd), "arm": (0.0, self.arm_kd)})

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        return torch.zeros(env.num_envs, env.num_actions, device=env.device)


class ZeroActionController(Controller):
    """The default stance as a constant target under the task's own drives: the untrained reference."""

    name = "zero_action"

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        return torch.zeros(env.num_envs, env.num_actions, device=env.device)
