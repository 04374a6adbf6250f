"""Task variants of alma_recover: each is a config subclass that overrides a few fields."""

from __future__ import annotations

import math

from legged_fall.configs.alma_recover import AlmaRecoverCfg, AlmaRecoverTrainCfg


class AlmaRecoverArmTuckedCfg(AlmaRecoverCfg):
    """The paper's baseline: the arm is held tucked all episode and the policy drives only the legs."""

    class control(AlmaRecoverCfg.control):
        actuated_joints = "legs"



class AlmaRecoverObs1TrainCfg(AlmaRecoverTrainCfg):
    """Observation ablation 1: a symmetric critic that sees the actor's state only (noiseless)."""

    class runner(AlmaRecoverTrainCfg.runner):
        obs_groups = {"actor": ["policy"], "critic": ["state"]}


class AlmaRecoverObs3TrainCfg(AlmaRecoverTrainCfg):
    """Observation ablation 3: a time-variant actor that also sees the episode progress."""

    class runner(AlmaRecoverTrainCfg.runner):
        obs_groups = {"actor": ["policy", "episode_progress"], "critic": ["state", "privileged", "mdp"]}


class AlmaRecoverObs4TrainCfg(AlmaRecoverTrainCfg):
    """Observation ablation 4: the actor sees the privileged and MDP state too."""

    class runner(AlmaRecoverTrainCfg.runner):
        obs_groups = {"actor": ["policy", "privileged", "mdp"], "critic": ["state", "privileged", "mdp"]}


class AlmaRestCfg(AlmaRecoverCfg):
    """Resting: end the fall lying upright on the belly with the legs folded under the base."""

    class rewards(AlmaRecoverCfg.rewards):
        target_pose = "rest"

        class scales(AlmaRecoverCfg.rewards.scales):
            base_height = 0.0

    class success(AlmaRecoverCfg.success):
        min_base_height = 0.0
        max_base_tilt = math.radians(20.0)



class AlmaSelfRightCfg(AlmaRestCfg):
    """Self-righting: from a complete fall (actuators off for 2.0 s, as in the paper) back onto the belly."""

    class init_state(AlmaRestCfg.init_state):
        actuators_disabled_s = [2.0, 2.0]

