"""Widen a checkpoint's actor and critic MLPs without changing what they compute, so a trained run goes on larger.

Every run of alma_recover so far trained [256, 128, 64]; a larger network from iteration 0 costs the 2500 iterations
before the robot first stands. The widened network keeps every old weight; a new unit reads all units of the layer
below (torch's default Linear init) and is read by none above (weights zero), so the actions and values are
the old ones exactly until PPO's first step, whose gradient reaches the new units' outgoing weights first. The Adam
moments carry over: the old entries keep theirs, the new ones start with no momentum and the mean second moment of
their tensor's old entries (a zero second moment would make their first steps several times the rate).

    python -m rsl_rl_ext.widen <model_<it>.pt> <out.pt> --actor_hidden_dims 512 256 128 --critic_hidden_dims 512 256 128
"""

from __future__ import annotations

import argparse
import copy
import math
from pathlib import Path

import torch

from rsl_rl_ext.checkpoint import CheckpointError, linear_layers, parameter_names, read_checkpoint, write_checkpoint


def widen_mlp(state: dict, hidden_dims: list[int], generator: torch.Generator) -> None:
    """Widen an MLPModel's state dict in place to hidden_dims."""
    layers = linear_layers(state)
    old_dims = [int(state[f"{layer}.weight"].shape[0]) for layer in layers[:-1]]
    if len(hidden_dims) != len(old_dims) or any(new < old for new, old in zip(hidden_dims, old_dims)):
        raise CheckpointError(f"hidden_dims {hidden_dims} cannot hold the trained {old_dims}: give as many layers, "
                              f"each at least as wide")
    for i, layer in enumerate(layers):
        weight, bias = state[f"{layer}.weight"], state[f"{layer}.bias"]
        rows = hidden_dims[i] if i < len(hidden_dims) else weight.shape[0]
        cols = hidden_dims[i - 1] if i > 0 else weight.shape[1]
        bound = 1.0 / math.sqrt(cols)
        new_weight = (torch.rand(rows, cols, generator=generator) * 2 - 1) * bound
        new_bias = (torch.rand(rows, generator=generator) * 2 - 1) * bound
        new_weight[: weight.shape[0]] = 0.0  # the old units (and the outputs) read none of the new ones below
        new_weight[: weight.shape[0], : weight.shape[1]] = weight
        new_bias[: bias.shape[0]] = bias
        state[f"{layer}.weight"], state[f"{layer}.bias"] = new_weight.to(weight), new_bias.to(bias)


def _embed(old: torch.Tensor, shape: torch.Size, fill: float) -> torch.Tensor:
    """A tensor of shape with old in its leading corner and fill elsewhere."""
    out = torch.full(shape, fill, dtype=old.dtype, device=old.device)
    out[tuple(slice(0, n) for n in old.shape)] = old
    return out


def widen(checkpoint: dict, actor_hidden_dims: list[int], critic_hidden_dims: list[int], seed: int = 0) -> dict:
    """A copy of a checkpoint whose actor and critic have the given hidden sizes and compute what they computed."""
    out = copy.deepcopy(checkpoint)
    generator = torch.Generator().manual_seed(seed)
    state = out["optimizer_state_dict"]["state"]
    first_index = 0
    for model, dims in (("actor", actor_hidden_dims), ("critic", critic_hidden_dims)):
        weights = out[f"{model}_state_dict"]
        widen_mlp(weights, list(dims), generator)
        names = parameter_names(weights)
        for index, name in enumerate(names, start=first_index):
            moments = state.get(index)
            if moments is not None and moments["exp_avg"].shape != weights[name].shape:
                moments["exp_avg"] = _embed(moments["exp_avg"], weights[name].shape, 0.0)
                moments["exp_avg_sq"] = _embed(moments["exp_avg_sq"], weights[name].shape,
                                               float(moments["exp_avg_sq"].mean()))
        first_index += len(names)
        out["infos"]["train_cfg"][model]["hidden_dims"] = list(dims)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--actor_hidden_dims", type=int, nargs="+", required=True)
    parser.add_argument("--critic_hidden_dims", type=int, nargs="+", required=True)
    parser.add_argument("--seed", type=int, default=0, help="seed of the new units' initial weights")
    args = parser.parse_args()
    widened = widen(read_checkpoint(args.checkpoint), args.actor_hidden_dims, args.critic_hidden_dims, args.seed)
    write_checkpoint(widened, args.out)
    print(f"wrote {args.out}: actor {args.actor_hidden_dims}, critic {args.critic_hidden_dims}")


if __name__ == "__main__":
    main()
