"""The train / resume / play / export workflow end to end, and its error messages."""

import pytest
import torch

from legged_fall.scripts import play, train
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint

SMALL = ["--num_envs", "8", "--override", "env.sim.nthread=1", "--override", "train.runner.num_steps_per_env=8"]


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
    second = torch.load(f"{resumed}/model_1.pt", weights_only=False)  # rsl_rl resumes at the loaded iteration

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


def test_bad_task_or_key_fails_before_anything_is_written(tmp_path):
    with pytest.raises(KeyError, match="Registered tasks"):
        train.main(["--task=nope", "--logs_dir", str(tmp_path)])
    with pytest.raises(KeyError, match="Did you mean"):
        train.main(["--logs_dir", str(tmp_path), "--override", "env.rewards.scales.base_hight=1"])
    assert not any(tmp_path.iterdir())
