"""Small-signal stability of a learned leg drive in closed loop with a link, as the env steps it.

Around an operating point the network is linear in its history of position errors and velocities;
with a link of inertia I, integrated like MuJoCo holds a torque over a physics step, the history
evolves by one matrix per step. Its spectral radius above 1 means the joint rings up from any small
disturbance: the limit cycles of a free shank that open-loop torque errors never show. Training adds
a penalty on that radius over the inertias the robot presents (a free shank and foot about the knee
is 0.026 kg m^2 with the drive's armature, a leg in the air about its hip ~0.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch

# link integration substeps per physics step, as in the drive rig
SUBSTEPS = 5


def closed_loop_matrix(jacobian: torch.Tensor, inertia: torch.Tensor, lags: tuple[int, ...], dt: float) -> torch.Tensor:
    """(..., 2D, 2D) one-step map of the state [q_k .. q_k-D+1, v_k .. v_k-D+1], D = max(lags) + 1.

    jacobian (..., 2 L) is d tau / d (errors at lags, velocities at lags); inertia broadcasts to its batch
    shape. The link is integrated in SUBSTEPS semi-implicit Euler steps with the torque held.
    """
    shape = jacobian.shape[:-1]
    dtype = jacobian.dtype
    inertia = torch.as_tensor(inertia, dtype=dtype).expand(shape)
    depth = max(lags) + 1
    h = dt / SUBSTEPS
    # (q, v) -> a (q, v) + b tau over the step, for a free link
    a = torch.tensor([[1.0, dt], [0.0, 1.0]], dtype=dtype)
    b = torch.stack([h * h * SUBSTEPS * (SUBSTEPS + 1) / 2 / inertia, dt / inertia], dim=-1)
    # tau = sum_i -(d tau / d e_i) q_{k - lag_i} + (d tau / d v_i) v_{k - lag_i}, the target held still
    gain = torch.zeros(*shape, 2 * depth, dtype=dtype)
    for i, lag in enumerate(lags):
        gain[..., lag] = -jacobian[..., i]
        gain[..., depth + lag] = jacobian[..., len(lags) + i]
    m = torch.zeros(*shape, 2 * depth, 2 * depth, dtype=dtype)
    m[..., 0, :] = b[..., 0:1] * gain
    m[..., depth, :] = b[..., 1:2] * gain
    m[..., 0, 0] += a[0, 0]
    m[..., 0, depth] += a[0, 1]
    m[..., depth, depth] += a[1, 1]
    for j in range(1, depth):
        m[..., j, j - 1] = 1.0
        m[..., depth + j, depth + j - 1] = 1.0
    return m


def spectral_radius(model: torch.nn.Module, x: torch.Tensor, inertias: torch.Tensor, lags: tuple[int, ...],
                    dt: float, create_graph: bool = False) -> torch.Tensor:
    """(M, len(inertias)) closed-loop spectral radius of the model linearised at each row of x (M, 2 L)."""
    x = x.detach().clone().requires_grad_(True)
    with torch.enable_grad():
        (jacobian,) = torch.autograd.grad(model(x).sum(), x, create_graph=create_graph)
    jacobian = jacobian.double().unsqueeze(1).expand(-1, len(inertias), -1)
    m = closed_loop_matrix(jacobian, inertias.double().unsqueeze(0), lags, dt)
    return torch.linalg.eigvals(m).abs().max(dim=-1).values


@dataclass(frozen=True)
class StabilityPenalty:
    """Training penalty on closed-loop spectral radii above max_radius, over log-spaced link inertias."""

    inertia_range: tuple[float, float] = (0.012, 1.0)  # kg m^2
    num_inertias: int = 8
    # 0.99 per 5 ms step = decay faster than 2 /s; a PD of 85 / 4.7 on 1 kg m^2 decays at 2.35 /s
    max_radius: float = 0.99
    weight: float = 10.0
    points: int = 32  # operating points per evaluation: zero input plus rows of the batch
    every: int = 4  # minibatches between evaluations (each costs ~4 plain ones)

    def inertias(self) -> torch.Tensor:
        low, high = self.inertia_range
        return torch.exp(torch.linspace(math.log(low), math.log(high), self.num_inertias))

    def __call__(self, model: torch.nn.Module, batch: torch.Tensor, lags: tuple[int, ...], dt: float) -> torch.Tensor:
        """Weighted mean squared excess radius at zero input and the first rows of batch."""
        points = torch.cat([torch.zeros_like(batch[:1]), batch[: self.points - 1]])
        radius = spectral_radius(model, points, self.inertias(), lags, dt, create_graph=True)
        return self.weight * torch.relu(radius - self.max_radius).square().mean()
