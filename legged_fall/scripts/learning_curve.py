"""The deterministic learning curve of a run: Eval/* (mean actions on fixed falls) against env steps and hours.

    python -m legged_fall.scripts.learning_curve --run logs/alma_recover/<run> [--out DIR]

Reads the run's TensorBoard events and configs; writes learning_curve.csv and learning_curve.png to --out
(default: the run folder). Wall-clock hours count from the run's first logged iteration; a resumed run is
its own folder, so its hours start again.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib
import yaml
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

FIGURES = ("success_rate", "final_base_height", "return")


def read_curve(run: Path) -> list[dict[str, float]]:
    """One row per evaluated checkpoint: iteration, env steps, hours since the first iteration, Eval/* figures."""
    events = EventAccumulator(str(run), size_guidance={"scalars": 0})
    events.Reload()
    tags = events.Tags()["scalars"]
    if "Eval/success_rate" not in tags:
        raise SystemExit(f"{run} has no Eval/success_rate: train with train.runner.eval_episodes > 0")
    env_cfg = yaml.safe_load((run / "env.yaml").read_text())
    train_cfg = yaml.safe_load((run / "train.yaml").read_text())
    steps_per_iteration = env_cfg["env"]["num_envs"] * train_cfg["runner"]["num_steps_per_env"]
    start = min(e.wall_time for tag in tags for e in events.Scalars(tag))
    series = {name: {e.step: e for e in events.Scalars(f"Eval/{name}")} for name in FIGURES}
    rows = []
    for it, event in sorted(series["success_rate"].items()):
        row = {"iteration": it, "env_steps": (it + 1) * steps_per_iteration,
               "hours": (event.wall_time - start) / 3600.0}
        row.update({name: series[name][it].value for name in FIGURES if it in series[name]})
        rows.append(row)
    return rows


def plot(rows: list[dict[str, float]], path: Path, title: str) -> None:
    """Success and final base height against env steps (top row) and wall-clock hours (bottom row)."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7))
    for row, (key, label, scale) in zip(axes, (("env_steps", "env steps (millions)", 1e-6),
                                             ("hours", "wall-clock hours on 2 CPU cores", 1.0))):
        x = [r[key] * scale for r in rows]
        row[0].plot(x, [r["success_rate"] for r in rows], "o-")
        row[0].set(xlabel=label, ylabel="success rate", ylim=(0, 1))
        row[1].plot(x, [r["final_base_height"] for r in rows], "o-")
        row[1].axhline(0.5, color="k", lw=0.5, ls="--")
        row[1].set(xlabel=label, ylabel="final base height (m)")
    fig.suptitle(f"{title}: mean actions on fixed falls of the paper's task")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", type=Path, required=True, help="run folder with TensorBoard events and env/train.yaml")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: the run folder)")
    args = parser.parse_args(argv)
    out = args.out or args.run
    out.mkdir(parents=True, exist_ok=True)
    rows = read_curve(args.run)
    with open(out / "learning_curve.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, out / "learning_curve.png", args.run.name)
    last = rows[-1]
    print(f"wrote {out / 'learning_curve.csv'} and .png: {len(rows)} evaluations; last at iteration "
          f"{last['iteration']} ({last['env_steps'] / 1e6:.1f} M steps, {last['hours']:.2f} h): success "
          f"{last['success_rate']:.3f}, final base height {last['final_base_height']:.3f} m")
    return out


if __name__ == "__main__":
    main()
