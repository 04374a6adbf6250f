"""The left-right mirror for rsl-rl-lib's symmetry augmentation: derivation, involution, layout, physics."""

from types import SimpleNamespace

import mujoco
import numpy as np
import pytest
import torch
from rsl_rl.utils import resolve_callable
from tensordict import TensorDict

import legged_fall.sim.batched as batched
import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall.envs.symmetry import (
    check_joint_mirror,
    group_widths,
    joint_mirror,
    mirror_actions,
    mirror_batch,
    mirror_observations,
    partner,
)
from legged_fall.registry import make_cfgs, make_env
from legged_fall.sim.model import compile_model
from resources.robots import alma

ALL, LEGS = tuple(range(alma.NUM_JOINTS)), tuple(range(len(alma.LEG_JOINTS)))
# what the FK derivation gives (a regression table; the derivation itself is tested below)
EXPECTED_SIGNS = {"HAA": -1.0, "HFE": 1.0, "KFE": 1.0, "SH_ROT": -1.0, "SH_FLE": 1.0, "EL_FLE": 1.0,
                  "FA_ROT": -1.0, "WR_FLE": 1.0, "WR_ROT": -1.0}


def random_obs(num_actions, batch=5, seed=0):
    g = torch.Generator().manual_seed(seed)
    widths = group_widths(num_actions)
    return TensorDict({k: torch.randn(batch, w, generator=g) for k, w in widths.items()}, batch_size=[batch])


# -- 2. derivation: the mirrored configuration mirrors every body ---------------------------------------------
def test_joint_mirror_matches_the_table():
    jm = joint_mirror()
    for j, name in enumerate(alma.JOINT_NAMES):
        assert alma.JOINT_NAMES[jm.perm[j]] == partner(name)
        assert jm.sign[j] == EXPECTED_SIGNS[name.split("_", 1)[1] if name[:2] in alma.LEGS else name], name
    default = np.asarray(alma.default_joint_pos())
    np.testing.assert_allclose(jm.apply(default), default)  # HAA -0.15 left / +0.15 right is mirror-symmetric


def test_mirrored_configuration_puts_every_body_at_its_partners_mirror_image(model):
    jm = joint_mirror()
    configs = np.random.default_rng(3).uniform(-2.0, 2.0, (6, alma.NUM_JOINTS))
    res = check_joint_mirror(model, jm, configs)
    bodies = [model.body(i).name for i in range(model.nbody)]
    for i, b in enumerate(bodies):
        # body frames: the mirror image up to a fixed relabelling of axes (1e-7: the MJCF's pi/2 is 1.5707963)
        assert res.rotation[i] < 1e-6, b
        assert res.offset_normal[i] < 1e-6, b
        if b == "wrist":
            # the model's wrist joint sits 0.03 m off the plane along its own axis (pos "0 -0.03 0.4118" in the
            # forearm): the mirror slides it along that axis, which moves no other body
            assert res.position[i] == pytest.approx(0.06, abs=1e-6)
        else:
            assert res.position[i] < 1e-6, b
        # the legs' masses are mirrored exactly; base and arm centres of mass lie up to 1 mm off the plane
        assert res.com[i] < (1e-9 if b[:2] in alma.LEGS else 2.5e-3), b


def test_a_wrong_sign_or_permutation_fails_the_fk_check(model):
    jm = joint_mirror()
    configs = np.random.default_rng(4).uniform(-1.5, 1.5, (3, alma.NUM_JOINTS))
    for j in range(alma.NUM_JOINTS):
        sign = list(jm.sign)
        sign[j] = -sign[j]
        res = check_joint_mirror(model, type(jm)(jm.perm, tuple(sign)), configs)
        assert max(res.rotation.max(), res.position.max()) > 1e-2, alma.JOINT_NAMES[j]
    identity = type(jm)(tuple(range(alma.NUM_JOINTS)), jm.sign)
    assert check_joint_mirror(model, identity, configs).position.max() > 1e-2


# -- 1. mirroring twice is the identity --------------------------------------------------------------------------
@pytest.mark.parametrize("actuated", [ALL, LEGS])
def test_mirror_twice_is_the_identity(actuated):
    obs = random_obs(len(actuated))
    once = mirror_observations(obs, actuated)
    assert not torch.equal(once["policy"], obs["policy"])
    twice = mirror_observations(once, actuated)
    for k in obs.keys():
        torch.testing.assert_close(twice[k], obs[k], rtol=0, atol=0)
    actions = torch.randn(7, len(actuated))
    torch.testing.assert_close(mirror_actions(mirror_actions(actions, actuated), actuated), actions, rtol=0, atol=0)


