"""Average the networks of several checkpoints of one lineage into one checkpoint that evaluate.py and play.py read.

A probe of weight averaging (a soup of late checkpoints) against the checkpoint-to-checkpoint swing of success:

    python -m benchmarks.checkpoint_average --out /tmp/avg.pt <model_a.pt> <model_b.pt> ...
    python legged_fall/scripts/evaluate.py --task=alma_recover --checkpoint /tmp/avg.pt --controllers policy

The actor's and critic's float tensors (weights, action std, observation normalisers) are averaged elementwise; the
normaliser's std is recomputed from the averaged variance; everything else (configs, iteration, optimiser, curricula)
is the last checkpoint's.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

import torch

from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint

NETWORKS = ("actor_state_dict", "critic_state_dict")


def average_checkpoints(paths: list[Path]) -> dict:
    """The last checkpoint of paths with its networks replaced by the elementwise mean over all of them."""
    if len(paths) < 2:
        raise CheckpointError(f"average needs two checkpoints or more, got {len(paths)}")
    checkpoints = [read_checkpoint(p) for p in paths]
    averaged = checkpoints[-1]
    tasks = {c["infos"]["task"] for c in checkpoints}
    if len(tasks) > 1:
        raise CheckpointError(f"the checkpoints belong to different tasks {sorted(tasks)}: average one lineage's")
    for network in NETWORKS:
        state = {}
        for name, tensor in averaged[network].items():
            shapes = {tuple(c[network][name].shape) for c in checkpoints}
            if len(shapes) > 1:
                raise CheckpointError(f"{network}.{name} has shapes {sorted(shapes)} across the checkpoints: "
                                      f"average checkpoints of one network architecture")
            state[name] = (torch.stack([c[network][name] for c in checkpoints]).mean(0)
                           if tensor.is_floating_point() else tensor)
        if "obs_normalizer._var" in state:
            state["obs_normalizer._std"] = state["obs_normalizer._var"].sqrt()
        averaged[network] = state
    return averaged


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoints", nargs="+", type=Path, help="model_<i>.pt files of one lineage")
    parser.add_argument("--out", type=Path, required=True, help="the averaged checkpoint's path")
    args = parser.parse_args()
    try:
        averaged = average_checkpoints(args.checkpoints)
    except CheckpointError as err:
        raise SystemExit(f"error: {err}") from None
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_name(args.out.name + ".tmp")
    torch.save(averaged, tmp)
    os.replace(tmp, args.out)  # never leave a half-written checkpoint behind
    print(f"{args.out}: the mean of {len(args.checkpoints)} checkpoints, configs of iteration {averaged['iter']}")


if __name__ == "__main__":
    main()
