"""The one task registry: task name -> (env class, env config class, train config class)."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any

from legged_fall.configs.alma_recover import BEFORE_FIELD_EXISTED
from legged_fall.configs.base_config import BaseConfig, apply_overrides, missing_from, set_field, update_from_dict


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


def make_cfgs(name: str, overrides: list[str] | None = None, env_fields: dict[str, Any] | None = None
              ) -> tuple[BaseConfig, BaseConfig]:
    """Fresh env and train configs of a task with env_fields (dotted path: value) and then the overrides applied."""
    task = get_task(name)
    env_cfg, train_cfg = task.env_cfg_class(), task.train_cfg_class()
    for path, value in (env_fields or {}).items():
        set_field(env_cfg, path, value, root="env.")
    apply_overrides({"env": env_cfg, "train": train_cfg}, overrides or [])
    return env_cfg, train_cfg


def make_cfgs_as_trained(name: str, saved_env_cfg: dict[str, Any]) -> tuple[BaseConfig, BaseConfig]:
    """The task's configs with a checkpoint's saved env config on them; a field it predates takes the value it was
    trained with (BEFORE_FIELD_EXISTED), not today's default."""
    env_cfg, train_cfg = make_cfgs(name, env_fields=missing_from(saved_env_cfg, BEFORE_FIELD_EXISTED))
    update_from_dict(env_cfg, saved_env_cfg, root="env.")
    return env_cfg, train_cfg


def make_env(name: str, env_cfg: BaseConfig, device: str = "cpu", seed: int = 0):
    return get_task(name).env_class(env_cfg, device=device, seed=seed)
