"""alma_crouch: the README's worked example of a new state-transition task, end the fall crouched and still.

Everything the task needs lives here: its target pose, a reward term of its own, its success bounds.
"""

from __future__ import annotations

import torch

from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.envs.rewards import RecoveryRewards
from resources.robots import alma

# Hips and knees bent further than the stance (HFE 0.3, KFE 0.6): held by the drives the base sits at 0.47-0.50 m.
CROUCH_POSE = {
    **{f"{leg}_HFE": (0.5 if leg.endswith("F") else -0.5) for leg in alma.LEGS},
    **{f"{leg}_KFE": (-1.0 if leg.endswith("F") else 1.0) for leg in alma.LEGS},
}


class CrouchRewards(RecoveryRewards):
    """The recovery terms and a base-height term that peaks at the crouch height instead of rising beyond it."""

    def _reward_crouch_height(self) -> torch.Tensor:
        error = self.env.base_height - self.cfg.target_base_height
        return torch.exp(-(error**2) / self.cfg.sigma_base_height)


class AlmaCrouchCfg(AlmaRecoverCfg):
    class rewards(AlmaRecoverCfg.rewards):
        terms_class = "legged_fall.tasks.crouch:CrouchRewards"
        target_pose = CROUCH_POSE
        target_base_height = 0.47
        sigma_base_height = 0.005
        task_window_terms = ["stand_joint_position", "crouch_height", "base_orientation"]

        class scales(AlmaRecoverCfg.rewards.scales):
            base_height = 0.0
            crouch_height = 600.0

    class success(AlmaRecoverCfg.success):
        min_base_height = 0.42
        max_base_height = 0.52  # standing (0.57 m) is not a crouch
