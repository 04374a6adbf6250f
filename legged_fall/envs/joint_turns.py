"""Joint references that follow whole turns: a leg wound a full turn about its hip or knee is the same leg.

For the joints of control.turning_joints, the drive target q* = reference + action_scale * a and the
observed angle q - reference are taken about reference = default + 2 pi k, the turn k of the default
nearest the joint. k moves only once the joint is more than pi + turn_hysteresis from its reference, so
a knee swung just past the antipode and back keeps its reference, and only to turns whose reference
lies inside the joint's stops.
"""

from __future__ import annotations

import math
import re

import torch

from legged_fall.utils.in_flight import InFlight


def match_joints(patterns: list[str], joint_names: tuple[str, ...], option: str = "control.turning_joints"
                 ) -> torch.Tensor:
    """(J,) bool: the joints whose name fully matches one of the regular expressions (".*_KFE") of `option`."""
    mask = [any(re.fullmatch(p, name) for p in patterns) for name in joint_names]
    unmatched = [p for p in patterns if not any(re.fullmatch(p, name) for name in joint_names)]
    if unmatched:
        raise ValueError(f"{option} patterns {unmatched} match no joint; the joints are {joint_names}")
    return torch.tensor(mask, dtype=torch.bool)


class JointTurns(InFlight):
    """The turn k of each env's joint references, default + 2 pi k; zero for the joints that do not turn."""

    in_flight = ("turns", "reference")

    def __init__(self, default: torch.Tensor, limits: torch.Tensor, turning: torch.Tensor, hysteresis: float,
                 num_envs: int) -> None:
        if hysteresis < 0.0 or hysteresis >= math.pi:
            raise ValueError(f"control.turn_hysteresis={hysteresis} must lie in [0, pi): at pi or more a joint "
                             "could be a whole turn from its reference without switching")
        device = default.device
        self.default = default
        self.turning = turning.to(device)
        self.threshold = math.pi + hysteresis
        # the turns whose reference stays inside the stops; limits are (J, 2)
        self.k_min = torch.where(self.turning, torch.ceil((limits[:, 0] - default) / (2 * math.pi)), 0.0)
        self.k_max = torch.where(self.turning, torch.floor((limits[:, 1] - default) / (2 * math.pi)), 0.0)
        self.turns = torch.zeros(num_envs, default.shape[-1], device=device)
        self.reference = default.repeat(num_envs, 1)

    def update(self, joint_pos: torch.Tensor) -> None:
        """Move a joint's reference to its nearest turn once the joint is past pi + hysteresis from it."""
        if not self.turning.any():
            return
        far = (joint_pos - self.reference).abs() > self.threshold
        switch = far & self.turning
        if switch.any():
            nearest = torch.round((joint_pos - self.default) / (2 * math.pi))
            nearest = torch.maximum(torch.minimum(nearest, self.k_max), self.k_min)
            self.turns = torch.where(switch, nearest, self.turns)
            self.reference = self.default + 2 * math.pi * self.turns

    def reset(self, env_ids: torch.Tensor) -> None:
        """New episodes start about the default's own turn (update then follows the drawn joint angles)."""
        self.turns[env_ids] = 0.0
        self.reference[env_ids] = self.default
