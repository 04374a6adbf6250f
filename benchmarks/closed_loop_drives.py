"""The drives in closed loop in the env: do the joints come to rest when the robot is held by its actuators?

(a) falls: the same random falls of alma_recover (one seed) for the leg actuator network and for the SEA
    drive it was trained from, holding the default pose (zero action) or random held targets
    (legged_fall.evaluation.closed_loop.hold_rollout); per (model, actions): the share of envs with any
    joint whose RMS speed over the last 0.5 s exceeds 1 rad/s (and which group: legs, arm), the median
    final max joint speed and the mean RMS tracking error over the episode;
(b) standing: a quiet standing start held with zero action at every corner of base mass, ground friction,
    arm delay and arm friction: min base height, max joint speed at 2 s, over 2-3 s and at the end (3 s);
(c) the network's cost per physics step next to BatchedSim.step at N = 1024 (benchmarks.actuator_net);
(d) the cost of the legs' joint friction (MuJoCo frictionloss, which the network's legs get): BatchedSim.step
    on the same fallen robots with and without it, interleaved.

Last line: `oscillating_envs net=<share> sea=<share>` (zero-action falls).

    python -m benchmarks.closed_loop_drives [--num_envs 256] [--seed 0] [--network PATH] [--skip-standing]
        [--skip-cost]
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time
from pathlib import Path

import torch

from benchmarks.actuator_net import cost, timed
from benchmarks.common import fallen_states
from legged_fall.actuators.actuator_net import resolve_network_path
from legged_fall.actuators.net_model import load_network
from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.evaluation.closed_loop import OSCILLATION_SPEED, STANDING_START, WINDOW_S, hold_rollout
from legged_fall.sim.batched import BatchedSim
from resources.robots import alma

TASK = "alma_recover"
NETWORK = "resources/actuator_nets/anydrive_sea_net.pt"
BASE_MASS = (-5.0, 5.0)  # kg, the ends of the randomisation
FRICTION = (0.5, 1.25)
ARM_DELAY = (0, 3)  # physics steps
ARM_FRICTION = (0.0, 0.5)  # Nm
STAND_S, STAND_CHECK_S = 3.0, 2.0
MIN_HEIGHT, MAX_SPEED = 0.5, 0.01  # the paper's success thresholds (m, rad/s)


def leg_models(network: str) -> dict[str, list[str]]:
    return {"net": [f"env.actuators.legs.network_path={network}"], "sea": ["env.actuators.legs.model=sea"]}


def falls(models: dict[str, list[str]], num_envs: int, duration_s: float, seed: int) -> dict[str, float]:
    """Print the falls table; the zero-action oscillating share per model."""
    n_legs = len(alma.LEG_JOINTS)
    print(f"(a) {num_envs} falls of {TASK}, seed {seed}, {duration_s:g} s, observation noise off; oscillating = any "
          f"joint RMS speed > {OSCILLATION_SPEED:g} rad/s over the last {WINDOW_S:g} s")
    print(f"    {'legs':<5} {'actions':<8} {'oscillating':>11} {'(legs':>6} {'arm)':>5} {'median final':>13} "
          f"{'tracking':>9} {'final base':>11} {'unstable':>8} {'time':>6}")
    print(f"    {'':<5} {'':<8} {'share':>11} {'':>6} {'':>5} {'max |qd| rad/s':>13} {'rms rad':>9} "
          f"{'median m':>11} {'resets':>8} {'s':>6}")
    shares = {}
    for (name, overrides), random_targets in itertools.product(models.items(), (False, True)):
        start = time.perf_counter()
        r = hold_rollout(TASK, overrides, num_envs, duration_s, seed, random_targets=random_targets)
        moving = r.window_rms_speed > OSCILLATION_SPEED
        share = float(r.oscillating.float().mean())
        if not random_targets:
            shares[name] = share
        legs, arm = (float(m.any(-1).float().mean()) for m in (moving[:, :n_legs], moving[:, n_legs:]))
        print(f"    {name:<5} {'random' if random_targets else 'zero':<8} {share:11.3f} {legs:6.3f} {arm:5.3f} "
              f"{float(r.final_max_speed.median()):13.4f} {float(r.tracking_error.mean()):9.3f} "
              f"{float(r.final_base_height.median()):11.3f} {r.unstable_resets:8d} {time.perf_counter() - start:6.1f}")
    return shares


def standing(models: dict[str, list[str]], num_envs: int, seed: int) -> None:
    check, end = f"{STAND_CHECK_S:g}", f"{STAND_S:g}"
    print(f"(b) standing start held with zero action, {num_envs} envs per corner, {end} s: min base height (m) at "
          f"{check} s and {end} s; max joint speed (rad/s) at {check} s, over {check}-{end} s and at {end} s "
          f"(targets: > {MIN_HEIGHT:g} m, < {MAX_SPEED:g} rad/s from {check} s on)")
    header = "".join(f" | {name:>3} {'height':>6} {f'@{check}s':>7} {f'{check}-{end}s':>7} {f'@{end}s':>7}"
                     for name in models)
    print(f"    {'mass':>5} {'fric':>5} {'delay':>5} {'armfr':>5}{header}")
    worst = {name: [float("inf"), 0.0, 0.0] for name in models}
    for mass, friction, delay, arm_friction in itertools.product(BASE_MASS, FRICTION, ARM_DELAY, ARM_FRICTION):
        corner = [f"env.domain_rand.added_base_mass_range=[{mass}, {mass}]",
                  f"env.domain_rand.friction_range=[{friction}, {friction}]",
                  f"env.actuators.arm.delay_steps_range=[{delay}, {delay}]",
                  f"env.actuators.arm.friction_range=[{arm_friction}, {arm_friction}]"]
        row = f"    {mass:+5.1f} {friction:5.2f} {delay:5d} {arm_friction:5.2f}"
        for name, overrides in models.items():
            r = hold_rollout(TASK, [*overrides, *STANDING_START, *corner], num_envs, STAND_S, seed,
                             record_s=(STAND_CHECK_S,), peak_from_s=STAND_CHECK_S)
            height = min(float(r.base_height_at[STAND_CHECK_S].min()), float(r.final_base_height.min()))
            at_check, peak, final = (float(r.speed_at[STAND_CHECK_S].max()), float(r.peak_speed.max()),
                                     float(r.final_max_speed.max()))
            worst[name] = [min(worst[name][0], height), max(worst[name][1], peak), max(worst[name][2], final)]
            row += f" | {'':>3} {height:6.3f} {at_check:7.4f} {peak:7.4f} {final:7.4f}"
        print(row)
    for name, (height, peak, final) in worst.items():
        print(f"    {name}: min base height {height:.3f} m ({'PASS' if height > MIN_HEIGHT else 'FAIL'}); "
              f"max joint speed over {check}-{end} s {peak:.4f} rad/s ({'PASS' if peak < MAX_SPEED else 'FAIL'}), "
              f"at {end} s {final:.4f} rad/s ({'PASS' if final < MAX_SPEED else 'FAIL'})")


def friction_cost(num_envs: int, steps: int, repeats: int) -> float:
    """Print and return the median ratio of BatchedSim.step's time with the legs' joint friction to without."""
    friction = AlmaRecoverCfg.actuators.legs.joint_friction
    qpos, qvel = (torch.from_numpy(a) for a in fallen_states(num_envs))
    sims = []
    for value in (0.0, friction):
        sim = BatchedSim(num_envs, nthread=2)
        if value:
            sim.set_added_joint_friction(alma.LEG_JOINTS, value)
        sim.reset(qpos=qpos, qvel=qvel)
        sims.append(sim)
    torque = torch.zeros(num_envs, alma.NUM_JOINTS)
    ms = [[timed(lambda sim=sim: sim.step(torque), steps) for sim in sims] for _ in range(repeats)]
    ratio = statistics.median(with_ / without for without, with_ in ms)
    print(f"(d) BatchedSim.step at N = {num_envs}, fallen robots: {statistics.median(m[0] for m in ms):.2f} ms "
          f"without leg joint friction, {statistics.median(m[1] for m in ms):.2f} ms with {friction:g} Nm: "
          f"ratio {ratio:.3f}")
    return ratio


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num_envs", type=int, default=256, help="falls per (model, actions)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--duration", type=float, default=6.0, help="s per fall (the task's horizon)")
    parser.add_argument("--network", default=NETWORK, help="leg network (relative paths from the repo root)")
    parser.add_argument("--standing_envs", type=int, default=4)
    parser.add_argument("--cost_envs", type=int, default=1024)
    parser.add_argument("--skip-standing", action="store_true")
    parser.add_argument("--skip-cost", action="store_true")
    args = parser.parse_args()
    torch.set_num_threads(1)
    network = Path(args.network).resolve() if Path(args.network).exists() else resolve_network_path(args.network)
    print(f"leg network {network}")
    models = leg_models(str(network))
    shares = falls(models, args.num_envs, args.duration, args.seed)
    if not args.skip_standing:
        standing(models, args.standing_envs, args.seed)
    if not args.skip_cost:
        cost(load_network(network), args.cost_envs, steps=20, repeats=5, label="(c) the network's step")
        friction_cost(args.cost_envs, steps=20, repeats=5)
    print(f"oscillating_envs net={shares['net']:.3f} sea={shares['sea']:.3f}")


if __name__ == "__main__":
    main()
