"""Turn a checkpoint's actor with a state-independent action std into one with a state-dependent (log) std head.

The mean head keeps its weights; the std head starts at zero weights and the bias log(init_std), so the converted
actor gives the same mean actions and a std of init_std everywhere. The Adam moments follow the parameters (the
std parameter's are dropped, the last layer's are padded with zeros) so that train.py --resume continues the run.

    python convert_to_state_std.py SRC.pt DST.pt 0.68
"""

import math
import sys

import torch


def main(src: str, dst: str, init_std: float) -> None:
    ckpt = torch.load(src, weights_only=False, map_location="cpu")
    actor = ckpt["actor_state_dict"]
    last = max(int(k.split(".")[1]) for k in actor if k.startswith("mlp."))
    weight, bias = actor[f"mlp.{last}.weight"], actor[f"mlp.{last}.bias"]
    actor[f"mlp.{last}.weight"] = torch.cat([weight, torch.zeros_like(weight)])
    actor[f"mlp.{last}.bias"] = torch.cat([bias, torch.full_like(bias, math.log(init_std))])
    del actor["distribution.std_param"]
    optim = ckpt["optimizer_state_dict"]
    actor_ids = optim["param_groups"][0]["params"]  # [std_param, mlp weights and biases...]
    state = {i - 1: s for i, s in optim["state"].items() if i != actor_ids[0]}
    for i in (len(actor_ids) - 3, len(actor_ids) - 2):  # the last layer's weight and bias, after the shift
        for key in ("exp_avg", "exp_avg_sq"):
            state[i][key] = torch.cat([state[i][key], torch.zeros_like(state[i][key])])
    optim["state"] = state
    optim["param_groups"][0]["params"] = actor_ids[:-1]
    optim["param_groups"][1]["params"] = [i - 1 for i in optim["param_groups"][1]["params"]]
    ckpt["infos"]["train_cfg"]["actor"]["distribution_cfg"] = {
        "class_name": "HeteroscedasticGaussianDistribution", "init_std": init_std, "std_type": "log"}
    torch.save(ckpt, dst)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
