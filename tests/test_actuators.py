"""Actuator models: SEA drive response, arm delay and friction, network histories, drive logs and training."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from torch import nn

from legged_fall.actuator_training.drive_fit import rms, segment_split, train_network
from legged_fall.actuator_training.drive_log import (
    DriveLog,
    DriveLogError,
    load_drive_log,
    save_drive_log,
    training_pairs,
)
from legged_fall.actuator_training.response import TARGETS, steady_torque, step_response
from legged_fall.actuators import ACTUATOR_MODELS, IdealPD, make_actuator, torque_speed_limits
from legged_fall.actuators.actuator_net import ActuatorNet
from legged_fall.actuators.arm_drive import DelayedFrictionPD
from legged_fall.actuators.sea import SEADrive
from legged_fall.scripts.generate_drive_data import generate
from resources.robots import alma

DT = 0.005
SHIPPED_NET = "resources/actuator_nets/anydrive_sea_net.pt"


def leg_cfg(model: str, **overrides) -> SimpleNamespace:
    """A leg actuator config with the fields of every model."""
    kp, kd = alma.LEG_PD_GAINS
    fields = dict(model=model, kp=kp, kd=kd, torque_limit=alma.LEG_TORQUE_LIMIT, velocity_limit=alma.LEG_VELOCITY_LIMIT,
                  stall_torque=alma.LEG_ENVELOPE_STALL_TORQUE, network_path=SHIPPED_NET, friction_range=(0.0, 0.5),
                  delay_steps_range=(0, 3))
    return SimpleNamespace(**{**fields, **overrides})


# -- SEA drive simulator ---------------------------------------------------------------------------

def test_sea_step_response_matches_targets():
    rise, overshoot = step_response(SEADrive(1, ("j",), 0.0005, "cpu"))
    assert abs(rise - TARGETS.rise_s) <= 0.3 * TARGETS.rise_s, rise
    assert abs(overshoot - TARGETS.overshoot) <= 0.3 * TARGETS.overshoot, overshoot


def test_sea_steady_state_gains_and_saturation():
    drive = SEADrive(1, ("j",), DT, "cpu")
    stiffness = steady_torque(drive, 0.2, 0.0) / 0.2
    # the slope between two speeds of one sign cancels the Coulomb friction
    velocity_gain = (steady_torque(drive, 0.2, 1.0) - steady_torque(drive, 0.2, 3.0)) / 2.0
    assert stiffness == pytest.approx(TARGETS.stiffness, rel=0.03)
    assert velocity_gain == pytest.approx(TARGETS.velocity_gain, rel=0.05)
    assert TARGETS.saturation[0] <= steady_torque(drive, 2.0, 0.0) <= TARGETS.saturation[1]
    assert steady_torque(drive, 1.0, 7.5) == pytest.approx(TARGETS.torque_at_1rad_7p5, abs=3.0)


# -- every model ------------------------------------------------------------------------------------

@pytest.mark.parametrize("model", sorted(ACTUATOR_MODELS))
def test_torque_finite_and_within_envelope(model):
    torch.manual_seed(0)
    n, joints = 16, alma.LEG_JOINTS
    actuator = make_actuator(leg_cfg(model), joints, n, DT, "cpu")
    qd = 20.0 * torch.rand(n, len(joints)) - 10.0  # each joint moves at its own constant speed
    q = torch.zeros(n, len(joints))
    for _ in range(60):
        tau = actuator.compute(6.0 * torch.rand(n, len(joints)) - 3.0, q, qd)
        lower, upper = torque_speed_limits(qd, alma.LEG_TORQUE_LIMIT, alma.LEG_VELOCITY_LIMIT,
                                           alma.LEG_ENVELOPE_STALL_TORQUE)
        assert torch.isfinite(tau).all()
        assert (tau >= lower - 1e-4).all() and (tau <= upper + 1e-4).all()
        q = q + qd * DT
    assert tau.abs().max() > 10.0  # the drive did push


def test_ideal_pd_envelope():
    pd = IdealPD(1, ("j",) * 4, DT, "cpu", kp=80.0, kd=2.0, torque_limit=80.0, velocity_limit=7.5,
                 stall_torque=120.0)
    qd = torch.tensor([[0.0, 5.0, -5.0, -8.0]])
    tau_up = pd.compute(torch.full((1, 4), 10.0), torch.zeros(1, 4), qd)
    tau_down = pd.compute(torch.full((1, 4), -10.0), torch.zeros(1, 4), qd)
    # along the motion the line stall 120 (1 - |v| / 7.5) caps it; braking gets the full 80 Nm
    assert tau_up[0].tolist() == pytest.approx([80.0, 40.0, 80.0, 80.0])
    assert tau_down[0].tolist() == pytest.approx([-80.0, -80.0, -40.0, 0.0])
    inside = pd.compute(torch.full((1, 4), 0.1), torch.zeros(1, 4), torch.zeros(1, 4))
    assert inside[0].tolist() == pytest.approx([8.0] * 4)


# -- arm drive --------------------------------------------------------------------------------------

def make_arm(n: int, friction=(0.0, 0.0), delay=(0, 3)) -> DelayedFrictionPD:
    kp, kd = alma.ARM_PD_GAINS
    return DelayedFrictionPD(n, alma.ARM_JOINTS, DT, "cpu", kp, kd, alma.ARM_TORQUE_LIMIT, alma.ARM_VELOCITY_LIMIT,
                             friction_range=friction, delay_steps_range=delay)


def test_arm_delay_is_exact_per_env():
    """The position target arrives d steps late; the PD acts on the current q, qd; friction is the solver's."""
    torch.manual_seed(1)
    n, steps = 40, 12
    kp, kd = alma.ARM_PD_GAINS
    arm = make_arm(n, friction=(0.1, 0.3))
    delays = arm.delay_steps.clone()
    assert set(delays.tolist()) == {0, 1, 2, 3}
    targets = 0.5 * torch.rand(steps, n, 6) - 0.25
    q = 0.2 * torch.rand(steps, n, 6) - 0.1
    qd = 0.6 * torch.rand(steps, n, 6) - 0.3
    out = torch.stack([arm.compute(targets[k], q[k], qd[k]) for k in range(steps)])
    for env, d in enumerate(delays.tolist()):
        # the episode's first target stands for the ones before it
        seen = targets[(torch.arange(steps) - d).clamp(min=0), env]
        expected = kp * (seen - q[:, env]) - kd * qd[:, env]
        assert torch.allclose(out[:, env], expected, atol=1e-5), f"env {env} delay {d}"
    # a reset env draws a new delay, and its first target fills its history: full torque at once
    arm.reset(torch.tensor([0, 1]))
    first = arm.compute(targets[0], q[0], qd[0])
    for env in (0, 1):
        expected = kp * (targets[0, env] - q[0, env]) - kd * qd[0, env]
        assert torch.allclose(first[env], expected, atol=1e-5)


