"""Compile a robot's scene with the measurement sensors the envs and the damage metrics read."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from resources.robots import alma
from resources.robots.spec import RobotSpec


@dataclass(frozen=True)
class SensorLayout:
    """Where each measured quantity lies in sensordata (start index, count of 3-vectors)."""

    ground_force: tuple[int, int]  # contact force on each robot body from the ground, world frame
    robot_force: tuple[int, int]  # contact force on each robot body from other robot bodies
    body_acc: tuple[int, int]  # proper linear acceleration of each body's COM (includes -g)
    joint_force: tuple[int, int]  # internal force child <- parent at each joint, joint frame
    foot_force: tuple[int, int]  # ground contact force on each foot sphere
    ground_dist: int  # signed distance of the deepest robot-ground contact (0 when none penetrates)
    self_dist: int  # signed distance of the deepest contact between two robot bodies
    dim: int

# contact sensor reductions (mjtSensor contact intprm[1])
_MINDIST, _NETFORCE = 1, 3


class ModelLoadError(RuntimeError):
    """The robot or scene file could not be compiled into a MuJoCo model."""

def _contact_force_sensor(spec: mujoco.MjSpec, name: str, first: tuple, second: tuple) -> None:
    """Net contact force on `second` from `first`, world frame (MuJoCo: normal from first to second)."""
    data_force = 1 << int(mujoco.mjtConDataField.mjCONDATA_FORCE)
    spec.add_sensor(
        name=name,
        type=mujoco.mjtSensor.mjSENS_CONTACT,
        objtype=first[0],
        objname=first[1],
        reftype=second[0],
        refname=second[1],
        intprm=[data_force, _NETFORCE, 1],
    )

def build_spec(robot: RobotSpec = alma.SPEC, scene_xml: Path | str | None = None) -> mujoco.MjSpec:
    """Load the robot's scene (or scene_xml) and add one sensor per measured quantity, in SensorLayout order."""
    scene_xml = robot.scene_xml if scene_xml is None else scene_xml
    try:
        spec = mujoco.MjSpec.from_file(str(scene_xml))
    except Exception as err:  # MuJoCo raises ValueError with the parser's message
        raise ModelLoadError(
            f"could not load the MuJoCo scene {scene_xml}: {err}. Check the file exists and is valid "
            f"MJCF (the shipped scene is {robot.scene_xml})."
        ) from err
    if robot.model_edit is not None:
        robot.model_edit(spec)
    geom, body, xbody = mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_XBODY
    ground, base = robot.ground_geom, robot.base_body
    for b in robot.robot_bodies:
        _contact_force_sensor(spec, f"ground_force/{b}", (geom, ground), (body, b))
    for b in robot.robot_bodies:
        # subtree of the base = the whole robot: every self-contact that involves body b
        _contact_force_sensor(spec, f"robot_force/{b}", (xbody, base), (body, b))
    for b in robot.robot_bodies:
        spec.add_sensor(name=f"body_acc/{b}", type=mujoco.mjtSensor.mjSENS_FRAMELINACC, objtype=body, objname=b)
    for j in robot.joint_names:
        spec.add_sensor(name=f"joint_force/{j}", type=mujoco.mjtSensor.mjSENS_FORCE,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=j)
    for g in robot.foot_geoms:
        _contact_force_sensor(spec, f"foot_force/{g}", (geom, ground), (geom, g))
    spec.add_sensor(name="ground_dist", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=geom, objname=ground,
                    reftype=xbody, refname=base,
                    intprm=[1 << int(mujoco.mjtConDataField.mjCONDATA_DIST), _MINDIST, 1])
    spec.add_sensor(name="self_dist", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=xbody, objname=base,
                    reftype=xbody, refname=base,
                    intprm=[1 << int(mujoco.mjtConDataField.mjCONDATA_DIST), _MINDIST, 1])
    return spec

def sensor_layout(robot: RobotSpec = alma.SPEC) -> SensorLayout:
    """The layout build_spec produces for the robot."""
    nb, nj, nf = len(robot.robot_bodies), robot.num_joints, len(robot.foot_geoms)
    starts, counts, at = [], [nb, nb, nb, nj, nf], 0
    for c in counts:
        starts.append(at)
        at += 3 * c
    return SensorLayout(*zip(starts, counts), ground_dist=at, self_dist=at + 1, dim=at + 2)

def compile_model(robot: RobotSpec = alma.SPEC, scene_xml: Path | str | None = None) -> mujoco.MjModel:
    """The robot's compiled scene (or scene_xml's) with sensors, checked against the spec's joint order."""
    scene_xml = robot.scene_xml if scene_xml is None else scene_xml
    spec = build_spec(robot, scene_xml)
    try:
        model = spec.compile()
    except Exception as err:
        raise ModelLoadError(f"could not compile the MuJoCo scene {scene_xml}: {err}") from err
    names = tuple(model.joint(i).name for i in range(1, model.njnt))
    if names != robot.joint_names or model.nu != robot.num_joints:
        raise ModelLoadError(
            f"{scene_xml} has joints {names} and {model.nu} actuators; legged_fall expects a free base "
            f"followed by {robot.joint_names}, one torque actuator each."
        )
    if model.nsensordata != sensor_layout(robot).dim:
        raise ModelLoadError(f"{scene_xml} declares sensors of its own; legged_fall adds them itself.")
    return model
