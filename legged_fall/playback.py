"""What play.py does: rebuild a trained task from its checkpoint, replay it, export the policy, render video."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

import legged_fall.tasks  # noqa: F401  (registers the tasks)
from legged_fall import LOGS_DIR, ROOT_DIR
from legged_fall.configs.base_config import BaseConfig, apply_overrides
from legged_fall.registry import get_task, make_cfgs_as_trained, make_env
from legged_fall.utils import runs
from rsl_rl_ext.checkpoint import CheckpointError, read_checkpoint
from rsl_rl_ext.runner import FallRunner


@dataclass
class LoadedPolicy:
    """A trained policy with the env of its task, rebuilt from the checkpoint's stored configs."""

    env: object
    runner: FallRunner
    policy: torch.nn.Module
    checkpoint: Path
    run_dir: Path  # where play writes exported/ and videos/: the run folder, or logs/... for the shipped policy


@dataclass(frozen=True)
class CheckpointChoice:
    """The checkpoint that play / evaluate use and the folder their outputs go to."""

    path: Path
    out_dir: Path
    shipped: bool = False


def resolve_checkpoint(task: str, load_run: str = "-1", checkpoint: int | str | Path = -1,
                       experiment: str | None = None, logs_root: str | Path | None = None) -> CheckpointChoice:
    """The checkpoint named by --checkpoint <file>, or by --load_run / --checkpoint <iteration or best>.

    With neither given and no run of the task's experiment in logs_root, the task's shipped policy
    (resources/policies/<task>/model.pt), saying so; its outputs then go to <logs>/<experiment>/shipped_policy/.
    """
    if isinstance(checkpoint, Path):
        if str(load_run) != "-1":
            raise CheckpointError(f"--checkpoint {checkpoint} names a checkpoint file, --load_run {load_run} a run: "
                                  f"pass one of them (or --checkpoint <iteration> with --load_run)")
        return CheckpointChoice(checkpoint, checkpoint.parent)
    logs_root = Path(logs_root) if logs_root else LOGS_DIR
    experiment = experiment or get_task(task).train_cfg_class().runner.experiment_name or task
    if str(load_run) == "-1" and checkpoint == -1 and not runs.list_runs(logs_root, experiment):
        shipped = runs.shipped_checkpoint(task)
        if not shipped.is_file():
            raise CheckpointError(f"no runs with checkpoints in {logs_root / experiment} and no shipped policy at "
                                  f"{shipped}: train one (python legged_fall/scripts/train.py --task={task}) or pass "
                                  f"--checkpoint <path to a .pt file>")
        print(f"no run of '{experiment}' in {logs_root}: using the shipped policy {_shown(shipped)}")
        return CheckpointChoice(shipped, logs_root / experiment / "shipped_policy", shipped=True)
    path = runs.find_checkpoint(runs.find_run(logs_root, experiment, load_run), checkpoint)
    return CheckpointChoice(path, path.parent)


def _shown(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(ROOT_DIR))
    except ValueError:
        return str(path)


def env_cfg_from_checkpoint(task: str, infos: dict, overrides: list[str] | None = None) -> BaseConfig:
    """The task's env config as it was trained, with play-time overrides (env.* keys) on top.

    The curriculum is off (the paper's task, whatever the training's aids were) unless an override sets it. A
    field the checkpoint predates takes the value it was trained with (BEFORE_FIELD_EXISTED), not today's default.
    """
    env_cfg, _ = make_cfgs_as_trained(task, infos["env_cfg"])
    env_cfg.paper_task()
    apply_overrides({"env": env_cfg}, overrides or [])
    return env_cfg


def load_policy(task: str, path: Path, num_envs: int | None = None, device: str = "cpu",
                overrides: list[str] | None = None, noise: bool = False, seed: int = 0,
                out_dir: Path | None = None) -> LoadedPolicy:
    """Load the checkpoint at path into a fresh env of its task (noise off unless asked)."""
    data = read_checkpoint(path, expected_task=task)
    env_cfg = env_cfg_from_checkpoint(task, data["infos"], overrides)
    if num_envs is not None:
        env_cfg.env.num_envs = num_envs
    env_cfg.observations.noise.enabled = noise
    return policy_from_checkpoint(task, data, env_cfg, path, device=device, seed=seed, out_dir=out_dir)


