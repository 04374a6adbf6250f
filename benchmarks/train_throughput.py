"""End-to-end PPO throughput of alma_recover (env steps/s over full iterations) against raw MuJoCo stepping.

Each configuration runs in its own process (OMP_WAIT_POLICY must be set before torch starts): a few
PPO iterations at the task defaults, then the raw mujoco.batch rate of the same model and N in the
same process. An env step is `decimation` physics steps, so the ratio compares
env_steps/s x decimation with raw physics steps/s.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time


def measure(num_envs: int, torch_threads: int, iterations: int) -> dict:
    import torch

    torch.set_num_threads(torch_threads)
    from mujoco.batch import Batch

    import legged_fall.tasks  # noqa: F401
    from legged_fall.registry import make_cfgs, make_env
    from legged_fall.training import rsl_rl_cfg
    from rsl_rl_ext.runner import FallRunner

    env_cfg, train_cfg = make_cfgs("alma_recover")
    env_cfg.env.num_envs = num_envs
    env = make_env("alma_recover", env_cfg)
    runner = FallRunner(env, rsl_rl_cfg(train_cfg), None, "cpu", "alma_recover", {})
    runner.learn(1, init_at_random_ep_len=True)  # warm-up
    t0 = time.perf_counter()
    runner.learn(iterations)
    elapsed = time.perf_counter() - t0
    env_rate = iterations * num_envs * train_cfg.runner.num_steps_per_env / elapsed
    qpos, qvel = env.sim.state_arrays()
    raw = Batch(env.sim.model, nsim=num_envs, nthread=env.sim.batch.nthread)
    raw.bind("qpos")[:] = qpos
    raw.bind("qvel")[:] = qvel
    raw.forward()
    raw.step(nstep=5)
    t0 = time.perf_counter()
    nstep = max(20, 20_000 // num_envs)
    raw.step(nstep=nstep)
    raw_rate = nstep * num_envs / (time.perf_counter() - t0)
    ratio = env_rate * env_cfg.sim.decimation / raw_rate
    return {"env_steps_per_s": env_rate, "raw_physics_steps_per_s": raw_rate, "ratio": ratio}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--num_envs", type=int, nargs="+", default=[256])
    parser.add_argument("--iterations", type=int, default=5)
    parser.add_argument("--settings", nargs="+", default=["2:PASSIVE", "1:PASSIVE", "2:ACTIVE"],
                        help="torch_threads:OMP_WAIT_POLICY pairs to compare")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        n, threads = (int(x) for x in args.child.split(","))
        print(json.dumps(measure(n, threads, args.iterations)))
        return
    print(f"{'N':>6} {'torch thr':>9} {'OMP wait':>9} {'env steps/s':>12} {'raw phys/s':>11} {'ratio':>6}")
    default_ratio = None
    for n in args.num_envs:
        for setting in args.settings:
            threads, policy = setting.split(":")
            env = {**os.environ, "OMP_WAIT_POLICY": policy}
            out = subprocess.run([sys.executable, "-m", "benchmarks.train_throughput", "--child", f"{n},{threads}",
                                  "--iterations", str(args.iterations)], env=env, capture_output=True, text=True,
                                 check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            print(f"{n:>6} {threads:>9} {policy:>9} {r['env_steps_per_s']:>12,.0f} "
                  f"{r['raw_physics_steps_per_s']:>11,.0f} {r['ratio']:>6.3f}")
            if default_ratio is None:
                default_ratio = r["ratio"]
    print(f"ratio_vs_raw_mujoco={default_ratio:.3f}")


if __name__ == "__main__":
    main()
