"""Arm drive: joint PD with a random delay of its position command and per-episode random Coulomb joint friction."""

from __future__ import annotations

import torch

from legged_fall.actuators.ideal_pd import IdealPD


class DelayedFrictionPD(IdealPD):
    """IdealPD whose position target arrives a random whole number of physics steps late, with Coulomb friction.

    The delay is where it is on the robot: in the command that reaches the drive over the bus. The drive's
    own joint loop closes at its own high rate on its own encoder, so its damping acts on the current
    joint velocity; delaying the whole PD torque instead would put the damping a quarter period late on
    the light wrist joints and make them ring. Per episode (on reset) each env draws one delay in
    [delay_steps_range] (inclusive) and each of its joints a friction torque in friction_range, which the
    simulator's solver applies (joint_friction): as a torque f sign(qd) computed here once a physics step, it
    made a resting wrist chatter at the physics rate (qd +-0.07 rad/s every other step, its angle still), which
    fails the 0.01 rad/s stillness test. The envelope bounds the drive torque.
    """

    in_flight = ("friction", "delay_steps", "_targets", "_ptr", "_fresh")

    def __init__(self, num_envs: int, joint_names: tuple[str, ...], dt: float, device: torch.device | str,
                 kp: float, kd: float, torque_limit: float, velocity_limit: float,
                 stall_torque: float | None = None, friction_range: tuple[float, float] = (0.0, 0.0),
                 delay_steps_range: tuple[int, int] = (0, 0), generator: torch.Generator | None = None) -> None:
        super().__init__(num_envs, joint_names, dt, device, kp, kd, torque_limit, velocity_limit, stall_torque,
                         generator)
        if not 0 <= friction_range[0] <= friction_range[1]:
            raise ValueError(f"friction_range {friction_range} must be (low, high) with 0 <= low <= high (Nm)")
        if not 0 <= delay_steps_range[0] <= delay_steps_range[1]:
            raise ValueError(f"delay_steps_range {delay_steps_range} must be (low, high) whole steps, 0 <= low <= high")
        self.friction_range = (float(friction_range[0]), float(friction_range[1]))
        self.delay_steps_range = (int(delay_steps_range[0]), int(delay_steps_range[1]))
        self.friction = torch.zeros((num_envs, self.num_joints), device=self.device)
        self.delay_steps = torch.zeros(num_envs, dtype=torch.long, device=self.device)
        # ring buffer (depth, N, J) of position targets; _ptr is where the newest one is
        self._depth = self.delay_steps_range[1] + 1
        self._targets = torch.zeros((self._depth, num_envs, self.num_joints), device=self.device)
        self._ptr = 0
        self._env_rows = torch.arange(num_envs, device=self.device)
        # envs whose target history must be filled with their first target on the next step
        self._fresh = torch.ones(num_envs, dtype=torch.bool, device=self.device)
        self.reset(self._env_rows)

    @classmethod
    def from_config(cls, cfg, joint_names: tuple[str, ...], num_envs: int, dt: float, device,
                    generator: torch.Generator | None = None) -> DelayedFrictionPD:
        """IdealPD's config plus optional friction_range (Nm) and delay_steps_range (physics steps)."""
        return cls(num_envs, joint_names, dt, device, cfg.kp, cfg.kd, cfg.torque_limit, cfg.velocity_limit,
                   getattr(cfg, "stall_torque", None), tuple(getattr(cfg, "friction_range", (0.0, 0.0))),
                   tuple(getattr(cfg, "delay_steps_range", (0, 0))), generator)

    def reset(self, env_ids: torch.Tensor) -> None:
        """Draw new friction and delay; the first target of the new episode is taken as the one before it."""
        n = len(env_ids)
        low, high = self.friction_range
        self.friction[env_ids] = low + (high - low) * torch.rand((n, self.num_joints), device=self.device,
                                                                 generator=self.generator)
        low_steps, high_steps = self.delay_steps_range
        self.delay_steps[env_ids] = torch.randint(low_steps, high_steps + 1, (n,), device=self.device,
                                                  generator=self.generator)
        self._fresh[env_ids] = True

    @property
    def joint_friction(self) -> torch.Tensor:
        """(N, J) this episode's friction torques (Nm), for the solver."""
        return self.friction

    def compute(self, q_target: torch.Tensor, q: torch.Tensor, qd: torch.Tensor) -> torch.Tensor:
        self._ptr = (self._ptr + 1) % self._depth
        self._targets[self._ptr] = q_target
        fresh = self._fresh.nonzero().squeeze(1)
        if len(fresh) > 0:
            self._targets[:, fresh] = q_target[fresh]
            self._fresh[fresh] = False
        delayed = self._targets[(self._ptr - self.delay_steps) % self._depth, self._env_rows].to(q.dtype)
        tau = self.pd_torque(delayed, q, qd)
        return self.clip(tau, qd)
