"""Per-step damage and recovery quantities of a batch of episodes, and their per-episode summaries."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np
import torch

from legged_fall.evaluation import landing

IMPULSE_FLOOR = 0.05  # N s; base impulses below this are not expected to damage the base (paper)

# The fall part: the drives catch the fall in it, the stand-up comes after (the shipped policy's successes rise above
# 0.45 m for good 1.2-2.6 s, p10-p90, after the drives come back); the paper compares the damage "during the fall"
FALL_PART_S = 1.0
# the parts of an episode the damage figures are computed over: (name in summary.json, heading)
PARTS = (("whole_episode", "whole episode"),
         ("controlled_part", "controlled part (the steps after the actuators come back)"),
         ("fall_part", f"fall (the first {FALL_PART_S:g} s after the actuators come back: the drives catch the fall)"))
# windows (from_s, to_s] of time after the actuators come back: the catch, the righting on the ground, the stand, the
# rest; where in the episode a controller's damage lies, beside freeze's and damp's
WINDOWS_S = ((0.0, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, math.inf))


def window_steps(window: tuple[float, float], policy_dt: float) -> tuple[float, float]:
    """(from, to] of a window of WINDOWS_S in controlled steps, the first controlled step counting 1."""
    return tuple(math.inf if math.isinf(s) else round(s / policy_dt) for s in window)


def window_label(from_s: float, to_s: float | None) -> str:
    """A window of WINDOWS_S (to_s inf or None: to the horizon) as a table heading."""
    return f"after {from_s:g} s" if to_s is None or math.isinf(to_s) else f"{from_s:g}-{to_s:g} s"


@dataclass
class EpisodeBatch:
    """Time series (episodes, steps) and per-episode values of one controller's evaluation."""

    base_impulse: np.ndarray  # N s of base contact impulse in each policy step
    base_acc: np.ndarray  # m/s^2, magnitude of the base COM acceleration averaged over the policy step
    joint_force: np.ndarray  # N, largest internal force over all joints within the policy step
    leg_joint_force: np.ndarray  # N, the same over the leg joints: the arm's own peaks apart (ANYmal C: all joints)
    base_height: np.ndarray  # m
    active: np.ndarray  # whether the actuators were enabled in the step
    mean_abs_torque: np.ndarray  # (episodes, joints) Nm, over the steps with the actuators enabled
    episode_return: np.ndarray  # (episodes,) undiscounted sum of the task's rewards
    success: np.ndarray  # (episodes,) bool
    landing_gravity_z: np.ndarray  # (episodes,) projected gravity z when the actuators came back (NaN: never)
    landing: np.ndarray  # (episodes,) int8 landing class of landing_gravity_z (landing.BELLY, SIDE, BACK, NONE)
    final_gravity_z: np.ndarray  # (episodes,) projected gravity z at the horizon

    @staticmethod
    def concatenate(batches: list[EpisodeBatch]) -> EpisodeBatch:
        names = [f.name for f in fields(EpisodeBatch)]
        return EpisodeBatch(**{n: np.concatenate([getattr(b, n) for b in batches]) for n in names})

    def save(self, path) -> None:
        np.savez_compressed(path, **{f.name: getattr(self, f.name) for f in fields(self)})