def test_arm_friction_is_drawn_per_episode_and_joint_for_the_solver():
    arm = make_arm(200, friction=(0.1, 0.5), delay=(0, 0))
    f = arm.joint_friction
    assert f.shape == (200, 6) and f.min() >= 0.1 and f.max() <= 0.5 and f.std() > 0.05
    before = f.clone()
    arm.reset(torch.tensor([0, 1]))
    assert not torch.equal(arm.joint_friction[:2], before[:2]) and torch.equal(arm.joint_friction[2:], before[2:])


# -- actuator network -------------------------------------------------------------------------------

class Probe(nn.Module):
    """A 'network' whose output is a weighted sum of its 6 inputs, to read which history it was fed."""

    def __init__(self) -> None:
        super().__init__()
        self.register_buffer("w", torch.tensor([1.0, 10.0, 100.0, 0.0, 0.0, 0.0]))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x * self.w).sum(-1)


def test_network_history_is_two_and_four_steps_and_resets_per_env():
    net = ActuatorNet(2, ("a", "b"), DT, "cpu", torch.jit.script(Probe()), 1e6, 1e6, None)
    zero = torch.zeros(2, 2)
    errors = [0.001 * (k + 1) for k in range(8)]
    for k, e in enumerate(errors):
        out = net.compute(torch.full((2, 2), e), zero, zero)
        expected = e + 10 * (errors[k - 2] if k >= 2 else 0.0) + 100 * (errors[k - 4] if k >= 4 else 0.0)
        assert torch.allclose(out, torch.full((2, 2), expected))
    net.reset(torch.tensor([0]))
    out = net.compute(torch.full((2, 2), 0.5), zero, zero)
    assert torch.allclose(out[0], torch.full((2,), 0.5))  # env 0 starts from zero history
    assert torch.allclose(out[1], torch.full((2,), 0.5 + 10 * errors[-2] + 100 * errors[-4]))  # env 1 keeps its own


