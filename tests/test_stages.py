"""The recipe's stages (train.runner.stages): one train.py run that goes on from a checkpoint as a resume would."""

from pathlib import Path

import pytest
import torch
import yaml

import legged_fall.tasks  # noqa: F401
from legged_fall.configs.base_config import to_dict
from legged_fall.registry import make_cfgs, make_cfgs_as_trained
from legged_fall.scripts import learning_curve, train
from legged_fall.training import rsl_rl_cfg

SHORT = ["env.env.num_envs=16", "env.sim.nthread=1", "env.env.episode_length_s=0.6",
         "env.init_state.actuators_disabled_s=[0.04, 0.1]", "env.rewards.task_window_s=0.3",
         "train.runner.num_steps_per_env=20", "train.runner.eval_episodes=4", "train.runner.save_interval=1"]
# after model_1: more envs, the actor at a fixed rate, half the falls late
STAGE = ("train.runner.stages=[{after_iteration: 1, set: {env.env.num_envs: 24, train.algorithm.schedule: fixed, "
         "train.algorithm.learning_rate: 2.0e-4, env.curriculum.late_falls.share: 0.5}}]")


def _args(tmp_path: Path, overrides: list[str], seed: tuple[str, ...] = ("--seed", "3")) -> list[str]:
    return ["--task=alma_recover", "--logs_dir", str(tmp_path), *seed,
            *[a for o in overrides for a in ("--override", o)]]


def _load(path: Path) -> dict:
    return torch.load(path, weights_only=False)


def test_a_staged_run_goes_on_after_its_checkpoint_exactly_as_a_resume_from_it(tmp_path):
    staged = Path(train.main([*_args(tmp_path, [*SHORT, STAGE]), "--max_iterations", "4"]))
    before, after = _load(staged / "model_1.pt"), _load(staged / "model_3.pt")
    assert before["infos"]["env_cfg"]["env"]["num_envs"] == 16
    assert after["infos"]["env_cfg"]["env"]["num_envs"] == 24
    assert after["infos"]["env_cfg"]["curriculum"]["late_falls"]["share"] == 0.5
    assert after["infos"]["learning_rate"] == pytest.approx(2e-4)  # fixed: the adaptive rate is left behind
    assert yaml.safe_load((staged / "env_after_1.yaml").read_text())["env"]["num_envs"] == 24
    assert yaml.safe_load((staged / "env.yaml").read_text())["env"]["num_envs"] == 16
    # a resume from the checkpoint before the stage starts the stage too, and gives the same iterations: its fresh
    # falls are drawn with the run's seed, which the checkpoint holds
    resumed = Path(train.main([*_args(tmp_path, ["train.runner.eval_episodes=4"], seed=()), "--max_iterations", "2",
                               "--resume", "--checkpoint", str(staged / "model_1.pt")]))
    assert yaml.safe_load((resumed / "env.yaml").read_text())["env"]["num_envs"] == 24
    again = _load(resumed / "model_3.pt")
    assert again["iter"] == after["iter"] == 3
    for part in ("actor_state_dict", "critic_state_dict"):
        for name, value in after[part].items():
            assert torch.equal(value, again[part][name]), f"{part}.{name}"
    assert again["infos"]["env_state"]["curriculum"] == after["infos"]["env_state"]["curriculum"]
    # the curve counts each stage's env steps at its own batch (16 envs, then 24)
    rows = learning_curve.read_curve([staged])
    assert [r["env_steps"] for r in rows] == [16 * 20, 2 * 16 * 20, 2 * 16 * 20 + 24 * 20, 2 * 16 * 20 + 2 * 24 * 20]


@pytest.mark.parametrize("stages, message", [
    ("[{after_iteration: 5, set: {env.curriculum.late_fals.share: 0.5}}]", "env.curriculum.late_falls.share"),
    ("[{after_iteration: 5, set: {}}, {after_iteration: 5, set: {}}]", "above the stage before's (5)"),
    ("[{after: 5, set: {}}]", "a stage is {'after_iteration'"),
    ("[{after_iteration: 5, set: {train.runner.max_iterations: 9}}]", "cannot be set by a stage"),
])
def test_a_bad_stage_fails_before_anything_is_built_or_written(tmp_path, stages, message):
    with pytest.raises(ValueError, match="train.runner.stages") as err:
        train.main([*_args(tmp_path, [*SHORT, f"train.runner.stages={stages}"]), "--max_iterations", "1"])
    assert message in str(err.value)
    assert not (tmp_path / "alma_recover").exists()


def test_a_checkpoint_from_before_the_stages_resumes_without_them():
    env_cfg, train_cfg = make_cfgs("alma_recover")
    assert train_cfg.runner.stages  # the recipe's default has stages
    saved = rsl_rl_cfg(train_cfg)
    _, as_saved = make_cfgs_as_trained("alma_recover", to_dict(env_cfg), saved)
    assert as_saved.runner.stages == train_cfg.runner.stages
    del saved["stages"]
    _, older = make_cfgs_as_trained("alma_recover", to_dict(env_cfg), saved)
    assert older.runner.stages == []