class Recorder:
    """Collects the per-step quantities of env while every env runs one episode from a common start.

    Create it right after env.reset(), before the first env.step.
    """

    def __init__(self, env) -> None:
        self.env = env
        self.rows: dict[str, list[torch.Tensor]] = {k: [] for k in ("base_impulse", "base_acc", "joint_force",
                                                                     "leg_joint_force", "base_height", "active")}
        self.legs = env.robot.columns("legs")
        self.abs_torque = torch.zeros(env.num_envs, env.num_joints, device=env.device)
        self.active_steps = torch.zeros(env.num_envs, device=env.device)
        self.episode_return = torch.zeros(env.num_envs, device=env.device)
        self.success = None
        self.final_gz = torch.full((env.num_envs,), float("nan"), device=env.device)
        # the episodes' disabled periods (at the horizon the env has already reset to the next episode's)
        self.disabled_steps = env.disabled_steps.clone()
        self.base_mass = env.damage.masses[:, 0].clone()  # this episode's randomised base mass
        self.steps = 0  # policy steps recorded
        self.landing_gz = torch.full((env.num_envs,), float("nan"), device=env.device)
        self.landed = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
        self._record_landing(None)

    def _record_landing(self, ended: torch.Tensor | None) -> None:
        """Keep the base orientation of the envs whose drives act from the coming step on, for the first time.

        At the start (self.steps = 0) these are the episodes with the actuators on from step 0.
        """
        env = self.env
        onset = (self.disabled_steps == self.steps) & ~self.landed
        if ended is not None:
            onset[ended] = False  # already reset: the state would be the next episode's start
        self.landing_gz[onset] = env.projected_gravity[onset, 2]
        self.landed |= onset

    def record(self, reward: torch.Tensor, extras: dict) -> None:
        """Call after each env.step; reads the step's quantities before the env's own reset runs over them."""
        env = self.env
        active = self.steps >= self.disabled_steps  # whether the drives acted in the step just taken
        self.steps += 1
        self.rows["base_impulse"].append(env.damage.base_impulse)
        self.rows["base_acc"].append(env.damage.net_force[:, 0].norm(dim=-1) / self.base_mass)
        self.rows["joint_force"].append(env.damage.peak_joint_force.max(dim=-1).values)
        self.rows["leg_joint_force"].append(env.damage.peak_joint_force[:, self.legs].max(dim=-1).values)
        height = env.base_height.clone()
        end = extras.get("episode_end")
        if end is not None:  # the env has already reset these: take their state at the horizon
            height[end["env_ids"]] = end["final_base_height"]
            if self.success is None:
                self.success = torch.zeros(env.num_envs, dtype=torch.bool, device=env.device)
            self.success[end["env_ids"]] = end["success"]
            self.final_gz[end["env_ids"]] = end["final_gravity_z"]
        self._record_landing(None if end is None else end["env_ids"])
        self.rows["base_height"].append(height)
        self.rows["active"].append(active)
        self.abs_torque += env.torques.abs() * active.unsqueeze(-1)
        self.active_steps += active.float()
        self.episode_return += reward

    def batch(self) -> EpisodeBatch:
        series = {k: torch.stack(v, dim=1).cpu().numpy() for k, v in self.rows.items()}
        mean_torque = (self.abs_torque / self.active_steps.clamp(min=1).unsqueeze(-1)).cpu().numpy()
        success = np.zeros(self.env.num_envs, bool) if self.success is None else self.success.cpu().numpy()
        gz = self.landing_gz.cpu().numpy()
        return EpisodeBatch(**series, mean_abs_torque=mean_torque, episode_return=self.episode_return.cpu().numpy(),
                            success=success, landing_gravity_z=gz, landing=landing.classify(gz),
                            final_gravity_z=self.final_gz.cpu().numpy())


def _mean(values: np.ndarray) -> float | None:
    values = values[~np.isnan(values)]
    return float(values.mean()) if values.size else None


def _percentile(values: np.ndarray, q: float) -> float | None:
    values = values[~np.isnan(values)]
    return float(np.percentile(values, q)) if values.size else None


def _max(values: np.ndarray) -> float | None:
    values = values[~np.isnan(values)]
    return float(values.max()) if values.size else None


