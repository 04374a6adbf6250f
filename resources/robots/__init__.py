"""Robot descriptions, one package per robot (MJCF beside its asset module), each with a RobotSpec."""

from __future__ import annotations

from resources.robots.spec import RobotSpec


def get_robot(name: str) -> RobotSpec:
    """The spec of a robot by name (the env config's `robot` field)."""
    from resources.robots import alma, anymal_c

    robots = {spec.name: spec for spec in (alma.SPEC, anymal_c.SPEC)}
    if name not in robots:
        raise KeyError(f"unknown robot {name!r}; the robots are {sorted(robots)}")
    return robots[name]
