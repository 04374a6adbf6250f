"""Open-loop responses of a leg drive model (one joint, held or moved at constant speed) and the facts' targets.

Every figure is the drive's torque response to the position error: the joint is locked (q = 0) while
the target steps or oscillates, or moves at constant speed. A model's torque for physics step k is
applied over [k dt, (k + 1) dt] and is stamped at the middle of that interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch

from legged_fall.actuator_training.drive_rig import Links, run_rig
from legged_fall.actuators.base import Actuator


@dataclass(frozen=True)
class DriveTargets:
    """Measured behaviour of a published ANYmal C drive network (robot facts sheet)."""

    stiffness: float = 85.0  # Nm/rad at steady state
    velocity_gain: float = 4.7  # Nm s/rad at steady state
    saturation: tuple[float, float] = (82.0, 84.0)  # Nm
    torque_at_1rad_7p5: float = 24.0  # Nm at 1 rad error and +7.5 rad/s
    rise_s: float = 0.025  # 63 % rise of the step response
    overshoot: float = 0.24
    natural_hz: float = 12.8  # second-order fit of the error response
    damping: float = 0.4
    delay_s: float = 0.002

    def frequency_response(self, freq_hz: float) -> tuple[float, float]:
        """(gain, phase in degrees) of the second-order-plus-delay fit at freq_hz."""
        s = 2j * math.pi * freq_hz
        wn = 2 * math.pi * self.natural_hz
        g = wn ** 2 / (s ** 2 + 2 * self.damping * wn * s + wn ** 2) * np.exp(-s * self.delay_s)
        return abs(g), math.degrees(np.angle(g))


TARGETS = DriveTargets()


def torque_trace(actuator: Actuator, q_target: np.ndarray, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """Torque of env 0, joint 0 of a freshly reset actuator driven through the given per-step sequences."""
    actuator.reset(torch.tensor([0]))
    shape = (actuator.num_envs, actuator.num_joints)
    out = np.empty(len(q_target))
    for k in range(len(q_target)):
        out[k] = float(actuator.compute(torch.full(shape, float(q_target[k])), torch.full(shape, float(q[k])),
                                        torch.full(shape, float(qd[k])))[0, 0])
    return out


def rise_and_overshoot(signal: np.ndarray, dt: float) -> tuple[float, float]:
    """(63 % rise time in s, overshoot fraction) of a step response sampled at the middle of dt intervals."""
    final = float(np.mean(signal[-len(signal) // 4:]))
    t = (np.arange(len(signal)) + 0.5) * dt
    k = int(np.argmax(signal >= 0.632 * final))
    rise = t[0] if k == 0 else float(np.interp(0.632 * final, signal[k - 1: k + 1], t[k - 1: k + 1]))
    return rise, float(signal.max() / final - 1.0)


def step_response(actuator: Actuator, amplitude: float = 0.2, duration: float = 0.3,
                  settle: float = 0.05) -> tuple[float, float]:
    """(63 % rise time in s, overshoot) of the torque after a target step at t = 0, joint locked at 0."""
    pre, n = round(settle / actuator.dt), round(duration / actuator.dt)
    target = np.concatenate([np.zeros(pre), np.full(n, amplitude)])
    zero = np.zeros(pre + n)
    return rise_and_overshoot(torque_trace(actuator, target, zero, zero)[pre:], actuator.dt)


def closed_loop_step(actuator: Actuator, inertia: float, amplitude: float = 0.2,
                     duration: float = 0.6) -> tuple[float, float]:
    """(63 % rise time in s, overshoot) of the position of a free link of inertia after a target step."""
    n = round(duration / actuator.dt)
    q, _, _ = run_rig(actuator, Links.free(inertia), torch.full((n, 1), amplitude, dtype=torch.float64))
    # q[k] is the state at the start of step k; shift by half a step to the rise_and_overshoot convention
    return rise_and_overshoot(q[1:, 0].numpy(), actuator.dt)[0] - 0.5 * actuator.dt, float(q.max() / amplitude - 1)


def frequency_response(actuator: Actuator, freq_hz: float, amplitude: float = 0.1) -> tuple[float, float]:
    """(gain relative to TARGETS.stiffness, phase in degrees) of the torque for a sine target, joint locked."""
    dt = actuator.dt
    settle = max(0.3, 2.0 / freq_hz)
    measure = 4.0 / freq_hz
    n = round((settle + measure) / dt)
    t = (np.arange(n) + 0.5) * dt
    zero = np.zeros(n)
    tau = torque_trace(actuator, amplitude * np.sin(2 * math.pi * freq_hz * np.arange(n) * dt), zero, zero)
    keep = t >= settle
    w = 2 * math.pi * freq_hz * t[keep]
    basis = np.stack([np.sin(w), np.cos(w), np.ones_like(w)], axis=1)
    (a, b, _), *_ = np.linalg.lstsq(basis, tau[keep], rcond=None)
    return math.hypot(a, b) / (TARGETS.stiffness * amplitude), math.degrees(math.atan2(b, a))


def steady_torque(actuator: Actuator, error: float, velocity: float, duration: float = 0.3) -> float:
    """Torque after the joint has moved at constant velocity with a constant position error for duration."""
    n = round(duration / actuator.dt)
    q = velocity * np.arange(n) * actuator.dt
    return float(torque_trace(actuator, q + error, q, np.full(n, velocity))[-1])
