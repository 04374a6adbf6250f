"""Tiny training runs for the tests of checkpoint conversions: one to convert, one that resumes from the result."""

from pathlib import Path

from legged_fall.scripts import train
from rsl_rl_ext.checkpoint import read_checkpoint

SMALL = ["--num_envs", "8", "--override", "env.sim.nthread=1", "--override", "train.runner.num_steps_per_env=8",
         "--override", "train.runner.eval_episodes=0"]
# Adam steps after 2 iterations before a conversion and 2 after it: 5 epochs x 4 minibatches each
STEPS_AFTER_RESUME = 4 * 5 * 4


def train_small(logs: Path, *overrides: str) -> str:
    """A 2-iteration run of alma_recover on 8 envs; returns its model_1.pt."""
    run = train.main(["--task=alma_recover", "--max_iterations", "2", "--logs_dir", str(logs), "--seed", "3",
                      *SMALL, *overrides])
    return f"{run}/model_1.pt"


def resume_small(logs: Path, converted: Path) -> dict:
    """2 more iterations from a converted checkpoint, its configs as saved; returns the checkpoint they end with."""
    run = train.main(["--task=alma_recover", "--max_iterations", "2", "--logs_dir", str(logs), "--resume",
                      "--checkpoint", str(converted), *SMALL[:2]])
    return read_checkpoint(f"{run}/model_3.pt")


def adam_steps(checkpoint: dict) -> set[float]:
    """The step counts of a checkpoint's Adam state."""
    return {float(s["step"]) for s in checkpoint["optimizer_state_dict"]["state"].values()}
