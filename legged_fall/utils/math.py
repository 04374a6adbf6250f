"""Quaternion helpers on batched torch tensors (MuJoCo's wxyz convention), and uniform draws."""

from __future__ import annotations

import torch


def quat_rotate(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Express vectors v (N, 3) given in the frames of unit quaternions q (N, 4, wxyz) in the world frame."""
    w, xyz = q[:, :1], q[:, 1:]
    t = 2.0 * torch.cross(xyz, v, dim=-1)
    return v + w * t + torch.cross(xyz, t, dim=-1)


def quat_rotate_inverse(q: torch.Tensor, v: torch.Tensor) -> torch.Tensor:
    """Express world-frame vectors v (N, 3) in the frames of unit quaternions q (N, 4, wxyz)."""
    return quat_rotate(torch.cat([q[:, :1], -q[:, 1:]], dim=-1), v)  # the conjugate rotates back


def projected_gravity(q: torch.Tensor) -> torch.Tensor:
    """The unit gravity direction (0, 0, -1) in the base frame."""
    down = torch.zeros(q.shape[0], 3, dtype=q.dtype, device=q.device)
    down[:, 2] = -1.0
    return quat_rotate_inverse(q, down)


def quat_from_euler_xyz(roll: torch.Tensor, pitch: torch.Tensor, yaw: torch.Tensor) -> torch.Tensor:
    """Unit quaternions (wxyz) of the rotation yaw(z) * pitch(y) * roll(x)."""
    cr, sr = torch.cos(roll / 2), torch.sin(roll / 2)
    cp, sp = torch.cos(pitch / 2), torch.sin(pitch / 2)
    cy, sy = torch.cos(yaw / 2), torch.sin(yaw / 2)
    return torch.stack(
        (
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ),
        dim=-1,
    )


def uniform(bounds, shape, generator: torch.Generator, device: torch.device | str = "cpu",
            dtype: torch.dtype = torch.float32) -> torch.Tensor:
    """Uniform draws in bounds = (low, high) of the given shape from generator."""
    low, high = bounds
    return low + (high - low) * torch.rand(shape, generator=generator, device=device, dtype=dtype)
