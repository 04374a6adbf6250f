"""Shared set-up for the benchmarks: a batch of limp robots lying on the ground after a fall."""

from __future__ import annotations

import numpy as np
import torch

from legged_fall.sim.batched import BatchedSim
from resources.robots import alma


def fallen_states(num_envs: int, seed: int = 0, settle_s: float = 1.5) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, qvel) of num_envs limp robots at rest on the ground after falls in random directions."""
    rng = np.random.default_rng(seed)
    sim = BatchedSim(num_envs, nthread=2)
    qpos = np.tile(sim.model.qpos0, (num_envs, 1))
    qpos[:, 2] = 0.7
    axis = rng.normal(size=(num_envs, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(0, np.pi, size=num_envs)
    qpos[:, 3] = np.cos(angle / 2)
    qpos[:, 4:7] = axis * np.sin(angle / 2)[:, None]
    qpos[:, 7:] = np.array(alma.default_joint_pos()) + rng.uniform(-0.5, 0.5, size=(num_envs, alma.NUM_JOINTS))
    sim.reset(qpos=torch.from_numpy(qpos))
    zero = torch.zeros(num_envs, alma.NUM_JOINTS)
    sim.step(zero, nstep=int(settle_s / sim.dt))
    return sim.state_arrays()
