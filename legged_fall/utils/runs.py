"""Run folders under logs/<experiment>/<date-time>_<run_name>/ and the checkpoints in them."""

from __future__ import annotations

import re
from datetime import datetime
from pathlib import Path

from rsl_rl_ext.checkpoint import CheckpointError


def new_run_dir(logs_root: Path, experiment: str, run_name: str) -> Path:
    """A fresh folder name; two runs started in the same second get a numbered suffix."""
    stamp = datetime.now().strftime("%Y-%m-%d_%H-%M-%S")
    base = logs_root / experiment / (f"{stamp}_{run_name}" if run_name else stamp)
    run, n = base, 1
    while run.exists():
        run, n = base.with_name(f"{base.name}-{n}"), n + 1
    return run


def find_run(logs_root: Path, experiment: str, load_run: str | int = -1) -> Path:
    """The named run of an experiment, or its latest for -1."""
    root = logs_root / experiment
    runs = sorted(p for p in root.glob("*") if p.is_dir() and list(p.glob("model_*.pt"))) if root.is_dir() else []
    if str(load_run) == "-1":
        if not runs:
            raise CheckpointError(f"no runs with checkpoints in {root}; train first (train.py --task=...) or pass "
                                  f"--experiment_name / --load_run")
        return runs[-1]
    run = Path(str(load_run))
    run = run if run.is_absolute() else root / run
    if not run.is_dir():
        names = ", ".join(p.name for p in runs[-5:]) or "none"
        raise CheckpointError(f"run {run} does not exist; runs of '{experiment}' with checkpoints: {names}")
    return run


def find_checkpoint(run_dir: Path, checkpoint: int = -1) -> Path:
    """model_<checkpoint>.pt of a run, or its highest iteration for -1."""
    models = {int(m.group(1)): p for p in run_dir.glob("model_*.pt") if (m := re.fullmatch(r"model_(\d+)\.pt", p.name))}
    if not models:
        raise CheckpointError(f"run {run_dir} has no model_<iteration>.pt checkpoint")
    if checkpoint == -1:
        return models[max(models)]
    if checkpoint not in models:
        raise CheckpointError(f"run {run_dir} has no model_{checkpoint}.pt; it has iterations {sorted(models)}")
    return models[checkpoint]
