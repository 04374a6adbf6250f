"""Train the leg actuator network on a 400 Hz drive log and compare it with ideal PD models.

    python -m legged_fall.scripts.train_actuator_net --data /tmp/drive_log.npz --out DIR [--epochs N] [--seed S]

Holds out whole 2 s segments of single joints for validation, prints train/validation RMS torque error
next to the ideal PD (Kp 80, Kd 2, and least-squares Kp/Kd), and writes DIR/anydrive_sea_net.pt
(TorchScript, input scaling inside) and DIR/anydrive_sea_net.png (predicted vs measured on held-out data).
The loss also pays for closed-loop instability on light links (legged_fall/actuator_training/drive_stability.py);
the worst closed-loop spectral radius over those links is printed at the end (below 1 is stable).
To ship a network, --out resources/actuator_nets.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib
import torch

from legged_fall.actuator_training.drive_fit import fit_pd, ideal_pd_torque, predict, rms, segment_split, train_network
from legged_fall.actuator_training.drive_log import history_lags, load_drive_log, training_pairs
from legged_fall.actuator_training.drive_stability import StabilityPenalty, spectral_radius
from legged_fall.actuators.net_model import HISTORY_S, TORQUE_HOLD_S, save_network
from resources.robots import alma

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

NETWORK_NAME = "anydrive_sea_net"
SEGMENT_S = 2.0
VAL_FRACTION = 0.2
PLOT_S = 1.0


def plot_validation(path: Path, time_s: torch.Tensor, measured: torch.Tensor, net: torch.Tensor,
                    pd: torch.Tensor, scatter: tuple[torch.Tensor, torch.Tensor]) -> None:
    """PNG: a held-out stretch over time, and predicted vs measured over all held-out samples."""
    fig, (ax_t, ax_s) = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [2, 1]})
    ax_t.plot(time_s, measured, "k", lw=1.5, label="measured (SEA sim + noise)")
    ax_t.plot(time_s, net, "C0", lw=1, label="actuator network")
    ax_t.plot(time_s, pd, "C3", lw=1, ls="--", label="ideal PD 80/2")
    ax_t.set(xlabel="time in held-out segment (s)", ylabel="joint torque (Nm)")
    ax_t.legend(loc="best", fontsize=8)
    measured_all, predicted_all = scatter
    ax_s.plot(measured_all, predicted_all, ",", alpha=0.3)
    lim = float(measured_all.abs().max())
    ax_s.plot([-lim, lim], [-lim, lim], "k", lw=0.5)
    ax_s.set(xlabel="measured torque (Nm)", ylabel="network torque (Nm)", title="all held-out samples")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--data", type=Path, required=True, help="drive log .npz (actuator_training/drive_log.py)")
    parser.add_argument("--out", type=Path, required=True, help="output folder (resources/actuator_nets ships it)")
    parser.add_argument("--epochs", type=int, default=20)
    parser.add_argument("--no-stability", action="store_true", help="train on the torque error alone")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    torch.set_num_threads(2)
    start = time.perf_counter()

    log = load_drive_log(args.data)
    x, y = training_pairs(log)
    first = history_lags(log.sample_rate)[-1]
    train, val = segment_split(len(x), log.num_joints, first, round(SEGMENT_S * log.sample_rate), VAL_FRACTION,
                               args.seed)
    print(f"{args.data}: {log.num_joints} joints x {log.num_samples} samples; "
          f"{int(train.sum()):,} training / {int(val.sum()):,} validation pairs")

    def report(epoch: int, train_rms: float, val_rms: float) -> None:
        print(f"epoch {epoch + 1:3d}  train rms {train_rms:.3f} Nm  val rms {val_rms:.3f} Nm")

    stability = None if args.no_stability else StabilityPenalty()
    model, _ = train_network(x[train], y[train], x[val], y[val], args.epochs, args.seed, stability=stability,
                             report=report)
    inertias = StabilityPenalty().inertias()
    radius = spectral_radius(model, torch.zeros(1, x.shape[-1]), inertias,
                             tuple(round(a / TORQUE_HOLD_S) for a in HISTORY_S), TORQUE_HOLD_S)[0]
    print("closed-loop spectral radius at rest, per link inertia: "
          + ", ".join(f"{float(i):.3f} kg m^2: {float(r):.3f}" for i, r in zip(inertias, radius)))

    kp, kd = alma.LEG_PD_GAINS
    kp_fit, kd_fit = fit_pd(x[train], y[train])
    errors = {
        "network": (rms(predict(model, x[train]), y[train]), rms(predict(model, x[val]), y[val])),
        f"ideal PD Kp {kp:g} Kd {kd:g}": (rms(ideal_pd_torque(x[train], kp, kd), y[train]),
                                          rms(ideal_pd_torque(x[val], kp, kd), y[val])),
        f"ideal PD fitted Kp {kp_fit:.1f} Kd {kd_fit:.2f}": (rms(ideal_pd_torque(x[train], kp_fit, kd_fit), y[train]),
                                                             rms(ideal_pd_torque(x[val], kp_fit, kd_fit), y[val])),
    }
    print(f"{'model':<34} {'train rms (Nm)':>15} {'val rms (Nm)':>13}")
    for name, (train_rms, val_rms) in errors.items():
        print(f"{name:<34} {train_rms:>15.3f} {val_rms:>13.3f}")

    net_path = args.out / f"{NETWORK_NAME}.pt"
    save_network(model, net_path, {
        "data": str(args.data), "samples": log.num_joints * log.num_samples, "epochs": args.epochs,
        "seed": args.seed, "stability_penalty": stability is not None, "val_rms_nm": errors["network"][1],
        "pd_80_2_val_rms_nm": errors[f"ideal PD Kp {kp:g} Kd {kd:g}"][1], "pd_fit_gains": [kp_fit, kd_fit],
    })
    # the plotted stretch: the start of the first held-out segment
    joint = int(val.any(0).nonzero()[0])
    rows = val[:, joint].nonzero().squeeze(1)[: round(PLOT_S * log.sample_rate)]
    plot_validation(args.out / f"{NETWORK_NAME}.png", (rows - rows[0]).float() / log.sample_rate,
                    y[rows, joint], predict(model, x[rows, joint]), ideal_pd_torque(x[rows, joint], kp, kd),
                    (y[val], predict(model, x[val])))
    print(f"wrote {net_path} and {net_path.with_suffix('.png')} ({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
