"""The actuator network: its input layout, architecture with baked-in scaling, and its TorchScript file."""

from __future__ import annotations

import json
from pathlib import Path

import torch
from torch import nn

# Ages of the (position error, velocity) samples the network sees: now, 0.01 s and 0.02 s ago.
HISTORY_S = (0.0, 0.01, 0.02)
NUM_INPUTS = 2 * len(HISTORY_S)
# The network's torque is the mean over the physics step that follows its input (the env's 200 Hz step):
# MuJoCo holds it over that step, and a torque sampled at the step's start lags the drive by half a step,
# enough to make a free shank ring.
TORQUE_HOLD_S = 0.005
HIDDEN_SIZES = (32, 32, 32)
TRAIN_COMMAND = "python -m legged_fall.scripts.train_actuator_net --data <drive log .npz> --out <dir>"
_META_FILE = "actuator_net.json"


def stack_inputs(errors: torch.Tensor, velocities: torch.Tensor) -> torch.Tensor:
    """(..., 6) network input from (..., 3) position errors and velocities ordered as HISTORY_S."""
    return torch.cat([errors, velocities], dim=-1)


class ScaledMLP(nn.Module):
    """MLP (6 -> 3 x 32 softsign -> 1) that standardises its input and rescales its torque output itself."""

    def __init__(self, input_mean: torch.Tensor, input_std: torch.Tensor, output_scale: float) -> None:
        super().__init__()
        widths = (NUM_INPUTS, *HIDDEN_SIZES)
        self.hidden = nn.ModuleList([nn.Linear(a, b) for a, b in zip(widths[:-1], widths[1:])])
        self.out = nn.Linear(widths[-1], 1)
        self.register_buffer("input_mean", input_mean.float().reshape(NUM_INPUTS))
        self.register_buffer("input_std", input_std.float().reshape(NUM_INPUTS))
        self.register_buffer("output_scale", torch.tensor(float(output_scale)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(M,) torque in Nm for (M, 6) inputs in physical units (rad, rad/s)."""
        x = (x - self.input_mean) / self.input_std
        for layer in self.hidden:
            x = layer(x)
            # softsign; in place when no gradient is needed, which makes the env's call ~20 % cheaper
            x = x / (x.abs() + 1.0) if torch.is_grad_enabled() else x.div_(x.abs().add_(1.0))
        return self.out(x).squeeze(-1) * self.output_scale


def save_network(model: ScaledMLP, path: Path, provenance: dict) -> None:
    """Write the network as TorchScript, with its input layout and provenance in an embedded JSON file."""
    meta = {"history_s": list(HISTORY_S), "torque_hold_s": TORQUE_HOLD_S,
            "inputs": "pos_error x3, velocity x3 (newest first)", **provenance}
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.jit.script(model).save(str(path), _extra_files={_META_FILE: json.dumps(meta)})


def load_network(path: Path, device: torch.device | str = "cpu", dt: float | None = None) -> torch.jit.ScriptModule:
    """The TorchScript actuator network at path; clear errors for a missing, broken or mismatched file.

    With dt, the physics step it will run at must be the step its torque was averaged over in training.
    """
    if not path.is_file():
        raise FileNotFoundError(f"actuator network file {path} not found; train one with `{TRAIN_COMMAND}` "
                                f"(or point network_path at resources/actuator_nets/anydrive_sea_net.pt)")
    extra = {_META_FILE: ""}
    try:
        net = torch.jit.load(str(path), map_location=device, _extra_files=extra)
    except (RuntimeError, ValueError) as err:
        raise RuntimeError(f"actuator network file {path} is not a loadable TorchScript module ({err}); "
                           f"re-create it with `{TRAIN_COMMAND}`") from err
    meta = json.loads(extra[_META_FILE] or "{}")
    history = meta.get("history_s")
    if history is not None and tuple(history) != HISTORY_S:
        raise ValueError(f"actuator network {path} was trained with history {history} s, this code feeds "
                         f"{list(HISTORY_S)} s; retrain it with `{TRAIN_COMMAND}`")
    hold = meta.get("torque_hold_s")
    if dt is not None and hold is not None and abs(hold - dt) > 1e-9:
        raise ValueError(f"actuator network {path} gives the mean torque over {hold} s steps but the physics "
                         f"steps at {dt} s; use sim.dt={hold} or retrain it for this step with `{TRAIN_COMMAND}`")
    return net.eval()

