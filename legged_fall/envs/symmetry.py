"""Left-right mirror of ALMA for rsl-rl-lib's symmetry augmentation (algorithm.symmetry_cfg).

The mirror is the reflection about the base's x-z plane: the legs swap LF<->RF, LH<->RH, the arm maps
onto itself. A polar vector v -> (vx, -vy, vz), an angular velocity (pseudo-vector) w -> (-wx, wy, -wz).
A joint maps to its partner with a sign, q'[j] = sign[j] * q[perm[j]]. The signs are not written down:
joint_mirror() derives them from the MuJoCo model's forward kinematics (with the conjugation rule
M Rot(a, t) M = Rot(-M a, t), a joint whose partner's axis is -M a keeps its angle, one whose
partner's axis is +M a negates it), and check_joint_mirror() verifies them on random configurations.

Observation layout mirrored (legged_fall/envs/observations.py):
  policy, state     projected gravity (3, vector), base angular velocity (3, pseudo-vector),
                    joint_pos - reference (18: the default, a turn on for a wound turning joint),
                    joint_vel (18), actions (env.num_actions)
  privileged        foot contacts (4, LEGS order), body contacts (DAMAGE_BODIES order),
                    base linear velocity (3, vector), base height (1)
  mdp, episode_progress   unchanged
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np
import torch
from tensordict import TensorDict

from resources.robots import alma

REFLECT = np.diag([1.0, -1.0, 1.0])  # the mirror about the base x-z plane
VECTOR_SIGN = (1.0, -1.0, 1.0)
PSEUDO_VECTOR_SIGN = (-1.0, 1.0, -1.0)
STATE_HEAD = 3 + 3 + 2 * alma.NUM_JOINTS  # policy/state width before the action term
UNCHANGED_GROUPS = {"mdp": 3, "episode_progress": 1}


def partner(name: str) -> str:
    """The mirror partner of a joint, body or geom name: LF_x <-> RF_x, LH_x <-> RH_x, others themselves."""
    if name[:2] in alma.LEGS:
        return {"L": "R", "R": "L"}[name[0]] + name[1:]
    return name


def name_permutation(names: tuple[str, ...]) -> list[int]:
    """perm with names[perm[i]] == partner(names[i])."""
    return [names.index(partner(n)) for n in names]


@dataclass(frozen=True)
class JointMirror:
    """q'[j] = sign[j] * q[perm[j]] in alma.JOINT_NAMES order."""

    perm: tuple[int, ...]
    sign: tuple[float, ...]

    def apply(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(self.sign) * np.asarray(q)[..., list(self.perm)]


def _kinematics(model: mujoco.MjModel, data: mujoco.MjData, q: np.ndarray) -> None:
    """Forward kinematics with the base at the origin, unrotated: world frame = base frame."""
    data.qpos[:] = 0.0
    data.qpos[3] = 1.0
    data.qpos[7:] = q
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)


def _model() -> mujoco.MjModel:
    from legged_fall.sim.model import compile_model

    return compile_model()


def derive_joint_mirror(model: mujoco.MjModel) -> JointMirror:
    """The joint permutation and signs from the joint axes at q = 0, checked on random configurations."""
    names = tuple(model.joint(i).name for i in range(1, model.njnt))
    if names != alma.JOINT_NAMES:
        raise ValueError(f"the model's joints {names} are not alma.JOINT_NAMES {alma.JOINT_NAMES}")
    perm = name_permutation(names)
    data = mujoco.MjData(model)
    _kinematics(model, data, np.zeros(len(names)))
    axes = data.xaxis[1:]  # world (= base) axis of each hinge, JOINT_NAMES order
    sign = []
    for j, p in enumerate(perm):
        dot = float(-(REFLECT @ axes[p]) @ axes[j])
        if abs(abs(dot) - 1.0) > 1e-6:
            raise ValueError(
                f"joint {names[j]}'s axis {axes[j]} is neither the mirror image of {names[p]}'s axis "
                f"{axes[p]} nor its opposite at q = 0: the model is not left-right symmetric"
            )
        sign.append(float(np.sign(dot)))
    mirror = JointMirror(tuple(perm), tuple(sign))
    res = check_joint_mirror(model, mirror, np.random.default_rng(0).uniform(-1.5, 1.5, (4, len(names))))
    if res.rotation.max() > 1e-6 or res.offset_normal.max() > 1e-6:
        raise ValueError(f"the mirrored configuration does not mirror the bodies: {res}")
    default = np.asarray(alma.default_joint_pos())
    if not np.allclose(mirror.apply(default), default, atol=1e-9):
        raise ValueError("the default stance is not mirror-symmetric; the joint_pos - default term would not mirror")
    return mirror


