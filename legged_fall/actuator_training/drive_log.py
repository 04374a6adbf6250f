"""Drive data logs (format version 1): writing, strict loading, and the actuator network's training pairs.

A drive log is one ``.npz`` file (``numpy.savez``) with these named arrays; T samples, J joints:

==============  ==========  ======  =============================================================
name            shape       unit    meaning
==============  ==========  ======  =============================================================
format_version  ()          -       integer 1
sample_rate     ()          Hz      nominal rate of the samples (400 for the actuator network)
time            (T,)        s       sample time stamps, strictly increasing, spaced 1 / sample_rate
joint_names     (J,)        -       one name per joint column (str)
q_target        (T, J)      rad     position target the drive was given at that sample
q               (T, J)      rad     measured joint (output-side) position
qd              (T, J)      rad/s   measured joint velocity
tau             (T, J)      Nm      measured joint torque (the torque sensor / spring torque)
==============  ==========  ======  =============================================================

All joints share one time base. Converting a real ANYdrive log: resample every channel onto a uniform
400 Hz grid (time stamps may jitter by up to 5 % of the period), use the output-side encoder for q,
the drive's velocity estimate for qd and its joint torque measurement for tau, and put one column per
joint (columns may also be separate recording sessions of one drive, as long as they share the time
base). Gaps and NaNs are not allowed: cut a log into separate files instead. The generated logs of
``legged_fall.scripts.generate_drive_data`` log as tau the spring torque averaged over the sample period
that follows the time stamp (the torque the simulator applies over that step).
"""

from __future__ import annotations

import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from legged_fall.actuators.net_model import HISTORY_S, TORQUE_HOLD_S, stack_inputs

FORMAT_VERSION = 1
NETWORK_SAMPLE_RATE = 400.0
CHANNELS = ("q_target", "q", "qd", "tau")
REQUIRED = ("format_version", "sample_rate", "time", "joint_names") + CHANNELS
GENERATE_COMMAND = "python -m legged_fall.scripts.generate_drive_data --out <file.npz>"
# allowed deviation of a time step from 1 / sample_rate, as a fraction of the period
TIME_JITTER = 0.05


class DriveLogError(ValueError):
    """A drive log file that does not follow the format of legged_fall.actuator_training.drive_log."""


@dataclass
class DriveLog:
    """One drive log in memory; arrays as in the module docstring."""

    sample_rate: float
    time: np.ndarray
    joint_names: np.ndarray
    q_target: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    tau: np.ndarray

    @property
    def num_samples(self) -> int:
        return len(self.time)

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)


def save_drive_log(path: Path, log: DriveLog) -> None:
    """Write log to path in format version 1 (checked first, so a written file always loads)."""
    if path.suffix != ".npz":
        raise ValueError(f"drive log path {path} must end in .npz (numpy.savez would append it)")
    arrays = {"format_version": np.array(FORMAT_VERSION), "sample_rate": np.array(float(log.sample_rate)),
              "time": log.time, "joint_names": np.asarray(log.joint_names, dtype=str),
              **{c: getattr(log, c) for c in CHANNELS}}
    validate(arrays, str(path), expected_rate=None)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez(path, **arrays)


