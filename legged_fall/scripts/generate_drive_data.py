"""Generate a 400 Hz drive log from the SEA simulator driving a loaded link, like the real drive-data collection.

Each column of the log is one simulated drive (one episode) moving a link with random inertia, a
gravity-like load and viscous loss (some links are locked, like a leg in stance), under random external
loads and impacts. Its position target changes every 2 s segment among sines and log chirps (1-25 Hz),
random steps, smooth random motion and holds. Logged q, qd and tau carry encoder and torque-sensor noise.

    python -m legged_fall.scripts.generate_drive_data --out /tmp/drive_log.npz [--samples 2000000] [--seed 0]
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from legged_fall.actuator_training.drive_log import NETWORK_SAMPLE_RATE, DriveLog, save_drive_log
from legged_fall.actuator_training.drive_rig import Links, run_rig
from legged_fall.actuators.sea import SEADrive, SEAParams
from legged_fall.utils.math import uniform

SEGMENT_S = 2.0
F64 = torch.float64
MAX_EPISODE_S = 10.0
MIN_DRIVES = 8


@dataclass(frozen=True)
class Excitation:
    """Ranges of the random excitation, links and sensor noise."""

    target_amplitude: tuple[float, float] = (0.02, 0.4)  # rad, log-uniform
    # every drive's target wanders slowly (0.05-0.5 Hz) by up to this much (rad) under the excitation
    base_amplitude: float = 0.5
    # excitations fade in and out over this time (s) at segment edges, so a new segment is no huge step
    fade: float = 0.1
    frequency: tuple[float, float] = (1.0, 25.0)  # Hz, sines (log-uniform) and chirp sweep
    # peak target speed of sines and chirps (rad/s): a leg cannot follow 0.4 rad at 25 Hz (63 rad/s), so
    # the amplitude falls as 1/f above a corner, like the excitation of a real leg
    target_speed: float = 6.0
    step_hold: tuple[float, float] = (0.05, 0.5)  # s, mean hold time of the random steps
    # relative frequency of the segment kinds: sine, chirp, steps, smooth random, hold
    kind_weights: tuple[float, ...] = (1.0, 1.0, 1.0, 1.0, 1.0)
    # kg m^2 at the joint (link plus the drive's reflected armature), log-uniform: from below the lightest
    # real segment (a free shank and foot about the knee, 0.026 with armature) to a loaded stance
    link_inertia: tuple[float, float] = (0.01, 2.0)
    locked_fraction: float = 0.15  # links held still (foot on the ground)
    gravity_torque: float = 30.0  # Nm, max of m g l
    # Loads on a link lighter than this (kg m^2) shrink with its inertia: a free shank's gravity torque
    # is ~0.6 Nm and nothing pushes it with 20 Nm, while a leg in stance carries the full loads
    full_load_inertia: float = 0.3
    link_damping: float = 0.5  # Nm s/rad, max
    load_bias: float = 20.0  # Nm, per-segment constant external load, uniform +-
    load_wobble: float = 10.0  # Nm, max amplitude of the slow (0.2-5 Hz) external load
    impact_rate: float = 1.0  # impacts per second
    impact_dv: float = 3.0  # rad/s, max velocity change an impact gives the link
    impact_duration: tuple[int, int] = (2, 8)  # samples (5-20 ms)
    impact_max: float = 300.0  # Nm
    position_noise: float = 1e-4  # rad, encoder
    velocity_noise: float = 0.02  # rad/s, velocity estimate
    torque_noise: float = 0.2  # Nm, torque sensor


def _log_uniform(low: float, high: float, shape: tuple[int, ...], gen: torch.Generator) -> torch.Tensor:
    return torch.exp(uniform((math.log(low), math.log(high)), shape, gen, dtype=F64))


def _slow_wave(shape: tuple[int, ...], tau: torch.Tensor, freq: tuple[float, float], gen: torch.Generator,
               num_waves: int = 3) -> torch.Tensor:
    """(*shape, len(tau)) mean of random sines of frequencies (Hz) in freq."""
    f = _log_uniform(*freq, (*shape, num_waves, 1), gen)
    phase = uniform((0.0, 2 * math.pi), (*shape, num_waves, 1), gen, dtype=F64)
    return torch.sin(2 * math.pi * f * tau + phase).sum(-2) / num_waves


def make_targets(num_seg: int, num_drives: int, seg_len: int, rate: float, ex: Excitation,
                 gen: torch.Generator) -> torch.Tensor:
    """(num_seg * seg_len, num_drives) position targets, one random excitation kind per segment and drive."""
    shape = (num_seg, num_drives)
    tau = torch.arange(seg_len, dtype=torch.float64) / rate
    amplitude = _log_uniform(*ex.target_amplitude, shape, gen).unsqueeze(-1)
    f = _log_uniform(*ex.frequency, shape, gen).unsqueeze(-1)
    sine = torch.sin(2 * math.pi * f * tau + uniform((0, 2 * math.pi), shape, gen, dtype=F64).unsqueeze(-1))
    sine = sine * torch.clamp(ex.target_speed / (2 * math.pi * f), max=amplitude)
    # log chirp from 1 to 25 Hz over the segment (or back down)
    k = ex.frequency[1] / ex.frequency[0]
    duration = seg_len / rate
    up = torch.rand(shape, generator=gen).unsqueeze(-1) < 0.5
    sweep_t = torch.where(up, tau, duration - tau)
    chirp = torch.sin(2 * math.pi * ex.frequency[0] * duration / math.log(k) * (k ** (sweep_t / duration) - 1))
    chirp_f = ex.frequency[0] * k ** (sweep_t / duration)
    chirp = chirp * torch.clamp(ex.target_speed / (2 * math.pi * chirp_f), max=amplitude)
    # steps: a new random level whenever a Bernoulli switch fires (mean hold time per segment)
    hold = uniform(ex.step_hold, shape, gen, dtype=F64).unsqueeze(-1)
    switches = torch.rand((*shape, seg_len), generator=gen, dtype=torch.float64) < 1.0 / (hold * rate)
    levels = uniform((-1.0, 1.0), (*shape, seg_len + 1), gen, dtype=F64)
    steps = amplitude * torch.gather(levels, -1, torch.cumsum(switches, -1))
    smooth = amplitude * _slow_wave(shape, tau, (0.3, 5.0), gen)
    hold_still = torch.zeros_like(sine)
    kinds = torch.stack([sine, chirp, steps, smooth, hold_still])  # (kinds, seg, drives, S)
    if len(ex.kind_weights) != len(kinds):
        raise ValueError(f"kind_weights needs {len(kinds)} weights (sine, chirp, steps, smooth, hold)")
    weights = torch.tensor(ex.kind_weights, dtype=torch.float64)
    kind = torch.multinomial(weights, num_seg * num_drives, replacement=True, generator=gen).reshape(shape)
    chosen = torch.gather(kinds, 0, kind[None, :, :, None].expand(1, *shape, seg_len))[0]
    fade = torch.clamp(torch.minimum(tau, duration - tau) / ex.fade, max=1.0)
    window = 0.5 - 0.5 * torch.cos(math.pi * fade)
    excitation = (window * chosen).permute(0, 2, 1).reshape(num_seg * seg_len, num_drives)
    episode_t = torch.arange(num_seg * seg_len, dtype=torch.float64) / rate
    base = ex.base_amplitude * _slow_wave((num_drives,), episode_t, (0.05, 0.5), gen)
    return base.T + excitation


def load_scale(inertia: torch.Tensor, ex: Excitation) -> torch.Tensor:
    """(num_drives,) factor on the gravity and external loads of links of the given inertia."""
    return torch.clamp(inertia / ex.full_load_inertia, max=1.0)


def make_loads(num_seg: int, num_drives: int, seg_len: int, rate: float, inertia: torch.Tensor, ex: Excitation,
               gen: torch.Generator) -> torch.Tensor:
    """(T, num_drives) external torque on the link: per-segment bias, slow wobble and short impacts."""
    shape = (num_seg, num_drives)
    tau = torch.arange(seg_len, dtype=torch.float64) / rate
    bias = uniform((-ex.load_bias, ex.load_bias), shape, gen, dtype=F64).unsqueeze(-1)
    wobble = uniform((0.0, ex.load_wobble), shape, gen, dtype=F64).unsqueeze(-1)
    wobble = wobble * _slow_wave(shape, tau, (0.2, 5.0), gen)
    load = (bias + wobble).permute(0, 2, 1).reshape(num_seg * seg_len, num_drives) * load_scale(inertia, ex)
    # impacts: rectangular pulses whose impulse gives the link a random velocity change
    starts = torch.rand(load.shape, generator=gen, dtype=torch.float64) < ex.impact_rate / rate
    rows, cols = starts.nonzero(as_tuple=True)
    duration = torch.randint(ex.impact_duration[0], ex.impact_duration[1] + 1, rows.shape, generator=gen)
    dv = uniform((-ex.impact_dv, ex.impact_dv), rows.shape, gen, dtype=F64)
    amplitude = (inertia[cols] * dv * rate / duration).clamp(-ex.impact_max, ex.impact_max)
    for k in range(ex.impact_duration[1]):
        live = (k < duration) & (rows + k < len(load))
        load.index_put_((rows[live] + k, cols[live]), amplitude[live], accumulate=True)
    return load


def sample_links(num_drives: int, ex: Excitation, gen: torch.Generator) -> Links:
    """The random link of each drive: inertia log-uniform, gravity load scaled down on light links."""
    inertia = _log_uniform(*ex.link_inertia, (num_drives,), gen)
    return Links(
        inertia=inertia,
        gravity=uniform((0.0, ex.gravity_torque), (num_drives,), gen, dtype=F64) * load_scale(inertia, ex),
        gravity_phase=uniform((-math.pi, math.pi), (num_drives,), gen, dtype=F64),
        damping=uniform((0.0, ex.link_damping), (num_drives,), gen, dtype=F64),
        locked=torch.rand(num_drives, generator=gen, dtype=torch.float64) < ex.locked_fraction,
    )


def generate(samples: int, seed: int, params: SEAParams | None = None, ex: Excitation | None = None) -> DriveLog:
    """A drive log of at least `samples` samples (all drives together) at the network's 400 Hz."""
    return generate_with_links(samples, seed, params, ex)[0]


