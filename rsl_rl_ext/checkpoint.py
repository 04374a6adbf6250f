"""Checkpoints that carry their task and configs, so that play and evaluation rebuild the exact task."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import torch


class CheckpointError(RuntimeError):
    """A checkpoint is missing, unreadable or from another task."""


def read_checkpoint(path: str | Path, expected_task: str | None = None, map_location: str = "cpu") -> dict:
    """Load a checkpoint; check it is a legged_fall checkpoint of expected_task (when given)."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist; train first or pass --load_run/--checkpoint")
    try:
        data = torch.load(path, map_location=map_location, weights_only=False)
    except Exception as err:
        raise CheckpointError(f"checkpoint {path} could not be read ({type(err).__name__}: {err}); the file is "
                              f"corrupt or not a torch checkpoint: pick another with --checkpoint") from err
    infos = data.get("infos") if isinstance(data, dict) else None
    if not isinstance(infos, dict) or "task" not in infos:
        raise CheckpointError(f"checkpoint {path} has no legged_fall task information; it was not written by "
                              f"legged_fall's train.py")
    if expected_task is not None and infos["task"] != expected_task:
        raise CheckpointError(f"checkpoint {path} was trained on task '{infos['task']}', not '{expected_task}': "
                              f"run with --task={infos['task']} or load a run of '{expected_task}'")
    return data


def parameter_names(state_keys: Iterable[str]) -> list[str]:
    """A model's parameter names in the order its optimiser numbers them (its state dict's, without the buffers)."""
    return [k for k in state_keys if not k.startswith("obs_normalizer.")]


def linear_layers(state_dict: dict) -> list[str]:
    """The prefixes of an MLPModel's Linear layers, input first ('mlp.0', 'mlp.2', ...)."""
    return sorted({k.rsplit(".", 1)[0] for k in state_dict if k.startswith("mlp.")}, key=lambda k: int(k[4:]))


def write_checkpoint(data: dict, out: Path) -> None:
    """Save a checkpoint to a new file, whole or not at all; refuse to overwrite one."""
    if out.exists():
        raise SystemExit(f"{out} exists; name another file or remove it")
    tmp = out.with_suffix(".partial")
    torch.save(data, tmp)
    tmp.rename(out)
