"""A recipe's stages (train.runner.stages): config fields set after given checkpoints, as a resume with them would."""

from __future__ import annotations

import copy

from legged_fall.configs.base_config import BaseConfig, ConfigKeyError, set_fields

# the run's length is fixed when it starts, and a stage cannot re-plan the stages
NOT_SET_BY_A_STAGE = ("train.runner.max_iterations", "train.runner.stages")


def apply_stage(env_cfg: BaseConfig, train_cfg: BaseConfig, stage: dict) -> None:
    """Set a stage's fields (dotted paths from the env or train root) on the configs."""
    barred = sorted(set(stage["set"]) & set(NOT_SET_BY_A_STAGE))
    if barred:
        raise ConfigKeyError(f"{barred} cannot be set by a stage: {', '.join(NOT_SET_BY_A_STAGE)} are the run's")
    set_fields({"env": env_cfg, "train": train_cfg}, stage["set"])


def check_stages(env_cfg: BaseConfig, train_cfg: BaseConfig) -> None:
    """Raise ValueError for a malformed stage or one that sets an unknown field, before any training: a typo must not
    stop a run hours in, at its stage."""
    env, train = copy.deepcopy(env_cfg), copy.deepcopy(train_cfg)
    previous = -1
    for i, stage in enumerate(train_cfg.runner.stages):
        where = f"train.runner.stages[{i}]"
        if not (isinstance(stage, dict) and set(stage) == {"after_iteration", "set"}
                and isinstance(stage["set"], dict)):
            raise ValueError(f"{where} is {stage!r}; a stage is {{'after_iteration': <int>, 'set': "
                             f"{{'env.<field>' or 'train.<field>': <value>}}}}")
        after = stage["after_iteration"]
        if isinstance(after, bool) or not isinstance(after, int) or after <= previous:
            raise ValueError(f"{where}.after_iteration is {after!r}; it must be an int above the stage before's "
                             f"({previous}): stages run in the order of their iterations")
        try:
            apply_stage(env, train, stage)
        except ConfigKeyError as err:
            raise ValueError(f"{where}: {err}") from err
        previous = after


def stage_after(train_cfg: BaseConfig, iteration: int) -> dict | None:
    """The stage that trains on from model_<iteration>.pt, if one does."""
    return next((s for s in train_cfg.runner.stages if s["after_iteration"] == iteration), None)


def segment_end(train_cfg: BaseConfig, first: int, end: int) -> int:
    """The iteration (exclusive) at which the process training iterations first.. stops for its next stage, or end."""
    starts = [s["after_iteration"] + 1 for s in train_cfg.runner.stages if first < s["after_iteration"] + 1 < end]
    return min(starts, default=end)
