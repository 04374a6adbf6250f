"""PNG plots in the manner of the paper's figures, one line or panel per controller."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from legged_fall.evaluation import landing  # noqa: E402
from legged_fall.evaluation.metrics import IMPULSE_FLOOR, EpisodeBatch  # noqa: E402


def plot_all(results: dict[str, EpisodeBatch], dt: float, out: Path, joint_names: tuple[str, ...]) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    paths = []

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    parts = {"whole episode": lambda b: np.ones_like(b.active, dtype=bool),
             "controlled part (actuators back)": lambda b: b.active.astype(bool)}
    all_hits = [b.base_impulse[b.base_impulse >= IMPULSE_FLOOR] for b in results.values()]
    top = max((h.max() for h in all_hits if h.size), default=1.0)
    bins = np.linspace(IMPULSE_FLOOR, max(top, 2 * IMPULSE_FLOOR), 40)
    scale = "log" if any(h.size for h in all_hits) else "linear"  # the controlled part's are a subset
    for ax, (part, mask) in zip(axes, parts.items()):
        for name, b in results.items():
            x = b.base_impulse[mask(b)]
            h = x[x >= IMPULSE_FLOOR]
            ax.hist(h, bins=bins, histtype="step", linewidth=1.5, label=f"{name} ({h.size} steps)")
        ax.set(xlabel="base contact impulse per step (N s)", yscale=scale, title=part)
        ax.legend(fontsize=8)
    axes[0].set_ylabel(f"steps with base impulse >= {IMPULSE_FLOOR} N s")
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
    x = np.arange(len(joint_names))
    for i, (name, b) in enumerate(results.items()):
        ax.bar(x + i * width, b.mean_abs_torque.mean(axis=0), width, label=name)
    ax.set_xticks(x + 0.4 - width / 2, joint_names, rotation=60, fontsize=7)
    ax.set(ylabel="mean |torque| (Nm)", title="Mean drive torque per joint (actuators enabled)")
    ax.legend()
    paths.append(_save(fig, out / "mean_torque.png"))

    fig, ax = plt.subplots(figsize=(6, 4))
    classes = [c for c in landing.CLASSES if any((b.landing == c).any() for b in results.values())]
    if classes:
        x = np.arange(len(classes))
        for i, (name, b) in enumerate(results.items()):
            rates = [b.success[b.landing == c].mean() if (b.landing == c).any() else 0.0 for c in classes]
            ax.bar(x + i * width, rates, width, label=name)
        counts = [int((next(iter(results.values())).landing == c).sum()) for c in classes]
        ax.set_xticks(x + 0.4 - width / 2, [f"{landing.NAMES[c]} ({n})" for c, n in zip(classes, counts)])
        ax.legend()
    ax.set(ylim=(0, 1), ylabel="success rate", title="Success per landing class (episodes)")
    paths.append(_save(fig, out / "landing_success.png"))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
