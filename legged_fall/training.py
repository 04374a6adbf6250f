"""What train.py does: resolve the task's configs, build the env and the runner, and learn."""

from __future__ import annotations

import argparse
import random
from pathlib import Path

import numpy as np
import torch

import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall import LOGS_DIR
from legged_fall.configs.base_config import BaseConfig, save_yaml, to_dict
from legged_fall.registry import make_cfgs, make_env
from legged_fall.utils.runs import find_checkpoint, find_run, new_run_dir
from rsl_rl_ext.runner import FallRunner


def resolve_cfgs(args: argparse.Namespace) -> tuple[BaseConfig, BaseConfig]:
    """The task's configs with --override and the common flags applied (flags win)."""
    env_cfg, train_cfg = make_cfgs(args.task, args.override)
    if args.num_envs is not None:
        env_cfg.env.num_envs = args.num_envs
    if args.seed is not None:
        train_cfg.seed = args.seed
    if getattr(args, "max_iterations", None) is not None:
        train_cfg.runner.max_iterations = args.max_iterations
    if args.experiment_name is not None:
        train_cfg.runner.experiment_name = args.experiment_name
    if getattr(args, "run_name", None) is not None:
        train_cfg.runner.run_name = args.run_name
    return env_cfg, train_cfg


def rsl_rl_cfg(train_cfg: BaseConfig) -> dict:
    """The train config as the dict rsl-rl-lib's OnPolicyRunner reads."""
    cfg = to_dict(train_cfg)
    runner = cfg.pop("runner")
    return {
        "num_steps_per_env": runner["num_steps_per_env"],
        "save_interval": runner["save_interval"],
        "obs_groups": runner["obs_groups"],
        "logger": runner["logger"],
        "run_name": runner["run_name"],
        "algorithm": cfg["algorithm"],
        "actor": cfg["actor"],
        "critic": cfg["critic"],
    }


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def train(args: argparse.Namespace) -> Path:
    """Train the task; return the run folder (checkpoints, TensorBoard events, env.yaml, train.yaml)."""
    logs_root = Path(args.logs_dir) if args.logs_dir else LOGS_DIR
    env_cfg, train_cfg = resolve_cfgs(args)
    experiment = train_cfg.runner.experiment_name
    resume_from = None
    if args.resume:  # find it before anything is built or written
        resume_from = find_checkpoint(find_run(logs_root, experiment, args.load_run), args.checkpoint)
    seed_everything(train_cfg.seed)
    env = make_env(args.task, env_cfg, device=args.device, seed=train_cfg.seed)
    run_dir = new_run_dir(logs_root, experiment, train_cfg.runner.run_name)
    run_dir.mkdir(parents=True, exist_ok=False)
    save_yaml(env_cfg, str(run_dir / "env.yaml"))
    save_yaml(train_cfg, str(run_dir / "train.yaml"))
    runner = FallRunner(env, rsl_rl_cfg(train_cfg), str(run_dir), args.device, args.task, to_dict(env_cfg))
    runner.add_git_repo_to_log(__file__)
    if resume_from is not None:
        print(f"resuming from {resume_from}")
        runner.load(str(resume_from))
    runner.learn(train_cfg.runner.max_iterations, init_at_random_ep_len=True)
    return run_dir
