"""Which checkpoint a training's model_best.pt would hold, from its logged in-training evaluations.

Replays FallRunner's rule (higher Eval/success_rate, a tie broken by the higher Eval/return, the earlier kept at a
full tie) on the Eval/ figures of a run and its resumed runs in training order, for runs trained before the rule
existed; prints the pick, the runner-up checkpoints and the last.

    python -m benchmarks.best_checkpoint_replay --run <run folder> [<resumed run folder> ...] [--top 5]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from legged_fall.scripts.learning_curve import read_curve
from rsl_rl_ext.runner import BEST_CHECKPOINT, eval_rank, is_better


def replay(runs: list[Path]) -> tuple[dict, list[dict]]:
    """The row model_best.pt would hold at the end, and every evaluated row in training order."""
    rows = read_curve(runs)
    best = None
    for row in rows:
        if is_better(row, best):
            best = row
    return best, rows


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--run", type=Path, nargs="+", required=True, help="run folders in training order")
    parser.add_argument("--top", type=int, default=5, help="how many of the best checkpoints to list")
    args = parser.parse_args(argv)
    best, rows = replay(args.run)
    print(f"{BEST_CHECKPOINT} would hold model_{best['iteration']}.pt: in-training success "
          f"{best['success_rate']:.3f}, return {best['return']:.2f}, at {best['hours']:.2f} h")
    ranked = sorted(rows, key=eval_rank, reverse=True)[: args.top]
    for row in ranked:
        print(f"  model_{row['iteration']}: success {row['success_rate']:.3f}, return {row['return']:.2f}")
    last = rows[-1]
    print(f"the last, model_{last['iteration']}: success {last['success_rate']:.3f}, return {last['return']:.2f}")
    return best


if __name__ == "__main__":
    main()