def policy_from_checkpoint(task: str, data: dict, env_cfg: BaseConfig, path: Path, device: str = "cpu",
                           seed: int = 0, out_dir: Path | None = None) -> LoadedPolicy:
    """The policy of an already read checkpoint (read_checkpoint's dict) in a fresh env built from env_cfg."""
    infos = data["infos"]
    env = make_env(task, env_cfg, device=device, seed=seed)
    runner = FallRunner(env, infos["train_cfg"], None, device, task, infos["env_cfg"])
    # what FallRunner.load does, without reading the file again (no optimiser: nothing is trained)
    runner.alg.load(data, {"actor": True, "critic": True, "iteration": True}, strict=True)
    runner.current_learning_iteration = data["iter"]
    if "env_state" in infos:
        env.load_training_state(infos["env_state"])
    path = Path(path)
    return LoadedPolicy(env, runner, runner.get_inference_policy(device), path,
                        Path(out_dir) if out_dir is not None else path.parent)


@dataclass
class EpisodeOutcome:
    """What play prints per episode."""

    env_id: int
    success: bool
    final_base_height: float
    peak_base_impulse: float  # N s, largest base contact impulse over one policy step


@dataclass
class Rollout:
    outcomes: list[EpisodeOutcome] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)


def rollout(loaded: LoadedPolicy, renderer=None) -> Rollout:
    """One full episode in every env from a fresh reset; frames of env 0 when a renderer is given."""
    env, policy = loaded.env, loaded.policy
    result = Rollout()
    with torch.inference_mode():
        obs = env.reset()
        peak = torch.zeros(env.num_envs, device=env.device)
        for _ in range(env.max_episode_length):
            obs, _, _, extras = env.step(policy(obs))
            peak = torch.maximum(peak, env.damage.base_impulse)
            end = extras.get("episode_end")
            if end is not None:
                for i, env_id in enumerate(end["env_ids"].tolist()):
                    result.outcomes.append(EpisodeOutcome(env_id, bool(end["success"][i]),
                                                          float(end["final_base_height"][i]), float(peak[env_id])))
                peak[end["env_ids"]] = 0.0
            if renderer is not None:
                result.frames.append(renderer.render())
    return result


def export_policy(loaded: LoadedPolicy) -> dict[str, Path]:
    """TorchScript and ONNX copies of the policy in <run>/exported/; checked to give the loaded policy's actions."""
    out = loaded.run_dir / "exported"
    loaded.runner.export_policy_to_jit(str(out), "policy.pt")
    loaded.runner.export_policy_to_onnx(str(out), "policy.onnx")
    paths = {"torchscript": out / "policy.pt", "onnx": out / "policy.onnx"}
    obs = loaded.env.get_observations()
    groups = loaded.runner.cfg["obs_groups"]["actor"]
    flat = torch.cat([obs[g] for g in groups], dim=-1).cpu()
    scripted = torch.jit.load(str(paths["torchscript"]))
    with torch.inference_mode():
        expected = loaded.policy(obs).cpu()
        jit_err = float((scripted(flat) - expected).abs().max())
    import onnxruntime

    session = onnxruntime.InferenceSession(str(paths["onnx"]), providers=["CPUExecutionProvider"])
    # rsl_rl exports the ONNX graph for a batch of one observation
    onnx_out = np.concatenate([session.run(None, {"obs": row[None].numpy()})[0] for row in flat])
    onnx_err = float(np.abs(onnx_out - expected.numpy()).max())
    if jit_err > 1e-5 or onnx_err > 1e-4:
        raise RuntimeError(f"exported policy differs from the loaded one (TorchScript {jit_err:.2e}, "
                           f"ONNX {onnx_err:.2e}); the export is not usable")
    return paths