@dataclass
class MirrorResiduals:
    """Worst case over the configurations, per body of the model (index = body id; world body 0 is zero).

    position        |p'_b - M p_partner(b)|, body origins
    com             |c'_b - M c_partner(b)|, body centres of mass
    rotation        change over the configurations of R'_b^T M R_partner(b) M (the mirrored frame up to a fixed
                    relabelling of the body's axes), Frobenius
    offset_normal   change over the configurations of R'_b^T (M p_partner(b) - p'_b), and the part of that fixed
                    offset across the body's joint axis: the mirror may only slide a joint along its own axis
    """

    position: np.ndarray
    com: np.ndarray
    rotation: np.ndarray
    offset_normal: np.ndarray


def check_joint_mirror(model: mujoco.MjModel, mirror: JointMirror, configs: np.ndarray) -> MirrorResiduals:
    """How far the mirrored configurations are from putting every body at its partner's mirror image."""
    data = mujoco.MjData(model)
    bodies = tuple(model.body(i).name for i in range(model.nbody))
    bperm = name_permutation(bodies)

    def poses(q):
        _kinematics(model, data, q)
        return data.xpos.copy(), data.xipos.copy(), data.xmat.reshape(-1, 3, 3).copy()

    def relative(q):
        p, c, r = poses(q)
        pm, cm, rm = poses(mirror.apply(q))
        mp, mc = p[bperm] @ REFLECT, c[bperm] @ REFLECT
        mr = REFLECT @ r[bperm] @ REFLECT
        rel_rot = np.einsum("bji,bjk->bik", rm, mr)
        rel_off = np.einsum("bji,bj->bi", rm, mp - pm)
        return np.linalg.norm(pm - mp, axis=1), np.linalg.norm(cm - mc, axis=1), rel_rot, rel_off

    _, _, rot0, off0 = relative(np.zeros(model.njnt - 1))
    # a joint slid along its own (local) axis: the only offset a hinge chain's kinematics cannot see
    local_axis = np.zeros((model.nbody, 3))
    for j in range(1, model.njnt):
        local_axis[model.jnt_bodyid[j]] = model.jnt_axis[j]
    across = off0 - np.sum(off0 * local_axis, axis=1, keepdims=True) * local_axis
    res = MirrorResiduals(np.zeros(model.nbody), np.zeros(model.nbody), np.zeros(model.nbody),
                          np.linalg.norm(across, axis=1))
    for q in np.atleast_2d(configs):
        pos, com, rot, off = relative(q)
        res.position = np.maximum(res.position, pos)
        res.com = np.maximum(res.com, com)
        res.rotation = np.maximum(res.rotation, np.linalg.norm(rot - rot0, axis=(1, 2)))
        res.offset_normal = np.maximum(res.offset_normal, np.linalg.norm(off - off0, axis=1))
    return res


@functools.lru_cache(maxsize=1)
def joint_mirror() -> JointMirror:
    """The derived joint mirror of the shipped ALMA model (computed once)."""
    return derive_joint_mirror(_model())


# -- observation and action layout ------------------------------------------------------------------------------
@dataclass(frozen=True)
class SignedPermutation:
    """x' = x[..., index] * sign."""

    index: torch.Tensor
    sign: torch.Tensor

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        return x[..., self.index] * self.sign.to(x.dtype)


def _signed(pairs: list[tuple[int, float]], device) -> SignedPermutation:
    index = torch.tensor([i for i, _ in pairs], dtype=torch.long, device=device)
    sign = torch.tensor([s for _, s in pairs], dtype=torch.float32, device=device)
    return SignedPermutation(index, sign)


def action_pairs(actuated: tuple[int, ...]) -> list[tuple[int, float]]:
    """(source index, sign) per action for the actions driving the joints `actuated` (JOINT_NAMES indices)."""
    jm = joint_mirror()
    slot = {j: k for k, j in enumerate(actuated)}
    missing = [alma.JOINT_NAMES[jm.perm[j]] for j in actuated if jm.perm[j] not in slot]
    if missing:
        raise ValueError(f"the actuated joints are not closed under the mirror: their partners {missing} are held")
    return [(slot[jm.perm[j]], jm.sign[j]) for j in actuated]


