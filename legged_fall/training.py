"""What train.py does: resolve the task's configs, build the env and the runner, and learn."""

from __future__ import annotations

import argparse
import copy
import random
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch

import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall import LOGS_DIR
from legged_fall.configs.base_config import (
    BaseConfig,
    apply_overrides,
    save_yaml,
    to_dict,
    update_from_dict,
)
from legged_fall.evaluation.controllers import PolicyController
from legged_fall.evaluation.run import evaluate_controller
from legged_fall.registry import make_cfgs, make_cfgs_as_trained, make_env
from legged_fall.utils.runs import find_checkpoint, find_run, new_run_dir
from rsl_rl_ext.checkpoint import read_checkpoint
from rsl_rl_ext.runner import FallRunner


def resolve_cfgs(args: argparse.Namespace, trained: dict | None = None) -> tuple[BaseConfig, BaseConfig]:
    """The task's configs, or those a checkpoint trained with (trained: its infos), then --override, then the common
    flags (flags win).

    A resume trains on with the checkpoint's configs, not today's defaults, so a default changed since (a new
    field, a new value) does not silently change the run; a field the checkpoint predates takes the value it was
    trained with (BEFORE_FIELD_EXISTED). --override changes either on purpose.
    """
    if trained is None:
        env_cfg, train_cfg = make_cfgs(args.task, args.override)
    else:
        env_cfg, train_cfg = make_cfgs_as_trained(args.task, trained["env_cfg"])
        update_from_dict(train_cfg, train_sections(trained["train_cfg"], train_cfg), root="train.")
        apply_overrides({"env": env_cfg, "train": train_cfg}, args.override or [])
    if args.num_envs is not None:
        env_cfg.env.num_envs = args.num_envs
    if args.seed is not None:
        train_cfg.seed = args.seed
    if getattr(args, "max_iterations", None) is not None:
        train_cfg.runner.max_iterations = args.max_iterations
    if args.experiment_name is not None:
        train_cfg.runner.experiment_name = args.experiment_name
    train_cfg.runner.experiment_name = train_cfg.runner.experiment_name or args.task
    if getattr(args, "run_name", None) is not None:
        train_cfg.runner.run_name = args.run_name
    return env_cfg, train_cfg


# runner fields that legged_fall's scripts read themselves; every other runner field goes to rsl-rl-lib
OWN_RUNNER_FIELDS = ("experiment_name", "max_iterations", "eval_episodes")


def rsl_rl_cfg(train_cfg: BaseConfig) -> dict:
    """The train config as the dict rsl-rl-lib's OnPolicyRunner reads: the runner section flattened into it."""
    cfg = to_dict(train_cfg)
    runner = cfg.pop("runner")
    cfg.pop("seed")
    return {**{k: v for k, v in runner.items() if k not in OWN_RUNNER_FIELDS}, **cfg}


def train_sections(saved: dict, train_cfg: BaseConfig) -> dict:
    """A checkpoint's rsl-rl-lib train dict (rsl_rl_cfg's output) back in the sections of train_cfg; the keys
    rsl-rl-lib adds itself (multi_gpu) are dropped."""
    fields = to_dict(train_cfg)
    sections = {k: v for k, v in saved.items() if k in fields and k != "runner"}
    sections["runner"] = {k: v for k, v in saved.items() if k in fields["runner"]}
    return sections


# seed of the fixed falls of the in-training evaluation (evaluate.py's default seed draws others)
EVAL_SEED = 12345


def make_evaluator(task: str, env_cfg: BaseConfig, episodes: int, device: str
                   ) -> Callable[[torch.nn.Module], dict[str, float]]:
    """Scores a policy on fixed falls of the paper's task: mean actions, no observation noise, no curricula."""
    cfg = copy.deepcopy(env_cfg).paper_task()
    cfg.env.num_envs = episodes
    cfg.observations.noise.enabled = False
    env = make_env(task, cfg, device=device, seed=EVAL_SEED)

    def evaluate(policy: torch.nn.Module) -> dict[str, float]:
        batch = evaluate_controller(env, PolicyController(policy), episodes, seed=EVAL_SEED)
        return {"success_rate": float(batch.success.mean()),
                "final_base_height": float(batch.base_height[:, -1].mean()),
                "return": float(batch.episode_return.mean())}

    return evaluate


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
        resume_from = (args.checkpoint if isinstance(args.checkpoint, Path)
                       else find_checkpoint(find_run(logs_root, experiment, args.load_run), args.checkpoint))
        env_cfg, train_cfg = resolve_cfgs(args, read_checkpoint(resume_from, expected_task=args.task)["infos"])
    seed_everything(train_cfg.seed)
    env = make_env(args.task, env_cfg, device=args.device, seed=train_cfg.seed)
    run_dir = new_run_dir(logs_root, experiment, train_cfg.runner.run_name)
    run_dir.mkdir(parents=True, exist_ok=False)
    save_yaml(env_cfg, str(run_dir / "env.yaml"))
    save_yaml(train_cfg, str(run_dir / "train.yaml"))
    episodes = train_cfg.runner.eval_episodes
    evaluator = make_evaluator(args.task, env_cfg, episodes, args.device) if episodes > 0 else None
    runner = FallRunner(env, rsl_rl_cfg(train_cfg), str(run_dir), args.device, args.task, to_dict(env_cfg),
                        evaluator)
    runner.add_git_repo_to_log(__file__)
    if resume_from is not None:
        print(f"resuming from {resume_from}")
        runner.load(str(resume_from))
    runner.learn(train_cfg.runner.max_iterations, init_at_random_ep_len=True)
    return run_dir
