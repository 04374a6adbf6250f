"""rsl-rl-lib's symmetry extension, with the mirror loss read from the policy loss's own forward pass."""

from __future__ import annotations

import torch
from rsl_rl.extensions import Symmetry
from rsl_rl.models import MLPModel
from rsl_rl.storage import RolloutStorage


class SharedForwardSymmetry(Symmetry):
    """Symmetry whose mirror loss reuses the action means of PPO's forward pass on the augmented batch.

    rsl-rl-lib's compute_loss runs the actor a second time on that batch, with autograd, even when the loss is
    only logged (use_mirror_loss False): 15-19 % of the PPO update on 2 CPU cores (benchmarks/ppo_update.py).
    PPO.update calls compute_loss right after its own actor forward on the same observations and parameters,
    so the means are the same numbers.
    """

    def compute_loss(self, actor: MLPModel, batch: RolloutStorage.Batch, original_batch_size: int) -> torch.Tensor:
        if not self.use_data_augmentation:
            return super().compute_loss(actor, batch, original_batch_size)
        mean_actions = actor.output_mean
        if mean_actions.shape[0] != batch.observations.batch_size[0]:
            raise RuntimeError("SharedForwardSymmetry.compute_loss must follow the actor's forward on the augmented "
                               "batch (rsl-rl-lib's PPO.update); use rsl_rl.extensions.Symmetry elsewhere")
        _, mirrored = self.data_augmentation_func(env=self.env, obs=None, actions=mean_actions[:original_batch_size])
        loss = torch.nn.functional.mse_loss(mean_actions[original_batch_size:], mirrored.detach()[original_batch_size:])
        return loss if self.use_mirror_loss else loss.detach()
