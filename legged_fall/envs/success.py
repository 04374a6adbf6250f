"""Success criteria at the horizon; a task names its own in success.criterion ("module:function")."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import torch

if TYPE_CHECKING:
    from legged_fall.envs.fall_recovery_env import FallRecoveryEnv


def holds_still(env: FallRecoveryEnv) -> torch.Tensor:
    """(N,) the paper's criterion: base above success.min_base_height and every joint slower than max_joint_speed.

    With success.max_base_height set, the base must also be below it (a crouch); with max_base_tilt, within that
    angle of upright (the resting tasks).
    """
    c = env.cfg.success
    ok = (env.base_height > c.min_base_height) & (env.joint_vel.abs().max(dim=-1).values < c.max_joint_speed)
    if c.max_base_height is not None:
        ok &= env.base_height < c.max_base_height
    if c.max_base_tilt is not None:
        ok &= -env.projected_gravity[:, 2] > math.cos(c.max_base_tilt)
    return ok
