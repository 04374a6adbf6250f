"""Run folders under logs/<experiment>/<date-time>_<run_name>/, the checkpoints in them, and the shipped policies.

Imports nothing heavy (no torch) so that the scripts can use it while parsing their flags.
"""

from __future__ import annotations

import argparse
import re
from datetime import datetime
from pathlib import Path

from legged_fall import ROOT_DIR

# resources/policies/<task>/model.pt: the checkpoint play.py and evaluate.py fall back to when a task has no run
SHIPPED_POLICIES_DIR = ROOT_DIR / "resources" / "policies"
SHIPPED_CHECKPOINT = "model.pt"
BEST = "best"  # --checkpoint best: the run's checkpoint that scored best in training


def _checkpoint_error(message: str) -> Exception:
    from rsl_rl_ext.checkpoint import CheckpointError

    return CheckpointError(message)


def new_run_dir(logs_root: Path, experiment: str, run_name: str) -> Path:
    """A fresh folder name; two runs started in the same second get a numbered suffix."""
    stamp = datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    base = logs_root / experiment / (f"{stamp}_{run_name}" if run_name else stamp)
    run, n = base, 1
    while run.exists():
        run, n = base.with_name(f"{base.name}-{n}"), n + 1
    return run


def list_runs(logs_root: Path, experiment: str) -> list[Path]:
    """The run folders of an experiment that hold a checkpoint, oldest first."""
    root = logs_root / experiment
    return sorted(p for p in root.glob("*") if p.is_dir() and list(p.glob("model_*.pt"))) if root.is_dir() else []


def find_run(logs_root: Path, experiment: str, load_run: str | int = -1) -> Path:
    """The named run of an experiment, or its latest for -1."""
    root = logs_root / experiment
    runs = list_runs(logs_root, experiment)
    if str(load_run) == "-1":
        if not runs:
            raise _checkpoint_error(f"no runs with checkpoints in {root}; train first (train.py --task=...) or pass "
                                    f"--experiment_name / --load_run")
        return runs[-1]
    run = Path(str(load_run))
    run = run if run.is_absolute() else root / run
    if not run.is_dir():
        names = ", ".join(p.name for p in runs[-5:]) or "none"
        raise _checkpoint_error(f"run {run} does not exist; runs of '{experiment}' with checkpoints: {names}")
    return run


def find_checkpoint(run_dir: Path, checkpoint: int | str = -1) -> Path:
    """model_<checkpoint>.pt of a run, its highest iteration for -1, or for "best" the best it scored in training."""
    if checkpoint == BEST:
        from rsl_rl_ext.runner import BEST_CHECKPOINT

        best = run_dir / BEST_CHECKPOINT
        if not best.is_file():
            raise _checkpoint_error(f"run {run_dir} has no {BEST_CHECKPOINT}: it is written by the in-training "
                                    f"evaluation (train.runner.eval_episodes > 0) at a save; pass an iteration")
        return best
    models = {int(m.group(1)): p for p in run_dir.glob("model_*.pt") if (m := re.fullmatch(r"model_(\d+)\.pt", p.name))}
    if not models:
        raise _checkpoint_error(f"run {run_dir} has no model_<iteration>.pt checkpoint")
    if checkpoint == -1:
        return models[max(models)]
    if checkpoint not in models:
        raise _checkpoint_error(f"run {run_dir} has no model_{checkpoint}.pt; it has iterations {sorted(models)}")
    return models[checkpoint]


def shipped_checkpoint(task: str) -> Path:
    """Where the shipped policy of a task lives (it may not exist)."""
    return SHIPPED_POLICIES_DIR / task / SHIPPED_CHECKPOINT


def checkpoint_arg(value: str) -> int | str | Path:
    """--checkpoint: a path to a .pt file (an existing file, or any value ending in .pt), "best", else an
    iteration."""
    path = Path(value).expanduser()
    if value.endswith(".pt") or path.is_file():
        return path
    if value == BEST:
        return BEST
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{value!r} is neither an iteration number, 'best', nor the path to a "
                                         f".pt checkpoint file") from None