def generate_with_links(samples: int, seed: int, params: SEAParams | None = None,
                        ex: Excitation | None = None) -> tuple[DriveLog, Links]:
    """generate's drive log and the link each of its drives (columns) moved."""
    ex = ex or Excitation()
    rate = NETWORK_SAMPLE_RATE
    seg_len = round(SEGMENT_S * rate)
    num_drives = max(MIN_DRIVES, math.ceil(samples / (MAX_EPISODE_S * rate)))
    num_samples = math.ceil(samples / num_drives)
    num_seg = math.ceil(num_samples / seg_len)
    gen = torch.Generator().manual_seed(seed)

    links = sample_links(num_drives, ex, gen)
    targets = make_targets(num_seg, num_drives, seg_len, rate, ex, gen)[:num_samples]
    loads = make_loads(num_seg, num_drives, seg_len, rate, links.inertia, ex, gen)[:num_samples]
    drive = SEADrive(1, tuple(f"sea_{i:03d}" for i in range(num_drives)), 1.0 / rate, "cpu", params)
    q, qd, tau = run_rig(drive, links, targets, loads)

    def noisy(x: torch.Tensor, sigma: float) -> np.ndarray:
        return (x + sigma * torch.randn(x.shape, generator=gen, dtype=torch.float64)).numpy()

    log = DriveLog(
        sample_rate=rate, time=np.arange(num_samples) / rate, joint_names=np.array(drive.joint_names),
        q_target=targets.numpy(), q=noisy(q, ex.position_noise), qd=noisy(qd, ex.velocity_noise),
        tau=noisy(tau, ex.torque_noise),
    )
    return log, links


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="output .npz drive log")
    parser.add_argument("--samples", type=int, default=2_000_000, help="total samples over all drives")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(1)
    start = time.perf_counter()
    log = generate(args.samples, args.seed)
    save_drive_log(args.out, log)
    print(f"wrote {args.out}: {log.num_joints} drives x {log.num_samples} samples at {log.sample_rate:g} Hz "
          f"({log.num_joints * log.num_samples:,} samples, {time.perf_counter() - start:.1f} s); "
          f"torque rms {np.sqrt(np.mean(log.tau ** 2)):.1f} Nm, |qd| p99 {np.percentile(np.abs(log.qd), 99):.2f} rad/s")


if __name__ == "__main__":
    main()
