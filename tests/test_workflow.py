"""The train / resume / play / export workflow end to end, and its error messages."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch

from legged_fall.scripts import evaluate, play, train
from legged_fall.utils import runs
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint

SMALL = ["--num_envs", "8", "--override", "env.sim.nthread=1", "--override", "train.runner.num_steps_per_env=8",
         "--override", "train.runner.eval_episodes=0"]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    logs = tmp_path_factory.mktemp("logs")
    run = train.main(["--task=alma_recover", "--max_iterations", "2", "--logs_dir", str(logs), "--seed", "3", *SMALL])
    return logs, run


def test_training_writes_checkpoints_configs_and_events(trained):
    logs, run = trained
    names = {p.name for p in (logs / "alma_recover").glob("*/*")}
    assert {"model_0.pt", "model_1.pt", "env.yaml", "train.yaml"} <= names
    assert any(n.startswith("events.out.tfevents") for n in names)
    ckpt = read_checkpoint(f"{run}/model_1.pt", expected_task="alma_recover")
    assert ckpt["infos"]["env_cfg"]["env"]["num_envs"] == 8
    assert ckpt["infos"]["train_cfg"]["num_steps_per_env"] == 8
    assert ckpt["iter"] == 1


def test_resume_continues_from_the_checkpoint(trained, capsys):
    logs, run = trained
    resumed = train.main(["--task=alma_recover", "--max_iterations", "1", "--logs_dir", str(logs), "--resume",
                          "--load_run", run.split("/")[-1], *SMALL])
    assert resumed != run
    assert f"resuming from {run}/model_1.pt" in capsys.readouterr().out
    first = torch.load(f"{run}/model_1.pt", weights_only=False)
    second = torch.load(f"{resumed}/model_2.pt", weights_only=False)  # the iteration after the checkpoint's
    assert second["iter"] == 2 and not Path(f"{resumed}/model_1.pt").exists()

    def adam_steps(ckpt):
        return int(next(iter(ckpt["optimizer_state_dict"]["state"].values()))["step"])

    # 5 epochs x 4 mini-batches per iteration: the optimizer went on from where the first run stopped
    assert adam_steps(first) == 40 and adam_steps(second) == 60


def test_play_replays_exports_and_records_video(trained, capsys):
    logs, run = trained
    play.main(["--task=alma_recover", "--logs_dir", str(logs), "--load_run", run.split("/")[-1], "--num_envs", "2",
               "--override", "env.env.episode_length_s=0.3", "--video"])
    out = capsys.readouterr().out
    assert out.count("final base height") == 2
    assert "exported torchscript" in out and "exported onnx" in out
    exported = torch.jit.load(f"{run}/exported/policy.pt")
    assert exported(torch.zeros(1, 60)).shape == (1, 18)
    assert (logs / "alma_recover" / run.split("/")[-1] / "videos" / "model_1.mp4").stat().st_size > 1000


def test_checkpoint_errors(trained, tmp_path):
    logs, run = trained
    with pytest.raises(CheckpointError, match="trained on task 'alma_recover', not 'alma_rest'"):
        read_checkpoint(f"{run}/model_1.pt", expected_task="alma_rest")
    bad = tmp_path / "model_0.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="could not be read"):
        read_checkpoint(bad)
    with pytest.raises(CheckpointError, match="does not exist"):
        read_checkpoint(tmp_path / "missing.pt")
    with pytest.raises(CheckpointError, match="no runs with checkpoints"):
        play.main(["--task=alma_rest", "--logs_dir", str(logs)])
    with pytest.raises(CheckpointError, match="does not exist"):
        play.main(["--task=alma_recover", "--logs_dir", str(logs), "--load_run", "no_such_run"])


def test_checkpoint_flag_takes_an_iteration_or_a_file(tmp_path):
    assert runs.checkpoint_arg("-1") == -1 and runs.checkpoint_arg("12") == 12
    assert runs.checkpoint_arg("some/where/policy.pt") == Path("some/where/policy.pt")  # need not exist yet
    (tmp_path / "weights").write_bytes(b"")
    assert runs.checkpoint_arg(str(tmp_path / "weights")) == tmp_path / "weights"  # an existing file
    with pytest.raises(SystemExit):
        play.main(["--checkpoint", "latest"])
    with pytest.raises(CheckpointError, match="pass one of them"):
        play.main(["--checkpoint", str(tmp_path / "x.pt"), "--load_run", "some_run"])


def test_play_and_evaluate_take_a_checkpoint_file(trained, tmp_path, capsys, monkeypatch):
    logs, run = trained
    ckpt = tmp_path / "elsewhere" / "my_policy.pt"  # outside any run folder
    ckpt.parent.mkdir()
    shutil.copy(f"{run}/model_1.pt", ckpt)
    no_runs = tmp_path / "logs"
    play.main(["--checkpoint", str(ckpt), "--logs_dir", str(no_runs), "--num_envs", "2",
               "--override", "env.env.episode_length_s=0.2"])
    out = capsys.readouterr().out
    assert f"loaded {ckpt}" in out and "shipped" not in out
    assert out.count("final base height") == 2
    assert (ckpt.parent / "exported" / "policy.onnx").is_file()

    reads = []
    load = torch.load
    monkeypatch.setattr(torch, "load", lambda f, *a, **k: (reads.append(str(f)), load(f, *a, **k))[1])
    results = tmp_path / "results"
    evaluate.main(["--controllers", "policy,damp", "--checkpoint", str(ckpt), "--episodes", "2", "--num_envs", "2",
                   "--out", str(results), "--override", "env.env.episode_length_s=0.3"])
    assert reads.count(str(ckpt)) == 1  # one read of the checkpoint for everything
    # the override reaches every controller's env: the same falls, the same horizon
    assert np.load(results / "episodes_policy.npz")["base_height"].shape == (2, 30)
    assert np.load(results / "episodes_damp.npz")["base_height"].shape == (2, 30)
    summary = json.loads((results / "summary.json").read_text())
    assert summary["meta"]["checkpoint"] == str(ckpt) and not summary["meta"]["shipped_policy"]
    steps = {n: c["whole_episode"]["steps"] for n, c in summary["controllers"].items()}
    assert steps == {"policy": 60, "damp": 60}
    landings = {n: {k: v["episodes"] for k, v in c["landing"].items()} for n, c in summary["controllers"].items()}
    assert landings["policy"] == landings["damp"]  # identical falls until the drives come back


def test_the_shipped_policy_is_the_fallback_and_says_so(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(runs, "SHIPPED_POLICIES_DIR", tmp_path / "policies")
    no_runs = tmp_path / "logs"
    with pytest.raises(CheckpointError, match=r"no shipped policy at .*model\.pt: train one \(python "
                                              r"legged_fall/scripts/train\.py --task=alma_recover\) or pass "
                                              r"--checkpoint <path to a \.pt file>"):
        play.main(["--logs_dir", str(no_runs)])
    # the shipped checkpoint: a 1-iteration tiny training's
    trained = train.main(["--task=alma_recover", "--max_iterations", "1", "--logs_dir", str(tmp_path / "train"),
                          "--override", "train.runner.eval_episodes=0", *SMALL])
    shipped = tmp_path / "policies" / "alma_recover" / "model.pt"
    shipped.parent.mkdir(parents=True)
    shutil.copy(f"{trained}/model_0.pt", shipped)
    capsys.readouterr()
    play.main(["--logs_dir", str(no_runs), "--num_envs", "2", "--override", "env.env.episode_length_s=0.2"])
    out = capsys.readouterr().out
    assert f"no run of 'alma_recover' in {no_runs}: using the shipped policy {shipped}" in out
    assert f"loaded {shipped}" in out and out.count("final base height") == 2
    # its outputs go to the logs, not into the shipped folder
    assert (no_runs / "alma_recover" / "shipped_policy" / "exported" / "policy.pt").is_file()
    assert sorted(p.name for p in shipped.parent.iterdir()) == ["model.pt"]
    evaluate.main(["--controllers", "policy", "--logs_dir", str(no_runs), "--episodes", "2", "--num_envs", "2",
                   "--override", "env.env.episode_length_s=0.2"])
    assert "using the shipped policy" in capsys.readouterr().out
    (summary,) = (no_runs / "alma_recover" / "shipped_policy" / "evaluation").glob("*_model/summary.json")
    meta = json.loads(summary.read_text())["meta"]
    assert meta["checkpoint"] == str(shipped) and meta["shipped_policy"]


def test_bad_task_or_key_fails_before_anything_is_written(tmp_path):
    with pytest.raises(KeyError, match="Registered tasks"):
        train.main(["--task=nope", "--logs_dir", str(tmp_path)])
    with pytest.raises(KeyError, match="Did you mean"):
        train.main(["--logs_dir", str(tmp_path), "--override", "env.rewards.scales.base_hight=1"])
    assert not any(tmp_path.iterdir())
