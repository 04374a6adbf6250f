"""Shared fixtures: one compiled ALMA model for the whole test session."""

import os

# headless rendering for play --video: must be chosen before mujoco is first imported
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402
import torch  # noqa: E402

from legged_fall.sim.model import compile_model  # noqa: E402

torch.set_num_threads(1)


@pytest.fixture(scope="session")
def model():
    return compile_model()
