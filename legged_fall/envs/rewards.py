"""The paper's reward terms as _reward_<name> methods; a term is active when its config scale is non-zero.

A task with terms of its own subclasses RecoveryRewards beside its config and names the subclass in
rewards.terms_class; rewards.task_window_terms lists the terms that count only in the task window.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch

from legged_fall.configs.base_config import to_dict
from legged_fall.envs.joint_turns import match_joints
from legged_fall.utils.in_flight import InFlight

if TYPE_CHECKING:
    from legged_fall.envs.fall_recovery_env import FallRecoveryEnv


def capped_excess(value: torch.Tensor, threshold: float, cap: float) -> torch.Tensor:
    """The part of value above threshold, at most cap: the damage hinges leave ordinary loads free and keep single
    impacts from making the term heavy-tailed."""
    return (value - threshold).clamp(min=0.0, max=cap)


def target_excess(env: FallRecoveryEnv) -> torch.Tensor:
    """(N, J) how far each joint's drive target lies past its stops (rad); 0 inside the range."""
    low, high = env.joint_limits[:, 0], env.joint_limits[:, 1]
    return (env.joint_targets - high).clamp(min=0.0) + (low - env.joint_targets).clamp(min=0.0)


class RecoveryRewards(InFlight):
    """Sums the active terms, each scaled by its weight times the policy step, and keeps per-term episode sums."""

    in_flight = ("episode_sums",)

    def __init__(self, env: FallRecoveryEnv) -> None:
        self.env = env
        self.cfg = env.cfg.rewards
        scales = to_dict(self.cfg.scales)
        missing = [name for name in scales if not hasattr(self, f"_reward_{name}")]
        if missing:
            known = sorted(m[len("_reward_"):] for m in dir(self) if m.startswith("_reward_"))
            raise ValueError(f"reward scale(s) {missing} have no _reward_<name> term; known terms: {known}")
        unknown = sorted(set(self.cfg.task_window_terms) - set(scales))
        if unknown:
            raise ValueError(f"rewards.task_window_terms {unknown} have no scale in rewards.scales: {sorted(scales)}")
        gated = self.cfg.upright_gated_terms
        unknown = sorted(set(gated) - set(scales))
        if unknown:
            raise ValueError(f"rewards.upright_gated_terms {unknown} have no scale in rewards.scales: {sorted(scales)}")
        ramped = env.curriculum.ramped_scales()
        unknown = sorted(set(ramped) - set(scales))
        if unknown:
            raise ValueError(f"curriculum.damage_ramp.scales {unknown} are not reward terms; known terms: "
                             f"{sorted(scales)}")
        # a term at 0 that the ramp raises is active from the first step (its ramped scale is 0 until the ramp starts)
        self.scales = {name: scale for name, scale in scales.items() if scale != 0 or ramped.get(name, 0) != 0}
        self.unit = env.dt * self.cfg.return_scale
        self.window_terms = frozenset(self.cfg.task_window_terms) & self.scales.keys()  # the active ones
        self.gated_terms = frozenset(gated)
        self.terms = {name: getattr(self, f"_reward_{name}") for name in self.scales}
        if "stop_pressing" in self.scales:
            self.stop_joints = match_joints(self.cfg.stop_pressing_joints, env.robot.joint_names,
                                            "rewards.stop_pressing_joints").to(env.device)
        self.task_window_steps = int(round(self.cfg.task_window_s / env.dt))
        self.episode_sums = {name: torch.zeros(env.num_envs, device=env.device) for name in self.scales}

    def in_task_window(self) -> torch.Tensor:
        """(N,) whether the step just taken lies in the last task_window_s of the episode."""
        return self.env.episode_length_buf > self.env.max_episode_length - self.task_window_steps

    def compute(self) -> torch.Tensor:
        """(N,) reward of the step just taken; zero while the actuators are disabled.

        Task terms count fully in the task window and with the curriculum's dense weight before it; the
        upright-gated terms are multiplied by the base's uprightness, max(0, -g_b . e_z); the curriculum's
        light penalties and damage ramp set their terms' scales.
        """
        enabled = self.env.actuators_enabled_last_step.float()
        dense = self.env.curriculum.value("dense_task_weight")
        window = self.in_task_window().float() * (1.0 - dense) + dense
        upright = torch.clamp(-self.env.projected_gravity[:, 2], min=0.0) if self.gated_terms else None
        total = torch.zeros(self.env.num_envs, device=self.env.device)
        for name, term in self.terms.items():
            value = term() * (self.env.curriculum.term_scale(name, self.scales[name]) * self.unit) * enabled
            if name in self.window_terms:
                value = value * window
            if name in self.gated_terms:
                value = value * upright
            self.episode_sums[name] += value
            total += value
        return total

    def reset(self, env_ids: torch.Tensor) -> dict[str, torch.Tensor]:
        """Per-term episode sums of env_ids (for logging), then zero them."""
        sums = {}
        for name, values in self.episode_sums.items():
            sums[name] = values[env_ids].clone()
            values[env_ids] = 0.0
        return sums

    # -- time-variant task terms ---------------------------------------------------------------
    def _reward_stand_joint_position(self) -> torch.Tensor:
        env = self.env
        # about the same whole turn as the actions: a wound turning joint in the target pose is in the target pose
        target = env.target_joint_pos + (env.joint_reference - env.default_joint_pos)
        err = torch.sum((target - env.joint_pos) ** 2, dim=-1)
        return torch.exp(-err / (self.cfg.sigma_joint_pos * env.num_joints))

    def _reward_base_height(self) -> torch.Tensor:
        shortfall = torch.clamp(self.cfg.target_base_height - self.env.base_height, min=0.0)
        return torch.exp(-(shortfall**2) / self.cfg.sigma_base_height)

    def _reward_base_orientation(self) -> torch.Tensor:
        return -self.env.projected_gravity[:, 2]  # -g_b . e_z: +1 upright, -1 upside-down

    def _reward_joint_stillness(self) -> torch.Tensor:
        # bounded, unlike the joint_velocity penalty, so a wrist chattering at 1.4 rad/s costs a share of the
        # task reward instead of 1e-5 of it; per joint, so each joint that comes to rest earns its part; only
        # with the base above the success height, so a robot lying still earns nothing
        env = self.env
        still = torch.exp(-env.joint_vel.square() / self.cfg.sigma_joint_vel).mean(dim=-1)
        return still * (env.base_height > env.cfg.success.min_base_height)

    def _reward_stop_pressing(self) -> torch.Tensor:
        # the rest most failed falls end in: the hips splayed on their abduction stops, their drive targets past them.
        # Only in the task window, whatever the curriculum's dense weight: the successes press them while righting
        return torch.sum(target_excess(self.env)[:, self.stop_joints], dim=-1) * self.in_task_window()

    # -- time-invariant damage terms over the set B ----------------------------------------------
    def _reward_body_collision(self) -> torch.Tensor:
        return torch.sum(self.env.damage.contact_impulse.square().sum(-1), dim=-1)

    def _reward_momentum_change(self) -> torch.Tensor:
        return torch.sum(self.env.damage.net_force.norm(dim=-1), dim=-1)

    def _reward_body_yank(self) -> torch.Tensor:
        damage = self.env.damage
        return torch.sum((damage.net_impulse - damage.last_net_impulse).square().sum(-1), dim=-1)

    def _reward_joint_internal_force(self) -> torch.Tensor:
        # linear and capped: the squeezes of self-contact reach 20-30 kN and would outweigh everything else
        cfg = self.cfg
        excess = capped_excess(self.env.damage.peak_joint_force, cfg.joint_force_threshold, cfg.joint_force_cap)
        return torch.sum(excess / 1000.0, dim=-1)

    def _reward_base_acceleration(self) -> torch.Tensor:
        # a hinge on the evaluated quantity: the catch and the righting push the base at 10-20 m/s^2 where freeze's
        # p95 is 3.8; capped because single impacts reach 250 m/s^2
        return capped_excess(self.env.damage.base_acceleration, self.cfg.base_acc_threshold, self.cfg.base_acc_cap)

    # -- smoothness terms ----------------------------------------------------------------------
    def _reward_action_rate(self) -> torch.Tensor:
        return torch.sum((self.env.actions - self.env.last_actions) ** 2, dim=-1)

    def _reward_joint_velocity(self) -> torch.Tensor:
        return torch.sum(self.env.joint_vel**2, dim=-1)

    def _reward_torques(self) -> torch.Tensor:
        return torch.sum(self.env.torques**2, dim=-1)

    def _reward_joint_acceleration(self) -> torch.Tensor:
        return torch.sum(self.env.joint_acc**2, dim=-1)
