"""Physics steps per second of BatchedSim (with its torch read-out) against raw mujoco.batch stepping.

Both run the same model, the same thread count and the same fallen robots (limp, lying in contact
with the ground), interleaved in one process so machine noise hits both alike.
Last line: ratio_vs_raw_mujoco=<median ratio at N=1024>.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import torch
from mujoco.batch import Batch

from benchmarks.common import fallen_states
from legged_fall.sim.batched import BatchedSim
from resources.robots import alma


def time_steps(step, nstep: int) -> float:
    step()  # warm-up
    t0 = time.perf_counter()
    for _ in range(nstep):
        step()
    return nstep / (time.perf_counter() - t0)


def measure(num_envs: int, nthread: int, nstep: int, repeats: int) -> tuple[list[float], list[float]]:
    """(ours, raw) physics steps per second per repeat, each counting num_envs simulations."""
    qpos, qvel = fallen_states(num_envs)
    sim = BatchedSim(num_envs, nthread=nthread)
    raw = Batch(sim.model, nsim=num_envs, nthread=nthread)
    torque = torch.zeros(num_envs, alma.NUM_JOINTS)

    def ours() -> None:
        sim.step(torque)
        # the read-out an env makes every physics step: every state tensor touched once
        _ = sim.state.joint_pos.float(), sim.state.contact_force.float(), sim.body_linear_acc()

    ours_rates, raw_rates = [], []
    for _ in range(repeats):
        sim.reset(qpos=torch.from_numpy(qpos), qvel=torch.from_numpy(qvel))
        raw.bind("qpos")[:] = qpos
        raw.bind("qvel")[:] = qvel
        raw.forward()
        ours_rates.append(num_envs * time_steps(ours, nstep))
        raw_rates.append(num_envs * time_steps(raw.step, nstep))
    return ours_rates, raw_rates


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--num_envs", type=int, nargs="+", default=[256, 1024, 4096])
    parser.add_argument("--nthread", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--steps", type=int, default=100, help="physics steps per timing")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    torch.set_num_threads(1)
    ratio_1024 = None
    print(f"nthread={args.nthread} torch_threads={torch.get_num_threads()}")
    print(f"{'N':>6} {'ours steps/s':>14} {'raw steps/s':>14} {'ratio':>7}")
    for n in args.num_envs:
        ours, raw = measure(n, args.nthread, max(10, args.steps * 1024 // n), args.repeats)
        ratio = statistics.median(o / r for o, r in zip(ours, raw))
        print(f"{n:>6} {statistics.median(ours):>14,.0f} {statistics.median(raw):>14,.0f} {ratio:>7.3f}")
        if n == 1024:
            ratio_1024 = ratio
    if ratio_1024 is not None:
        print(f"ratio_vs_raw_mujoco={ratio_1024:.3f}")


if __name__ == "__main__":
    main()
