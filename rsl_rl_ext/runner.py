"""rsl_rl's OnPolicyRunner, extended with task-aware checkpoints."""

from __future__ import annotations

import os

from rsl_rl.env import VecEnv
from rsl_rl.runners import OnPolicyRunner

from rsl_rl_ext.checkpoint import read_checkpoint


class FallRunner(OnPolicyRunner):
    """Stores the task name and the resolved env and train configs inside every checkpoint."""

    def __init__(self, env: VecEnv, train_cfg: dict, log_dir: str | None, device: str, task: str,
                 env_cfg: dict) -> None:
        self.task = task
        self.env_cfg_dict = env_cfg
        super().__init__(env, train_cfg, log_dir=log_dir, device=device)

    def save(self, path: str, infos: dict | None = None) -> None:
        infos = {**(infos or {}), "task": self.task, "env_cfg": self.env_cfg_dict, "train_cfg": self.cfg}
        tmp = f"{path}.tmp"
        super().save(tmp, infos)
        os.replace(tmp, path)  # never leave a half-written checkpoint behind

    def load(self, path: str, load_cfg: dict | None = None, strict: bool = True,
             map_location: str | None = None) -> dict:
        read_checkpoint(path, expected_task=self.task, map_location=map_location or "cpu")
        return super().load(path, load_cfg, strict, map_location)
