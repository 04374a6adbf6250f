"""What evaluate.py does: build the controllers, run them on the same falls, write the results folder."""

from __future__ import annotations

import argparse
import copy
import shlex
import sys
import time
from datetime import datetime
from pathlib import Path

from tqdm import tqdm

import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall import LOGS_DIR
from legged_fall.configs.base_config import apply_overrides, to_dict
from legged_fall.evaluation.controllers import (
    Controller,
    DampController,
    FreezeController,
    PolicyController,
    ZeroActionController,
)
from legged_fall.evaluation.metrics import summarize
from legged_fall.evaluation.plots import plot_all
from legged_fall.evaluation.report import write_report
from legged_fall.evaluation.run import evaluate_controller
from legged_fall.playback import CheckpointChoice, env_cfg_from_checkpoint, policy_from_checkpoint, resolve_checkpoint
from legged_fall.registry import get_task, make_env
from rsl_rl_ext.checkpoint import read_checkpoint

CONTROLLERS = ("policy", "freeze", "damp", "zero_action")


def evaluate(args: argparse.Namespace) -> Path:
    names = [c.strip() for c in args.controllers.split(",") if c.strip()]
    unknown = [c for c in names if c not in CONTROLLERS]
    if unknown or not names:
        raise ValueError(f"unknown controller(s) {unknown}; choose from {', '.join(CONTROLLERS)}")
    choice = data = None
    if "policy" in names:
        choice = resolve_checkpoint(args.task, args.load_run, args.checkpoint, args.experiment_name, args.logs_dir)
        data = read_checkpoint(choice.path, args.task)  # the only read of the checkpoint
        env_cfg = env_cfg_from_checkpoint(args.task, data["infos"], args.override)
    else:
        env_cfg = get_task(args.task).env_cfg_class().paper_task()
        apply_overrides({"env": env_cfg}, args.override)
    # the one resolved config every controller's env is built from: the same falls, horizon and models
    env_cfg.env.num_envs = min(args.num_envs, args.episodes)
    env_cfg.observations.noise.enabled = False
    ckpt = choice.path if choice else None
    out = Path(args.out) if args.out else _default_out(args, choice)

    def build(name: str) -> tuple[object, Controller]:
        cfg = copy.deepcopy(env_cfg)
        if name == "policy":
            loaded = policy_from_checkpoint(args.task, data, cfg, ckpt, device=args.device)
            return loaded.env, PolicyController(loaded.policy)
        return build_baseline(args.task, name, cfg, args.device)

    results, summaries = {}, {}
    start = time.perf_counter()
    policy_dt = env_cfg.sim.dt * env_cfg.sim.decimation
    steps_per_controller = args.episodes * int(round(env_cfg.env.episode_length_s / policy_dt))
    with tqdm(total=steps_per_controller * len(names), unit="env-step", unit_scale=True, desc="evaluate") as bar:
        for name in names:
            env, controller = build(name)
            bar.set_postfix_str(name)
            results[name] = evaluate_controller(env, controller, args.episodes, args.seed, bar)
            summaries[name] = summarize(results[name], env.robot.columns("legs"), env.dt,
                                        env.cfg.success.min_base_height)
            dt, joint_names = env.dt, env.robot.joint_names
    elapsed = time.perf_counter() - start
    out.mkdir(parents=True, exist_ok=True)
    for name, batch in results.items():
        batch.save(out / f"episodes_{name}.npz")
    meta = {"task": args.task, "episodes": args.episodes, "seed": args.seed, "checkpoint": str(ckpt) if ckpt else None,
            "shipped_policy": bool(choice and choice.shipped),
            "seconds": round(elapsed, 1), "command": "evaluate.py " + " ".join(shlex.quote(a) for a in sys.argv[1:]),
            "env_cfg": to_dict(env_cfg)}
    json_path, md_path = write_report(summaries, meta, out)
    plot_all(results, dt, out / "plots", joint_names)
    print(md_path.read_text())
    print(f"{args.episodes} episodes x {len(names)} controllers in {elapsed:.0f} s; results in {out}")
    return out


def build_baseline(task: str, name: str, env_cfg, device: str = "cpu") -> tuple[object, Controller]:
    """The env and controller of a baseline ("freeze", "damp", "zero_action") on env_cfg, which it edits: freeze
    and damp run the leg drives on the baselines' actuator model."""
    b = env_cfg.baselines
    if name in ("freeze", "damp"):
        env_cfg.actuators.legs.model = b.leg_actuator_model
    env = make_env(task, env_cfg, device=device)
    if name == "freeze":
        return env, FreezeController(b.freeze.leg_kp, b.freeze.leg_kd, b.freeze.arm_kp, b.freeze.arm_kd)
    if name == "damp":
        return env, DampController(b.damp.leg_kd, b.damp.arm_kd)
    return env, ZeroActionController()


def _default_out(args: argparse.Namespace, choice: CheckpointChoice | None) -> Path:
    stamp = datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    if choice is not None:
        return choice.out_dir / "evaluation" / f"{stamp}_{choice.path.stem}"
    root = Path(args.logs_dir) if args.logs_dir else LOGS_DIR
    return root / "evaluation" / f"{stamp}_{args.task}"
