"""ANYmal C without the arm: ALMA's model with the arm's subtree and drives removed (52.13 kg).

ALMA's model was written from the ANYmal C facts plus the arm's, so the legs, base and their drives are the same.
"""

from __future__ import annotations

import mujoco

from resources.robots import alma
from resources.robots.spec import RobotSpec


def remove_arm(spec: mujoco.MjSpec) -> None:
    """Delete the arm's bodies (from its mount down) and its drives from ALMA's scene."""
    spec.delete(spec.body(alma.ARM_BODIES[0]))
    for actuator in list(spec.actuators):
        if actuator.name in alma.ARM_JOINTS:
            spec.delete(actuator)


STAND = {j: alma.DEFAULT_JOINT_POS[j] for j in alma.LEG_JOINTS}
SPEC = RobotSpec(
    name="anymal_c", scene_xml=alma.SCENE_XML, joint_groups={"legs": alma.LEG_JOINTS}, legs=alma.LEGS,
    base_body=alma.BASE_BODY, robot_bodies=tuple(b for b in alma.ROBOT_BODIES if b not in alma.ARM_BODIES),
    damage_bodies=(alma.BASE_BODY,) + alma.THIGH_BODIES + alma.SHANK_BODIES, shank_bodies=alma.SHANK_BODIES,
    foot_geoms=alma.FOOT_GEOMS, poses={"stand": STAND}, ground_geom=alma.GROUND_GEOM, model_edit=remove_arm,
)
