"""N copies of a robot's scene stepped across CPU threads by mujoco.batch, read out as torch tensors."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import mujoco
import numpy as np
import torch
from mujoco.batch import Batch

from legged_fall.sim.model import SensorLayout, compile_model, sensor_layout
from resources.robots import alma
from resources.robots.spec import RobotSpec

# MuJoCo's own instability checks (it resets a simulation that trips them)
INSTABILITY_WARNINGS = [int(w) for w in (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)]


@dataclass
class SimState:
    """Torch views of the simulator state; refreshed in place by every step (float64, on the sim's device)."""

    base_pos: torch.Tensor  # (N, 3) world
    base_quat: torch.Tensor  # (N, 4) wxyz, world
    base_lin_vel: torch.Tensor  # (N, 3) world frame
    base_ang_vel: torch.Tensor  # (N, 3) base frame
    joint_pos: torch.Tensor  # (N, J) in the robot's joint_names order
    joint_vel: torch.Tensor  # (N, J)
    joint_acc: torch.Tensor  # (N, J)
    ground_force: torch.Tensor  # (N, B, 3) contact force from the ground on each of the robot's robot_bodies
    robot_force: torch.Tensor  # (N, B, 3) contact force from other robot bodies
    body_acc: torch.Tensor  # (N, B, 3) proper acceleration of each body's COM (accelerometer: a - g), world
    joint_force: torch.Tensor  # (N, J, 3) internal (constraint) force transmitted by each joint
    foot_force: torch.Tensor  # (N, 4, 3) ground contact force on each foot

    @property
    def contact_force(self) -> torch.Tensor:
        """Total contact force on each body (ground and self-contact)."""
        return self.ground_force + self.robot_force


class BatchedSim:
    """Holds N environments of one model; steps them all in one call per physics step."""

    def __init__(
        self,
        num_envs: int,
        nthread: int = 0,
        device: str | torch.device = "cpu",
        model: mujoco.MjModel | None = None,
        max_joint_vel: float = 100.0,
        robot: RobotSpec = alma.SPEC,
    ) -> None:
        self.robot = robot
        self.model = model if model is not None else compile_model(robot)
        self.num_envs = num_envs
        self.device = torch.device(device)
        self.dt = float(self.model.opt.timestep)
        # per policy step the env sets the drives' friction by joint name: look the dofs up once
        self._dof_of = {self.model.joint(j).name: int(self.model.jnt_dofadr[j]) for j in range(self.model.njnt)}
        self.max_joint_vel = max_joint_vel
        self.layout: SensorLayout = sensor_layout(robot)
        self.batch = Batch(self.model, nsim=num_envs, nthread=nthread)
        self._qpos = self.batch.bind("qpos")
        self._qvel = self.batch.bind("qvel")
        self._qacc = self.batch.bind("qacc")
        self._ctrl = self.batch.bind("ctrl")
        self._sensordata = self.batch.bind("sensordata")
        self._xfrc_applied = self.batch.bind("xfrc_applied")
        self._time = self.batch.bind("time")
        self._qacc_warmstart = self.batch.bind("qacc_warmstart")
        self._base_id = self.model.body(robot.base_body).id
        self._warned = self._instability_counts()
        self._gravity = torch.tensor(self.model.opt.gravity, device=self.device)
        self.body_ids = torch.tensor([self.model.body(b).id for b in robot.robot_bodies])
        self.unstable = torch.zeros(num_envs, dtype=torch.bool, device=self.device)
        self.state = self._make_state()
        self.reset()

    # -- per-environment model parameters --------------------------------------------------------
    def body_mass(self) -> np.ndarray:
        """Live (N, nbody) per-environment body masses; write to randomise, then call set_const()."""
        return self.batch.expand("body_mass")

    def geom_friction(self) -> np.ndarray:
        """Live (N, ngeom, 3) per-environment geom friction."""
        return self.batch.expand("geom_friction")

    def set_const(self, env_ids: torch.Tensor | None = None) -> None:
        """Recompute the constants derived from edited masses (subtree masses and the like)."""
        self.batch.set_const(None if env_ids is None else np.asarray(torch.as_tensor(env_ids).cpu(), dtype=np.int64))

    def set_added_joint_friction(self, joint_names: tuple[str, ...], friction: float | torch.Tensor) -> None:
        """Dry friction (Nm, MuJoCo frictionloss) on the named joints on top of the model's own: one value, (N,)
        per env, or (N, J) per env and joint."""
        dofs = [self._dof_of[name] for name in joint_names]
        added = torch.as_tensor(friction, dtype=torch.float64).cpu().numpy()
        added = added if added.ndim == 2 else added.reshape(-1, 1)
        self.batch.expand("dof_frictionloss")[:, dofs] = self.model.dof_frictionloss[dofs] + added

    def masses(self) -> torch.Tensor:
        """(N, B) mass of each of the robot's robot_bodies per environment."""
        masses = self.batch.expanded("body_mass")
        if masses is None:
            masses = np.broadcast_to(self.model.body_mass, (self.num_envs, self.model.nbody))
        return torch.as_tensor(np.ascontiguousarray(masses[:, self.body_ids.numpy()]), device=self.device)

    # -- stepping ---------------------------------------------------------------------------------
    def step(self, torque: torch.Tensor, nstep: int = 1) -> torch.Tensor:
        """Apply (N, J) joint torques for nstep physics steps; return the envs that went unstable."""
        self._ctrl[:] = torque.detach().to("cpu", torch.float64).numpy()
        self.batch.step(nstep=nstep)
        self._refresh()
        return self.unstable

    def set_base_wrench(self, force: torch.Tensor, torque: torch.Tensor) -> None:
        """Push every env's base at its COM with an external (N, 3) world-frame force and torque from the next step."""
        wrench = torch.cat([force, torque], dim=-1).detach().to("cpu", torch.float64).numpy()
        self._xfrc_applied[:, self._base_id, :] = wrench

    def _instability_counts(self) -> np.ndarray:
        return self.batch.warning[:, INSTABILITY_WARNINGS, 1].sum(axis=1)

    def _refresh(self) -> None:
        """Copy the bound arrays to the device (CUDA) and flag unstable envs."""
        if self.device.type != "cpu":
            self._copy_to_device()
        counts = self._instability_counts()
        warned = torch.from_numpy(counts > self._warned)
        self._warned = counts
        qvel = self.state.joint_vel
        bad = warned.to(self.device) | ~torch.isfinite(qvel).all(1) | (qvel.abs() > self.max_joint_vel).any(1)
        bad |= ~torch.isfinite(self.state.base_pos).all(1)
        self.unstable.copy_(bad)

    # -- reset ------------------------------------------------------------------------------------
    def reset(self, env_ids: torch.Tensor | np.ndarray | None = None, qpos: torch.Tensor | None = None,
              qvel: torch.Tensor | None = None) -> None:
        """Reset env_ids (all if None) to the model defaults or to the given (n, nq) / (n, nv) states."""
        ids = None if env_ids is None else np.asarray(torch.as_tensor(env_ids).cpu(), dtype=np.int64)
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        rows = slice(None) if ids is None else ids
        if qpos is not None:
            self._qpos[rows] = torch.as_tensor(qpos).detach().cpu().double().numpy()
        if qvel is not None:
            self._qvel[rows] = torch.as_tensor(qvel).detach().cpu().double().numpy()
        self._ctrl[rows] = 0.0
        self.batch.forward(ids)
        self._warned = self._instability_counts()
        if self.device.type != "cpu":
            self._copy_to_device()
        self.unstable[slice(None) if ids is None else torch.as_tensor(ids, device=self.device)] = False

    # -- read-out ---------------------------------------------------------------------------------
    def _views(self) -> dict[str, np.ndarray]:
        n, lay, sd = self.num_envs, self.layout, self._sensordata

        def vec3(block: tuple[int, int]) -> np.ndarray:
            return sd[:, block[0]: block[0] + 3 * block[1]].reshape(n, block[1], 3)

        return dict(
            base_pos=self._qpos[:, 0:3], base_quat=self._qpos[:, 3:7],
            base_lin_vel=self._qvel[:, 0:3], base_ang_vel=self._qvel[:, 3:6],
            joint_pos=self._qpos[:, 7:], joint_vel=self._qvel[:, 6:], joint_acc=self._qacc[:, 6:],
            ground_force=vec3(lay.ground_force), robot_force=vec3(lay.robot_force),
            body_acc=vec3(lay.body_acc), joint_force=vec3(lay.joint_force), foot_force=vec3(lay.foot_force),
        )

    def _make_state(self) -> SimState:
        """On the CPU the state tensors alias MuJoCo's arrays, so a step costs no copy at all."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # outputs are read-only numpy arrays
            tensors = {k: torch.from_numpy(v) for k, v in self._views().items()}
        if self.device.type != "cpu":
            tensors = {k: v.to(self.device) for k, v in tensors.items()}
        state = SimState(**tensors)
        return state

    def _copy_to_device(self) -> None:
        for name, view in self._views().items():
            getattr(self.state, name).copy_(torch.from_numpy(np.ascontiguousarray(view)), non_blocking=True)

    def body_linear_acc(self) -> torch.Tensor:
        """(N, B, 3) COM acceleration with gravity removed (the sensors report proper acceleration)."""
        return self.state.body_acc + self._gravity

    def self_penetration(self, env_ids: torch.Tensor) -> torch.Tensor:
        """(n,) depth of the deepest contact between two robot bodies of env_ids at their current state (m)."""
        ids = np.asarray(torch.as_tensor(env_ids).cpu(), dtype=np.int64)
        self.batch.forward(ids, stage=mujoco.mjtStage.mjSTAGE_ACC)
        return torch.from_numpy(-self._sensordata[ids, self.layout.self_dist]).clamp(min=0.0).to(self.device)

    def lift_above_ground(self, env_ids: torch.Tensor, clearance: float = 0.01) -> None:
        """Raise the base of env_ids so that no robot geom penetrates the ground (random initial poses)."""
        ids = np.asarray(torch.as_tensor(env_ids).cpu(), dtype=np.int64)
        if len(ids) == 0:
            return
        self.batch.forward(ids, stage=mujoco.mjtStage.mjSTAGE_ACC)
        depth = -self._sensordata[ids, self.layout.ground_dist]
        lift = np.where(depth > 0, depth + clearance, 0.0)
        self._qpos[ids, 2] += lift
        self.batch.forward(ids)
        if self.device.type != "cpu":
            self._copy_to_device()

    # -- the episodes in flight -------------------------------------------------------------------
    def in_flight_state(self) -> dict[str, torch.Tensor]:
        """Copies of what the next step integrates from, float64 on the CPU: MuJoCo's physics state less the
        controls (every step sets them) and of the applied forces only the base's (set_base_wrench's)."""
        arrays = {"time": self._time, "qpos": self._qpos, "qvel": self._qvel, "qacc_warmstart": self._qacc_warmstart,
                  "base_wrench": self._xfrc_applied[:, self._base_id]}
        return {name: torch.from_numpy(array.copy()) for name, array in arrays.items()}

    def load_in_flight_state(self, state: dict[str, torch.Tensor]) -> None:
        """Restore in_flight_state()'s copies; the outputs (sensors, accelerations) follow at the next step."""
        self._time[:] = state["time"].numpy()
        self._qpos[:] = state["qpos"].numpy()
        self._qvel[:] = state["qvel"].numpy()
        self._qacc_warmstart[:] = state["qacc_warmstart"].numpy()
        self._xfrc_applied[:, self._base_id] = state["base_wrench"].numpy()
        if self.device.type != "cpu":
            self._copy_to_device()

    def state_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of (qpos, qvel) of every environment, for a later reset()."""
        return self._qpos.copy(), self._qvel.copy()

    def get_data(self, env: int, data: mujoco.MjData | None = None) -> mujoco.MjData:
        """One environment as an MjData (written into data when given) with derived quantities computed."""
        data = self.batch.get_data(env, data)
        mujoco.mj_forward(self.model, data)
        return data
