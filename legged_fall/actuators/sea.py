"""Physics-based series-elastic leg drive (ANYdrive-like): outer PD, inner torque loop, rotor and output spring."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import torch

from legged_fall.actuators.base import Actuator, torque_speed_limits


@dataclass(frozen=True)
class SEAParams:
    """Drive parameters, all reflected to the joint side of the gear, tuned to the facts sheet's drive targets.

    With the joint locked the torque loop is a second-order system with
    w_n^2 = (1 + kpt) k_s / J_r and 2 zeta w_n J_r = b + (1 + kpt) d_s + kdt k_s: the values below give
    12.8 Hz and zeta 0.40, plus the command delay (see resources/actuator_nets/README.md for the fit).
    """

    # Outer impedance: the steady-state stiffness the identified drive shows (85 Nm/rad). Its steady-state
    # velocity gain (4.7 Nm s/rad, target moving with the joint) is kd + b / (1 + kpt) + kp * command_delay:
    # the rotor's viscous loss and the delayed target add 0.48 and 0.34 to kd.
    kp: float = 85.0
    kd: float = 3.88
    # Command (bus) delay of the position target. The facts' second-order fit has 2 ms; 4 ms puts the 63 %
    # rise nearer the measured 25 ms while keeping the phase at 20 Hz within ~15 deg of that fit.
    command_delay: float = 0.004
    # Inner torque loop (the illustrative set of the facts sheet).
    kpt: float = 0.04
    kdt: float = 0.0085  # s
    rotor_inertia: float = 0.0483  # kg m^2; 0.05 of the illustrative set gives 12.6 Hz, this gives 12.8 Hz
    spring_stiffness: float = 300.0  # Nm/rad
    spring_damping: float = 0.05  # Nm s/rad; a little structural damping in the spring lifts zeta to 0.40
    rotor_damping: float = 0.5  # Nm s/rad, viscous loss of motor and gear
    coulomb_friction: float = 0.3  # Nm, within the facts' 0.1-0.5 Nm
    # Motor torque-speed curve: peak torque 83 Nm (the drive saturates near 82-84 Nm at the joint), and a
    # line from 110 Nm stall to 10 rad/s no-load that leaves ~24 Nm at 1 rad error and +7.5 rad/s.
    motor_peak_torque: float = 83.0
    motor_stall_torque: float = 110.0
    motor_max_speed: float = 10.0  # rad/s
    # Integration step of the rotor; 0.5 ms keeps the explicit update far inside its stability limit
    # (w_n h = 0.04, total damping x h / J_r = 0.03).
    substep: float = 0.0005

    @classmethod
    def from_overrides(cls, overrides: dict[str, float] | None) -> SEAParams:
        """The default parameters with some replaced by name (e.g. from a config dict)."""
        overrides = dict(overrides or {})
        unknown = set(overrides) - {f.name for f in fields(cls)}
        if unknown:
            raise ValueError(f"unknown SEA parameter(s) {sorted(unknown)}; valid names: "
                             f"{[f.name for f in fields(cls)]}")
        return cls(**overrides)


class SEADrive(Actuator):
    """Per-joint series-elastic drive simulator; returns the spring (output) torque averaged over each step.

    The rotor is integrated in substeps inside every physics step. The joint side is taken to move at
    constant velocity across the step (MuJoCo holds the torque over it), so the returned mean spring
    torque is the impulse the joint actually receives. With an envelope (peak, max_vel, stall) the
    output is clipped to the joint's rated torque-speed envelope, like every other leg model, so a
    policy meets the same limits whichever drive model runs; without one it is the raw spring torque.
    """

    in_flight = ("rotor_pos", "rotor_vel", "_targets", "_ptr", "_fresh")

    def __init__(self, num_envs: int, joint_names: tuple[str, ...], dt: float, device: torch.device | str,
                 params: SEAParams | None = None, envelope: tuple[float, float, float | None] | None = None) -> None:
        super().__init__(num_envs, joint_names, dt, device)
        self.params = params if params is not None else SEAParams()
        self.envelope = envelope
        p = self.params
        # the outer PD gains, which the freeze and damp baselines replace
        self.kp, self.kd = p.kp, p.kd
        self.num_substeps = max(1, math.ceil(dt / p.substep - 1e-9))
        self.h = dt / self.num_substeps
        # delay = whole_steps * dt + remainder: in each step the first substeps still see the target of
        # whole_steps + 1 steps ago, the rest the one of whole_steps ago
        whole_steps = int(p.command_delay / dt + 1e-9)
        remainder = p.command_delay - whole_steps * dt
        self._late_substeps = min(self.num_substeps, round(remainder / self.h))
        self._target_history = whole_steps + 2
        shape = (num_envs, self.num_joints)
        self.rotor_pos = torch.zeros(shape, device=self.device)
        self.rotor_vel = torch.zeros(shape, device=self.device)
        self._targets = torch.zeros((self._target_history, *shape), device=self.device)
        self._ptr = 0
        # envs whose rotor must be put at the joint (zero spring deflection) on their next step
        self._fresh = torch.ones(num_envs, dtype=torch.bool, device=self.device)

    @classmethod
    def from_config(cls, cfg, joint_names: tuple[str, ...], num_envs: int, dt: float, device,
                    generator: torch.Generator | None = None) -> SEADrive:
        """SEAParams defaults overridden by the optional dict cfg.sea_params, clipped to cfg's envelope."""
        envelope = (cfg.torque_limit, cfg.velocity_limit, getattr(cfg, "stall_torque", None))
        return cls(num_envs, joint_names, dt, device, SEAParams.from_overrides(getattr(cfg, "sea_params", None)),
                   envelope)

    def reset(self, env_ids: torch.Tensor) -> None:
        self._fresh[env_ids] = True

    def set_gains(self, kp: float, kd: float) -> None:
        self.kp, self.kd = float(kp), float(kd)

    def _start_fresh(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> None:
        """Unloaded spring and a settled command history for envs that were just reset."""
        ids = self._fresh.nonzero().squeeze(1)
        if len(ids) == 0:
            return
        self.rotor_pos[ids] = q[ids]
        self.rotor_vel[ids] = qd[ids]
        self._targets[:, ids] = q_target[ids]
        self._fresh[ids] = False

    def _substep(self, target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        """Advance the rotor by one substep; returns the spring torque at its start."""
        p, h = self.params, self.h
        deflection_rate = self.rotor_vel - qd
        tau_s = p.spring_stiffness * (self.rotor_pos - q) + p.spring_damping * deflection_rate
        tau_ref = self.kp * (target - q) - self.kd * qd
        # dtau_s/dt from the spring's deflection rate: a drive differentiates its measured deflection
        tau_m = tau_ref + p.kpt * (tau_ref - tau_s) - p.kdt * p.spring_stiffness * deflection_rate
        lower, upper = torque_speed_limits(self.rotor_vel, p.motor_peak_torque, p.motor_max_speed,
                                           p.motor_stall_torque)
        tau_m = torch.clamp(tau_m, lower, upper)
        vel = self.rotor_vel + h * (tau_m - tau_s - p.rotor_damping * self.rotor_vel) / p.rotor_inertia
        # Coulomb friction as an impulse that may stop the rotor but never reverse it, so it sticks
        # without the chatter of a sign() term
        friction_dv = h * p.coulomb_friction / p.rotor_inertia
        self.rotor_vel = torch.sign(vel) * (vel.abs() - friction_dv).clamp(min=0.0)
        self.rotor_pos = self.rotor_pos + h * self.rotor_vel
        return tau_s

    def compute(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        out_dtype = q.dtype
        q_target, q, qd = (x.to(self.rotor_pos.dtype) for x in (q_target, q, qd))
        self._start_fresh(q_target, q, qd)
        self._ptr = (self._ptr + 1) % self._target_history
        self._targets[self._ptr] = q_target
        older = self._targets[(self._ptr - self._target_history + 1) % self._target_history]
        newer = self._targets[(self._ptr - self._target_history + 2) % self._target_history]
        tau_sum = torch.zeros_like(q)
        for i in range(self.num_substeps):
            target = older if i < self._late_substeps else newer
            tau_sum += self._substep(target, q + qd * (i * self.h), qd)
        tau = tau_sum / self.num_substeps
        if self.envelope is not None:
            tau = torch.clamp(tau, *torque_speed_limits(qd, *self.envelope))
        return tau.to(out_dtype)
