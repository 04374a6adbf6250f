"""Shared set-up for the benchmarks: limp robots lying on the ground after a fall, the options, loading and
rollout of the analyses of a policy on fixed falls, and the arm's contacts in a state."""

from __future__ import annotations

import argparse

import mujoco
import numpy as np
import torch

from legged_fall.evaluation.run import control_steps, start_falls
from legged_fall.playback import LoadedPolicy, load_policy
from legged_fall.sim.batched import BatchedSim
from resources.robots import alma

TASK = "alma_recover"  # the task the policy analyses load their checkpoints into


def fallen_states(num_envs: int, seed: int = 0, settle_s: float = 1.5) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, qvel) of num_envs limp robots at rest on the ground after falls in random directions."""
    rng = np.random.default_rng(seed)
    sim = BatchedSim(num_envs, nthread=2)
    qpos = np.tile(sim.model.qpos0, (num_envs, 1))
    qpos[:, 2] = 0.7
    axis = rng.normal(size=(num_envs, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    angle = rng.uniform(0, np.pi, size=num_envs)
    qpos[:, 3] = np.cos(angle / 2)
    qpos[:, 4:7] = axis * np.sin(angle / 2)[:, None]
    qpos[:, 7:] = np.array(alma.default_joint_pos()) + rng.uniform(-0.5, 0.5, size=(num_envs, alma.NUM_JOINTS))
    sim.reset(qpos=torch.from_numpy(qpos))
    zero = torch.zeros(num_envs, alma.NUM_JOINTS)
    sim.step(zero, nstep=int(settle_s / sim.dt))
    return sim.state_arrays()


def policy_analysis_parser(doc: str, episodes: int) -> argparse.ArgumentParser:
    """The options of an analysis of a policy on fixed falls: its checkpoint, the number of falls and their seed."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--checkpoint", default="resources/policies/alma_recover/model.pt")
    parser.add_argument("--episodes", type=int, default=episodes)
    parser.add_argument("--seed", type=int, default=7)
    return parser


def parse_and_load(parser: argparse.ArgumentParser, argv: list[str] | None) -> tuple[argparse.Namespace, LoadedPolicy]:
    """The parsed options and the checkpoint's policy in an env of one episode per fall."""
    args = parser.parse_args(argv)
    return args, load_policy(TASK, args.checkpoint, num_envs=args.episodes)


def episode_peaks(env, controller, seed: int, on_step=None) -> np.ndarray:
    """(envs, joints) largest internal force of each joint over each episode's controlled part (N)."""
    peak = torch.zeros(env.num_envs, env.num_joints)
    with torch.inference_mode():
        obs = start_falls(env, controller, seed)
        # the last step would reset the envs to the next falls
        for _ in control_steps(env, controller, obs, env.max_episode_length - 1):
            force = env.damage.peak_joint_force.cpu() * env.actuators_enabled_last_step.cpu().unsqueeze(-1)
            peak = torch.maximum(peak, force)
            if on_step is not None:
                on_step(env)
    return peak.numpy()


def arm_body_ids(model: mujoco.MjModel) -> set[int]:
    """The body ids of ALMA's arm links."""
    return {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in alma.ARM_BODIES}


def arm_contacts(model: mujoco.MjModel, data: mujoco.MjData, arm: set[int]) -> list[tuple[int, int, int]]:
    """(contact index, body 1, body 2) of each of data's contacts that touches a body in arm."""
    found = []
    for c in range(data.ncon):
        b1, b2 = int(model.geom_bodyid[data.contact[c].geom1]), int(model.geom_bodyid[data.contact[c].geom2])
        if b1 in arm or b2 in arm:
            found.append((c, b1, b2))
    return found


def body_pair_name(model: mujoco.MjModel, b1: int, b2: int) -> str:
    """'a - b', the two bodies' names in alphabetical order."""
    return " - ".join(sorted(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in (b1, b2)))
