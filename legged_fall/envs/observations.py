"""Observation groups of the fall-recovery envs, returned as one TensorDict for rsl_rl's obs_groups.

policy            actor state with Gaussian noise: projected gravity, base angular velocity (base
                  frame), joint positions relative to the default stance (env.joint_reference: a turn on
                  for a wound turning joint), joint velocities, last action
state             the same terms without noise
privileged        foot contacts, body contacts (set B), base linear velocity (base frame), base height
mdp               time left in the episode, actuators-enabled flag, time left in the disabled phase
episode_progress  elapsed fraction of the episode, on its own (the paper's ablation configuration 3)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import torch
from tensordict import TensorDict

from legged_fall.utils.math import quat_rotate_inverse

if TYPE_CHECKING:
    from legged_fall.envs.fall_recovery_env import FallRecoveryEnv

CONTACT_THRESHOLD = 1.0  # N; a body touches something when its contact force exceeds this


def state_terms(env: FallRecoveryEnv) -> dict[str, torch.Tensor]:
    """The actor's state terms, noiseless."""
    return {
        "projected_gravity": env.projected_gravity,
        "base_ang_vel": env.base_ang_vel,
        "joint_pos": env.joint_pos - env.joint_reference,
        "joint_vel": env.joint_vel,
        "actions": env.actions,
    }


def compute_observations(env: FallRecoveryEnv) -> TensorDict:
    """All observation groups for every environment."""
    cfg = env.cfg.observations
    terms = state_terms(env)
    state = torch.cat(list(terms.values()), dim=-1)
    if cfg.noise.enabled:
        noisy = [
            value + getattr(cfg.noise, name) * torch.randn(value.shape, generator=env.generator, device=env.device)
            if hasattr(cfg.noise, name) else value
            for name, value in terms.items()
        ]
        policy = torch.cat(noisy, dim=-1)
    else:
        policy = state
    s = env.sim.state
    foot_contact = s.foot_force.norm(dim=-1).float() > CONTACT_THRESHOLD
    body_contact = env.damage.contact_force.norm(dim=-1) > CONTACT_THRESHOLD
    base_lin_vel = quat_rotate_inverse(env.base_quat, s.base_lin_vel.float())
    privileged = torch.cat(
        [foot_contact.float(), body_contact.float(), base_lin_vel, s.base_pos[:, 2:3].float()], dim=-1
    )
    steps_left = (env.max_episode_length - env.episode_length_buf).float()
    disabled_left = (env.disabled_steps - env.episode_length_buf).clamp(min=0).float()
    mdp = torch.stack(
        [
            steps_left / env.max_episode_length,
            env.actuators_enabled.float(),
            disabled_left * env.dt,
        ],
        dim=-1,
    )
    progress = (env.episode_length_buf.float() / env.max_episode_length).unsqueeze(-1)
    groups = {"policy": policy, "state": state, "privileged": privileged, "mdp": mdp, "episode_progress": progress}
    clip = cfg.clip
    return TensorDict(
        {k: torch.clamp(v, -clip, clip) for k, v in groups.items()}, batch_size=[env.num_envs], device=env.device
    )
