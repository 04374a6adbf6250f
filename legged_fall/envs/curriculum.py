"""Training aids that fade linearly to the paper's task over a number of policy steps."""

from __future__ import annotations


class FadingCurriculum:
    """Counts the env's policy steps; each aid's value goes from its config value to 0 over cfg.steps."""

    def __init__(self, cfg) -> None:
        self.cfg = cfg
        self.steps = 0

    def value(self, name: str) -> float:
        """The aid's current value (its config value until the fade starts, 0 once it is over)."""
        start = float(getattr(self.cfg, name))
        if self.cfg.steps <= 0:
            return 0.0
        return start * max(0.0, 1.0 - self.steps / self.cfg.steps)

    def step(self) -> None:
        self.steps += 1

    def state_dict(self) -> dict:
        return {"steps": self.steps}

    def load_state_dict(self, state: dict) -> None:
        self.steps = int(state["steps"])
