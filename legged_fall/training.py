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
)
from legged_fall.evaluation.controllers import PolicyController
from legged_fall.evaluation.run import evaluate_controller
from legged_fall.registry import make_cfgs, make_cfgs_as_trained, make_env
from legged_fall.stages import apply_stage, check_stages, segment_end, stage_after
from legged_fall.utils.in_flight import InFlightMismatch
from legged_fall.utils.runs import find_checkpoint, find_run, new_run_dir
from rsl_rl_ext.checkpoint import read_checkpoint
from rsl_rl_ext.runner import FallRunner


def resolve_cfgs(args: argparse.Namespace, checkpoint: dict | None = None) -> tuple[BaseConfig, BaseConfig]:
    """The task's configs, or those a checkpoint (read_checkpoint's dict) trained with and the stage that starts
    after it, then --override, then the common flags (flags win).

    A resume trains on with the checkpoint's configs, not today's defaults, so a default changed since (a new
    field, a new value) does not silently change the run; a field the checkpoint predates takes the value it was
    trained with (BEFORE_FIELD_EXISTED). --override changes either on purpose.
    """
    if checkpoint is None:
        env_cfg, train_cfg = make_cfgs(args.task, args.override)
    else:
        infos = checkpoint["infos"]
        env_cfg, train_cfg = make_cfgs_as_trained(args.task, infos["env_cfg"], infos["train_cfg"])
        if "seed" not in infos["train_cfg"] and args.seed is None:
            print(f"the checkpoint predates its saved seed: the resume draws with the task's seed {train_cfg.seed} "
                  "(--seed <the run's seed> to draw the run's falls at a stage or a fresh start)")
        stage = stage_after(train_cfg, checkpoint["iter"])
        if stage is not None:
            apply_stage(env_cfg, train_cfg, stage)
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
    # the seed rides along (rsl-rl-lib ignores it) so that a checkpoint holds it and a resume draws its run's falls
    return {**{k: v for k, v in runner.items() if k not in OWN_RUNNER_FIELDS}, **cfg}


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
    """Train the task through its stages; return the run folder (checkpoints, TensorBoard events, env.yaml and
    train.yaml, and env_after_<i>.yaml and train_after_<i>.yaml for a stage that starts after model_<i>.pt)."""
    logs_root = Path(args.logs_dir) if args.logs_dir else LOGS_DIR
    env_cfg, train_cfg = resolve_cfgs(args)
    experiment = train_cfg.runner.experiment_name
    resume_from, first, continue_episodes = None, 0, False
    if args.resume:  # find it before anything is built or written
        resume_from = (args.checkpoint if isinstance(args.checkpoint, Path)
                       else find_checkpoint(find_run(logs_root, experiment, args.load_run), args.checkpoint))
        checkpoint = read_checkpoint(resume_from, expected_task=args.task)
        env_cfg, train_cfg = resolve_cfgs(args, checkpoint)
        first = checkpoint["iter"] + 1
        # a stage that trains on from the checkpoint starts fresh falls in the uninterrupted run too
        continue_episodes = stage_after(train_cfg, checkpoint["iter"]) is None
    check_stages(env_cfg, train_cfg)
    run_dir = new_run_dir(logs_root, experiment, train_cfg.runner.run_name)
    end = first + train_cfg.runner.max_iterations
    config_suffix = ""
    while True:
        runner, continues = start_process(args.task, env_cfg, train_cfg, run_dir, args.device, resume_from,
                                          config_suffix, continue_episodes)
        stop = segment_end(train_cfg, first, end)
        runner.learn(stop - first, init_at_random_ep_len=not continues)
        if stop == end:
            return run_dir
        # the next stage trains on from the checkpoint just written, exactly as a resume with its fields would
        resume_from = run_dir / f"model_{stop - 1}.pt"
        apply_stage(env_cfg, train_cfg, stage_after(train_cfg, stop - 1))
        config_suffix, first, continue_episodes = f"_after_{stop - 1}", stop, False
        del runner  # its env's simulator before the next one's


def start_process(task: str, env_cfg: BaseConfig, train_cfg: BaseConfig, run_dir: Path, device: str,
                  resume_from: Path | None, config_suffix: str, continue_episodes: bool = False
                  ) -> tuple[FallRunner, bool]:
    """Seed, build the env and the runner and load resume_from, as a fresh train.py process would; a stage
    (config_suffix not "") goes on in its run's folder and writes its configs as env<suffix>.yaml and
    train<suffix>.yaml. With continue_episodes the env goes on with resume_from's episodes where they fit it;
    returns the runner and whether it does."""
    seed_everything(train_cfg.seed)
    env = make_env(task, env_cfg, device=device, seed=train_cfg.seed)
    run_dir.mkdir(parents=True, exist_ok=bool(config_suffix))  # after the env: a failed start leaves no folder
    save_yaml(env_cfg, str(run_dir / f"env{config_suffix}.yaml"))
    save_yaml(train_cfg, str(run_dir / f"train{config_suffix}.yaml"))
    episodes = train_cfg.runner.eval_episodes
    evaluator = make_evaluator(task, env_cfg, episodes, device) if episodes > 0 else None
    runner = FallRunner(env, rsl_rl_cfg(train_cfg), str(run_dir), device, task, to_dict(env_cfg), evaluator)
    runner.add_git_repo_to_log(__file__)
    continues = False
    if resume_from is not None:
        print(f"resuming from {resume_from}")
        infos = runner.load(str(resume_from))
        continues = continue_episodes and load_episodes(runner, infos)
    return runner, continues


def load_episodes(runner: FallRunner, infos: dict) -> bool:
    """Go on with a checkpoint's episodes in flight where they fit the runner's env; otherwise say why fresh falls
    start."""
    if "episodes_in_flight" not in infos:
        print("the checkpoint predates saved episodes: the resumed run starts fresh falls in every env")
        return False
    try:
        runner.env.load_in_flight_state(infos["episodes_in_flight"])
    except InFlightMismatch as err:
        print(f"the checkpoint's episodes do not fit this env ({err}): the resumed run starts fresh falls")
        return False
    runner.load_episode_log_state(infos["episode_log"])
    return True
