"""Per-step damage and recovery quantities of a batch of episodes, and their per-episode summaries."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import torch

IMPULSE_FLOOR = 0.05  # N s; base impulses below this are not expected to damage the base (paper)


@dataclass
class EpisodeBatch:
    """Time series (episodes, steps) and per-episode values of one controller's evaluation."""

    base_impulse: np.ndarray  # N s of base contact impulse in each policy step
    base_acc: np.ndarray  # m/s^2, magnitude of the base COM acceleration averaged over the policy step
    joint_force: np.ndarray  # N, largest internal force over all joints within the policy step
    base_height: np.ndarray  # m
    active: np.ndarray  # whether the actuators were enabled in the step
    mean_abs_torque: np.ndarray  # (episodes, joints) Nm, over the steps with the actuators enabled
    episode_return: np.ndarray  # (episodes,) undiscounted sum of the task's rewards
    success: np.ndarray  # (episodes,) bool

    @staticmethod
    def concatenate(batches: list[EpisodeBatch]) -> EpisodeBatch:
        names = [f.name for f in fields(EpisodeBatch)]
        return EpisodeBatch(**{n: np.concatenate([getattr(b, n) for b in batches]) for n in names})

    def save(self, path) -> None:
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in fields(self)})


class Recorder:
    """Collects the per-step quantities of env while every env runs one episode from a common start."""

    def __init__(self, env) -> None:
        self.env = env
        self.rows: dict[str, list[torch.Tensor]] = {k: [] for k in ("base_impulse", "base_acc", "joint_force",
                                                                     "base_height", "active")}
        self.abs_torque = torch.zeros(env.num_envs, env.num_joints, device=env.device)
        self.active_steps = torch.zeros(env.num_envs, device=env.device)
        self.episode_return = torch.zeros(env.num_envs, device=env.device)
        self.success = None

    def record(self, reward: torch.Tensor, extras: dict) -> None:
        """Call after each env.step; reads the step's quantities before the env's own reset runs over them."""
        env = self.env
        active = env.actuators_enabled_last_step | (env.episode_length_buf == 0)  # a reset env ended its episode
        self.rows["base_impulse"].append(env.last_base_impulse.clone())
        self.rows["base_acc"].append(env.net_force[:, 0].norm(dim=-1) / env.masses[:, 0])
        self.rows["joint_force"].append(env.peak_joint_force.max(dim=-1).values)
        height = env.base_height.clone()
        end = extras.get("episode_end")
        if end is not None:  # the env has already reset these: take their state at the horizon
            height[end["env_ids"]] = end["final_base_height"]
            if self.success is None:
                self.success = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
            self.success[end["env_ids"]] = end["success"]
        self.rows["base_height"].append(height)
        self.rows["active"].append(active)
        self.abs_torque += env.torques.abs() * active.unsqueeze(-1)
        self.active_steps += active.float()
        self.episode_return += reward

    def batch(self) -> EpisodeBatch:
        series = {k: torch.stack(v, dim=1).cpu().numpy() for k, v in self.rows.items()}
        mean_torque = (self.abs_torque / self.active_steps.clamp(min=1).unsqueeze(-1)).cpu().numpy()
        success = np.zeros(self.env.num_envs, bool) if self.success is None else self.success.cpu().numpy()
        return EpisodeBatch(**series, mean_abs_torque=mean_torque, episode_return=self.episode_return.cpu().numpy(),
                            success=success)


def summarize(b: EpisodeBatch) -> dict:
    """The paper's figures of one controller."""
    hits = b.base_impulse[b.base_impulse >= IMPULSE_FLOOR]
    peak_impulse = b.base_impulse.max(axis=1)
    peak_acc = b.base_acc.max(axis=1)
    peak_force = b.joint_force.max(axis=1)
    p95_force = np.percentile(b.joint_force, 95, axis=1)
    p95_acc_t = np.percentile(b.base_acc, 95, axis=0)
    return {
        "episodes": int(len(b.success)),
        "success_rate": float(b.success.mean()),
        "episode_return_mean": float(b.episode_return.mean()),
        "base_impulse_steps_over_floor": int(hits.size),
        "base_impulse_over_floor_mean_Ns": float(hits.mean()) if hits.size else 0.0,
        "peak_base_impulse_mean_Ns": float(peak_impulse.mean()),
        "peak_base_impulse_p95_Ns": float(np.percentile(peak_impulse, 95)),
        "base_acc_mean_ms2": float(b.base_acc.mean()),
        "base_acc_p95_peak_over_time_ms2": float(p95_acc_t.max()),
        "peak_base_acc_mean_ms2": float(peak_acc.mean()),
        "peak_base_acc_max_ms2": float(peak_acc.max()),
        "peak_joint_force_mean_N": float(peak_force.mean()),
        "peak_joint_force_p95_N": float(np.percentile(peak_force, 95)),
        "joint_force_p95_in_fall_mean_N": float(p95_force.mean()),
        "mean_abs_torque_Nm": b.mean_abs_torque.mean(axis=0).round(3).tolist(),
        "mean_abs_leg_torque_Nm": float(b.mean_abs_torque[:, :12].mean()),
        "final_base_height_mean_m": float(b.base_height[:, -1].mean()),
    }
