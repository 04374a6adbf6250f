"""Where the fade gate would have armed and first held on a training that ran without it, from its logged heights.

Feeds each iteration's Episode/final_base_height (the mean over the training episodes that ended in it) to the
curriculum's own gate as that many episodes (num_envs * num_steps_per_env / episode length, with the first run
folder's num_envs: the fades end before the stages change it), and steps the curriculum through the iteration.
Up to the first hold the run with the gate is the run without it (the gate draws no random numbers); after it the
two part, so the later holds printed (the spans of iterations in which the gate held) are what the gate makes of
the logged heights, an estimate only.

    python -m benchmarks.fade_gate_replay --run <run folder> [<resumed run folder> ...]
        [--min_final_base_height 0.5] [--episodes 1000]
"""

from __future__ import annotations

import argparse
from pathlib import Path
from types import SimpleNamespace

import torch
import yaml
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall.envs.curriculum import FadingCurriculum
from legged_fall.registry import make_cfgs

TASK = "alma_recover"


def logged_heights(runs: list[Path]) -> dict[int, float]:
    """Episode/final_base_height by iteration; a later (resumed) process replaces the earlier from its first on."""
    heights: dict[int, float] = {}
    for run in runs:
        for file in sorted(run.glob("events.out.tfevents.*")):
            events = EventAccumulator(str(file), size_guidance={"scalars": 0})
            events.Reload()
            scalars = events.Scalars("Episode/final_base_height")
            first = min(e.step for e in scalars)
            heights = {it: h for it, h in heights.items() if it < first} | {e.step: e.value for e in scalars}
    return heights


def namespace(tree: dict) -> SimpleNamespace:
    """A config section read from a run's yaml, as the curriculum reads its config."""
    return SimpleNamespace(**{k: namespace(v) if isinstance(v, dict) else v for k, v in tree.items()})


def main(argv: list[str] | None = None) -> dict[str, int | None]:
    gate_default = make_cfgs(TASK)[0].curriculum.fade_gate
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", nargs="+", type=Path, required=True, help="run folders, in training order")
    parser.add_argument("--min_final_base_height", type=float, default=gate_default.min_final_base_height)
    parser.add_argument("--episodes", type=int, default=gate_default.episodes)
    args = parser.parse_args(argv)
    env_cfg = yaml.safe_load((args.run[0] / "env.yaml").read_text())
    train_cfg = yaml.safe_load((args.run[0] / "train.yaml").read_text())
    cfg = namespace(env_cfg["curriculum"])
    cfg.fade_gate = SimpleNamespace(min_final_base_height=args.min_final_base_height, episodes=args.episodes)
    steps_per_iteration = train_cfg["runner"]["num_steps_per_env"]
    episode_steps = round(env_cfg["env"]["episode_length_s"] / (env_cfg["sim"]["dt"] * env_cfg["sim"]["decimation"]))
    episodes_per_iteration = env_cfg["env"]["num_envs"] * steps_per_iteration / episode_steps
    curriculum = FadingCurriculum(cfg)
    heights = logged_heights(args.run)
    armed_at = None
    spans: list[list[int]] = []  # [first, last] iteration of each span in which the gate held
    owed = 0.0  # the fraction of an episode carried to the next iteration
    for it in range(min(heights), max(heights) + 1):
        owed += episodes_per_iteration
        if it in heights and int(owed) > 0:
            curriculum.observe_episode_ends(torch.full((int(owed),), heights[it]))
            owed -= int(owed)
        if armed_at is None and curriculum.gate_armed:
            armed_at = it
        if curriculum.gate_holds():
            if spans and spans[-1][1] == it - 1:
                spans[-1][1] = it
            else:
                spans.append([it, it])
        for _ in range(steps_per_iteration):
            curriculum.step()
        if it % 100 == 0:
            print(f"iteration {it}: logged {heights.get(it, float('nan')):.3f} m, gate mean "
                  f"{curriculum.gate_height:.3f} m, fade progress {curriculum.fade_steps / cfg.steps:.3f}")
    held = sum(last - first + 1 for first, last in spans)
    print(f"gate at {args.min_final_base_height} m over {args.episodes} episodes ({episodes_per_iteration:.1f} an "
          f"iteration): armed at iteration {armed_at}, first holds at {spans[0][0] if spans else None}; held "
          f"{held} iterations in all, in spans {', '.join(f'{a}-{b}' for a, b in spans)}")
    return {"armed_at": armed_at, "spans": spans}


if __name__ == "__main__":
    main()
