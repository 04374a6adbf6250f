"""Initial fall states: random base pose and velocity, joint state, and how long the actuators stay off."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from legged_fall.utils.math import quat_from_euler_xyz, uniform


@dataclass
class FallStates:
    """Sampled initial states for n environments."""

    qpos: torch.Tensor  # (n, 7 + J)
    qvel: torch.Tensor  # (n, 6 + J)
    disabled_steps: torch.Tensor  # (n,) policy steps with zero torque at the episode's start

    def stand(self, mask: torch.Tensor, default_joint_pos: torch.Tensor) -> None:
        """Make the masked states upright and still in the default stance with the drives on (keeping yaw)."""
        yaw_quat = self.qpos[mask, 3:7].clone()
        yaw_quat[:, 1:3] = 0.0  # drop roll and pitch approximately; the drives then hold the stance
        self.qpos[mask, 2] = 0.0  # the env lifts the feet onto the ground
        self.qpos[mask, 3:7] = yaw_quat / yaw_quat.norm(dim=-1, keepdim=True).clamp(min=1e-6)
        self.qpos[mask, 7:] = default_joint_pos
        self.qvel[mask] = 0.0
        self.disabled_steps[mask] = 0


def sample_fall_states(cfg, n: int, default_joint_pos: torch.Tensor, joint_limits: torch.Tensor,
                       policy_dt: float, generator: torch.Generator) -> FallStates:
    """Draw n falls from the init_state config (ranges in its units); joint_limits is (J, 2)."""
    device = default_joint_pos.device
    num_joints = default_joint_pos.shape[-1]
    qpos = torch.zeros(n, 7 + num_joints, device=device)
    qpos[:, 2] = uniform(cfg.base_height_range, n, generator, device)
    qpos[:, 3:7] = quat_from_euler_xyz(
        uniform(cfg.roll_range, n, generator, device),
        uniform(cfg.pitch_range, n, generator, device),
        uniform(cfg.yaw_range, n, generator, device),
    )
    noise = uniform((-cfg.joint_pos_noise, cfg.joint_pos_noise), (n, num_joints), generator, device)
    qpos[:, 7:] = torch.clamp(default_joint_pos + noise, joint_limits[:, 0], joint_limits[:, 1])
    qvel = torch.zeros(n, 6 + num_joints, device=device)
    qvel[:, 0:3] = uniform(cfg.base_lin_vel_range, (n, 3), generator, device)
    qvel[:, 3:6] = uniform(cfg.base_ang_vel_range, (n, 3), generator, device)
    qvel[:, 6:] = uniform(cfg.joint_vel_range, (n, num_joints), generator, device)
    disabled_s = uniform(cfg.actuators_disabled_s, n, generator, device)
    disabled_steps = torch.round(disabled_s / policy_dt).long()
    return FallStates(qpos, qvel, disabled_steps)
