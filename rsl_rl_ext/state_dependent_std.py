"""Turn a checkpoint's state-independent action std into a state-dependent one, so a trained run can go on with it.

rsl-rl-lib's GaussianDistribution holds one std per action for every state; its HeteroscedasticGaussianDistribution
lets the actor's last layer output a (log) std beside each mean. The converted actor gives the same means and, at
first, the same std in every state (the std head's weights zero, its biases the log of the old, capped std), and the
Adam moments carry over: the mean rows keep theirs, the std rows start from the old std parameter's second moment.

    python -m rsl_rl_ext.state_dependent_std <model_<it>.pt> <out.pt>
"""

from __future__ import annotations

import argparse
import copy
import math
from pathlib import Path

import torch

from rsl_rl_ext.checkpoint import CheckpointError, linear_layers, parameter_names, read_checkpoint, write_checkpoint

HETEROSCEDASTIC = "HeteroscedasticGaussianDistribution"


def to_state_dependent_std(checkpoint: dict) -> dict:
    """A copy of a checkpoint whose actor outputs a log std per state, equal at first to the checkpoint's std."""
    out = copy.deepcopy(checkpoint)
    train_cfg = out["infos"]["train_cfg"]
    dist_cfg = train_cfg["actor"]["distribution_cfg"]
    if dist_cfg["class_name"] != "GaussianDistribution" or dist_cfg.get("std_type", "scalar") != "scalar":
        raise CheckpointError(f"the actor's distribution is {dist_cfg}; only a GaussianDistribution with "
                              f"std_type 'scalar' converts")
    actor = out["actor_state_dict"]
    std = actor.pop("distribution.std_param")
    cap = train_cfg["algorithm"].get("action_std_cap")
    std_max = float(cap["max"]) if cap is not None and out["iter"] >= cap["from_iteration"] else math.inf
    log_std = std.clamp(1e-6, std_max).log()
    layer = linear_layers(actor)[-1]
    weight, bias = actor[f"{layer}.weight"], actor[f"{layer}.bias"]
    actor[f"{layer}.weight"] = torch.cat([weight, torch.zeros_like(weight)])
    actor[f"{layer}.bias"] = torch.cat([bias, log_std])
    dist_cfg.update(class_name=HETEROSCEDASTIC, std_type="log", init_std=float(std.mean()))
    _convert_adam_state(out["optimizer_state_dict"], list(checkpoint["actor_state_dict"]), layer)
    return out


def _convert_adam_state(optimizer_state: dict, actor_keys: list[str], layer: str) -> None:
    """Drop the std parameter's Adam state and widen the last layer's, in the optimiser's parameter numbering."""
    index = {name: i for i, name in enumerate(parameter_names(actor_keys))}
    state = optimizer_state["state"]
    std_state = state.pop(index["distribution.std_param"], None)
    for name in (f"{layer}.weight", f"{layer}.bias"):
        moments = state.get(index[name])
        if moments is None:
            continue
        second = torch.zeros_like(moments["exp_avg_sq"])
        if std_state is not None:
            second = std_state["exp_avg_sq"].view(-1, *[1] * (second.dim() - 1)).expand_as(second).clone()
        moments["exp_avg"] = torch.cat([moments["exp_avg"], torch.zeros_like(moments["exp_avg"])])
        moments["exp_avg_sq"] = torch.cat([moments["exp_avg_sq"], second])
    # renumber: the parameters after the std parameter move down by one
    removed = index["distribution.std_param"]
    optimizer_state["state"] = {(i - 1 if i > removed else i): s for i, s in state.items()}
    for group in optimizer_state["param_groups"]:
        group["params"] = [i - 1 if i > removed else i for i in group["params"] if i != removed]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkpoint", type=Path)
    parser.add_argument("out", type=Path)
    args = parser.parse_args()
    write_checkpoint(to_state_dependent_std(read_checkpoint(args.checkpoint)), args.out)
    print(f"wrote {args.out}: the actor's std now depends on the state ({HETEROSCEDASTIC}, log std)")


if __name__ == "__main__":
    main()
