"""Where the peak joint internal forces of a policy come from, next to freeze's and damp's on the same falls.

(a) per controller, the peak joint internal force of each episode's controlled part over the leg joints and over
    the arm joints (mean and p95); (b) for the policy, the joint that carries each episode's peak; (c) for the
    policy's episodes with a shoulder joint above --shoulder_force, the contacts on the arm links at the first such
    step: with the robot's own links (the folded arm pressed on itself, left out of the damage rewards) or the ground;
    (d) per controller, the legs' peak in windows of time after the drives come back (is the excess the fall, the
    righting on the ground or the stand?).

    python -m benchmarks.joint_force_sources [--checkpoint resources/policies/alma_recover/model.pt]
        [--episodes 256] [--seed 7] [--shoulder_force 4000]
"""

from __future__ import annotations

import copy
from collections import Counter

import mujoco
import numpy as np
import torch

from benchmarks.common import (
    TASK,
    arm_body_ids,
    arm_contacts,
    body_pair_name,
    episode_peaks,
    parse_and_load,
    policy_analysis_parser,
)
from legged_fall.evaluation.cli import build_baseline
from legged_fall.evaluation.controllers import PolicyController
from legged_fall.evaluation.metrics import WINDOWS_S, window_label, window_steps
from resources.robots import alma

SHOULDER_JOINTS = ("SH_ROT", "SH_FLE")


class LegPeakWindows:
    """Each episode's largest leg joint internal force in each window of time after its drives came back."""

    def __init__(self, env, legs: np.ndarray) -> None:
        self.legs = torch.from_numpy(legs)
        self.bounds = [window_steps(w, env.dt) for w in WINDOWS_S]
        self.peak = torch.zeros(env.num_envs, len(WINDOWS_S))

    def __call__(self, env) -> None:
        controlled_steps = (env.episode_length_buf - env.disabled_steps).cpu()  # the step just taken counts as 1
        force = env.damage.peak_joint_force.cpu()[:, self.legs].max(dim=-1).values
        for w, (lo, hi) in enumerate(self.bounds):
            inside = (controlled_steps > lo) & (controlled_steps <= hi)
            self.peak[:, w] = torch.maximum(self.peak[:, w], force * inside)


class ArmContactSurvey:
    """At the first step of each env with a shoulder joint above a force: are the arm's contacts self or ground?"""

    def __init__(self, env, shoulder_force: float) -> None:
        m = env.sim.model
        self.model, self.threshold = m, shoulder_force
        self.shoulder = [env.robot.joint_names.index(j) for j in SHOULDER_JOINTS]
        self.arm_bodies = arm_body_ids(m)
        self.robot_bodies = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in alma.ROBOT_BODIES}
        self.seen: set[int] = set()
        self.kinds: Counter = Counter()
        self.pairs: Counter = Counter()

    def __call__(self, env) -> None:
        force = env.damage.peak_joint_force[:, self.shoulder].max(dim=-1).values
        hit = (force > self.threshold) & env.actuators_enabled_last_step
        for e in torch.nonzero(hit).flatten().tolist():
            if e not in self.seen:
                self.seen.add(e)
                self._classify(env.sim.get_data(e))

    def _classify(self, data: mujoco.MjData) -> None:
        """Count the arm contact with the largest normal force as self-contact or ground contact."""
        m, f6, best = self.model, np.zeros(6), (0.0, None)
        for c, b1, b2 in arm_contacts(m, data, self.arm_bodies):
            mujoco.mj_contactForce(m, data, c, f6)
            if abs(f6[0]) > best[0]:
                best = (abs(f6[0]), (b1, b2))
        if best[1] is None:
            self.kinds["no arm contact"] += 1
            return
        b1, b2 = best[1]
        self_contact = b1 in self.robot_bodies and b2 in self.robot_bodies
        self.kinds["self" if self_contact else "ground"] += 1
        self.pairs[body_pair_name(m, b1, b2)] += 1


def main(argv: list[str] | None = None) -> None:
    parser = policy_analysis_parser(__doc__, episodes=256)
    parser.add_argument("--shoulder_force", type=float, default=4000.0, help="N")
    args, loaded = parse_and_load(parser, argv)
    env = loaded.env
    legs = np.zeros(env.num_joints, bool)
    legs[env.robot.columns("legs")] = True
    survey = ArmContactSurvey(env, args.shoulder_force)
    windows = {"policy": LegPeakWindows(env, legs)}
    peaks = {"policy": episode_peaks(env, PolicyController(loaded.policy), args.seed,
                                     lambda e: (survey(e), windows["policy"](e)))}
    for name in ("freeze", "damp"):
        baseline_env, controller = build_baseline(TASK, name, copy.deepcopy(env.cfg))
        windows[name] = LegPeakWindows(baseline_env, legs)
        peaks[name] = episode_peaks(baseline_env, controller, args.seed, windows[name])

    print(f"{args.episodes} falls of seed {args.seed}, {args.checkpoint}; peak joint internal force per episode "
          "over its controlled part (N)")
    print("| controller | legs, mean | legs, p95 | arm, mean | arm, p95 | all joints, mean |")
    print("|---|---|---|---|---|---|")
    for name, p in peaks.items():
        leg, arm = p[:, legs].max(axis=1), p[:, ~legs].max(axis=1)
        print(f"| {name} | {leg.mean():.0f} | {np.percentile(leg, 95):.0f} | {arm.mean():.0f} | "
              f"{np.percentile(arm, 95):.0f} | {p.max(axis=1).mean():.0f} |")
    at = Counter(env.robot.joint_names[j] for j in peaks["policy"].argmax(axis=1))
    print("\npolicy: joint of each episode's peak:", ", ".join(f"{j} {n}" for j, n in at.most_common()))
    print(f"policy: {len(survey.seen)} episodes with a shoulder joint above {args.shoulder_force:.0f} N; the arm's "
          f"largest contact at the first such step: {dict(survey.kinds)}")
    print("  by body pair:", ", ".join(f"{p} {n}" for p, n in survey.pairs.most_common(6)))
    print("\nlegs' peak joint internal force per episode in windows of time after the drives come back, mean (N)")
    print("| controller | " + " | ".join(window_label(*w) for w in WINDOWS_S) + " |")
    print("|---|" + "---|" * len(WINDOWS_S))
    for name, w in windows.items():
        print(f"| {name} | " + " | ".join(f"{v:.0f}" for v in w.peak.mean(dim=0).tolist()) + " |")


if __name__ == "__main__":
    main()
