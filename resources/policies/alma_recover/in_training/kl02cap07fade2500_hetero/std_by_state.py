"""The action std of a state-dependent-std actor by state over its deterministic rollouts (mean actions).

    python resources/policies/alma_recover/in_training/kl02cap07fade2500_hetero/std_by_state.py CHECKPOINT
"""

import sys

import numpy as np
import torch

from legged_fall.evaluation.controllers import PolicyController
from legged_fall.evaluation.run import control_steps, start_falls
from legged_fall.playback import load_policy


def main(checkpoint: str, falls: int = 256, seed: int = 7) -> None:
    loaded = load_policy("alma_recover", checkpoint, num_envs=falls)
    env, actor = loaded.env, loaded.runner.alg.actor
    controller = PolicyController(loaded.policy)
    height, std = [], []
    with torch.inference_mode():
        obs = start_falls(env, controller, seed)
        # the last step would reset the envs
        for _ in control_steps(env, controller, obs, env.max_episode_length - 1):
            actor(env.get_observations(), stochastic_output=True)
            std.append(actor.output_std.mean(-1).numpy().copy())
            height.append(env.base_height.numpy().copy())
    height, std = np.stack(height), np.stack(std)
    last_second = np.arange(len(height))[:, None] >= len(height) - round(1.0 / env.dt)
    groups = {"base below 0.4 m": height < 0.4, "base 0.4-0.5 m": (height >= 0.4) & (height <= 0.5),
              "base above 0.5 m": height > 0.5, "base above 0.5 m, last second": (height > 0.5) & last_second}
    for name, mask in groups.items():
        quantiles = np.percentile(std[mask], [10, 50, 90]).round(3)
        print(f"{name}: mean std {std[mask].mean():.3f}, p10 / p50 / p90 {quantiles} ({mask.sum()} states)")


if __name__ == "__main__":
    main(sys.argv[1])
