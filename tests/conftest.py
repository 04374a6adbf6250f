"""Shared fixtures: one compiled ALMA model for the whole test session."""

import pytest
import torch

from legged_fall.sim.model import compile_model

torch.set_num_threads(1)


@pytest.fixture(scope="session")
def model():
    return compile_model()
