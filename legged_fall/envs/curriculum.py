"""Training aids that fade linearly to the paper's task over a number of policy steps, penalties held light, and
damage weights that ramp."""

from __future__ import annotations

import torch

FADE_SECTIONS = ("standup_fade",)  # curriculum subsections that are fades of their own, after the first


class FadingCurriculum:
    """Counts the env's policy steps and gives each aid's value, summed over the fades that hold it.

    A fade switches its aids on at its start at their config values and takes them linearly to 0 at its end:
    the curriculum section itself from fade_start to steps, then each of FADE_SECTIONS from start to steps.
    The light_penalties section holds the named reward terms at a share of their task scale until its step; the
    damage_ramp section takes the named terms' scales linearly from their task scale at its start to its own at its
    end, and holds them there; the late_falls section, held throughout, draws a share of the falls with the actuators
    off longer; the hard_falls section, held throughout, replays a share of the falls the policy rose from late.
    The fade_gate section, where on, holds the fades' progress while the running mean final base height of the
    training episodes is back below its threshold after it first reached it, as a mean over its full horizon of
    episodes: the aids fade no faster than the policy learns to do without them, and a run whose policy keeps up
    fades on the steps alone.
    steps = 0 turns every aid off (the paper's task).
    """

    def __init__(self, cfg) -> None:
        self.cfg = cfg
        self.steps = 0
        self.held_steps = 0  # steps at which the fade gate held the fades
        self.gate_height: float | None = None  # running mean final base height of the training episodes (m)
        self.gate_episodes = 0  # training episodes folded into that mean
        self.gate_armed = False  # whether that mean, over its full horizon, has reached the gate's threshold once

    @property
    def fade_steps(self) -> int:
        """The fades' progress: the steps taken less those the gate held them."""
        return self.steps - self.held_steps

    def _gate_threshold(self) -> float:
        gate = getattr(self.cfg, "fade_gate", None)
        return 0.0 if self.cfg.steps <= 0 or gate is None else float(gate.min_final_base_height)

    def observe_episode_ends(self, final_base_height: torch.Tensor) -> None:
        """Fold the final base heights of the training episodes just ended at the horizon into the gate's mean."""
        if self._gate_threshold() <= 0 or len(final_base_height) == 0:
            return
        ended, horizon = len(final_base_height), self.cfg.fade_gate.episodes
        self.gate_episodes += ended
        # the plain mean of the episodes so far until they fill the horizon, then an exponential mean over about
        # that many, however many end in one step
        weight = max(ended / self.gate_episodes, 1.0 - (1.0 - 1.0 / horizon) ** ended)
        mean = float(final_base_height.mean())
        self.gate_height = mean if self.gate_height is None else self.gate_height + weight * (mean - self.gate_height)
        # armed only over a full horizon: the first episodes of a run end higher (0.55 m at corrected_fresh's
        # iteration 0) than those of its slow start (0.36-0.48 m to about 500), which it would otherwise hold
        self.gate_armed |= self.gate_episodes >= horizon and self.gate_height >= self._gate_threshold()

    def gate_holds(self) -> bool:
        """Whether the gate holds the fades now: a fade in progress and the policy's mean final height fallen back
        below the threshold."""
        threshold = self._gate_threshold()
        if not self.gate_armed or threshold <= 0 or self.gate_height is None or self.gate_height >= threshold:
            return False
        return any(start <= self.fade_steps < end for start, end, _ in self._fades())

    def gate_log(self) -> dict[str, torch.Tensor]:
        """The gate's state for the training log; empty where it is off."""
        if self._gate_threshold() <= 0 or self.gate_height is None:
            return {}
        return {"Curriculum/gate_base_height": torch.tensor(self.gate_height),
                "Curriculum/fade_progress": torch.tensor(self.fade_steps / self.cfg.steps)}

    def _fades(self):
        yield getattr(self.cfg, "fade_start", 0), self.cfg.steps, self.cfg
        for name in FADE_SECTIONS:
            fade = getattr(self.cfg, name, None)
            if fade is not None:
                yield fade.start, fade.steps, fade

    def value(self, name: str) -> float:
        """The aid's current value: per fade, its config value at the fade's start, 0 before it and at its end."""
        if self.cfg.steps <= 0:
            return 0.0
        total = 0.0
        for start, end, fade in self._fades():
            if end > start and start <= self.fade_steps and hasattr(fade, name):
                total += float(getattr(fade, name)) * max(0.0, (end - self.fade_steps) / (end - start))
        return total

    def term_scale(self, name: str, scale: float) -> float:
        """The reward term's scale now, from its task scale: light_penalties.weight times it for the light terms until
        their step, then ramped toward damage_ramp.scales[name] between the ramp's start and end."""
        if self.cfg.steps <= 0:
            return scale
        light = getattr(self.cfg, "light_penalties", None)
        if light is not None and name in light.terms and self.steps < light.until:
            scale *= float(light.weight)
        ramp = getattr(self.cfg, "damage_ramp", None)
        if ramp is not None and name in ramp.scales and ramp.until > ramp.start:
            share = min(1.0, max(0.0, (self.steps - ramp.start) / (ramp.until - ramp.start)))
            scale += share * (float(ramp.scales[name]) - scale)
        return scale

    def ramped_scales(self) -> dict[str, float]:
        """The scales the damage ramp takes its terms to; none in the paper's task or where the config has no ramp."""
        ramp = getattr(self.cfg, "damage_ramp", None)
        return {} if self.cfg.steps <= 0 or ramp is None else dict(ramp.scales)

    def held(self, section: str, *fields: str) -> tuple[float, ...]:
        """The fields of a section held through training (late_falls, hard_falls); zeros in the paper's task or
        where the config has no such section."""
        cfg = getattr(self.cfg, section, None)
        if self.cfg.steps <= 0 or cfg is None:
            return (0.0,) * len(fields)
        return tuple(float(getattr(cfg, f)) for f in fields)

    def step(self) -> None:
        if self.gate_holds():
            self.held_steps += 1
        self.steps += 1

    def state_dict(self) -> dict:
        return {"steps": self.steps, "held_steps": self.held_steps, "gate_height": self.gate_height,
                "gate_episodes": self.gate_episodes, "gate_armed": self.gate_armed}

    def load_state_dict(self, state: dict) -> None:
        self.steps = int(state["steps"])
        # checkpoints from before the gate: never held
        self.held_steps = int(state.get("held_steps", 0))
        self.gate_height = state.get("gate_height")
        # checkpoints from before the count kept an exponential mean already: a full horizon
        full = 0 if self.gate_height is None else self.cfg.fade_gate.episodes
        self.gate_episodes = int(state.get("gate_episodes", full))
        self.gate_armed = bool(state.get("gate_armed", False))
