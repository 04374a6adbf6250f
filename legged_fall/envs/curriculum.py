"""Training aids that fade linearly to the paper's task over a number of policy steps."""

from __future__ import annotations


class FadingCurriculum:
    """Counts the env's policy steps; each aid holds its config value until cfg.fade_start, then goes to 0 at
    cfg.steps. A resumed run gets a second fade by setting fade_start to its checkpoint's step count."""

    def __init__(self, cfg) -> None:
        self.cfg = cfg
        self.steps = 0

    def value(self, name: str) -> float:
        """The aid's current value (its config value until the fade starts, 0 once it is over)."""
        start = float(getattr(self.cfg, name))
        first = getattr(self.cfg, "fade_start", 0)
        if self.cfg.steps <= first:
            return 0.0
        return start * min(1.0, max(0.0, (self.cfg.steps - self.steps) / (self.cfg.steps - first)))

    def step(self) -> None:
        self.steps += 1

    def state_dict(self) -> dict:
        return {"steps": self.steps}

    def load_state_dict(self, state: dict) -> None:
        self.steps = int(state["steps"])
