"""alma_recover: the paper's finite-horizon fall damage reduction and recovery task, and its PPO settings."""

from __future__ import annotations

import math

from legged_fall.configs.base_config import BaseConfig
from resources.robots import alma

# fields added with a default that changes what an older checkpoint did, and the value it was trained with (paths
# from the env or train root): a checkpoint whose configs lack one is replayed, evaluated and resumed with that value
BEFORE_FIELD_EXISTED = {"env.control.turning_joints": [], "train.runner.stages": [],
                        "env.curriculum.fade_gate.min_final_base_height": 0.0}


class AlmaRecoverCfg(BaseConfig):
    """Environment config of the recovery task; other tasks subclass it and override fields."""

    def paper_task(self) -> AlmaRecoverCfg:
        """Turn the training aids (the curriculum) off, as every evaluation and replay runs the task; returns self."""
        self.curriculum.steps = 0
        return self

    robot = "alma"  # resources/robots: its spec names the model, joint groups, body sets and poses

    class env:
        num_envs = 256  # 2 CPU cores: 256 envs x 48 steps is ~1.5 s of collection and ~1.4 s of PPO update (symmetry)
        # Horizon of the finite MDP. The paper does not give it; 6 s = up to 1.5 s with the actuators off,
        # ~2.5 s to stop the fall and stand up, and the 2 s window in which the task rewards count.
        episode_length_s = 6.0
        num_actions = alma.NUM_JOINTS

    class sim:
        dt = 0.005  # 200 Hz physics
        decimation = 2  # 100 Hz policy
        nthread = 0  # 0: every CPU core
        max_joint_vel = 100.0  # rad/s; beyond it a simulation is flagged unstable and reset

    class init_state:
        """Random falls: the initial base and joint state and how long the actuators stay disabled."""

        base_height_range = [0.35, 0.85]  # m
        # roll and yaw uniform, pitch up to +-90 deg: falls forward, backward, sideways and upside-down
        roll_range = [-math.pi, math.pi]
        pitch_range = [-math.pi / 2, math.pi / 2]
        yaw_range = [-math.pi, math.pi]
        base_lin_vel_range = [-1.0, 1.0]  # m/s per axis
        base_ang_vel_range = [-2.0, 2.0]  # rad/s per axis
        joint_pos_noise = 0.6  # rad around the default stance, clipped to the joint limits
        joint_vel_range = [-2.0, 2.0]  # rad/s
        actuators_disabled_s = [0.04, 1.5]  # zero torque for this long at the episode's start (paper)
        sampler = "legged_fall.envs.resets:sample_fall_states"  # draws the start states from these ranges
        max_self_penetration = 0.005  # m; joint draws that put links deeper into each other are redrawn

    class control:
        # q* = action_scale * a + q_default; large enough that random actions can roll a robot lying on its side
        action_scale = 0.5
        clip_actions = 10.0
        actuated_joints = "all"  # "legs": the policy drives the legs, the arm is held at its tucked default
        # joints (regular expressions) whose target and observed angle are taken about the whole turn of the
        # default nearest them (legged_fall/envs/joint_turns.py); a turn switches pi + turn_hysteresis away.
        # The hips' and knees' flexion turns freely to the +-3 pi stops: a leg wound a turn is the same leg
        turning_joints = [".*_HFE", ".*_KFE"]
        turn_hysteresis = 0.5  # rad

    class actuators:
        """Drive models per joint group (legged_fall/actuators): "ideal_pd", "actuator_net", "sea",
        "delayed_friction_pd". The paper: a learned actuator network for the series-elastic leg drives,
        ideal arm drives with randomised friction and torque delay."""

        class legs:
            model = "actuator_net"
            network_path = "resources/actuator_nets/anydrive_sea_net.pt"  # see the README beside it
            kp, kd = alma.LEG_PD_GAINS  # the gains the network was trained at; used by ideal_pd
            torque_limit = alma.LEG_TORQUE_LIMIT
            velocity_limit = alma.LEG_VELOCITY_LIMIT
            stall_torque = alma.LEG_ENVELOPE_STALL_TORQUE
            # The drive's Coulomb friction (the SEA model's 0.3 Nm), applied by MuJoCo's solver at the joint. The
            # network's torque, computed once a step from inputs with 0.02 rad/s of velocity noise, cannot stick a
            # joint: without it a standing robot sways at ~0.6 Hz, 0.021-0.026 rad/s at 2-3 s (the SEA 0.005-0.008).
            joint_friction = 0.3

        class arm:
            model = "delayed_friction_pd"
            kp, kd = alma.ARM_PD_GAINS
            torque_limit = alma.ARM_TORQUE_LIMIT
            velocity_limit = alma.ARM_VELOCITY_LIMIT
            friction_range = [0.0, 0.5]  # Nm of Coulomb friction per joint, drawn per episode, applied by the solver
            delay_steps_range = [0, 3]  # physics steps (0-15 ms) of torque delay, drawn per episode

    class observations:
        """Observation groups; the runner's obs_groups pick them per network."""

        clip = 100.0

        class noise:
            """Gaussian actor-observation noise (std), in the units of each term."""

            enabled = True
            projected_gravity = 0.05
            base_ang_vel = 0.2  # rad/s
            joint_pos = 0.01  # rad
            joint_vel = 1.5  # rad/s

    class rewards:
        """Every reward is multiplied by the policy step (0.01 s) as in legged_gym, so scales are per second.

        Units of the damage terms, over the set B of shanks, thighs, base and arm links (the foot
        spheres are not in B: standing on them is the goal):
          body_collision     sum_b ||lambda_b||^2, lambda_b = contact impulse on b over the policy step (N s)
          momentum_change    sum_b ||m_b a_b||, COM acceleration averaged over the policy step (N)
          body_yank          sum_b ||F_b[t] - F_b[t-1]||^2, F_b = net-force impulse m_b a_b dt over the step (N s)
          joint_internal_force  sum_j clip(F_j - joint_force_threshold, 0, joint_force_cap), F_j = peak internal
                             force of joint j in the step (kN); not a term of the paper, only one of its metrics
          base_acceleration  clip(|a_base| - base_acc_threshold, 0, base_acc_cap), a_base = the base's COM
                             acceleration averaged over the step (m/s^2); likewise only one of the paper's metrics
        Squared terms use impulses so that an impact of a few kN weighs like the task terms, not 1e4 more.
        """

        terms_class = "legged_fall.envs.rewards:RecoveryRewards"  # holds the _reward_<name> terms
        task_window_s = 2.0  # task rewards only in the last 2 s
        # the time-variant terms
        task_window_terms = ["stand_joint_position", "base_height", "base_orientation", "joint_stillness"]
        # terms paid in proportion to the base's uprightness max(0, -g_z): a robot lying on its side with its
        # legs in the stance earns nothing from them (Playground's Go1Getup gates its posture terms likewise)
        upright_gated_terms: list[str] = []
        # target of the stand_joint_position term: a pose of resources/robots/alma, or {joint: angle} on the stance
        target_pose = "stand"
        target_base_height = 0.5  # m; the base-height reward is maximal at or above it
        # The paper gives neither kernel width. 0.04 m^2 still pays 0.1 of the height term to a base lying
        # 0.3 m short (0.01 paid nothing below 0.3 m); 0.1 rad^2 pays a robot on its side with its legs in
        # the stance pose 0.3 of the joint term instead of 0.9 (its legs are right, its body is not).
        sigma_base_height = 0.04  # m^2
        sigma_joint_pos = 0.1  # rad^2, on the mean squared joint error
        # Not a term of the paper: the success test holds every joint below 0.01 rad/s, which the quadratic
        # joint_velocity penalty prices at nothing next to the task terms. 1 (rad/s)^2 pays 0.78 at 0.5 rad/s,
        # about the speeds of a standing robot under an action std of 0.3, and 0.14 at the 1.4 rad/s of the
        # wrist's period-two chatter that fails most standing robots of some checkpoints; paid only with the
        # base above the success height
        sigma_joint_vel = 1.0  # (rad/s)^2, per joint
        # the joints whose drive targets past their stops the stop_pressing term counts (rad), in the task window only
        # and never densely: in the last 2 s 80 % of the failed falls press the hips' abduction stops, 0.4 % of the
        # successes, which press them in the first 3 s to right themselves (wide512 6400, 512 falls of seed 0)
        stop_pressing_joints = [".*_HAA"]
        # Every term is multiplied by this: returns of O(10), as the paper's Table II (12.9), which a critic
        # reaches in a few iterations; at 1 the returns of 50-2,000 leave it far behind its targets.
        return_scale = 0.01
        joint_force_threshold = 1000.0  # N; the joint_internal_force term leaves forces below it free
        joint_force_cap = 5000.0  # N of excess per joint and step that the term counts at most
        base_acc_threshold = 3.0  # m/s^2; below freeze's p95 over the controlled part (3.8), the target
        base_acc_cap = 50.0  # m/s^2 of excess per step that the base_acceleration term counts at most

        class scales:
            _open = True  # a task may add a term: a _reward_<name> method and its scale here
            stand_joint_position = 350.0
            base_height = 600.0
            base_orientation = 120.0
            # off: at 600 beside the std cap at 0.3, from armclear_fresh's 4400 on the model without the arm-base
            # contact, 0.840 on 512 falls over 4500-4800 against the cap alone's 0.822, within the checkpoints'
            # swing (in_training/armclear_fresh_still/)
            joint_stillness = 0.0
            # not a term of the paper; off: at -100 from the 1024-env run's 6200, 0.928-0.937 on the 2560 falls over
            # 6300-6500 against that run's 0.927-0.943, the belly landings unchanged (in_training/stoppress100_6200/)
            stop_pressing = 0.0
            body_collision = -0.2
            # 10x and 30x from the shipped policy: its base acceleration 4-6 % lower, success 0.007-0.014 lower
            # (in_training/mom10/)
            momentum_change = -5e-3
            body_yank = -5e-2
            joint_internal_force = 0.0  # off: at -100 from the shipped policy, mixed (in_training/jointforce/)
            # off: at -60 from the shipped policy, its p95 base acceleration 11 % lower, success 0.17 lower
            # (in_training/baseacc60/)
            base_acceleration = 0.0
            # smoothness: a standing robot must hold every joint below 0.01 rad/s; a tenth of these until the
            # curriculum's light_penalties end (the lineage's step 4, in_training/smooth/: 10x at iteration 4000)
            action_rate = -3e-2
            joint_velocity = -5e-3
            torques = -4e-7
            joint_acceleration = -1e-8

    class curriculum:
        """Training aids that fade out linearly (legged_fall/envs/curriculum.py); steps = 0: none.

        The first fade takes the aids below from fade_start to 0 at `steps`; standup_fade is a second one (off). After
        them the task is the paper's. The state (steps taken per env) is saved in checkpoints.
        """

        # 2500 iterations of 48 steps: with desired_kl 0.02 and the std cap two seeds stood up at the fade's end
        # (in_training/kl02cap07fade2500/, _seed1/), 400 iterations before the earlier fade to 3000 did
        steps = 120_000
        fade_start = 0
        # Starting upright (Playground's Go1Getup keeps 40 % standing resets): the policy meets the goal
        # state and learns to hold it still, which the success test asks as much as standing up.
        standing_fraction = 0.5  # share of resets that start standing still with the drives on, at first
        # The task terms also before the 2 s window: a pull toward upright and high from the first step
        dense_task_weight = 1.0  # weight of the task terms outside the task window, at first
        # HoST's assistance: an upward pull on the base, as a fraction of the robot's weight, while the drives act
        assist_force = 0.0
        # A torque (Nm) on the base that turns it upright, full on the side and upside down, 0 when upright, while
        # the drives act. Without it no policy learned to roll over: recipe2 after 1800 iterations ended 10 % of its
        # side and 4 % of its back landings upright (zero action 11 % / 7 %). Continued with this torque from 240 Nm
        # (its value at 1800 of the fade) to 0 at 3000: 79 % and 59 %, unassisted (1024 falls).
        righting_torque = 600.0

        class standup_fade:
            """A second fade, off by default (steps = 0): its aids, switched on at `start`, fade to 0 at `steps`, on top
            of the first fade's. The lineage shipped before, which ended its first fade sitting on its rear (base
            0.44 m, tilted 57 deg), stood up with it at 3200-3800 (start 153_600, steps 182_400). A fresh run of the
            earlier defaults (the first fade to 3000) stood up at 2900-3000 without it, and switching it on at 3200
            undid that (in-training success 0.086 against 0.773 at 3300; in_training/fresh/README.md)."""

            start = 0
            steps = 0
            assist_force = 0.5  # share of the robot's weight
            righting_torque = 300.0  # Nm
            standing_fraction = 0.0
            dense_task_weight = 0.0

        class fade_gate:
            """Holds the fades (the first and standup_fade) while the running mean final base height of the training
            episodes is back below min_final_base_height, once that mean, over its full horizon, has reached it (so
            the slow start of a run is not held); 0: off, the fades follow the steps alone. Without it
            corrected_fresh (seed 1, the model corrected in session 41) lay on after the first fade's end: that mean
            fell from 0.56 m at 2200 to 0.29 m at 2500 as the righting torque faded (0.062 in-training success at
            2800, 0.023 at 3500). Resumed from its 2000 with the gate at 0.5 m, the gate held the fade at 0.953
            (28 Nm) for about 96 iterations and the run stood up: 0.492 at 2600, 0.727 at 2800, 0.760 on 512 falls
            at 2900 (in_training/corrected_gate2000/). Replayed on the logged heights (benchmarks.fade_gate_replay),
            it arms at 505 on corrected_fresh, holds one iteration there and next at 2428: from iteration 0 it
            leaves that run as it was to about where the probe's gate held it. On the runs that stood up without it
            it holds 0 iterations (turns_fresh, armclear_fresh, both seed 2) or 6 (staged_fresh, seed 1, at 453)."""

            min_final_base_height = 0.5  # m
            episodes = 1000  # the mean's horizon: about 50 iterations of 256 envs

        class light_penalties:
            """The smoothness penalties at a tenth until iteration 4000, the default run's end. Raised 10x there on the
            lineage shipped before (in_training/smooth/), in-training success went 0.508 -> 0.648 at 4200 where the run
            without reached 0.586; on the shipped policy's run it dipped and came back to its level 400 iterations
            later (in_training/kl02cap07fade2500_penalties/). Full penalties from iteration 0 are not measured."""

            until = 192_000  # iteration 4000
            weight = 0.1
            terms = ["joint_velocity", "action_rate"]

        class late_falls:
            """A share of the training falls drawn with the actuators off from from_s to the range's end, held through
            training (the paper's task, evaluations included, draws the range uniformly). The policy does not see
            the time: only a fall that leaves little of the horizon pays for a fast stand-up, and most failures are
            such falls (the policy shipped before on the 2560 falls: 0.855 with the actuators off 1.2-1.5 s, 0.989
            below 0.3 s). Off in the first stage: the recipe's last stage (train.runner.stages) sets share 0.5 from
            4100, as the shipped policy's lineage had it (with the hips' and knees' turns switched on there too; 0.953
            at 5500 on the model before its correction). Against a control without it from the default command's
            seed-2 model_4100, 0.933 against 0.925 on 512 falls over 4200-4900, both drifting after 4400
            (in_training/gate_fresh_seed2/nolate4100/)."""

            share = 0.0
            from_s = 0.75

        class hard_falls:
            """A share of the training falls replayed from a pool of earlier training falls whose base rose above the
            success height for good only after rose_after_s, or never, held through training (the paper's task,
            evaluations included, replays none). The shipped policy's failures are such falls: on 512 falls those
            standing but still moving at the horizon rose at 4.5 s (p10-p90 3.4-5.1 s), the successes at 2.4 s
            (1.5-3.4 s); uniform draws give them a few percent of the updates. Off: share 0.25 for 400 iterations from
            the shipped lineage's 5100 scored 0.927 on the 2560 falls (mean of 5200-5500) against its control's 0.931
            (in_training/late05_hard025/)."""

            share = 0.0
            capacity = 1024  # falls; the oldest give way, so the pool follows the policy's current failures
            rose_after_s = 3.5

        class damage_ramp:
            """Damage weights that ramp, off by default (until <= start): each term named in `scales` goes linearly
            from its rewards.scales value at `start` to the value given here at `until` (policy steps), and stays
            there; a term at 0 in rewards.scales may be named. The paper's task (every evaluation) pays the
            rewards.scales values. Off: momentum_change to -0.15 and base_acceleration to -30 over 4100-4900 of the
            shipped lineage's last stage, held to 5500, lowered the p95 base acceleration by 30 % and success from
            0.953 to 0.713 (in_training/dmgramp/)."""

            start = 0
            until = 0
            scales: dict = {}  # {term: its scale from `until` on}

    class domain_rand:
        added_base_mass_range = [-5.0, 5.0]  # kg, per episode (paper)
        friction_range = [0.5, 1.25]  # ground friction of every robot geom, per episode

    class baselines:
        """The emergency controllers deployed on the robot, compared with the policy by evaluate.py.

        freeze holds the joint positions captured when the actuators come back, with the drives' deployed
        joint impedance; damp sets zero stiffness and pure joint damping. Gains in Nm/rad and Nm s/rad.
        The learned actuator network only knows the gains it was trained at, so the baselines run the leg
        drives on the physics SEA model (which the network was trained from) with these outer-loop gains.
        """

        leg_actuator_model = "sea"

        class freeze:
            leg_kp, leg_kd = alma.LEG_PD_GAINS
            arm_kp, arm_kd = alma.ARM_PD_GAINS

        class damp:
            leg_kd = 5.0
            arm_kd = 5.0

    class success:
        """The paper's success criterion at the horizon."""

        criterion = "legged_fall.envs.success:holds_still"  # (env) -> (N,) bool, reads the thresholds below
        min_base_height = 0.5  # m
        max_base_height = None  # m, checked when set (a crouch)
        max_joint_speed = 0.01  # rad/s
        max_base_tilt = None  # rad from upright, checked when set (the resting tasks)


