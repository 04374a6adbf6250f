"""The finite-horizon fall-and-recover MDP over the batched MuJoCo simulator, as an rsl_rl VecEnv."""

from __future__ import annotations

import torch
from rsl_rl.env import VecEnv
from rsl_rl.utils import resolve_callable
from tensordict import TensorDict

from legged_fall.actuators import JointActuators, make_actuator
from legged_fall.configs.alma_recover import AlmaRecoverCfg
from legged_fall.envs.curriculum import FadingCurriculum
from legged_fall.envs.damage import DamageMeter
from legged_fall.envs.fall_replay import HardFallPool
from legged_fall.envs.joint_turns import JointTurns, match_joints
from legged_fall.envs.observations import compute_observations
from legged_fall.envs.randomization import DomainRandomization
from legged_fall.sim.batched import BatchedSim
from legged_fall.utils.in_flight import InFlight, InFlightMismatch, check_fits, snapshot
from legged_fall.utils.math import projected_gravity, quat_rotate, uniform
from resources.robots import get_robot
from resources.robots.spec import RobotSpec


class FallRecoveryEnv(InFlight, VecEnv):
    """Random falls with the actuators off for a while, then the policy drives the robot to the horizon.

    The horizon is a true terminal (done without time_outs: never bootstrapped); only an environment
    reset because its simulation went unstable is reported as a time-out.
    """

    # the env's own buffers that a policy step reads of the steps before; its components list theirs
    in_flight = ("episode_length_buf", "disabled_steps", "last_actions", "robot_weight", "fall_qpos", "fall_qvel",
                 "last_low_step", "steps_since_reset", "_assisting", "unstable_resets")
    in_flight_components = ("randomization", "actuators", "damage", "joint_turns", "rewards")

    def __init__(self, cfg: AlmaRecoverCfg, device: str = "cpu", seed: int = 0) -> None:
        self.cfg = cfg
        self.device = torch.device(device)
        self.num_envs = cfg.env.num_envs
        self.dt = cfg.sim.dt * cfg.sim.decimation
        self.max_episode_length = int(round(cfg.env.episode_length_s / self.dt))
        self.generator = torch.Generator(device=self.device).manual_seed(seed)
        self.robot = get_robot(cfg.robot)
        self.sim = BatchedSim(self.num_envs, cfg.sim.nthread, self.device, max_joint_vel=cfg.sim.max_joint_vel,
                              robot=self.robot)
        if abs(self.sim.dt - cfg.sim.dt) > 1e-9:
            raise ValueError(f"sim.dt={cfg.sim.dt} but the MuJoCo scene steps at {self.sim.dt} s; edit scene.xml")
        self.num_joints = self.robot.num_joints
        self.default_joint_pos = torch.tensor(self.robot.default_joint_pos(), device=self.device)
        self.target_joint_pos = torch.tensor(target_pose(self.robot, cfg.rewards.target_pose), device=self.device)
        self.sample_falls = resolve_callable(cfg.init_state.sampler)
        self.success_criterion = resolve_callable(cfg.success.criterion)
        self.joint_limits = torch.tensor(self.sim.model.jnt_range[1:], dtype=torch.float, device=self.device)
        unlimited = torch.tensor(self.sim.model.jnt_limited[1:] == 0, device=self.device)
        self.joint_limits[unlimited] = torch.tensor([-torch.pi, torch.pi], device=self.device)
        stops = self.joint_limits.clone()
        stops[unlimited] = torch.tensor([-torch.inf, torch.inf], device=self.device)
        self.joint_turns = JointTurns(self.default_joint_pos, stops,
                                      match_joints(cfg.control.turning_joints, self.robot.joint_names),
                                      cfg.control.turn_hysteresis, self.num_envs)
        # the policy drives every joint, or one joint group with the others held at their default pose
        self.actuated = torch.arange(self.num_joints, device=self.device)
        groups = self.robot.joint_groups
        if cfg.control.actuated_joints in groups:
            self.actuated = self.actuated[self.robot.columns(cfg.control.actuated_joints)]
        elif cfg.control.actuated_joints != "all":
            raise ValueError(f"control.actuated_joints must be 'all' or a joint group {sorted(groups)}, "
                             f"not {cfg.control.actuated_joints!r}")
        self.num_actions = len(self.actuated)
        self.actuators = self._make_actuators()
        self.randomization = DomainRandomization(cfg.domain_rand, self.sim, self.generator_cpu())
        self.curriculum = FadingCurriculum(cfg.curriculum)
        self.rewards = resolve_callable(cfg.rewards.terms_class)(self)
        self._init_buffers()
        self.reset()

    def generator_cpu(self) -> torch.Generator:
        """The CPU-side generator for model-parameter randomisation (MuJoCo's arrays live on the CPU)."""
        seed = int(torch.randint(0, 2**31 - 1, (1,), generator=self.generator, device=self.device))
        return torch.Generator().manual_seed(seed)

    def _make_actuators(self) -> JointActuators:
        """One actuator per joint group of the robot, of the model its actuators.<group> config section names."""
        groups = {}
        self._drive_friction = []  # (joints, actuator) whose joint_friction the solver applies
        for name, joints in self.robot.joint_groups.items():
            if not hasattr(self.cfg.actuators, name):
                raise ValueError(f"the robot's joint group {name!r} has no actuators.{name} config section")
            actuator = make_actuator(getattr(self.cfg.actuators, name), joints, self.num_envs, self.sim.dt,
                                     self.device, self.generator)
            if torch.is_tensor(actuator.joint_friction) or actuator.joint_friction:
                self._drive_friction.append((joints, actuator))
            groups[name] = (self.robot.columns(name), actuator)
        return JointActuators(groups)

    def _apply_drive_friction(self, enabled: torch.Tensor) -> None:
        """The solver-side drive friction acts only while the drives do, as the friction inside a drive model's
        torque (zeroed while disabled): the disabled phase, the first impact, is the same under every model."""
        for joints, actuator in self._drive_friction:
            # read every step: a per-episode draw changes at resets; one value broadcasts over the joints as (N, 1)
            self.sim.set_added_joint_friction(joints, actuator.joint_friction * enabled.unsqueeze(-1))

    def _init_buffers(self) -> None:
        n, dev = self.num_envs, self.device
        self.episode_length_buf = torch.zeros(n, dtype=torch.long, device=dev)
        self.disabled_steps = torch.zeros(n, dtype=torch.long, device=dev)
        self.actions = torch.zeros(n, self.num_actions, device=dev)
        self.last_actions = torch.zeros_like(self.actions)
        self.torques = torch.zeros(n, self.num_joints, device=dev)
        self.joint_targets = self.default_joint_pos.repeat(n, 1)  # q* of the last policy step
        self.damage = DamageMeter(self.sim, self.cfg.sim.decimation, dev)
        self.robot_weight = self._robot_weight()
        self._assisting = False  # whether a pull is applied (set_base_force's value persists across steps)
        self.unstable_resets = 0
        # each episode's initial fall, the last step its base was below the success height and the steps since its
        # reset (the runner starts training at random episode lengths), for the hard-fall pool
        self.fall_qpos = torch.zeros(n, 7 + self.num_joints, device=dev)
        self.fall_qvel = torch.zeros(n, 6 + self.num_joints, device=dev)
        self.last_low_step = torch.zeros(n, dtype=torch.long, device=dev)
        self.steps_since_reset = torch.zeros(n, dtype=torch.long, device=dev)
        self.hard_falls = HardFallPool(self.cfg.curriculum.hard_falls.capacity, 7 + self.num_joints,
                                       6 + self.num_joints, dev)
        self._refresh_state()

    # -- state derived from the simulator ----------------------------------------------------------
    def _refresh_joints(self) -> None:
        """The joint state the actuators read every physics step."""
        self.joint_pos = self.sim.state.joint_pos.float()
        self.joint_vel = self.sim.state.joint_vel.float()

    def _refresh_state(self) -> None:
        """Everything observations and rewards read, once per policy step."""
        s = self.sim.state
        self._refresh_joints()
        self.base_quat = s.base_quat.float()
        self.base_height = s.base_pos[:, 2].float()
        self.projected_gravity = projected_gravity(self.base_quat)
        self.base_ang_vel = s.base_ang_vel.float()
        self.joint_acc = s.joint_acc.float()
        self.joint_turns.update(self.joint_pos)

    @property
    def joint_reference(self) -> torch.Tensor:
        """(N, J) the angles the actions and observed joint positions are taken about: the default stance, a whole
        turn on for a wound turning joint (control.turning_joints)."""
        return self.joint_turns.reference

    def _robot_weight(self) -> torch.Tensor:
        """(N,) weight of each env's robot with its randomised base mass (N)."""
        return self.sim.masses().float().sum(-1).to(self.device) * float(-self.sim.model.opt.gravity[2])

    def _apply_assistance(self) -> None:
        """The curriculum's help while the drives act: an upward pull on the base (a share of the robot's weight)
        and a righting torque that turns the base's z-axis toward the world's up."""
        share, righting = self.curriculum.value("assist_force"), self.curriculum.value("righting_torque")
        if share == 0.0 and righting == 0.0 and not self._assisting:  # nothing to apply or to clear
            return
        enabled = self.actuators_enabled.float()
        force = torch.zeros(self.num_envs, 3, device=self.device)
        force[:, 2] = share * self.robot_weight * enabled
        torque = torch.zeros_like(force)
        if righting != 0.0:
            up = -self.projected_gravity  # the world's up in the base frame
            axis = torch.zeros_like(up)  # e_z x up, the base-frame axis that turns e_z toward up
            axis[:, 0], axis[:, 1] = -up[:, 1], up[:, 0]
            # exactly upside down the cross product vanishes: roll about the base's x-axis. Anywhere else the
            # normalised cross product, whose mirror image is the mirrored state's (symmetry augmentation)
            norm = axis.norm(dim=-1, keepdim=True)
            axis = axis / norm.clamp(min=1e-9)
            axis[(norm[:, 0] < 1e-6) & (up[:, 2] < 0.0)] = torch.tensor([1.0, 0.0, 0.0], device=self.device)
            # full on the side and upside down, fading to 0 upright: 1 - cos(tilt), at most 1
            magnitude = righting * torch.clamp(1.0 - up[:, 2], max=1.0) * enabled
            torque = quat_rotate(self.base_quat.float(), axis) * magnitude.unsqueeze(-1)
        self.sim.set_base_wrench(force, torque)
        self._assisting = share != 0.0 or righting != 0.0

    @property
    def actuators_enabled(self) -> torch.Tensor:
        """(N,) whether the drives act in the coming policy step."""
        return self.episode_length_buf >= self.disabled_steps

    @property
    def actuators_enabled_last_step(self) -> torch.Tensor:
        """(N,) whether the drives acted in the policy step just taken."""
        return self.episode_length_buf - 1 >= self.disabled_steps

    # -- VecEnv --------------------------------------------------------------------------------------
    def get_observations(self) -> TensorDict:
        return self.obs

    def step(self, actions: torch.Tensor) -> tuple[TensorDict, torch.Tensor, torch.Tensor, dict]:
        clip = self.cfg.control.clip_actions
        self.actions = torch.clamp(actions.to(self.device), -clip, clip)
        target = self.joint_reference.clone()
        target[:, self.actuated] += self.cfg.control.action_scale * self.actions
        self.joint_targets = target
        enabled = self.actuators_enabled.float().unsqueeze(-1)
        self._apply_drive_friction(enabled[:, 0])
        self.damage.begin_step()
        self._apply_assistance()
        unstable = torch.zeros(self.num_envs, dtype=torch.bool, device=self.device)
        for _ in range(self.cfg.sim.decimation):
            torque = self.actuators.compute(target, self.joint_pos, self.joint_vel) * enabled
            unstable |= self.sim.step(torque)
            self.torques = torque
            self._refresh_joints()
            self.damage.add_physics_step()
        self._refresh_state()
        self.damage.end_step()
        self.episode_length_buf += 1
        self.curriculum.step()
        if self.curriculum.held("hard_falls", "share")[0] > 0:
            low = self.base_height < self.cfg.success.min_base_height
            self.last_low_step[low] = self.episode_length_buf[low]
            self.steps_since_reset += 1

        reward = self.rewards.compute()
        self.last_actions = self.actions.clone()
        self.damage.after_rewards()
        horizon = self.episode_length_buf >= self.max_episode_length
        done = horizon | unstable
        # whether the action just taken drove the joints (the drives were on), before resets clear the counters
        extras = {"time_outs": unstable.float(), "actuated": self.actuators_enabled_last_step.float(),
                  "standing": self.standing_in_task_window().float(), "log": {}}
        done_ids = done.nonzero(as_tuple=False).flatten()
        if len(done_ids) > 0:
            extras["log"] = self._episode_log(done_ids, horizon, unstable)
            self.curriculum.observe_episode_ends(self.base_height[done_ids[horizon[done_ids] & ~unstable[done_ids]]])
            extras["log"].update(self.curriculum.gate_log())
            extras["episode_end"] = {
                "env_ids": done_ids,
                "horizon": horizon[done_ids],
                "success": self.success()[done_ids],
                "final_base_height": self.base_height[done_ids].clone(),
                "final_gravity_z": self.projected_gravity[done_ids, 2].clone(),
            }
            extras["log"].update(self._remember_hard_falls(done_ids[horizon[done_ids] & ~unstable[done_ids]]))
            self.reset_idx(done_ids)
        self.obs = compute_observations(self)
        return self.obs, reward, done.float(), extras

    def _remember_hard_falls(self, ended_ids: torch.Tensor) -> dict:
        """Put the falls of the episodes just ended at the horizon whose base rose for good only late, or never, into
        the hard-fall pool (curriculum.hard_falls); returns their share and the pool's size for the log."""
        share, rose_after_s = self.curriculum.held("hard_falls", "share", "rose_after_s")
        if share <= 0 or len(ended_ids) == 0:
            return {}
        whole = self.steps_since_reset[ended_ids] >= self.max_episode_length
        hard = whole & (self.last_low_step[ended_ids] * self.dt > rose_after_s)
        ids = ended_ids[hard]
        self.hard_falls.add(self.fall_qpos[ids], self.fall_qvel[ids], self.disabled_steps[ids])
        log = {"Curriculum/hard_fall_pool": torch.tensor(float(self.hard_falls.size))}
        if whole.any():
            log["Episode/hard_fall_share"] = hard[whole].float().mean()
        return log

    def standing_in_task_window(self) -> torch.Tensor:
        """(N,) whether the step just taken ended with the base above the success height, in the task window and
        with the drives on: the states the success test's stillness is asked of."""
        up = self.base_height > self.cfg.success.min_base_height
        return up & self.rewards.in_task_window() & self.actuators_enabled_last_step

    def success(self) -> torch.Tensor:
        """(N,) whether each env meets the task's success criterion (success.criterion) now."""
        return self.success_criterion(self)

    def _episode_log(self, done_ids: torch.Tensor, horizon: torch.Tensor, unstable: torch.Tensor) -> dict:
        """Per-term reward sums of the finished episodes, success rate and final height at the horizon."""
        log = {f"Episode_Reward/{k}": v.mean() for k, v in self.rewards.reset(done_ids).items()}
        ended = horizon[done_ids] & ~unstable[done_ids]
        if ended.any():
            ids = done_ids[ended]
            log["Episode/success_rate"] = self.success()[ids].float().mean()
            log["Episode/final_base_height"] = self.base_height[ids].mean()
        n_unstable = int(unstable.sum())
        self.unstable_resets += n_unstable
        log["Episode/unstable_resets_total"] = torch.tensor(float(self.unstable_resets))
        return log

    def reset(self) -> TensorDict:
        """Reset every environment to a fresh fall."""
        self.reset_idx(torch.arange(self.num_envs, device=self.device))
        self.obs = compute_observations(self)
        return self.obs

    def reset_idx(self, env_ids: torch.Tensor) -> None:
        """Start new episodes in env_ids: randomise the model, draw a fall, clear the per-env state."""
        self.randomization.apply(env_ids)
        self.robot_weight[env_ids] = self._robot_weight()[env_ids]
        falls = self._sample_falls(env_ids)
        self.sim.lift_above_ground(env_ids)
        self.disabled_steps[env_ids] = falls.disabled_steps
        self.fall_qpos[env_ids] = falls.qpos
        self.fall_qvel[env_ids] = falls.qvel
        self.last_low_step[env_ids] = 0
        self.steps_since_reset[env_ids] = 0
        self.episode_length_buf[env_ids] = 0
        self.actions[env_ids] = 0.0
        self.last_actions[env_ids] = 0.0
        self.torques[env_ids] = 0.0
        self.actuators.reset(env_ids)
        self.joint_turns.reset(env_ids)
        self._refresh_state()
        self.damage.reset(env_ids)

    def _sample_falls(self, env_ids: torch.Tensor, tries: int = 5):
        """Draw falls into env_ids; redraw those whose random joint angles put one link inside another.

        Interpenetrating links would be pushed apart by an enormous contact impulse at the first step.
        Envs still in self-contact after the last try start from the default joint angles, which are free.
        """
        falls = self.sample_falls(self.cfg.init_state, len(env_ids), self.default_joint_pos, self.joint_limits,
                                   self.dt, self.generator)
        late_share, late_from_s = self.curriculum.held("late_falls", "share", "from_s")
        if late_share > 0:
            late = torch.rand(len(env_ids), generator=self.generator, device=self.device) < late_share
            low, high = self.cfg.init_state.actuators_disabled_s
            late_range = (min(max(late_from_s, low), high), high)  # within the task's range (self-righting's 2-2 s)
            falls.disabled_steps[late] = torch.round(
                uniform(late_range, int(late.sum()), self.generator, self.device) / self.dt).long()
        hard_share, = self.curriculum.held("hard_falls", "share")
        if hard_share > 0:
            self.hard_falls.replay(falls, hard_share, self.generator)
        standing = torch.rand(len(env_ids), generator=self.generator, device=self.device) < \
            self.curriculum.value("standing_fraction")
        falls.stand(standing, self.default_joint_pos)
        pending = torch.arange(len(env_ids), device=self.device)
        for attempt in range(tries + 1):
            self.sim.reset(env_ids[pending], qpos=falls.qpos[pending], qvel=falls.qvel[pending])
            bad = self.sim.self_penetration(env_ids[pending]) > self.cfg.init_state.max_self_penetration
            pending = pending[bad]
            if len(pending) == 0:
                break
            if attempt == tries - 1:
                falls.qpos[pending, 7:] = self.default_joint_pos
            else:
                redraw = self.sample_falls(self.cfg.init_state, len(pending), self.default_joint_pos,
                                            self.joint_limits, self.dt, self.generator)
                falls.qpos[pending, 7:] = redraw.qpos[:, 7:]
        return falls

    def training_state(self) -> dict:
        """What a resumed training needs of the env beyond its config: the curricula's progress, its random streams.

        The episodes in flight are in_flight_state()'s: without them a resumed run starts fresh falls in every env.
        """
        return {"curriculum": self.curriculum.state_dict(), "generator": self.generator.get_state(),
                "randomization_generator": self.randomization.generator.get_state(),
                "hard_falls": self.hard_falls.state_dict()}

    def load_training_state(self, state: dict) -> None:
        self.curriculum.load_state_dict(state["curriculum"])
        self.generator.set_state(state["generator"])
        self.randomization.generator.set_state(state["randomization_generator"])
        if "hard_falls" in state:  # checkpoints from before the pool start it empty
            self.hard_falls.load_state_dict(state["hard_falls"])

    def in_flight_state(self) -> dict:
        """The episodes under way: a resumed training that loads them goes on as the uninterrupted run would have.

        With training_state() and the runner's checkpoint it is everything the next step reads.
        """
        return {"env": super().in_flight_state(), "sim": self.sim.in_flight_state(),
                "observations": snapshot(self.obs.to_dict()),
                **{name: getattr(self, name).in_flight_state() for name in self.in_flight_components}}

    def load_in_flight_state(self, state: dict) -> None:
        """Go on with the saved episodes; InFlightMismatch, before anything changes, if they do not fit this env."""
        saved_envs = len(state["env"]["episode_length_buf"])
        if saved_envs != self.num_envs:
            raise InFlightMismatch(f"the episodes are of {saved_envs} envs and this env has {self.num_envs}")
        check_fits(state, self.in_flight_state())
        self.sim.load_in_flight_state(state["sim"])
        self._refresh_state()  # the joint turns' update in it is overwritten by their saved state
        for name in self.in_flight_components:
            getattr(self, name).load_in_flight_state(state[name])
        super().load_in_flight_state(state["env"])
        self.obs = TensorDict(snapshot(state["observations"]), batch_size=[self.num_envs], device=self.device)

    def reseed(self, seed: int) -> None:
        """Make the next reset draw the falls, drive parameters and model randomisation of `seed`."""
        self.generator.manual_seed(seed)
        self.randomization.generator.manual_seed(seed + 1)

    def actions_holding(self, joint_targets: torch.Tensor) -> torch.Tensor:
        """(N, num_actions) the actions whose joint targets q* are the given (N, J) joint positions."""
        return (joint_targets - self.joint_reference)[:, self.actuated] / self.cfg.control.action_scale

    def set_pd_gains(self, gains: dict[str, tuple[float, float]]) -> None:
        """Replace the joint PD gains (kp, kd) of the named drive groups (the freeze and damp baselines)."""
        for group, (kp, kd) in gains.items():
            self.actuators[group].set_gains(kp, kd)


def target_pose(robot: RobotSpec, pose: str | dict[str, float]) -> list[float]:
    """A task's target joint configuration: one of the robot's named poses, or {joint: angle} on top of the stance."""
    if isinstance(pose, str):
        return robot.pose(pose)
    unknown = sorted(set(pose) - set(robot.joint_names))
    if unknown:
        raise KeyError(f"rewards.target_pose names unknown joints {unknown}; {robot.name}'s are {robot.joint_names}")
    return [float(pose.get(j, q)) for j, q in zip(robot.joint_names, robot.default_joint_pos())]
