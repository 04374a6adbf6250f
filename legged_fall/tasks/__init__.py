"""Registers every task of legged_fall; a new state-transition task is a config subclass added here."""

from legged_fall.configs.alma_recover import AlmaRecoverCfg, AlmaRecoverTrainCfg
from legged_fall.configs.variants import (
    AlmaRecoverArmTuckedCfg,
    AlmaRecoverObs1TrainCfg,
    AlmaRecoverObs3TrainCfg,
    AlmaRecoverObs4TrainCfg,
    AlmaRestCfg,
    AlmaSelfRightCfg,
)
from legged_fall.envs.fall_recovery_env import FallRecoveryEnv
from legged_fall.registry import register
from legged_fall.tasks.anymal_recover import AnymalRecoverCfg, AnymalRecoverTrainCfg
from legged_fall.tasks.crouch import AlmaCrouchCfg

register("alma_recover", FallRecoveryEnv, AlmaRecoverCfg, AlmaRecoverTrainCfg)
register("alma_recover_arm_tucked", FallRecoveryEnv, AlmaRecoverArmTuckedCfg, AlmaRecoverTrainCfg)
# the paper's observation-configuration ablation (Table II): 1 symmetric, 3 time-variant actor, 4 privileged actor
register("alma_recover_obs1", FallRecoveryEnv, AlmaRecoverCfg, AlmaRecoverObs1TrainCfg)
register("alma_recover_obs3", FallRecoveryEnv, AlmaRecoverCfg, AlmaRecoverObs3TrainCfg)
register("alma_recover_obs4", FallRecoveryEnv, AlmaRecoverCfg, AlmaRecoverObs4TrainCfg)
register("alma_rest", FallRecoveryEnv, AlmaRestCfg, AlmaRecoverTrainCfg)
register("alma_self_right", FallRecoveryEnv, AlmaSelfRightCfg, AlmaRecoverTrainCfg)
register("alma_crouch", FallRecoveryEnv, AlmaCrouchCfg, AlmaRecoverTrainCfg)  # the README's worked example
register("anymal_recover", FallRecoveryEnv, AnymalRecoverCfg, AnymalRecoverTrainCfg)  # a second robot: spec + config
