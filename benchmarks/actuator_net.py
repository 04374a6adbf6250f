"""The shipped leg actuator network against the SEA simulator it was trained on, and its cost in the loop.

(a) validation RMS torque error on freshly generated held-out drive data (another seed) next to the
    ideal PD model's; (b) step, frequency and steady-state response of the SEA simulator and of the
    network (joint locked, or moving at constant speed), plus a closed-loop position step of a link,
    next to the facts sheet's targets; (c) milliseconds per physics step of the network for N envs x 12
    leg joints, and its share of BatchedSim(N).step, timed interleaved in one run.

    python -m benchmarks.actuator_net [--samples 1000000] [--seed 1] [--num_envs 1024]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from collections.abc import Callable

import torch

from benchmarks.common import fallen_states
from legged_fall.actuator_training.drive_fit import fit_pd, ideal_pd_torque, predict, rms
from legged_fall.actuator_training.drive_log import training_pairs
from legged_fall.actuator_training.drive_stability import closed_loop_matrix, spectral_radius
from legged_fall.actuator_training.response import (
    TARGETS,
    closed_loop_step,
    frequency_response,
    steady_torque,
    step_response,
)
from legged_fall.actuators.actuator_net import ActuatorNet, resolve_network_path
from legged_fall.actuators.base import Actuator
from legged_fall.actuators.net_model import HISTORY_S, NUM_INPUTS, TORQUE_HOLD_S, load_network
from legged_fall.actuators.sea import SEADrive
from legged_fall.scripts.generate_drive_data import generate
from legged_fall.sim.batched import BatchedSim
from resources.robots import alma

NETWORK = "resources/actuator_nets/anydrive_sea_net.pt"
FREQUENCIES = (1.0, 10.0, 20.0)
LINK_INERTIA = 0.3  # kg m^2, about a swinging ANYmal leg about its HFE
# kg m^2 at the joint with the drive's armature: below the lightest segment, a free shank and foot about the
# knee (0.026), a leg in the air about its hip (~0.3), up to the robot's weight on a joint
STABILITY_INERTIAS = (0.005, 0.01, 0.015, 0.02, 0.026, 0.05, 0.1, 0.3, 1.0, 2.0)
LIGHT_LINK_INERTIA = 0.026


def held_out_errors(network: torch.jit.ScriptModule, samples: int, seed: int) -> None:
    log = generate(samples, seed)
    x, y = training_pairs(log)
    x, y = x.reshape(-1, x.shape[-1]), y.reshape(-1)
    kp, kd = alma.LEG_PD_GAINS
    kp_fit, kd_fit = fit_pd(x, y)
    net_rms = rms(predict(network, x), y)
    pd_rms = rms(ideal_pd_torque(x, kp, kd), y)
    print(f"(a) held-out data: {log.num_joints} drives x {log.num_samples} samples at 400 Hz, seed {seed}")
    print(f"    network                      rms {net_rms:.3f} Nm   (target <= 1.0 Nm and < PD / 3 = {pd_rms / 3:.2f})")
    print(f"    ideal PD Kp {kp:g} Kd {kd:g}            rms {pd_rms:.3f} Nm   ratio network/PD {net_rms / pd_rms:.3f}")
    fit_rms = rms(ideal_pd_torque(x, kp_fit, kd_fit), y)
    print(f"    ideal PD fitted Kp {kp_fit:.1f} Kd {kd_fit:.2f}  rms {fit_rms:.3f} Nm")
    print(f"    actuator_net_rms={net_rms:.3f} pd_rms={pd_rms:.3f} "
          f"{'PASS' if net_rms <= 1.0 and net_rms < pd_rms / 3 else 'FAIL'}")


def response_row(name: str, make: Callable[[], Actuator]) -> None:
    rise, overshoot = step_response(make())
    stiffness = steady_torque(make(), 0.2, 0.0) / 0.2
    # the slope between two speeds of one sign cancels Coulomb friction
    velocity_gain = (steady_torque(make(), 0.2, 1.0) - steady_torque(make(), 0.2, 3.0)) / 2.0
    saturation = steady_torque(make(), 2.0, 0.0)
    fast = steady_torque(make(), 1.0, 7.5)
    freq = " ".join(f"{g:5.2f} {p:7.1f}" for g, p in (frequency_response(make(), f) for f in FREQUENCIES))
    print(f"    {name:<20} {rise * 1e3:6.1f} {overshoot * 100:6.1f} {freq}  {stiffness:6.1f} {velocity_gain:5.2f} "
          f"{saturation:6.1f} {fast:6.1f}")


def responses(network: torch.jit.ScriptModule) -> None:
    print("(b) torque response to the position error (joint locked, or moving at constant speed), raw models")
    print(f"    {'model':<20} {'rise':>6} {'over':>6} " + " ".join(f"{f'{f:g} Hz gain/phase':>13}" for f in FREQUENCIES)
          + f"  {'Nm/rad':>6} {'Nms/r':>5} {'sat':>6} {'1@7.5':>6}")
    print(f"    {'':<20} {'ms':>6} {'%':>6}" + " " * 42 + f"  {'':>6} {'':>5} {'Nm':>6} {'Nm':>6}")
    freq = " ".join(f"{g:5.2f} {p:7.1f}" for g, p in (TARGETS.frequency_response(f) for f in FREQUENCIES))
    print(f"    {'target (facts)':<20} {TARGETS.rise_s * 1e3:6.1f} {TARGETS.overshoot * 100:6.1f} {freq}  "
          f"{TARGETS.stiffness:6.1f} {TARGETS.velocity_gain:5.2f} {'82-84':>6} {TARGETS.torque_at_1rad_7p5:6.1f}")
    response_row("SEA, 0.5 ms steps", lambda: SEADrive(1, ("j",), 0.0005, "cpu"))
    response_row("SEA, 5 ms (env)", lambda: SEADrive(1, ("j",), 0.005, "cpu"))
    response_row("network, 5 ms (env)",
                 lambda: ActuatorNet(1, ("j",), 0.005, "cpu", network, float("inf"), float("inf"), None))
    print("    (target fit: 12.8 Hz, zeta 0.4, 2 ms delay; gains relative to 85 Nm/rad; 5 ms rows hold each target "
          "for the step, which adds 2.5 ms of lag)")
    for inertia in (LIGHT_LINK_INERTIA, LINK_INERTIA):
        sea_rise, sea_over = closed_loop_step(SEADrive(1, ("j",), 0.005, "cpu"), inertia)
        net = ActuatorNet(1, ("j",), 0.005, "cpu", network, float("inf"), float("inf"), None)
        net_rise, net_over = closed_loop_step(net, inertia)
        print(f"    closed-loop 0.2 rad position step of a free {inertia} kg m^2 link at 5 ms: SEA rise "
              f"{sea_rise * 1e3:.1f} ms overshoot {sea_over * 100:.1f} %, network rise {net_rise * 1e3:.1f} ms "
              f"overshoot {net_over * 100:.1f} %")


def stability(network: torch.jit.ScriptModule) -> None:
    lags = tuple(round(age / TORQUE_HOLD_S) for age in HISTORY_S)
    inertias = torch.tensor(STABILITY_INERTIAS, dtype=torch.float64)
    rest = torch.zeros(1, NUM_INPUTS)
    radius = spectral_radius(network, rest, inertias, lags, TORQUE_HOLD_S)[0]
    # the ringing frequency of the dominant eigenvalue, from its angle per step
    x = rest.clone().requires_grad_(True)
    (jacobian,) = torch.autograd.grad(network(x).sum(), x)
    matrix = closed_loop_matrix(jacobian.double().expand(len(inertias), -1), inertias, lags, TORQUE_HOLD_S)
    eigenvalues = torch.linalg.eigvals(matrix)
    dominant = eigenvalues.gather(-1, eigenvalues.abs().argmax(-1, keepdim=True)).squeeze(-1)
    hz = dominant.angle().abs() / (2 * math.pi * TORQUE_HOLD_S)
    print(f"(c) closed-loop spectral radius of the network at rest with a free link, {TORQUE_HOLD_S * 1e3:g} ms steps "
          f"(< 1 stable; dominant mode's frequency)")
    print("    inertia kg m^2 " + " ".join(f"{i:6.3f}" for i in STABILITY_INERTIAS))
    print("    radius         " + " ".join(f"{float(r):6.3f}" for r in radius))
    print("    mode Hz        " + " ".join(f"{float(f):6.1f}" for f in hz))
    unstable = [i for i, r in zip(STABILITY_INERTIAS, radius.tolist()) if r >= 1.0]
    print(f"    max_radius={float(radius.max()):.3f} unstable_inertias={unstable}")


def timed(fn: Callable[[], object], steps: int) -> float:
    """Milliseconds per call."""
    fn()
    start = time.perf_counter()
    for _ in range(steps):
        fn()
    return (time.perf_counter() - start) / steps * 1e3


def cost(network: torch.jit.ScriptModule, num_envs: int, steps: int, repeats: int,
         label: str = "(d)") -> tuple[float, float, float]:
    """Print and return the median ms per step of BatchedSim.step, the network and the SEA simulator."""
    qpos, qvel = fallen_states(num_envs)
    sim = BatchedSim(num_envs, nthread=2)
    sim.reset(qpos=torch.from_numpy(qpos), qvel=torch.from_numpy(qvel))
    legs = [alma.JOINT_NAMES.index(j) for j in alma.LEG_JOINTS]
    net = ActuatorNet(num_envs, alma.LEG_JOINTS, sim.dt, "cpu", network, alma.LEG_TORQUE_LIMIT,
                      alma.LEG_VELOCITY_LIMIT, alma.LEG_ENVELOPE_STALL_TORQUE)
    sea = SEADrive(num_envs, alma.LEG_JOINTS, sim.dt, "cpu",
                   envelope=(alma.LEG_TORQUE_LIMIT, alma.LEG_VELOCITY_LIMIT, alma.LEG_ENVELOPE_STALL_TORQUE))
    default = torch.tensor(alma.default_joint_pos(), dtype=torch.float32)[legs]
    torque = torch.zeros(num_envs, alma.NUM_JOINTS)

    def leg_state() -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        q = sim.state.joint_pos[:, legs].float()
        return default.expand_as(q), q, sim.state.joint_vel[:, legs].float()

    def sim_step() -> None:
        sim.step(torque)

    def net_step() -> None:
        torque[:, legs] = net.compute(*leg_state())

    def sea_step() -> None:
        sea.compute(*leg_state())

    sim_ms, net_ms, sea_ms = [], [], []
    for _ in range(repeats):
        sim_ms.append(timed(sim_step, steps))
        net_ms.append(timed(net_step, steps))
        sea_ms.append(timed(sea_step, steps))
    sim_t, net_t, sea_t = (statistics.median(m) for m in (sim_ms, net_ms, sea_ms))
    print(f"{label} cost at N={num_envs} (12 leg joints, torch threads {torch.get_num_threads()}, MuJoCo nthread 2)")
    print(f"    BatchedSim.step   {sim_t:7.3f} ms/step")
    print(f"    actuator network  {net_t:7.3f} ms/step  = {100 * net_t / sim_t:.1f} % of the sim step (target < 10 %)")
    print(f"    SEA simulator     {sea_t:7.3f} ms/step  = {100 * sea_t / sim_t:.1f} % of the sim step (for reference)")
    print(f"    network_share={net_t / sim_t:.3f}")
    return sim_t, net_t, sea_t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--network", default=NETWORK)
    parser.add_argument("--samples", type=int, default=1_000_000, help="held-out drive-log samples")
    parser.add_argument("--seed", type=int, default=1, help="seed of the held-out data (the shipped net used 0)")
    parser.add_argument("--num_envs", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=20, help="physics steps per timing")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--skip-responses", action="store_true", help="leave out (b)")
    parser.add_argument("--skip-cost", action="store_true", help="leave out (d)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    network = load_network(resolve_network_path(args.network), dt=TORQUE_HOLD_S)
    print(f"network {resolve_network_path(args.network)}")
    held_out_errors(network, args.samples, args.seed)
    if not args.skip_responses:
        responses(network)
    stability(network)
    if not args.skip_cost:
        cost(network, args.num_envs, args.steps, args.repeats)


if __name__ == "__main__":
    main()