@functools.lru_cache(maxsize=8)
def layout(actuated: tuple[int, ...], device: str = "cpu") -> dict[str, SignedPermutation | None]:
    """Mirror of each observation group (None: unchanged) for a policy driving the joints `actuated`."""
    jm = joint_mirror()
    n = alma.NUM_JOINTS
    vec = [(i, s) for i, s in enumerate(VECTOR_SIGN)]
    state = vec + [(3 + i, s) for i, s in enumerate(PSEUDO_VECTOR_SIGN)]
    for offset in (6, 6 + n):  # joint_pos - reference, joint_vel
        state += [(offset + p, s) for p, s in zip(jm.perm, jm.sign)]
    state += [(STATE_HEAD + i, s) for i, s in action_pairs(actuated)]
    feet = name_permutation(alma.FOOT_GEOMS)
    bodies = name_permutation(alma.DAMAGE_BODIES)
    privileged = [(i, 1.0) for i in feet] + [(len(feet) + i, 1.0) for i in bodies]
    at = len(feet) + len(bodies)
    privileged += [(at + i, s) for i, s in enumerate(VECTOR_SIGN)] + [(at + 3, 1.0)]
    groups: dict[str, SignedPermutation | None] = {
        "policy": _signed(state, device), "state": _signed(state, device), "privileged": _signed(privileged, device)}
    groups.update(dict.fromkeys(UNCHANGED_GROUPS))
    return groups


def group_widths(num_actions: int) -> dict[str, int]:
    """The width of each observation group the mirror expects."""
    head = STATE_HEAD + num_actions
    return {"policy": head, "state": head, "privileged": 4 + len(alma.DAMAGE_BODIES) + 3 + 1, **UNCHANGED_GROUPS}


def _actuated(env, obs: TensorDict | None, actions: torch.Tensor | None) -> tuple[int, ...]:
    """The joints the policy drives: from the env, else from the action or observation width."""
    if env is not None and getattr(env, "actuated", None) is not None:
        actuated = tuple(int(j) for j in torch.as_tensor(env.actuated).tolist())
        if hasattr(env, "num_actions") and len(actuated) != env.num_actions:
            raise ValueError(f"env.actuated has {len(actuated)} joints but env.num_actions is {env.num_actions}")
        return actuated
    if env is not None and hasattr(env, "num_actions"):
        num = int(env.num_actions)
    elif actions is not None:
        num = actions.shape[-1]
    elif obs is not None and "policy" in obs.keys():
        num = obs["policy"].shape[-1] - STATE_HEAD
    else:
        raise ValueError("cannot tell the number of actions: pass env, actions or a 'policy' observation group")
    if num not in (alma.NUM_JOINTS, len(alma.LEG_JOINTS)):
        raise ValueError(f"{num} actions: the mirror knows {alma.NUM_JOINTS} (all joints) or "
                         f"{len(alma.LEG_JOINTS)} (the legs, arm held)")
    return tuple(range(num))


def mirror_observations(obs: TensorDict, actuated: tuple[int, ...]) -> TensorDict:
    """The mirror image of every observation group; raises on an unknown group or an unexpected width."""
    groups = layout(actuated, str(obs.device) if obs.device is not None else "cpu")
    widths = group_widths(len(actuated))
    out = {}
    for key in obs.keys():
        if key not in groups:
            raise KeyError(f"observation group '{key}' has no mirror; legged_fall.envs.symmetry knows {sorted(groups)}")
        x = obs[key]
        if x.shape[-1] != widths[key]:
            raise ValueError(
                f"observation group '{key}' is {x.shape[-1]} wide; the mirror expects {widths[key]} for "
                f"{len(actuated)} actions ({widths}): update legged_fall/envs/symmetry.py to the new layout"
            )
        out[key] = x.clone() if groups[key] is None else groups[key](x)
    return TensorDict(out, batch_size=obs.batch_size, device=obs.device)


@functools.lru_cache(maxsize=8)
def _action_mirror(actuated: tuple[int, ...], device: str) -> SignedPermutation:
    return _signed(action_pairs(actuated), device)


def mirror_actions(actions: torch.Tensor, actuated: tuple[int, ...]) -> torch.Tensor:
    """The mirror image of actions (joint-target offsets from the mirror-symmetric default stance)."""
    if actions.shape[-1] != len(actuated):
        raise ValueError(f"actions are {actions.shape[-1]} wide; the env drives {len(actuated)} joints")
    return _action_mirror(actuated, str(actions.device))(actions)


def mirror_batch(env=None, obs: TensorDict | None = None, actions: torch.Tensor | None = None
                 ) -> tuple[TensorDict | None, torch.Tensor | None]:
    """rsl-rl-lib data_augmentation_func: originals first, their mirror images second, along dim 0."""
    actuated = _actuated(env, obs, actions)
    obs_aug = None if obs is None else torch.cat([obs, mirror_observations(obs, actuated)], dim=0)
    act_aug = None if actions is None else torch.cat([actions, mirror_actions(actions, actuated)], dim=0)
    return obs_aug, act_aug
