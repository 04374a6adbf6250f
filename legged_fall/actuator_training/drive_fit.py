"""Fitting leg-drive models to logged (input, torque) pairs: segment hold-out, network training, PD baselines."""

from __future__ import annotations

import math
from collections.abc import Callable

import torch

from legged_fall.actuator_training.drive_stability import StabilityPenalty
from legged_fall.actuators.ideal_pd import IdealPD
from legged_fall.actuators.net_model import HISTORY_S, TORQUE_HOLD_S, ScaledMLP
from resources.robots import alma


def segment_split(num_pairs: int, num_joints: int, first_sample: int, segment_samples: int, val_fraction: float,
                  seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """(train, validation) (T', J) masks over training pairs that hold out whole (segment, joint) blocks.

    Pair i is sample i + first_sample of the log. Pairs whose history reaches back into the previous
    segment belong to neither set, so no validation target shares an input with a training one.
    """
    sample = torch.arange(num_pairs) + first_sample
    segment = sample // segment_samples
    num_blocks = int(segment[-1]) + 1
    if num_blocks * num_joints < 2:
        raise ValueError(f"{num_pairs} pairs x {num_joints} joints hold one {segment_samples}-sample segment; "
                         f"use more data or shorter segments")
    generator = torch.Generator().manual_seed(seed)
    blocks = torch.randperm(num_blocks * num_joints, generator=generator)
    num_val = min(max(1, round(val_fraction * len(blocks))), len(blocks) - 1)
    is_val = torch.zeros(num_blocks * num_joints, dtype=torch.bool)
    is_val[blocks[:num_val]] = True
    is_val = is_val.reshape(num_blocks, num_joints)[segment]
    complete = (sample % segment_samples >= first_sample).unsqueeze(1)
    return complete & ~is_val, complete & is_val


def rms(pred: torch.Tensor, target: torch.Tensor) -> float:
    """Root-mean-square error in the targets' unit."""
    return float(torch.sqrt(torch.mean((pred.double() - target.double()) ** 2)))


def ideal_pd_torque(x: torch.Tensor, kp: float, kd: float) -> torch.Tensor:
    """(M,) torque of the leg's IdealPD (with its torque-speed envelope) for (M, 6) network inputs."""
    error, velocity = x[:, :1], x[:, len(HISTORY_S): len(HISTORY_S) + 1]
    pd = IdealPD(len(x), ("leg",), 0.005, x.device, kp, kd, alma.LEG_TORQUE_LIMIT, alma.LEG_VELOCITY_LIMIT,
                 alma.LEG_ENVELOPE_STALL_TORQUE)
    return pd.compute(error, torch.zeros_like(error), velocity).squeeze(1)


def fit_pd(x: torch.Tensor, y: torch.Tensor) -> tuple[float, float]:
    """Least-squares (Kp, Kd) of y = Kp error - Kd velocity on the newest error and velocity."""
    basis = torch.stack([x[:, 0], -x[:, len(HISTORY_S)]], dim=1).double()
    solution = torch.linalg.lstsq(basis, y.double().unsqueeze(1)).solution.squeeze(1)
    return float(solution[0]), float(solution[1])


def predict(model: torch.nn.Module, x: torch.Tensor, batch_size: int = 65536) -> torch.Tensor:
    """Model torque for every row of x, in batches without gradients."""
    with torch.no_grad():
        return torch.cat([model(x[i: i + batch_size]) for i in range(0, len(x), batch_size)])


def train_network(x_train: torch.Tensor, y_train: torch.Tensor, x_val: torch.Tensor, y_val: torch.Tensor,
                  epochs: int, seed: int, batch_size: int = 1024, lr: float = 3e-3,
                  stability: StabilityPenalty | None = None,
                  report: Callable[[int, float, float], None] | None = None) -> tuple[ScaledMLP, list[float]]:
    """Train the actuator network (Adam, cosine-decayed learning rate); returns it and its per-epoch val RMS.

    With a stability penalty the loss also pays for closed-loop instability of the network linearised at
    points of the batch, stepped at the env's physics step TORQUE_HOLD_S.
    """
    lags = tuple(round(age / TORQUE_HOLD_S) for age in HISTORY_S)
    torch.manual_seed(seed)
    model = ScaledMLP(x_train.mean(0), x_train.std(0).clamp(min=1e-6), float(y_train.std().clamp(min=1e-6)))
    optimizer = torch.optim.Adam(model.parameters(), lr=lr)
    steps_per_epoch = math.ceil(len(x_train) / batch_size)
    schedule = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=epochs * steps_per_epoch)
    scale = model.output_scale
    val_history = []
    for epoch in range(epochs):
        order = torch.randperm(len(x_train))
        total = 0.0
        for i in range(0, len(x_train), batch_size):
            rows = order[i: i + batch_size]
            # the loss on the scaled torque keeps the gradient size independent of the torque range
            fit = torch.mean(((model(x_train[rows]) - y_train[rows]) / scale) ** 2)
            loss = fit
            if stability is not None and (i // batch_size) % stability.every == 0:
                loss = fit + stability(model, x_train[rows], lags, TORQUE_HOLD_S)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            schedule.step()
            total += float(fit.detach()) * len(rows)
        train_rms = math.sqrt(total / len(x_train)) * float(scale)
        val_history.append(rms(predict(model, x_val), y_val))
        if report is not None:
            report(epoch, train_rms, val_history[-1])
    return model.eval(), val_history
