"""The one task registry: task name -> (env class, env config class, train config class)."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any

from legged_fall.configs.alma_recover import BEFORE_FIELD_EXISTED
from legged_fall.configs.base_config import (
    BaseConfig,
    apply_overrides,
    missing_from,
    set_fields,
    to_dict,
    update_from_dict,
)


@dataclass(frozen=True)
class Task:
    env_class: type
    env_cfg_class: type[BaseConfig]
    train_cfg_class: type[BaseConfig]


class UnknownTaskError(KeyError):
    def __str__(self) -> str:
        return str(self.args[0])


_TASKS: dict[str, Task] = {}


def register(name: str, env_class: type, env_cfg_class: type[BaseConfig], train_cfg_class: type[BaseConfig]) -> None:
    if name in _TASKS:
        raise ValueError(f"task '{name}' is already registered")
    _TASKS[name] = Task(env_class, env_cfg_class, train_cfg_class)


def task_names() -> list[str]:
    return sorted(_TASKS)


def get_task(name: str) -> Task:
    if name not in _TASKS:
        close = difflib.get_close_matches(name, _TASKS, n=3)
        hint = f" Did you mean {', '.join(close)}?" if close else ""
        raise UnknownTaskError(f"unknown task '{name}'.{hint} Registered tasks: {', '.join(task_names())}")
    return _TASKS[name]


def make_cfgs(name: str, overrides: list[str] | None = None, fields: dict[str, Any] | None = None
              ) -> tuple[BaseConfig, BaseConfig]:
    """Fresh env and train configs of a task with fields (dotted path from the env or train root: value) and then
    the overrides applied."""
    task = get_task(name)
    cfgs = {"env": task.env_cfg_class(), "train": task.train_cfg_class()}
    set_fields(cfgs, fields or {})
    apply_overrides(cfgs, overrides or [])
    return cfgs["env"], cfgs["train"]


def train_sections(saved: dict[str, Any], train_cfg: BaseConfig) -> dict[str, Any]:
    """A checkpoint's rsl-rl-lib train dict (training.rsl_rl_cfg's output) back in the sections of train_cfg; the
    keys rsl-rl-lib adds itself (multi_gpu) are dropped."""
    known = to_dict(train_cfg)
    sections = {k: v for k, v in saved.items() if k in known and k != "runner"}
    sections["runner"] = {k: v for k, v in saved.items() if k in known["runner"]}
    return sections


def make_cfgs_as_trained(name: str, saved_env_cfg: dict[str, Any], saved_train_cfg: dict[str, Any] | None = None
                         ) -> tuple[BaseConfig, BaseConfig]:
    """The task's configs with a checkpoint's saved env config (and rsl-rl-lib train dict, when given) on them; a
    field they predate takes the value it was trained with (BEFORE_FIELD_EXISTED), not today's default."""
    task = get_task(name)
    saved = {"env": saved_env_cfg}
    if saved_train_cfg is not None:
        saved["train"] = train_sections(saved_train_cfg, task.train_cfg_class())
    before = {path: value for path, value in missing_from(saved, BEFORE_FIELD_EXISTED).items()
              if path.partition(".")[0] in saved}
    env_cfg, train_cfg = make_cfgs(name, fields=before)
    update_from_dict(env_cfg, saved["env"], root="env.")
    if "train" in saved:
        update_from_dict(train_cfg, saved["train"], root="train.")
    return env_cfg, train_cfg


def make_env(name: str, env_cfg: BaseConfig, device: str = "cpu", seed: int = 0):
    return get_task(name).env_class(env_cfg, device=device, seed=seed)