class AlmaRecoverTrainCfg(BaseConfig):
    """PPO settings (rsl-rl-lib 5.x) of the recovery task."""

    seed = 1

    class runner:
        experiment_name = ""  # "": the task's name (logs/<task>/)
        run_name = ""
        # iterations 0-5500 with the stages below, as the shipped policy's lineage (seed 2) ran them before it went on
        # to 7900 on the corrected model. On a resume, --max_iterations counts the iterations still to run (rsl_rl's)
        max_iterations = 5501
        # The recipe after its first stage: after model_<after_iteration>.pt the run goes on from that checkpoint as
        # a resume with these fields set would (dotted paths from the env or train root; they win over the flags
        # and overrides the run started with). The shipped lineage on the model before its correction
        # (resources/policies/alma_recover/README.md): the first stage to 3700 (0.931 on the 2560 falls), the batch
        # doubled and the actor's rate fixed at 1e-4 to 4100, then half the training falls late (curriculum.late_falls)
        # to 5500 (0.953). Its first stage trained without the hips' and knees' whole turns, which came on at 4100.
        stages = [
            {"after_iteration": 3700, "set": {"env.env.num_envs": 512, "train.algorithm.schedule": "fixed",
                                              "train.algorithm.learning_rate": 1e-4}},
            {"after_iteration": 4100, "set": {"env.curriculum.late_falls.share": 0.5}},
        ]
        num_steps_per_env = 48  # as the paper: 4096 envs x 48 steps per iteration on a GPU
        save_interval = 100
        # every checkpoint is scored on this many fixed falls with mean actions (Eval/ in TensorBoard); 0: off
        eval_episodes = 128
        logger = "tensorboard"
        # Asymmetric actor-critic, the paper's configuration 2: the actor sees the noisy state only; the
        # critic sees the noiseless state, the privileged state and the MDP state (time left, ...).
        obs_groups = {"actor": ["policy"], "critic": ["state", "privileged", "mdp"]}

    class algorithm:
        class_name = "rsl_rl_ext.ppo:FallPPO"
        value_loss_coef = 1.0
        # clipping moves each value by at most clip_param per update: too slow for returns that change by
        # tens within a few iterations
        use_clipped_value_loss = False
        clip_param = 0.2
        entropy_coef = 0.001
        num_learning_epochs = 5
        num_mini_batches = 4
        learning_rate = 1e-3
        schedule = "adaptive"  # the actor's rate, from its KL
        # The critic's own fixed rate (rsl_rl_ext.ppo.FallPPO); None shares the actor's, which its KL holds at
        # 1e-5-3e-5 here. Measured over 36 iterations: value loss 0.16 against 0.41 with the shared rate.
        critic_learning_rate = 1e-3
        mask_disabled_actions = False  # keep the actions of the disabled phase (they do nothing) out of the policy loss
        # The paper does not give gamma; 0.995 (a 2 s half-life at 100 Hz) lets the value of standing at the
        # end reach back to the fall.
        gamma = 0.995
        lam = 0.98
        # at 0.01 the adaptive rate sat near its 1e-5 floor until the fade's end; at 0.02 it is ten times higher and
        # the rise started 300 iterations sooner (in_training/kl02from2000/)
        desired_kl = 0.02
        max_grad_norm = 1.0
        # The action std's cap from an iteration on (rsl_rl_ext.ppo.FallPPO). Uncapped at desired_kl 0.02 the std
        # drifted to 1.3 and the run lay through 2800 (in_training/kl02fade2500/); capped at 0.7 it stood up at 2500.
        action_std_cap = {"max": 0.7, "from_iteration": 0}
        # {"coef": c, "max_pairs": n}: c times the mean distance between the mean actions of consecutive standing
        # states joins every minibatch's loss (rsl_rl_ext.ppo.FallPPO); None: off. At 1 and 0.05 from the seed-2
        # stream's 4300 it cost the get-up within 100 iterations (0.559 and 0.711 on 512 falls against 0.947;
        # in_training/gate_fresh_seed2/still1_4300/, still005_4300/)
        stillness_loss = None
        # left-right mirror augmentation (legged_fall/envs/symmetry.py): every minibatch also holds the mirror of
        # each sample; works for 18 and 12 (arm tucked) actions
        symmetry_cfg = {
            "use_data_augmentation": True,
            "use_mirror_loss": False,
            "mirror_loss_coeff": 0.0,
            "data_augmentation_func": "legged_fall.envs.symmetry:mirror_batch",
        }

    class actor:
        class_name = "MLPModel"
        hidden_dims = [256, 128, 64]
        activation = "elu"
        obs_normalization = True
        # std 0.5 of a 0.5 rad action scale: at 1.0 the noise alone shakes a standing robot over
        distribution_cfg = {"class_name": "GaussianDistribution", "init_std": 0.5, "std_type": "scalar"}

    class critic:
        class_name = "MLPModel"
        hidden_dims = [256, 128, 64]
        activation = "elu"
        obs_normalization = True
