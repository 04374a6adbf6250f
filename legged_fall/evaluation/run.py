"""Evaluate controllers on identical randomised falls: the same seeds, disabled periods and model parameters."""

from __future__ import annotations

from collections.abc import Iterator

import torch
from tqdm import tqdm

from legged_fall.evaluation.controllers import Controller
from legged_fall.evaluation.metrics import EpisodeBatch, Recorder


def start_falls(env, controller: Controller, seed: int) -> torch.Tensor:
    """Reset every env to the falls drawn from seed and start controller on them; returns the first observation."""
    env.reseed(seed)
    obs = env.reset()
    controller.start(env)
    return obs


def control_steps(env, controller: Controller, obs: torch.Tensor, steps: int) -> Iterator[tuple[torch.Tensor, dict]]:
    """Step env `steps` policy steps under controller from obs, yielding each step's (reward, extras)."""
    for _ in range(steps):
        obs, reward, _, extras = env.step(controller.act(env, obs))
        yield reward, extras


def evaluate_controller(env, controller: Controller, episodes: int, seed: int, progress: tqdm | None = None
                        ) -> EpisodeBatch:
    """Run `episodes` full episodes (in batches of env.num_envs) under controller."""
    batches = []
    for b in range((episodes + env.num_envs - 1) // env.num_envs):
        with torch.inference_mode():
            obs = start_falls(env, controller, seed + 1000 * b)
            recorder = Recorder(env)
            for reward, extras in control_steps(env, controller, obs, env.max_episode_length):
                recorder.record(reward, extras)
                if progress is not None:
                    progress.update(env.num_envs)
        batches.append(recorder.batch())
    batch = EpisodeBatch.concatenate(batches)
    return EpisodeBatch(**{k: v[:episodes] for k, v in vars(batch).items()})