def _peaks(x: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(episodes,) largest x over the masked steps; NaN for an episode without any."""
    peak = np.where(mask, x, -np.inf).max(axis=1)
    return np.where(mask.any(axis=1), peak, np.nan)


def damage_figures(b: EpisodeBatch, mask: np.ndarray) -> dict:
    """The paper's damage figures over the (episode, step) samples in mask.

    Per-episode figures (peaks, sums) are taken over each episode's masked steps; an episode without any
    masked step counts 0 in the impulse sum and is left out of the other per-episode figures. A figure with
    no sample at all is None.
    """
    mask = np.asarray(mask, dtype=bool)
    impulse = b.base_impulse[mask]
    hits = impulse[impulse >= IMPULSE_FLOOR]
    acc = b.base_acc[mask]
    peak_impulse = _peaks(b.base_impulse, mask)
    peak_acc = _peaks(b.base_acc, mask)
    peak_force = _peaks(b.joint_force, mask)
    peak_leg_force = _peaks(b.leg_joint_force, mask)
    rows = mask.any(axis=1)
    force = np.where(mask, b.joint_force, np.nan)[rows]
    p95_force = np.nanpercentile(force, 95, axis=1) if rows.any() else np.array([])
    cols = mask.any(axis=0)
    acc_t = np.where(mask, b.base_acc, np.nan)[:, cols]
    p95_acc_t = np.nanpercentile(acc_t, 95, axis=0) if cols.any() else np.array([])
    return {
        "steps": int(mask.sum()),
        "base_impulse_sum_mean_Ns": float(np.where(mask, b.base_impulse, 0.0).sum(axis=1).mean()),
        "base_impulse_steps_over_floor": int(hits.size),
        "base_impulse_over_floor_mean_Ns": float(hits.mean()) if hits.size else 0.0,
        "peak_base_impulse_mean_Ns": _mean(peak_impulse),
        "peak_base_impulse_p95_Ns": _percentile(peak_impulse, 95),
        "base_acc_mean_ms2": _mean(acc),
        "base_acc_p95_ms2": _percentile(acc, 95),
        "base_acc_p95_peak_over_time_ms2": _max(p95_acc_t),
        "peak_base_acc_mean_ms2": _mean(peak_acc),
        "peak_base_acc_max_ms2": _max(peak_acc),
        "peak_joint_force_mean_N": _mean(peak_force),
        "peak_joint_force_p95_N": _percentile(peak_force, 95),
        "peak_leg_joint_force_mean_N": _mean(peak_leg_force),
        "joint_force_p95_in_fall_mean_N": _mean(p95_force),
    }


def base_acc_by_window(b: EpisodeBatch, policy_dt: float) -> list[dict]:
    """Base acceleration (mean, p95 over the steps) in each window of WINDOWS_S (to_s None: to the horizon); None
    where a window has no step."""
    controlled = b.active.astype(bool)
    steps_since_on = np.cumsum(controlled, axis=1)
    out = []
    for window in WINDOWS_S:
        lo, hi = window_steps(window, policy_dt)
        acc = b.base_acc[controlled & (steps_since_on > lo) & (steps_since_on <= hi)]
        out.append({"from_s": window[0], "to_s": None if math.isinf(window[1]) else window[1], "steps": int(acc.size),
                    "mean_ms2": _mean(acc), "p95_ms2": _percentile(acc, 95)})
    return out


DISABLED_BIN_S = 0.3  # width of the bins of success_by_disabled_period


def success_by_disabled_period(active: np.ndarray, success: np.ndarray, policy_dt: float,
                               bin_s: float = DISABLED_BIN_S) -> list[dict]:
    """Success per bin of the time the actuators stayed off at the start ((from_s, to_s] in bin_s steps): a fall
    whose drives come back late leaves less of the horizon to stand up in. Episodes whose drives never came back
    are left out."""
    came_back = active.any(axis=1)
    off_s = active.argmax(axis=1)[came_back] * policy_dt
    ok = success[came_back]
    # bins (from_s, to_s], so that the range's top (1.5 s) closes the last bin; the first holds 0 too;
    # the tolerance because 0.6 s / 0.3 s is 1.999... in floating point
    index = np.maximum(np.ceil(off_s / bin_s - 1e-9).astype(int) - 1, 0)
    out = []
    for i in range(int(index.max()) + 1 if len(index) else 0):
        mask = index == i
        n, k = int(mask.sum()), int(ok[mask].sum())
        out.append({"from_s": round(i * bin_s, 3), "to_s": round((i + 1) * bin_s, 3), "episodes": n,
                    "successes": k, "success_rate": k / n if n else None})
    return out


def summarize(b: EpisodeBatch, leg_columns: slice, policy_dt: float, min_base_height: float) -> dict:
    """The paper's figures of one controller: outcome, damage over the whole episode, its controlled part and
    the fall part of that, the base acceleration by time after the drives come back, success per landing class and
    per disabled period; leg_columns (robot.columns("legs")) pick the leg drives' torques, policy_dt is the step of
    the time series.

    failed_standing_rate is the share of episodes that failed with the base above min_base_height (the success
    criterion's) at the horizon: for the recovery task, robots that stood up but still moved."""
    controlled = b.active.astype(bool)
    steps_since_on = np.cumsum(controlled, axis=1)  # the drives stay on once back: 1 at their first step
    masks = {"whole_episode": np.ones_like(controlled), "controlled_part": controlled,
             "fall_part": controlled & (steps_since_on <= round(FALL_PART_S / policy_dt))}
    return {
        "episodes": int(len(b.success)),
        "success_rate": float(b.success.mean()),
        "failed_standing_rate": float((~b.success & (b.base_height[:, -1] > min_base_height)).mean()),
        "episode_return_mean": float(b.episode_return.mean()),
        "mean_abs_torque_Nm": b.mean_abs_torque.mean(axis=0).round(3).tolist(),
        "mean_abs_leg_torque_Nm": float(b.mean_abs_torque[:, leg_columns].mean()),
        "final_base_height_mean_m": float(b.base_height[:, -1].mean()),
        **{part: damage_figures(b, masks[part]) for part, _ in PARTS},
        "base_acc_by_window": base_acc_by_window(b, policy_dt),
        "landing": landing.success_by_landing(b.landing, b.success, b.final_gravity_z),
        "disabled_period": success_by_disabled_period(masks["controlled_part"], b.success, policy_dt),
    }