def test_observation_terms_mirror_as_vectors_pseudo_vectors_and_swapped_legs():
    obs = random_obs(alma.NUM_JOINTS, batch=1)
    m = mirror_observations(obs, ALL)
    s, ms = obs["state"][0], m["state"][0]
    torch.testing.assert_close(ms[0:3], s[0:3] * torch.tensor([1.0, -1.0, 1.0]))  # projected gravity
    torch.testing.assert_close(ms[3:6], s[3:6] * torch.tensor([-1.0, 1.0, -1.0]))  # angular velocity
    lf_haa, rf_haa, rh_kfe, lh_kfe = (alma.JOINT_NAMES.index(n) for n in ("LF_HAA", "RF_HAA", "RH_KFE", "LH_KFE"))
    sh_rot = alma.JOINT_NAMES.index("SH_ROT")
    for offset in (6, 24, 42):  # joint_pos, joint_vel, actions
        assert ms[offset + lf_haa] == -s[offset + rf_haa]
        assert ms[offset + rh_kfe] == s[offset + lh_kfe]
        assert ms[offset + sh_rot] == -s[offset + sh_rot]
    p, mp = obs["privileged"][0], m["privileged"][0]
    torch.testing.assert_close(mp[0:4], p[[1, 0, 3, 2]])  # feet LF RF LH RH
    lf_shank = 4 + alma.DAMAGE_BODIES.index("LF_shank")
    assert mp[lf_shank] == p[4 + alma.DAMAGE_BODIES.index("RF_shank")]
    torch.testing.assert_close(mp[-4:], p[-4:] * torch.tensor([1.0, -1.0, 1.0, 1.0]))  # base lin vel, height
    torch.testing.assert_close(m["mdp"], obs["mdp"])
    torch.testing.assert_close(m["episode_progress"], obs["episode_progress"])


# -- 4. mirror_batch: shapes, order, None, errors ---------------------------------------------------------------
@pytest.mark.parametrize("actuated", [ALL, LEGS])
def test_mirror_batch_puts_originals_first_and_mirrors_second(actuated):
    env = SimpleNamespace(num_actions=len(actuated), actuated=torch.tensor(actuated))
    obs, actions = random_obs(len(actuated), batch=6), torch.randn(6, len(actuated))
    obs_aug, act_aug = mirror_batch(env=env, obs=obs, actions=actions)
    assert obs_aug.batch_size == torch.Size([12]) and act_aug.shape == (12, len(actuated))
    mirrored = mirror_observations(obs, actuated)
    for k in obs.keys():
        assert obs_aug[k].shape == (12, obs[k].shape[-1])
        assert torch.equal(obs_aug[k][:6], obs[k]) and torch.equal(obs_aug[k][6:], mirrored[k])
    assert torch.equal(act_aug[:6], actions) and torch.equal(act_aug[6:], mirror_actions(actions, actuated))
    none_obs, only_act = mirror_batch(env=env, obs=None, actions=actions)
    assert none_obs is None and torch.equal(only_act, act_aug)
    only_obs, none_act = mirror_batch(env=env, obs=obs, actions=None)
    assert none_act is None and torch.equal(only_obs["policy"], obs_aug["policy"])
    # without an env the layout follows the widths
    assert torch.equal(mirror_batch(obs=obs, actions=actions)[1], act_aug)
    assert resolve_callable("legged_fall.envs.symmetry:mirror_batch") is mirror_batch


def test_a_wrong_layout_raises_a_clear_error():
    env = SimpleNamespace(num_actions=12, actuated=torch.arange(12))
    with pytest.raises(ValueError, match="'policy' is 60 wide; the mirror expects 54"):
        mirror_batch(env=env, obs=random_obs(18))
    obs = random_obs(18)
    obs["extra"] = torch.zeros(5, 2)
    with pytest.raises(KeyError, match="'extra' has no mirror"):
        mirror_batch(obs=obs)
    with pytest.raises(ValueError, match="13 actions"):
        mirror_batch(actions=torch.zeros(2, 13))
    with pytest.raises(ValueError, match="not closed under the mirror"):
        mirror_batch(env=SimpleNamespace(num_actions=1, actuated=torch.tensor([0])), actions=torch.zeros(2, 1))


# -- 3. physics: the mirror image of a trajectory is a trajectory -----------------------------------------------
OVERRIDES = [
    "env.env.num_envs=2", "env.sim.nthread=1", "env.observations.noise.enabled=false",
    "env.domain_rand.added_base_mass_range=[0,0]", "env.domain_rand.friction_range=[1,1]",
    "env.actuators.arm.friction_range=[0,0]", "env.actuators.arm.delay_steps_range=[0,0]",
    "env.actuators.legs.model=ideal_pd",  # the learned leg drive need not be odd in its inputs
    # the curriculum's righting torque mirrors too (a sign error would part the pair by rad/s); at its default
    # 600 Nm the fast spin it gives amplifies the 1 mm centre-of-mass asymmetry past the bounds below
    "env.curriculum.righting_torque=60",
]


STATE_TERMS = {"projected_gravity": slice(0, 3), "base_ang_vel": slice(3, 6), "joint_pos": slice(6, 24),
               "joint_vel": slice(24, 42)}


def symmetric_masses(robot=alma.SPEC):
    """The shipped model with the centres of mass of the base and arm links moved onto the plane (<= 1 mm)."""
    model = compile_model(robot)
    data = mujoco.MjData(model)
    data.qpos[3] = 1.0
    mujoco.mj_kinematics(model, data)
    for b in range(1, model.nbody):
        if partner(model.body(b).name) == model.body(b).name:
            com = data.xmat[b].reshape(3, 3) @ model.body_ipos[b] + data.xpos[b]
            com[1] = 0.0
            model.body_ipos[b] = data.xmat[b].reshape(3, 3).T @ (com - data.xpos[b])
    return model


