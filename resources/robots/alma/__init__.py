"""ALMA asset: joint order, default stance, limits and link groups beside the MJCF.

Everything else in legged_fall reads the robot's names and numbers from here, never hard-codes them.
"""

from __future__ import annotations

from pathlib import Path

from resources.robots.spec import RobotSpec

ASSET_DIR = Path(__file__).resolve().parent
SCENE_XML = ASSET_DIR / "scene.xml"

LEGS = ("LF", "RF", "LH", "RH")
LEG_JOINTS = tuple(f"{leg}_{j}" for leg in LEGS for j in ("HAA", "HFE", "KFE"))
ARM_JOINTS = ("SH_ROT", "SH_FLE", "EL_FLE", "FA_ROT", "WR_FLE", "WR_ROT")
JOINT_NAMES = LEG_JOINTS + ARM_JOINTS
# the drive groups, each driven by one actuator model (the env config's actuators.<group>)
JOINT_GROUPS = {"legs": LEG_JOINTS, "arm": ARM_JOINTS}
NUM_JOINTS = len(JOINT_NAMES)

BASE_BODY = "base"
THIGH_BODIES = tuple(f"{leg}_thigh" for leg in LEGS)
SHANK_BODIES = tuple(f"{leg}_shank" for leg in LEGS)
ARM_BODIES = ("arm_base", "shoulder", "upper_arm", "elbow", "forearm", "wrist", "flange")
ROBOT_BODIES = (BASE_BODY,) + tuple(
    b for leg in LEGS for b in (f"{leg}_hip", f"{leg}_thigh", f"{leg}_shank")
) + ARM_BODIES
# The paper's damage set B: "the shanks, the thighs, the base, and all the arm links".
DAMAGE_BODIES = (BASE_BODY,) + THIGH_BODIES + SHANK_BODIES + ARM_BODIES
FOOT_GEOMS = tuple(f"{leg}_foot" for leg in LEGS)
GROUND_GEOM = "ground"

# Arm folded back over the base: upper arm pointing aft, forearm folded forward above it to the elbow's stop
# (alma.xml). It is both the arm's default for the recovery task and the held pose of the arm-tucked ablation.
ARM_TUCKED = {"SH_ROT": 0.0, "SH_FLE": -1.55, "EL_FLE": 3.0, "FA_ROT": 0.0, "WR_FLE": 0.5, "WR_ROT": 0.0}
# Standing stance, feet tilted in under the hips and knees less bent than the common HFE 0.4 / KFE 0.8.
# Held by the drives alone (zero action) the common stance sags to 0.44-0.50 m, and at friction 0.5 its
# feet, 0.2 m outboard of the HAA axes, slide out until the base is at 0.32-0.34 m. This one stands
# still at 0.57-0.58 m over base mass +-5 kg and friction 0.5-1.25 (python -m benchmarks.closed_loop_drives).
DEFAULT_JOINT_POS = {
    **{f"{leg}_HAA": (-0.15 if leg.startswith("L") else 0.15) for leg in LEGS},
    **{f"{leg}_HFE": (0.3 if leg.endswith("F") else -0.3) for leg in LEGS},
    **{f"{leg}_KFE": (-0.6 if leg.endswith("F") else 0.6) for leg in LEGS},
    **ARM_TUCKED,
}
# Lying on the belly with the legs folded under the base: the resting and self-righting target.
REST_JOINT_POS = {
    **DEFAULT_JOINT_POS,
    **{f"{leg}_HFE": (1.4 if leg.endswith("F") else -1.4) for leg in LEGS},
    **{f"{leg}_KFE": (-2.6 if leg.endswith("F") else 2.6) for leg in LEGS},
}
POSES = {"stand": DEFAULT_JOINT_POS, "rest": REST_JOINT_POS}

LEG_TORQUE_LIMIT = 80.0
LEG_VELOCITY_LIMIT = 7.5
# Torque-speed envelope of the leg drive: tau_max = 120 (1 - |v| / 7.5), clipped to 80 Nm.
LEG_ENVELOPE_STALL_TORQUE = 120.0
ARM_TORQUE_LIMIT = 40.0
ARM_VELOCITY_LIMIT = 4.0

TORQUE_LIMITS = {j: (LEG_TORQUE_LIMIT if j in LEG_JOINTS else ARM_TORQUE_LIMIT) for j in JOINT_NAMES}

# Joint impedance commonly used for these drives (Nm/rad, Nm s/rad).
LEG_PD_GAINS = (80.0, 2.0)
ARM_PD_GAINS = (60.0, 5.0)


def default_joint_pos() -> list[float]:
    """Default stance in JOINT_NAMES order."""
    return pose("stand")


def pose(name: str) -> list[float]:
    """A named joint configuration in JOINT_NAMES order."""
    if name not in POSES:
        raise KeyError(f"unknown pose '{name}'; ALMA's poses are {sorted(POSES)}")
    return [POSES[name][j] for j in JOINT_NAMES]


SPEC = RobotSpec(name="alma", scene_xml=SCENE_XML, joint_groups=JOINT_GROUPS, legs=LEGS, base_body=BASE_BODY,
                 robot_bodies=ROBOT_BODIES, damage_bodies=DAMAGE_BODIES, shank_bodies=SHANK_BODIES,
                 foot_geoms=FOOT_GEOMS, poses=POSES, ground_geom=GROUND_GEOM)
