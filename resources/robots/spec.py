"""What legged_fall reads of a robot, in one object: the model file, joint groups, body sets and poses."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco


@dataclass(frozen=True)
class RobotSpec:
    """A legged robot for legged_fall: its MuJoCo scene and the names the env, sensors and metrics address.

    The model's hinge joints must follow the free base in the order of joint_groups, one torque actuator each.
    """

    name: str
    scene_xml: Path
    joint_groups: dict[str, tuple[str, ...]]  # drive group -> its joints; the env config has actuators.<group>
    legs: tuple[str, ...]  # leg name prefixes; the left-right mirror swaps L and R
    base_body: str
    robot_bodies: tuple[str, ...]  # every body of the robot, for the sensors
    damage_bodies: tuple[str, ...]  # the paper's set B; the base first
    shank_bodies: tuple[str, ...]  # they carry the foot spheres, whose ground contact is not damage
    foot_geoms: tuple[str, ...]
    poses: dict[str, dict[str, float]]  # named joint configurations; "stand" is the default stance
    ground_geom: str = "ground"
    # edits the scene's MjSpec before it is compiled (a variant of another robot's model file)
    model_edit: Callable[[mujoco.MjSpec], None] | None = field(default=None, compare=False)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j for joints in self.joint_groups.values() for j in joints)

    @property
    def num_joints(self) -> int:
        return len(self.joint_names)

    def pose(self, name: str) -> list[float]:
        """A named joint configuration in joint_names order."""
        if name not in self.poses:
            raise KeyError(f"unknown pose '{name}'; {self.name}'s poses are {sorted(self.poses)}")
        return [self.poses[name][j] for j in self.joint_names]

    def default_joint_pos(self) -> list[float]:
        """The default stance in joint_names order."""
        return self.pose("stand")

    def columns(self, group: str) -> slice:
        """The consecutive columns of a joint group in joint_names order."""
        if group not in self.joint_groups:
            raise KeyError(f"{self.name} has no joint group {group!r}; its groups are {sorted(self.joint_groups)}")
        joints = self.joint_groups[group]
        first = self.joint_names.index(joints[0])
        return slice(first, first + len(joints))
