"""Drives checked where they are used: the robot held by its actuators in the env, with fixed or random targets.

Every figure comes from the env's own step (physics, actuator models, randomisation), so a drive model
that is good open loop but rings on a light leg shows it here.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall.registry import make_cfgs, make_env

OSCILLATION_SPEED = 1.0  # rad/s: a joint whose RMS speed over the last window exceeds this is oscillating
WINDOW_S = 0.5  # s, the window at the end over which the RMS speed is taken
RANDOM_HOLD_S = 0.3  # s, random targets are held this long; the last one for the final second


@dataclass
class HoldResult:
    """Per-env outcome of a hold rollout."""

    window_rms_speed: torch.Tensor  # (N, J) rad/s, RMS joint speed over the last WINDOW_S
    final_speed: torch.Tensor  # (N, J) rad/s, |qd| at the end
    final_base_height: torch.Tensor  # (N,) m
    tracking_error: torch.Tensor  # (N,) rad, RMS of q* - q over every joint and step with the drives on
    # (N, J) rad/s |qd| and (N,) m base height at each time (s) asked for with record_s
    speed_at: dict[float, torch.Tensor] = field(default_factory=dict)
    base_height_at: dict[float, torch.Tensor] = field(default_factory=dict)
    peak_speed: torch.Tensor | None = None  # (N, J) rad/s, max |qd| from peak_from_s to the end, when asked for
    unstable_resets: int = 0  # envs the sim flagged unstable and reset during the rollout (0 expected)

    @property
    def oscillating(self) -> torch.Tensor:
        """(N,) whether any joint's RMS speed over the last window exceeds OSCILLATION_SPEED."""
        return (self.window_rms_speed > OSCILLATION_SPEED).any(dim=-1)

    @property
    def final_max_speed(self) -> torch.Tensor:
        """(N,) the fastest joint at the end, rad/s."""
        return self.final_speed.max(dim=-1).values


STANDING_START = [
    "env.init_state.base_height_range=[0.0, 0.0]",  # the sim lifts the robot onto its feet
    "env.init_state.roll_range=[0.0, 0.0]",
    "env.init_state.pitch_range=[0.0, 0.0]",
    "env.init_state.yaw_range=[0.0, 0.0]",
    "env.init_state.base_lin_vel_range=[0.0, 0.0]",
    "env.init_state.base_ang_vel_range=[0.0, 0.0]",
    "env.init_state.joint_pos_noise=0.0",
    "env.init_state.joint_vel_range=[0.0, 0.0]",
    "env.init_state.actuators_disabled_s=[0.0, 0.0]",
]


def hold_rollout(task: str, overrides: list[str], num_envs: int, duration_s: float, seed: int = 0,
                 random_targets: bool = False, record_s: tuple[float, ...] = (),
                 peak_from_s: float | None = None) -> HoldResult:
    """Run num_envs episodes of task for duration_s with the default pose (or random held targets) as target.

    Random targets are actions drawn uniformly in [-1, 1] and held RANDOM_HOLD_S each; the last draw is
    held for the final second, so that the end shows whether the drives settle on an arbitrary posture.
    record_s: times (s, multiples of the policy step, at most duration_s) at which the joint speeds and the
    base height are also kept; peak_from_s: the start (s) of the stretch over which the max |qd| is kept.
    """
    env_cfg, _ = make_cfgs(task, [f"env.env.num_envs={num_envs}", f"env.env.episode_length_s={duration_s + 1.0}",
                                  "env.observations.noise.enabled=false", "env.curriculum.steps=0", *overrides])
    env = make_env(task, env_cfg, seed=seed)
    steps = int(round(duration_s / env.dt))
    window = int(round(WINDOW_S / env.dt))
    hold = int(round(RANDOM_HOLD_S / env.dt))
    last_draw = steps - int(round(1.0 / env.dt))
    record_steps = {int(round(t / env.dt)): float(t) for t in record_s}
    if any(not 1 <= k <= steps for k in record_steps):
        raise ValueError(f"record_s {record_s} must lie in (0, duration_s = {duration_s}]")
    speed_at, base_height_at = {}, {}
    peak_from = None if peak_from_s is None else int(round(peak_from_s / env.dt))
    if peak_from is not None and not 1 <= peak_from <= steps:
        raise ValueError(f"peak_from_s {peak_from_s} must lie in (0, duration_s = {duration_s}]")
    peak = torch.zeros(num_envs, env.num_joints, device=env.device)
    generator = torch.Generator(device=env.device).manual_seed(seed + 7)
    actions = torch.zeros(num_envs, env.num_actions, device=env.device)
    speed_sq = torch.zeros(num_envs, env.num_joints, device=env.device)
    error_sq = torch.zeros(num_envs, device=env.device)
    error_count = torch.zeros(num_envs, device=env.device)
    with torch.inference_mode():
        env.reset()
        for k in range(steps):
            if random_targets and k % hold == 0 and k <= last_draw:
                actions = 2.0 * torch.rand(actions.shape, generator=generator, device=env.device) - 1.0
            env.step(actions)
            enabled = env.actuators_enabled_last_step.float()
            error_sq += enabled * (env.joint_targets - env.joint_pos).square().mean(dim=-1)
            error_count += enabled
            if k >= steps - window:
                speed_sq += env.joint_vel.square()
            if peak_from is not None and k + 1 >= peak_from:
                peak = torch.maximum(peak, env.joint_vel.abs())
            if k + 1 in record_steps:
                speed_at[record_steps[k + 1]] = env.joint_vel.abs().clone()
                base_height_at[record_steps[k + 1]] = env.base_height.clone()
    return HoldResult(
        window_rms_speed=torch.sqrt(speed_sq / window),
        final_speed=env.joint_vel.abs().clone(),
        final_base_height=env.base_height.clone(),
        tracking_error=torch.sqrt(error_sq / error_count.clamp(min=1.0)),
        speed_at=speed_at,
        base_height_at=base_height_at,
        peak_speed=None if peak_from is None else peak,
        unstable_resets=int(env.unstable_resets),
    )