def test_network_missing_or_broken_file_errors(tmp_path):
    missing = leg_cfg("actuator_net", network_path=str(tmp_path / "none.pt"))
    with pytest.raises(FileNotFoundError, match="none.pt not found; train one with .*train_actuator_net"):
        make_actuator(missing, alma.LEG_JOINTS, 1, DT, "cpu")
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a network")
    with pytest.raises(RuntimeError, match="broken.pt is not a loadable TorchScript module"):
        make_actuator(leg_cfg("actuator_net", network_path=str(broken)), alma.LEG_JOINTS, 1, DT, "cpu")


# -- drive logs ------------------------------------------------------------------------------------

def small_log(num: int = 40, joints: int = 2) -> DriveLog:
    rng = np.random.default_rng(0)
    return DriveLog(400.0, np.arange(num) / 400.0, np.array([f"j{i}" for i in range(joints)]),
                    *(rng.normal(size=(num, joints)) for _ in range(4)))


def write(path: Path, **changes) -> Path:
    log = small_log()
    arrays = {"format_version": 1, "sample_rate": 400.0, "time": log.time, "joint_names": log.joint_names,
              "q_target": log.q_target, "q": log.q, "qd": log.qd, "tau": log.tau}
    arrays.update(changes)
    np.savez(path, **{k: v for k, v in arrays.items() if v is not None})
    return path


def test_log_roundtrip_and_training_pairs(tmp_path):
    log = small_log()
    save_drive_log(tmp_path / "log.npz", log)
    loaded = load_drive_log(tmp_path / "log.npz")
    assert np.array_equal(loaded.tau, log.tau) and loaded.sample_rate == 400.0
    x, y = training_pairs(loaded)
    # T' = T - 9: 8 samples of history before a pair and the 2-sample (5 ms) torque hold from it
    assert x.shape == (31, 2, 6) and y.shape == (31, 2)
    err = log.q_target - log.q
    for t, j in ((0, 0), (20, 1), (30, 1)):  # pair t is sample t + 8: errors now, 4 and 8 samples back, velocities
        expected = [err[t + 8, j], err[t + 4, j], err[t, j], log.qd[t + 8, j], log.qd[t + 4, j], log.qd[t, j]]
        assert x[t, j].tolist() == pytest.approx(expected, rel=1e-6)
        # the target: the measured torque averaged over the 5 ms that start at the pair's sample
        assert float(y[t, j]) == pytest.approx((log.tau[t + 8, j] + log.tau[t + 9, j]) / 2, rel=1e-5, abs=1e-6)


def test_log_loader_errors(tmp_path):
    with pytest.raises(DriveLogError, match=r"lacks channel\(s\) \['tau'\]"):
        load_drive_log(write(tmp_path / "a.npz", tau=None))
    time = np.arange(40) / 400.0
    time[10] = time[8]
    with pytest.raises(DriveLogError, match="not strictly increasing at sample 10"):
        load_drive_log(write(tmp_path / "b.npz", time=time))
    with pytest.raises(DriveLogError, match="sampled at 200 Hz but 400 Hz is needed"):
        load_drive_log(write(tmp_path / "c.npz", sample_rate=200.0, time=np.arange(40) / 200.0))
    with pytest.raises(DriveLogError, match="does not match sample_rate 400 Hz"):
        load_drive_log(write(tmp_path / "d.npz", time=np.arange(40) / 200.0))
    with pytest.raises(DriveLogError, match=r"channel qd has shape \(39, 2\)"):
        load_drive_log(write(tmp_path / "e.npz", qd=np.zeros((39, 2))))
    nan_q = small_log().q
    nan_q[5, 1] = np.nan
    with pytest.raises(DriveLogError, match=r"channel q has a NaN or inf at index \(5, 1\)"):
        load_drive_log(write(tmp_path / "f.npz", q=nan_q))


# -- training ----------------------------------------------------------------------------------------

def test_tiny_training_lowers_validation_error():
    torch.manual_seed(0)
    log = generate(6000, seed=3)
    x, y = training_pairs(log)
    train, val = segment_split(len(x), log.num_joints, 8, 800, 0.25, seed=0)
    assert train.any() and val.any() and not (train & val).any()
    assert (val.any(0) != train.any(0)).all()  # whole joints' segments are held out
    _, history = train_network(x[train], y[train], x[val], y[val], epochs=6, seed=0, batch_size=256)
    assert history[-1] < 0.7 * history[0]
    assert history[-1] < 0.5 * rms(torch.zeros_like(y[val]), y[val])
