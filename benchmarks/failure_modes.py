"""Why a policy's failed falls fail: standing but still moving (which joints, how late it stood) or not standing.

On the given falls (the evaluation's first batch, no observation noise, mean actions), one policy step before the
horizon (the step after it resets the envs):
(a) the shares standing and still (the success test), standing but moving and not standing;
(b) for the standing-but-moving episodes, the joint that moves fastest and its speed, the angle and drive target
    error of the most common such joint against the successes' (and for an arm joint the arm's contacts), and when
    the base rose above rise_height for good and how long their actuators stayed off, against the successes';
(c) the share of the standing episodes that meets the success test at a few times before the horizon;
(d) for the episodes not standing, how long the actuators stayed off, against all episodes, how many end with a
    joint wound more than pi from its default (without control.turning_joints the drive's target reaches only
    action_scale * clip_actions from the default; with them a wound leg is driven about its own turn), their share of
    each landing class, and how many end upright (base within upright_deg of up: on its legs, too low) and how high,
    their orientation at the horizon by the landing classes, and how many end with a joint pressed at a stop (the
    drive's target past it), against the standing;
(e) how many successes and failures drive a joint of rewards.stop_pressing_joints past its stop before the task
    window and in it (the stop_pressing term's premise: the successes press the hips' stops while righting only).

    python -m benchmarks.failure_modes [--checkpoint resources/policies/alma_recover/model.pt] [--episodes 512]
        [--seed 7] [--rise_height 0.45] [--clamp_targets '.*_HAA']
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import torch
from tensordict import TensorDict

from benchmarks.common import (
    arm_body_ids,
    arm_contacts,
    body_pair_name,
    episode_peaks,
    parse_and_load,
    policy_analysis_parser,
)
from legged_fall.envs.joint_turns import match_joints
from legged_fall.envs.rewards import target_excess
from legged_fall.evaluation import landing
from legged_fall.evaluation.controllers import Controller, PolicyController


class StateLog:
    """Base height, joint speeds, the task's success criterion (env.success) and the projected gravity's z of every
    env after each policy step."""

    def __init__(self) -> None:
        self.height: list[np.ndarray] = []
        self.speed: list[np.ndarray] = []
        self.success: list[np.ndarray] = []
        self.gravity_z: list[np.ndarray] = []
        self.target_excess: list[np.ndarray] = []

    def __call__(self, env) -> None:
        self.target_excess.append(target_excess(env).cpu().numpy().copy())
        self.height.append(env.base_height.cpu().numpy().copy())
        self.speed.append(env.joint_vel.abs().cpu().numpy().copy())
        self.success.append(env.success().cpu().numpy().copy())
        self.gravity_z.append(env.projected_gravity[:, 2].cpu().numpy().copy())

    def arrays(self) -> tuple[np.ndarray, ...]:
        """(envs, steps) base height in m, (envs, steps, joints) joint speed in rad/s, (envs, steps) success and
        projected gravity z."""
        return tuple(np.stack(x, axis=1) for x in (self.height, self.speed, self.success, self.gravity_z))


def percentiles(x: np.ndarray, digits: int = 2) -> str:
    """p10 / p50 / p90 of x, or '-' without samples."""
    return " / ".join(f"{v:.{digits}f}" for v in np.percentile(x, [10, 50, 90])) if x.size else "-"


class TargetsInsideStops(Controller):
    """A controller whose drive targets for the given joints are clamped to the joints' range."""

    name = "policy"

    def __init__(self, controller: Controller, joints: torch.Tensor) -> None:
        self.controller, self.joints = controller, joints

    def start(self, env) -> None:
        self.controller.start(env)

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        actions = self.controller.act(env, obs)
        low, high = (env.actions_holding(env.joint_limits[:, i].expand(env.num_envs, -1)) for i in (0, 1))
        clamped = torch.minimum(torch.maximum(actions, low), high)
        return torch.where(self.joints[env.actuated].to(actions.device), clamped, actions)


