"""Time of alma_recover's PPO update with rsl-rl-lib's Symmetry against SharedForwardSymmetry, side by side.

One rollout at the task defaults is collected, then the update runs on it alternately with each mirror-loss
implementation (same batch, same process), so the ratio is measured under the same load.
"""

from __future__ import annotations

import argparse
import time

import torch
from rsl_rl.extensions import Symmetry

import legged_fall.tasks  # noqa: F401
from legged_fall.registry import make_cfgs, make_env
from legged_fall.training import rsl_rl_cfg
from rsl_rl_ext.runner import FallRunner
from rsl_rl_ext.symmetry import SharedForwardSymmetry


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--num_envs", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    env_cfg, train_cfg = make_cfgs("alma_recover", [f"env.env.num_envs={args.num_envs}"])
    env = make_env("alma_recover", env_cfg)
    runner = FallRunner(env, rsl_rl_cfg(train_cfg), None, "cpu", "alma_recover", {})
    runner.learn(1, init_at_random_ep_len=True)  # a rollout in the storage, and a warm-up update
    alg, shared = runner.alg, runner.alg.symmetry
    variants = {"rsl_rl Symmetry": Symmetry, "SharedForwardSymmetry": SharedForwardSymmetry}
    times: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(args.repeats):
        for name, symmetry_class in variants.items():
            alg.symmetry = symmetry_class(shared.env, shared.data_augmentation_func, shared.use_data_augmentation,
                                           shared.use_mirror_loss, shared.mirror_loss_coeff)
            t0 = time.perf_counter()
            alg.update()
            times[name].append(time.perf_counter() - t0)
    algorithm = train_cfg.algorithm
    print(f"torch threads {torch.get_num_threads()}, {args.num_envs} envs x {train_cfg.runner.num_steps_per_env} "
          f"steps, {algorithm.num_learning_epochs} epochs x {algorithm.num_mini_batches} minibatches")
    for name, t in times.items():
        print(f"{name:>22}: update {min(t):.3f} s (min of {len(t)}), median {sorted(t)[len(t) // 2]:.3f} s")
    ratio = min(times["SharedForwardSymmetry"]) / min(times["rsl_rl Symmetry"])
    print(f"update_time_ratio_shared_over_rsl_rl={ratio:.3f}")


if __name__ == "__main__":
    main()
