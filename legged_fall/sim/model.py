"""Compile the ALMA scene with the measurement sensors the envs and the damage metrics read."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco

from resources.robots import alma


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

def build_spec(scene_xml: Path | str = alma.SCENE_XML) -> mujoco.MjSpec:
    """Load the scene and add one sensor per measured quantity, in SensorLayout order."""
    try:
        spec = mujoco.MjSpec.from_file(str(scene_xml))
    except Exception as err:  # MuJoCo raises ValueError with the parser's message
        raise ModelLoadError(
            f"could not load the MuJoCo scene {scene_xml}: {err}. Check the file exists and is valid "
            f"MJCF (the shipped scene is {alma.SCENE_XML})."
        ) from err
    geom, body, xbody = mujoco.mjtObj.mjOBJ_GEOM, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_XBODY
    for b in alma.ROBOT_BODIES:
        _contact_force_sensor(spec, f"ground_force/{b}", (geom, alma.GROUND_GEOM), (body, b))
    for b in alma.ROBOT_BODIES:
        # subtree of the base = the whole robot: every self-contact that involves body b
        _contact_force_sensor(spec, f"robot_force/{b}", (xbody, alma.BASE_BODY), (body, b))
    for b in alma.ROBOT_BODIES:
        spec.add_sensor(name=f"body_acc/{b}", type=mujoco.mjtSensor.mjSENS_FRAMELINACC, objtype=body, objname=b)
    for j in alma.JOINT_NAMES:
        spec.add_sensor(name=f"joint_force/{j}", type=mujoco.mjtSensor.mjSENS_FORCE,
                        objtype=mujoco.mjtObj.mjOBJ_SITE, objname=j)
    for g in alma.FOOT_GEOMS:
        _contact_force_sensor(spec, f"foot_force/{g}", (geom, alma.GROUND_GEOM), (geom, g))
    spec.add_sensor(name="ground_dist", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=geom, objname=alma.GROUND_GEOM,
                    reftype=xbody, refname=alma.BASE_BODY,
                    intprm=[1 << int(mujoco.mjtConDataField.mjCONDATA_DIST), _MINDIST, 1])
    spec.add_sensor(name="self_dist", type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=xbody, objname=alma.BASE_BODY,
                    reftype=xbody, refname=alma.BASE_BODY,
                    intprm=[1 << int(mujoco.mjtConDataField.mjCONDATA_DIST), _MINDIST, 1])
    return spec

def sensor_layout() -> SensorLayout:
    """The layout build_spec produces."""
    nb, nj, nf = len(alma.ROBOT_BODIES), alma.NUM_JOINTS, len(alma.FOOT_GEOMS)
    starts, counts, at = [], [nb, nb, nb, nj, nf], 0
    for c in counts:
        starts.append(at)
        at += 3 * c
    return SensorLayout(*zip(starts, counts), ground_dist=at, self_dist=at + 1, dim=at + 2)

def compile_model(scene_xml: Path | str = alma.SCENE_XML) -> mujoco.MjModel:
    """The compiled scene with sensors, checked against the asset's joint order."""
    spec = build_spec(scene_xml)
    try:
        model = spec.compile()
    except Exception as err:
        raise ModelLoadError(f"could not compile the MuJoCo scene {scene_xml}: {err}") from err
    names = tuple(model.joint(i).name for i in range(1, model.njnt))
    if names != alma.JOINT_NAMES or model.nu != alma.NUM_JOINTS:
        raise ModelLoadError(
            f"{scene_xml} has joints {names} and {model.nu} actuators; legged_fall expects a free base "
            f"followed by {alma.JOINT_NAMES}, one torque actuator each."
        )
    if model.nsensordata != sensor_layout().dim:
        raise ModelLoadError(f"{scene_xml} declares sensors of its own; legged_fall adds them itself.")
    return model
