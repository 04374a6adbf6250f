"""How fast a standing robot's joints move under the action noise PPO trains with, against the success test's speed.

On the given falls (no observation noise), the policy's mean actions plus Gaussian noise of each given std (the
actor's std in training: its cap, 0.7 by default); over the steps with the base above the success height in the task
window, the fastest joint's speed (p10 / p50 / p90) and the share of those steps below the test's joint speed. The
mean actions (std 0) are what the evaluation scores; PPO's returns see only the noisy ones.

    python -m benchmarks.noise_stillness [--checkpoint resources/policies/alma_recover/model.pt] [--episodes 64]
        [--seed 7] [--stds 0 0.1 0.3 0.7]
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict

from benchmarks.common import episode_peaks, parse_and_load, policy_analysis_parser
from legged_fall.evaluation.controllers import PolicyController


class NoisyPolicyController(PolicyController):
    """The policy's mean action plus Gaussian noise of a fixed std, as PPO samples them in training."""

    def __init__(self, policy: torch.nn.Module, std: float) -> None:
        super().__init__(policy)
        self.std = std

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        actions = self.policy(obs)
        return actions + self.std * torch.randn_like(actions)


def standing_speeds(env, controller: PolicyController, seed: int) -> np.ndarray:
    """The fastest joint's speed (rad/s) at every step that ends standing in the task window."""
    speeds = []

    def record(env) -> None:
        speeds.append(env.joint_vel.abs()[env.standing_in_task_window()].max(dim=-1).values.cpu().numpy())

    episode_peaks(env, controller, seed, record)
    return np.concatenate(speeds)


def main(argv: list[str] | None = None) -> None:
    parser = policy_analysis_parser(__doc__, episodes=64)
    parser.add_argument("--stds", type=float, nargs="+", default=[0.0, 0.1, 0.3, 0.7])
    args, loaded = parse_and_load(parser, argv)
    env = loaded.env
    limit = env.cfg.success.max_joint_speed
    print(f"{args.episodes} falls of seed {args.seed}, {args.checkpoint}: the fastest joint of a robot standing in the "
          f"task window")
    for std in args.stds:
        torch.manual_seed(args.seed)
        speed = standing_speeds(env, NoisyPolicyController(loaded.policy, std), args.seed)
        p10, p50, p90 = np.percentile(speed, [10, 50, 90])
        print(f"  action noise std {std:g}: {p10:.3f} / {p50:.3f} / {p90:.3f} rad/s (p10 / p50 / p90), "
              f"{(speed < limit).mean():.3f} of {len(speed)} steps below {limit:g} rad/s")


if __name__ == "__main__":
    main()
