"""The deterministic learning curve of a training: Eval/* (mean actions on fixed falls) against env steps and hours.

    python -m legged_fall.scripts.learning_curve --run logs/alma_recover/<run> [<resumed run> ...] [--out DIR]

Reads the runs' TensorBoard events and configs; writes learning_curve.csv and learning_curve.png to --out
(default: the last run folder). Several run folders, in training order, are one training resumed from each
other (one events file per training process): a process replaces the earlier ones' evaluations from its first
iteration on, so a resume from an earlier checkpoint (a fork) keeps its own lineage, and its hours go on from
that point: training time on the machine, without the pauses between processes.
"""

from __future__ import annotations

import argparse
import csv
import textwrap
from pathlib import Path

import matplotlib
import yaml
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

FIGURES = ("success_rate", "final_base_height", "return")


def read_curve(runs: list[Path]) -> list[dict[str, float]]:
    """One row per evaluated iteration: iteration, env steps, training hours so far, Eval/* figures."""
    rows: dict[int, dict[str, float]] = {}
    # (first iteration, env steps before it, env steps per iteration) of each process: a resume may change num_envs
    segments: list[tuple[int, int, int]] = []

    def env_steps_after(it: int) -> int:
        first, before, per_iteration = max((s for s in segments if s[0] <= it), key=lambda s: s[0])
        return before + (it - first + 1) * per_iteration

    for run in runs:
        files = sorted(run.glob("events.out.tfevents.*"))
        if not files:
            raise SystemExit(f"{run} has no TensorBoard events file")
        for file in files:
            events = EventAccumulator(str(file), size_guidance={"scalars": 0})
            events.Reload()
            tags = events.Tags()["scalars"]
            if "Eval/success_rate" not in tags:
                continue
            scalars = [e for tag in tags for e in events.Scalars(tag)]
            # a process resumed from a checkpoint replaces what the earlier ones logged from its first iteration on
            # (a resume from an earlier checkpoint forks the training); its hours go on from the fork's
            first = min(e.step for e in events.Scalars("Perf/total_fps"))  # logged every iteration, by iteration
            steps_per_iteration = env_steps_per_iteration(run, first)
            # (before commit 303628b a resume ran the checkpoint's iteration again: first is then that iteration)
            hours_before = max((row["hours"] for it, row in rows.items() if it <= first), default=0.0)
            rows = {it: row for it, row in rows.items() if it < first}
            segments = [seg for seg in segments if seg[0] < first]
            before = env_steps_after(first - 1) if segments else first * steps_per_iteration
            segments.append((first, before, steps_per_iteration))
            start = min(e.wall_time for e in scalars)
            series = {name: {e.step: e for e in events.Scalars(f"Eval/{name}")} for name in FIGURES}
            for it, event in sorted(series["success_rate"].items()):
                row = {"iteration": it, "env_steps": env_steps_after(it),
                       "hours": hours_before + (event.wall_time - start) / 3600.0}
                row.update({name: series[name][it].value for name in FIGURES if it in series[name]})
                rows[it] = row
    if not rows:
        raise SystemExit(f"{', '.join(map(str, runs))}: no Eval/success_rate (train.runner.eval_episodes > 0)")
    return [rows[it] for it in sorted(rows)]


def env_steps_per_iteration(run: Path, first: int) -> int:
    """Env steps per iteration of the process of run that began at iteration first: in the configs of the last stage
    begun by then (env_after_<i>.yaml, train_after_<i>.yaml: from iteration i + 1 on), else in env.yaml, train.yaml."""
    begun = [i for i in (int(p.stem.removeprefix("env_after_")) for p in run.glob("env_after_*.yaml")) if i < first]
    suffix = f"_after_{max(begun)}" if begun else ""
    env_cfg = yaml.safe_load((run / f"env{suffix}.yaml").read_text())
    train_cfg = yaml.safe_load((run / f"train{suffix}.yaml").read_text())
    return env_cfg["env"]["num_envs"] * train_cfg["runner"]["num_steps_per_env"]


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
    # a training resumed several times names every run folder: wrap rather than crop
    fig.suptitle(textwrap.fill(f"{title}: mean actions on fixed falls of the paper's task", 110))
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", type=Path, nargs="+", required=True,
                        help="run folder(s) with TensorBoard events and env/train.yaml; resumed runs in training order")
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: the last run folder)")
    args = parser.parse_args(argv)
    out = args.out or args.run[-1]
    out.mkdir(parents=True, exist_ok=True)
    rows = read_curve(args.run)
    with open(out / "learning_curve.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot(rows, out / "learning_curve.png", " + ".join(run.name for run in args.run))
    last = rows[-1]
    print(f"wrote {out / 'learning_curve.csv'} and .png: {len(rows)} evaluations; last at iteration "
          f"{last['iteration']} ({last['env_steps'] / 1e6:.1f} M steps, {last['hours']:.2f} h): success "
          f"{last['success_rate']:.3f}, final base height {last['final_base_height']:.3f} m")
    return out


if __name__ == "__main__":
    main()
