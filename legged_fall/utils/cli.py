"""Command-line flags shared by train.py, play.py and evaluate.py."""

from __future__ import annotations

import argparse
import os

from legged_fall.utils.runs import SHIPPED_CHECKPOINT, checkpoint_arg


def configure_threads(nthread: int | None = None) -> None:
    """Torch threads on every core, idle ones sleeping: spinning OpenMP threads take the cores from MuJoCo.

    Measured by benchmarks/train_throughput.py: see the README.
    """
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    import torch

    torch.set_num_threads(nthread or os.cpu_count() or 1)


def base_parser(description: str) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--task", default="alma_recover", help="registered task name")
    parser.add_argument("--num_envs", type=int, default=None, help="number of parallel environments")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--device", default="cpu", help="torch device: cpu or cuda[:i]")
    parser.add_argument("--experiment_name", default=None)
    parser.add_argument("--load_run", default="-1", help="run folder name under logs/<experiment>, -1: latest")
    parser.add_argument("--checkpoint", type=checkpoint_arg, default=-1,
                        help="the path to a checkpoint file (.pt), used as it is; or the iteration of --load_run's "
                             "model_<iteration>.pt, -1: latest; or best: its model_best.pt, the best in-training "
                             "evaluation. play and evaluate: with neither flag and no run of the task, the shipped "
                             f"policy resources/policies/<task>/{SHIPPED_CHECKPOINT}")
    parser.add_argument("--logs_dir", default=None, help="root of the run folders (default: <repo>/logs)")
    parser.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                        help="set any config field, e.g. env.rewards.scales.base_height=300 (repeatable)")
    return parser