def mirrored_pair_errors(task, steps=20, seed=0):
    """Env 1 starts in the mirror state of env 0 and gets the mirrored actions: max |obs_1 - mirror(obs_0)| per
    observation group and per term of the state group."""
    env_cfg, _ = make_cfgs(task, OVERRIDES)
    env = make_env(task, env_cfg, seed=seed)
    jm = joint_mirror()
    perm, sign = list(jm.perm), torch.tensor(jm.sign, dtype=torch.float64)
    g = torch.Generator().manual_seed(seed)
    f64 = dict(dtype=torch.float64)
    qpos, qvel = torch.zeros(2, 7 + alma.NUM_JOINTS, **f64), torch.zeros(2, 6 + alma.NUM_JOINTS, **f64)
    # in the air (no ground contact within `steps`), tumbling, legs spread about the stance, arm raised clear
    # of the base so that no link touches another
    quat = torch.randn(4, generator=g, **f64)
    qpos[0, :7] = torch.cat([torch.tensor([0.1, 0.2, 2.0], **f64), quat / quat.norm()])
    arm_raised = torch.tensor([0.0, -0.6, 1.6, 0.0, 0.3, 0.0], **f64)
    qpos[0, 7:] = torch.tensor(alma.default_joint_pos(), **f64) + 0.2 * torch.randn(alma.NUM_JOINTS, generator=g, **f64)
    qpos[0, 7 + 12:] += arm_raised - torch.tensor(alma.pose("stand")[12:], **f64)
    qvel[0] = 0.5 * torch.randn(6 + alma.NUM_JOINTS, generator=g, **f64)
    qpos[1, :3] = qpos[0, :3] * torch.tensor([1.0, -1.0, 1.0], **f64)
    qpos[1, 3:7] = qpos[0, 3:7] * torch.tensor([1.0, -1.0, 1.0, -1.0], **f64)  # M R M for the quaternion
    qpos[1, 7:] = sign * qpos[0, 7:][perm]
    qvel[1, :3] = qvel[0, :3] * torch.tensor([1.0, -1.0, 1.0], **f64)  # world linear velocity: a vector
    qvel[1, 3:6] = qvel[0, 3:6] * torch.tensor([-1.0, 1.0, -1.0], **f64)  # base-frame angular velocity
    qvel[1, 6:] = sign * qvel[0, 6:][perm]
    env.sim.reset(qpos=qpos, qvel=qvel)
    env._refresh_state()
    env.damage.reset(torch.arange(2))
    env.actuators.reset(torch.arange(2))
    env.episode_length_buf[:] = 0
    env.disabled_steps[:] = 0
    actuated = tuple(env.actuated.tolist())
    errors, touched = {}, 0.0
    for _ in range(steps):
        _, actions = mirror_batch(env, actions=0.3 * torch.randn(1, env.num_actions, generator=g))
        obs, _, done, _ = env.step(actions)
        assert not done.any()
        touched = max(touched, float(obs["privileged"][:, : 4 + len(alma.DAMAGE_BODIES)].abs().max()))
        mirrored = mirror_observations(obs[0:1], actuated)
        diff = {k: obs[1:2][k] - mirrored[k] for k in obs.keys()}
        diff.update({f"state/{term}": diff["state"][:, cols] for term, cols in STATE_TERMS.items()})
        for k, d in diff.items():
            errors[k] = max(errors.get(k, 0.0), float(d.abs().max()))
    assert touched == 0.0, "a body touched something: contacts need not be symmetric"
    return errors


@pytest.mark.parametrize("task", ["alma_recover", "alma_recover_arm_tucked"])
def test_mirror_state_and_actions_give_the_mirror_trajectory(task, monkeypatch):
    # with the few-mm mass asymmetry of the shipped MJCF removed, the mirror is exact to float32 rounding
    monkeypatch.setattr(batched, "compile_model", symmetric_masses)
    errors = mirrored_pair_errors(task)
    assert max(errors.values()) < 1e-4, errors


@pytest.mark.parametrize("task", ["alma_recover", "alma_recover_arm_tucked"])
def test_shipped_model_is_mirror_symmetric_up_to_its_mass_asymmetry(task):
    # base and arm centres of mass up to 1 mm off the plane (see the FK test): over 0.2 s the trajectories part
    # by ~1e-3 in the base and joint angles, by ~3e-2 rad/s in the joint velocities of the light arm links
    errors = mirrored_pair_errors(task)
    assert errors["state/projected_gravity"] < 1e-3, errors
    assert errors["state/base_ang_vel"] < 5e-3, errors
    assert errors["state/joint_pos"] < 2e-3, errors
    assert errors["state/joint_vel"] < 6e-2, errors
    assert errors["privileged"] < 2e-3, errors  # base velocity and height; no contacts
    assert errors["mdp"] == 0.0 and errors["episode_progress"] == 0.0
