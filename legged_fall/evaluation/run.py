"""Evaluate controllers on identical randomised falls: the same seeds, disabled periods and model parameters."""

from __future__ import annotations

import torch
from tqdm import tqdm

from legged_fall.evaluation.controllers import Controller
from legged_fall.evaluation.metrics import EpisodeBatch, Recorder


def evaluate_controller(env, controller: Controller, episodes: int, seed: int, progress: tqdm | None = None
                        ) -> EpisodeBatch:
    """Run `episodes` full episodes (in batches of env.num_envs) under controller."""
    batches = []
    for b in range((episodes + env.num_envs - 1) // env.num_envs):
        with torch.inference_mode():
            env.reseed(seed + 1000 * b)
            obs = env.reset()
            controller.start(env)
            recorder = Recorder(env)
            for _ in range(env.max_episode_length):
                obs, reward, _, extras = env.step(controller.act(env, obs))
                recorder.record(reward, extras)
                if progress is not None:
                    progress.update(env.num_envs)
        batches.append(recorder.batch())
    batch = EpisodeBatch.concatenate(batches)
    return EpisodeBatch(**{k: v[:episodes] for k, v in vars(batch).items()})