def pressed_at_stops(env, margin: float) -> np.ndarray:
    """(envs, joints) bool: the joint lies within margin (rad) of a stop and its drive's last target lies past it."""
    q, target = env.joint_pos.cpu().numpy(), env.joint_targets.cpu().numpy()
    low, high = env.joint_limits[:, 0].cpu().numpy(), env.joint_limits[:, 1].cpu().numpy()
    return ((q < low + margin) & (target < low)) | ((q > high - margin) & (target > high))


def arm_contact_pairs(env, episodes: np.ndarray) -> Counter:
    """In how many of the episodes each pair of bodies touches, over the contacts with an arm link, in env's state."""
    m = env.sim.model
    arm = arm_body_ids(m)
    pairs: Counter = Counter()
    for e in np.nonzero(episodes)[0].tolist():
        found = {body_pair_name(m, b1, b2) for _, b1, b2 in arm_contacts(m, env.sim.get_data(e), arm)}
        pairs.update(found or {"no arm contact"})
    return pairs


def main(argv: list[str] | None = None) -> None:
    parser = policy_analysis_parser(__doc__, episodes=512)
    parser.add_argument("--rise_height", type=float, default=0.45, help="m; the base above it counts as risen")
    parser.add_argument("--upright_deg", type=float, default=30.0, help="a base within it of up counts as upright")
    parser.add_argument("--clamp_targets", default="", help="a counterfactual: the drive targets of the joints "
                        "matching this regular expression (.*_HAA) clamped to their range, the policy not retrained")
    parser.add_argument("--stop_margin", type=float, default=0.05, help="rad; a joint this close to a stop is at it")
    args, loaded = parse_and_load(parser, argv)
    env = loaded.env
    log = StateLog()
    controller = PolicyController(loaded.policy)
    if args.clamp_targets:
        clamped = match_joints([args.clamp_targets], env.robot.joint_names, "--clamp_targets")
        controller = TargetsInsideStops(controller, clamped)
    episode_peaks(env, controller, args.seed, log)
    disabled = env.disabled_steps.cpu().numpy()  # env.reseed + reset in episode_peaks drew these
    disabled_s = disabled * env.dt
    height, speed, success_t, gravity_z = log.arrays()
    standing = height[:, -1] > env.cfg.success.min_base_height
    success, down = success_t[:, -1], ~standing
    moving = standing & ~success
    print(f"{args.episodes} falls of seed {args.seed}, {args.checkpoint}, one step before the horizon: "
          f"standing and still {success.mean():.3f}, standing but moving {moving.mean():.3f}, "
          f"not standing {down.mean():.3f}")

    risen = height > args.rise_height
    # the first step of the last run above rise_height (the horizon's + 1 for a base below it at the end)
    last_below = np.where((~risen).any(axis=1), risen.shape[1] - 1 - np.argmax(~risen[:, ::-1], axis=1), -1)
    rise_s = (last_below + 1) * env.dt
    fastest = Counter(env.robot.joint_names[j] for j in speed[moving, -1].argmax(axis=1))
    print(f"\nstanding but moving ({moving.sum()}): fastest joint {dict(fastest.most_common())}")
    print(f"  its speed (rad/s) p10 / p50 / p90: {percentiles(speed[moving, -1].max(axis=1), 3)}")
    if fastest:  # where the most common of them stands against its drive target: still on its way, or held
        name = fastest.most_common(1)[0][0]
        j = env.robot.joint_names.index(name)
        angle = env.joint_pos[:, j].cpu().numpy()
        error = (env.joint_targets - env.joint_pos)[:, j].cpu().numpy()
        print(f"  {name} (rad, p10 / p50 / p90): angle {percentiles(angle[moving])}, target - angle "
              f"{percentiles(error[moving])}; the successes {percentiles(angle[success])}, "
              f"{percentiles(error[success])}")
        # a tucked arm's links touch each other and the base: which of them, and how often
        if name in env.robot.joint_groups.get("arm", ()):
            print(f"  the arm's contacts at the horizon, in how many of them: {dict(arm_contact_pairs(env, moving))}; "
                  f"of the successes ({success.sum()}): {dict(arm_contact_pairs(env, success))}")
    print(f"  rose above {args.rise_height} m for good at (s, p10 / p50 / p90): {percentiles(rise_s[moving])}; "
          f"the successes at {percentiles(rise_s[success])}")
    print(f"  actuators off for (s, p10 / p50 / p90) {percentiles(disabled_s[moving])}; the successes "
          f"{percentiles(disabled_s[success])}")

    before = [(s, round(s / env.dt)) for s in (1.0, 0.5, 0.2, 0.1, env.dt)]
    shares = ", ".join(f"{s:g} s before: {success_t[standing, -k].mean():.3f}" for s, k in before)
    print(f"\nstanding at the horizon, the share meeting the success test {shares}")
    print(f"\nnot standing ({down.sum()}): actuators off for (s, p10 / p50 / p90) {percentiles(disabled_s[down])}, "
          f"all falls {percentiles(disabled_s)}; final base height (m) {percentiles(height[down, -1])}")
    # episode_peaks stops one step before the horizon's reset, so env holds the final states
    wound = ((env.joint_pos - env.default_joint_pos).abs() > np.pi).any(dim=1).cpu().numpy()
    print(f"  ending with a joint wound more than pi from its default: {wound[down].sum()} of {down.sum()} not "
          f"standing, {wound[standing].sum()} of {standing.sum()} standing")
    # as the evaluation classes them: the state before the drives' first step (the task turns them off 0.04 s or more)
    onset = np.clip(disabled - 1, 0, gravity_z.shape[1] - 1)
    classes = landing.classify(np.where(disabled < gravity_z.shape[1], gravity_z[np.arange(len(onset)), onset], np.nan))
    print("  by landing class: " + ", ".join(f"{landing.NAMES[c]} {down[classes == c].sum()} of {(classes == c).sum()}"
                                               for c in landing.CLASSES))
    upright = down & (-gravity_z[:, -1] > np.cos(np.radians(args.upright_deg)))
    print(f"  upright (base within {args.upright_deg:g} deg of up), on its legs too low: {upright.sum()} of "
          f"{down.sum()}, final base height (m) {percentiles(height[upright, -1])}")
    final = landing.classify(gravity_z[:, -1])
    print("  their orientation at the horizon, by the same classes: "
          + ", ".join(f"{landing.NAMES[c]} {(down & (final == c)).sum()}" for c in landing.CLASSES))
    pressed = pressed_at_stops(env, args.stop_margin)
    names = env.robot.joint_names
    print(f"  a joint pressed at a stop (within {args.stop_margin:g} rad of it, the drive's target past it), by joint, "
          "not standing / standing: " + ", ".join(f"{names[j]} {pressed[down, j].sum()} / {pressed[standing, j].sum()}"
                                                  for j in np.nonzero(pressed.any(axis=0))[0]))
    legs = pressed[:, env.robot.columns("legs")].any(axis=1)
    print(f"  a leg joint pressed at a stop: {legs[down].sum()} of {down.sum()} not standing, "
          f"{legs[standing].sum()} of {standing.sum()} standing")

    # when the joints of the stop_pressing term press their stops: while righting, or in the rest at the horizon
    excess = np.stack(log.target_excess, axis=1)  # (envs, steps, joints)
    joints = match_joints(env.cfg.rewards.stop_pressing_joints, names, "rewards.stop_pressing_joints").numpy()
    pressing = (excess[:, :, joints] > args.stop_margin).any(axis=2)
    window = round(env.cfg.rewards.task_window_s / env.dt)
    before, last = pressing[:, :-window].any(axis=1), pressing[:, -window:].any(axis=1)
    print(f"\n{env.cfg.rewards.stop_pressing_joints} with a drive target more than {args.stop_margin:g} rad past a "
          f"stop, share of the episodes before the last {env.cfg.rewards.task_window_s:g} s / in them: the successes "
          f"{before[success].mean():.3f} / {last[success].mean():.3f}, the failures {before[~success].mean():.3f} / "
          f"{last[~success].mean():.3f}")


if __name__ == "__main__":
    main()