def load_drive_log(path: Path, expected_rate: float | None = NETWORK_SAMPLE_RATE) -> DriveLog:
    """The log at path, checked against the format; raises DriveLogError naming the problem."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"drive log {path} not found; generate one with `{GENERATE_COMMAND}`")
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError, zipfile.BadZipFile) as err:
        raise DriveLogError(f"drive log {path} is not a readable .npz file ({err}); write it with numpy.savez "
                            f"as described in legged_fall/actuator_training/drive_log.py") from err
    return validate(arrays, str(path), expected_rate)


def validate(arrays: dict[str, np.ndarray], name: str, expected_rate: float | None) -> DriveLog:
    """A DriveLog from named arrays, after checking every rule of the format."""
    missing = [k for k in REQUIRED if k not in arrays]
    if missing:
        raise DriveLogError(f"drive log {name} lacks channel(s) {missing}; a log needs {list(REQUIRED)}")
    version = int(arrays["format_version"])
    if version != FORMAT_VERSION:
        raise DriveLogError(f"drive log {name} has format_version {version}; this loader reads {FORMAT_VERSION}")
    rate = float(arrays["sample_rate"])
    if expected_rate is not None and abs(rate - expected_rate) > 1e-6 * expected_rate:
        raise DriveLogError(f"drive log {name} is sampled at {rate:g} Hz but {expected_rate:g} Hz is needed "
                            f"(the network's history of {HISTORY_S} s is counted in samples); resample the log")
    time = np.asarray(arrays["time"], dtype=np.float64)
    joint_names = np.asarray(arrays["joint_names"])
    if time.ndim != 1 or len(time) < 2:
        raise DriveLogError(f"drive log {name}: time must be a 1-D array of at least 2 samples, got {time.shape}")
    if joint_names.ndim != 1:
        raise DriveLogError(f"drive log {name}: joint_names must be 1-D, got shape {joint_names.shape}")
    shape = (len(time), len(joint_names))
    channels = {}
    for c in CHANNELS:
        data = np.asarray(arrays[c], dtype=np.float64)
        if data.shape != shape:
            raise DriveLogError(f"drive log {name}: channel {c} has shape {data.shape}, expected (T, J) = {shape} "
                                f"from time and joint_names")
        channels[c] = data
    for c, data in {"time": time, **channels}.items():
        bad = ~np.isfinite(data)
        if bad.any():
            first = tuple(int(i) for i in np.argwhere(bad)[0])
            raise DriveLogError(f"drive log {name}: channel {c} has a NaN or inf at index {first}; "
                                f"cut the log there into separate files")
    steps = np.diff(time)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0))
        raise DriveLogError(f"drive log {name}: time is not strictly increasing at sample {i + 1} "
                            f"({time[i]:.6f} s -> {time[i + 1]:.6f} s)")
    deviation = np.abs(steps * rate - 1.0)
    if deviation.max() > TIME_JITTER:
        i = int(np.argmax(deviation))
        raise DriveLogError(f"drive log {name}: time step {steps[i]:.6g} s at sample {i + 1} does not match "
                            f"sample_rate {rate:g} Hz (period {1 / rate:.6g} s)")
    return DriveLog(rate, time, joint_names, **channels)


def history_lags(sample_rate: float) -> list[int]:
    """The network's history ages in samples at sample_rate (0, 4, 8 at 400 Hz)."""
    lags = [round(age * sample_rate) for age in HISTORY_S]
    if any(abs(lag - age * sample_rate) > 1e-6 for lag, age in zip(lags, HISTORY_S)):
        raise DriveLogError(f"history ages {HISTORY_S} s are not whole samples at {sample_rate:g} Hz")
    return lags


def hold_samples(sample_rate: float) -> int:
    """Samples of the log in the network's torque-hold step TORQUE_HOLD_S (2 at 400 Hz)."""
    hold = round(TORQUE_HOLD_S * sample_rate)
    if hold < 1 or abs(hold - TORQUE_HOLD_S * sample_rate) > 1e-6:
        raise DriveLogError(f"the torque-hold step {TORQUE_HOLD_S} s is not a whole number of samples at "
                            f"{sample_rate:g} Hz")
    return hold


def training_pairs(log: DriveLog) -> tuple[torch.Tensor, torch.Tensor]:
    """(inputs (T', J, 6), target torque (T', J)) for every sample with a full history and hold step.

    The target is the measured torque averaged over the TORQUE_HOLD_S that starts at the sample: what the
    simulator must apply over its step. T' = T - 9 at 400 Hz.
    """
    lags = history_lags(log.sample_rate)
    first, hold = lags[-1], hold_samples(log.sample_rate)
    count = log.num_samples - first - hold + 1
    error = torch.from_numpy(log.q_target - log.q).float()
    velocity = torch.from_numpy(log.qd).float()
    errors = torch.stack([error[first - lag: first - lag + count] for lag in lags], dim=-1)
    velocities = torch.stack([velocity[first - lag: first - lag + count] for lag in lags], dim=-1)
    tau = torch.from_numpy(log.tau).float()
    target = torch.stack([tau[first + i: first + i + count] for i in range(hold)]).mean(dim=0)
    return stack_inputs(errors, velocities), target
