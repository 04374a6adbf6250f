"""anymal_recover: the paper's recovery task on a second robot, ANYmal C without the arm (resources/robots/anymal_c).

The robot is its spec and this config: the env, sensors, drives and evaluation read its joints and bodies from it.
"""

from __future__ import annotations

from legged_fall.configs.alma_recover import AlmaRecoverCfg, AlmaRecoverTrainCfg


class AnymalRecoverCfg(AlmaRecoverCfg):
    robot = "anymal_c"  # one drive group, "legs": the arm's actuator section is not used


class AnymalRecoverTrainCfg(AlmaRecoverTrainCfg):
    class algorithm(AlmaRecoverTrainCfg.algorithm):
        symmetry_cfg = None  # legged_fall/envs/symmetry.py mirrors ALMA's observation layout only
