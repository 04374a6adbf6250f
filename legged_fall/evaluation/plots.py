"""PNG plots in the manner of the paper's figures, one line or panel per controller."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from legged_fall.evaluation.metrics import IMPULSE_FLOOR, EpisodeBatch  # noqa: E402
from resources.robots import alma  # noqa: E402


def plot_all(results: dict[str, EpisodeBatch], dt: float, out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []

    fig, ax = plt.subplots(figsize=(6, 4))
    hits = {k: b.base_impulse[b.base_impulse >= IMPULSE_FLOOR] for k, b in results.items()}
    top = max((h.max() for h in hits.values() if h.size), default=1.0)
    bins = np.linspace(IMPULSE_FLOOR, top, 40)
    for name, h in hits.items():
        ax.hist(h, bins=bins, histtype="step", linewidth=1.5, label=f"{name} ({h.size} steps)")
    ax.set(xlabel="base contact impulse per step (N s)", ylabel="steps", yscale="log",
           title=f"Base contact impulse (steps >= {IMPULSE_FLOOR} N s)")
    ax.legend()
    paths.append(_save(fig, out / "base_impulse_hist.png"))

    fig, ax = plt.subplots(figsize=(6, 4))
    for name, b in results.items():
        t = np.arange(b.base_acc.shape[1]) * dt
        (line,) = ax.plot(t, b.base_acc.mean(axis=0), label=f"{name} mean")
        ax.plot(t, np.percentile(b.base_acc, 95, axis=0), linestyle="--", color=line.get_color(), label=f"{name} p95")
    ax.set(xlabel="time (s)", ylabel="base acceleration (m/s$^2$)", title="Base acceleration during the episode")
    ax.legend(fontsize=7)
    paths.append(_save(fig, out / "base_acc.png"))

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for name, b in results.items():
        axes[0].hist(b.joint_force.max(axis=1), bins=40, histtype="step", linewidth=1.5, label=name)
        axes[1].hist(np.percentile(b.joint_force, 95, axis=1), bins=40, histtype="step", linewidth=1.5, label=name)
    axes[0].set(xlabel="peak joint internal force per episode (N)", ylabel="episodes")
    axes[1].set(xlabel="95th percentile of joint internal force per episode (N)", ylabel="episodes")
    axes[0].legend()
    paths.append(_save(fig, out / "joint_force.png"))

    fig, axes = plt.subplots(1, len(results), figsize=(4 * len(results), 3.5), squeeze=False)
    for ax, (name, b) in zip(axes[0], results.items()):
        steps = b.base_height.shape[1]
        t = np.tile(np.arange(steps) * dt, b.base_height.shape[0])
        ax.hist2d(t, b.base_height.ravel(), bins=[min(steps, 120), 60], range=[[0, steps * dt], [0, 0.8]],
                  cmap="magma", norm=matplotlib.colors.LogNorm())
        ax.set(title=name, xlabel="time (s)", ylabel="base height (m)")
    paths.append(_save(fig, out / "recovery_profile.png"))

    fig, ax = plt.subplots(figsize=(12, 4))
    width = 0.8 / len(results)
    x = np.arange(alma.NUM_JOINTS)
    for i, (name, b) in enumerate(results.items()):
        ax.bar(x + i * width, b.mean_abs_torque.mean(axis=0), width, label=name)
    ax.set_xticks(x + 0.4 - width / 2, alma.JOINT_NAMES, rotation=60, fontsize=7)
    ax.set(ylabel="mean |torque| (Nm)", title="Mean drive torque per joint (actuators enabled)")
    ax.legend()
    paths.append(_save(fig, out / "mean_torque.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
