"""BatchedSim against hand-stepped MjData: trajectories, subset resets, instability flags, read-outs."""

import mujoco
import numpy as np
import pytest
import torch

from legged_fall.sim.batched import BatchedSim
from resources.robots import alma


def _random_torque(n, steps, seed=0):
    g = torch.Generator().manual_seed(seed)
    return (torch.rand(steps, n, 18, generator=g) - 0.5) * 40.0


def test_matches_hand_stepped_mjdata(model):
    n, steps = 3, 60
    sim = BatchedSim(n, nthread=2, model=model)
    torques = _random_torque(n, steps)
    for t in range(steps):
        sim.step(torques[t])
    for env in range(n):
        data = mujoco.MjData(model)
        for t in range(steps):
            data.ctrl[:] = torques[t, env].double().numpy()
            mujoco.mj_step(model, data)
        np.testing.assert_allclose(sim.state.joint_pos[env].numpy(), data.qpos[7:], atol=1e-10)
        np.testing.assert_allclose(sim.state.base_pos[env].numpy(), data.qpos[:3], atol=1e-10)
        np.testing.assert_allclose(sim.state.joint_vel[env].numpy(), data.qvel[6:], atol=1e-9)


def test_deterministic_for_fixed_inputs(model):
    runs = []
    for _ in range(2):
        sim = BatchedSim(4, nthread=2, model=model)
        for tau in _random_torque(4, 30, seed=3):
            sim.step(tau)
        runs.append(sim.state.joint_pos.clone())
    assert torch.equal(runs[0], runs[1])


def test_reset_subset_leaves_others_alone(model):
    n, steps = 4, 40
    torques = _random_torque(n, steps, seed=1)
    ref = BatchedSim(n, nthread=2, model=model)
    sim = BatchedSim(n, nthread=2, model=model)
    for t in range(steps):
        ref.step(torques[t])
        sim.step(torques[t])
        if t == 20:
            qpos = torch.from_numpy(model.qpos0.copy())[None]
            qpos[0, 2] = 1.5
            sim.reset(torch.tensor([1]), qpos=qpos)
            assert float(sim.state.base_pos[1, 2]) == pytest.approx(1.5)
    keep = [0, 2, 3]
    assert torch.equal(sim.state.joint_pos[keep], ref.state.joint_pos[keep])
    assert not torch.allclose(sim.state.joint_pos[1], ref.state.joint_pos[1])


def test_injected_nan_is_flagged_for_that_env_only(model):
    sim = BatchedSim(4, nthread=2, model=model)
    sim.step(torch.zeros(4, 18))
    sim._qvel[2, 8] = np.nan
    unstable = sim.step(torch.zeros(4, 18))
    assert unstable.tolist() == [False, False, True, False]
    sim.reset(torch.tensor([2]))
    assert not sim.step(torch.zeros(4, 18)).any()
    assert torch.isfinite(sim.state.joint_vel).all()


def test_exploding_state_is_flagged(model):
    sim = BatchedSim(2, nthread=1, model=model)
    sim._qvel[1, 6 + 17] = 1e4  # a wrist spinning far past any real speed, finite but exploding
    unstable = sim.step(torch.zeros(2, 18))
    assert unstable.tolist() == [False, True]


def test_readouts_of_a_free_fall_and_a_resting_robot(model):
    sim = BatchedSim(1, nthread=1, model=model)
    qpos = torch.from_numpy(model.qpos0.copy())[None]
    qpos[0, 2] = 3.0
    sim.reset(qpos=qpos)
    sim.step(torch.zeros(1, 18), nstep=10)
    # free fall: every body accelerates at g, no contact, joints carry no load
    acc = sim.body_linear_acc()[0]
    np.testing.assert_allclose(acc.numpy(), np.tile([0, 0, -9.81], (len(alma.ROBOT_BODIES), 1)), atol=1e-6)
    assert float(sim.state.contact_force.abs().max()) == 0.0
    assert float(sim.state.joint_force.norm(dim=-1).max()) < 1e-6


def test_per_env_parameters(model):
    sim = BatchedSim(2, nthread=1, model=model)
    mass = sim.body_mass()
    mass[1, model.body("base").id] += 5.0
    sim.set_const()
    masses = sim.masses()
    assert masses.shape == (2, len(alma.ROBOT_BODIES))
    assert float(masses[1, 0] - masses[0, 0]) == pytest.approx(5.0)
    friction = sim.geom_friction()
    assert friction.shape == (2, model.ngeom, 3)


def test_joint_friction_adds_to_the_named_joints_own_per_env(model):
    # what it does to a standing robot is tested in test_closed_loop (the stance is still from 2 s on)
    sim = BatchedSim(2, nthread=2, model=model)
    sim.set_added_joint_friction(alma.LEG_JOINTS, 0.3)
    sim.set_added_joint_friction(alma.LEG_JOINTS[:1], torch.tensor([0.0, 0.1]))  # set, not added to the 0.3
    legs = [int(model.jnt_dofadr[model.joint(j).id]) for j in alma.LEG_JOINTS]
    expected = np.repeat(model.dof_frictionloss[None].copy(), 2, axis=0)
    expected[:, legs[1:]] += 0.3
    expected[1, legs[0]] += 0.1
    np.testing.assert_allclose(sim.batch.expand("dof_frictionloss"), expected)
    per_joint = torch.tensor([[0.1, 0.2], [0.3, 0.4]])  # (N, J): per env and joint
    sim.set_added_joint_friction(alma.ARM_JOINTS[:2], per_joint)
    arm = [int(model.jnt_dofadr[model.joint(j).id]) for j in alma.ARM_JOINTS[:2]]
    expected[:, arm] += per_joint.numpy()
    np.testing.assert_allclose(sim.batch.expand("dof_frictionloss"), expected)
