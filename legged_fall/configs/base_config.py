"""Nested configuration classes in the legged_gym manner: a task subclasses and overrides any field."""

from __future__ import annotations

import copy
import difflib
import inspect
from typing import Any

import yaml


class ConfigDefinitionError(TypeError):
    """A config subclass names a field its base does not define, or redefines a section without its base."""


class BaseConfig:
    """Instantiates its nested classes recursively, so that each config object owns its own fields.

    A subclass of a config is checked when it is defined: every field it sets must exist in its base
    (a misspelt name would otherwise be a silent no-op), and a section it redefines must subclass the
    base's section (`class rewards(Base.rewards):`), or it would drop every field the base defines there.
    A section that sets `_open = True` (such as reward scales) may gain new fields.
    """

    def __init__(self) -> None:
        _instantiate_members(self)

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        base = cls.__mro__[1]
        if base is not BaseConfig:
            _check_against_base(cls, base, cls.__name__)


def _check_against_base(cls: type, base: type, path: str) -> None:
    """Raise ConfigDefinitionError for a field of cls that base lacks or a section that does not extend base's."""
    for name, value in vars(cls).items():
        if name.startswith("_") or (callable(value) and not inspect.isclass(value)):
            continue
        if not hasattr(base, name):
            if getattr(base, "_open", False):
                continue
            known = [k for k in dir(base) if not k.startswith("_")]
            close = difflib.get_close_matches(name, known, n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(close)}?" if close else f"; {base.__qualname__} defines {known}"
            raise ConfigDefinitionError(f"{path}.{name} is not a field of {base.__qualname__}{hint}")
        inherited = getattr(base, name)
        if inspect.isclass(inherited):
            if not (inspect.isclass(value) and issubclass(value, inherited)):
                raise ConfigDefinitionError(
                    f"{path}.{name} redefines the section {inherited.__qualname__} without extending it: write "
                    f"`class {name}({inherited.__qualname__}):` so that its other fields are kept")
            _check_against_base(value, inherited, f"{path}.{name}")


def _instantiate_members(obj: object) -> None:
    for name in dir(obj):
        if name.startswith("_"):
            continue
        value = getattr(obj, name)
        if inspect.isclass(value):
            member = value()
            setattr(obj, name, member)
            _instantiate_members(member)
        elif isinstance(value, (list, dict)):
            setattr(obj, name, copy.deepcopy(value))  # class-level mutables must not be shared


def _fields(obj: object) -> dict[str, Any]:
    return {k: getattr(obj, k) for k in dir(obj) if not k.startswith("_") and not callable(getattr(obj, k))}


def _is_node(value: Any) -> bool:
    return not isinstance(value, (int, float, str, bool, list, tuple, dict, type(None)))


def to_dict(cfg: object) -> dict[str, Any]:
    """Plain nested dict of a config object (for YAML, checkpoints and rsl_rl)."""
    out = {}
    for key, value in _fields(cfg).items():
        plain = list(value) if isinstance(value, tuple) else value
        out[key] = to_dict(value) if _is_node(value) else copy.deepcopy(plain)
    return out


def flat_keys(cfg: object, prefix: str = "") -> list[str]:
    """Every dotted field path of a config, for override checks and error hints."""
    keys = []
    for key, value in _fields(cfg).items():
        path = f"{prefix}{key}"
        if _is_node(value):
            keys.extend(flat_keys(value, path + "."))
        else:
            keys.append(path)
            if isinstance(value, dict):
                keys.extend(f"{path}.{k}" for k in value)
    return keys


class ConfigKeyError(KeyError):
    """An override or a loaded config names a field that does not exist."""

    def __str__(self) -> str:
        return str(self.args[0])


def set_field(cfg: object, path: str, value: Any, root: str = "") -> None:
    """Set the dotted field path of cfg to value; an unknown path raises with the closest valid names."""
    node: Any = cfg
    parts = path.split(".")
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        exists = part in node if isinstance(node, dict) else (not part.startswith("_") and hasattr(node, part))
        if not exists:
            valid = [f"{root}{k}" for k in flat_keys(cfg)]
            close = difflib.get_close_matches(f"{root}{path}", valid, n=5, cutoff=0.5)
            if close:
                hint = f" Did you mean: {', '.join(close)}?"
            else:
                hint = f" Valid keys start with: {root}{_first_level(cfg)}"
            raise ConfigKeyError(f"unknown config key '{root}{path}'.{hint}")
        if last:
            if isinstance(node, dict):
                node[part] = value
            else:
                if _is_node(getattr(node, part)):
                    raise ConfigKeyError(f"'{root}{path}' is a config section, not a field; set one of its fields")
                setattr(node, part, value)
        else:
            node = node[part] if isinstance(node, dict) else getattr(node, part)


def _first_level(cfg: object) -> str:
    return "{" + ", ".join(sorted(_fields(cfg))) + "}"


def update_from_dict(cfg: object, values: dict[str, Any], root: str = "") -> None:
    """Write a nested dict (as saved by to_dict) back into a config object."""
    for key, value in values.items():
        current = getattr(cfg, key, None)
        if isinstance(value, dict) and current is not None and _is_node(current):
            update_from_dict(current, value, f"{root}{key}.")
        else:
            set_field(cfg, key, value, root)


def missing_from(saved: dict[str, Any], fields: dict[str, Any]) -> dict[str, Any]:
    """The entries of fields (dotted path: value) whose path the saved nested dict lacks."""
    def has(path: str) -> bool:
        node: Any = saved
        for part in path.split("."):
            if not isinstance(node, dict) or part not in node:
                return False
            node = node[part]
        return True

    return {path: copy.deepcopy(value) for path, value in fields.items() if not has(path)}


def set_fields(cfgs: dict[str, object], fields: dict[str, Any]) -> None:
    """Set fields given as dotted paths from a root of cfgs ('env.rewards.scales.base_height': 300)."""
    for path, value in fields.items():
        root, _, rest = path.partition(".")
        if root not in cfgs or not rest:
            raise ConfigKeyError(f"'{path}' must start with one of {sorted(cfgs)} followed by a field, e.g. "
                                 f"env.rewards.scales.base_height")
        set_field(cfgs[root], rest, copy.deepcopy(value), root=f"{root}.")


def apply_overrides(cfgs: dict[str, object], overrides: list[str]) -> None:
    """Apply 'env.rewards.scales.base_height=300'-style overrides; values are parsed as YAML."""
    for item in overrides:
        if "=" not in item:
            raise ValueError(f"override '{item}' must look like section.field=value, e.g. env.env.num_envs=64")
        path, raw = item.split("=", 1)
        set_fields(cfgs, {path.strip(): parse_override_value(raw)})  # checks the root


def parse_override_value(raw: str) -> Any:
    """An override's value as YAML, and also as Python writes numbers and None: 1e-5, None, [1e-5, 2].

    YAML 1.1 reads 1e-5 (no dot) and None as strings, which then fail deep inside torch or rsl-rl-lib.
    """
    return _python_scalars(yaml.safe_load(raw))


def _python_scalars(value: Any) -> Any:
    if isinstance(value, list):
        return [_python_scalars(v) for v in value]
    if isinstance(value, dict):
        return {k: _python_scalars(v) for k, v in value.items()}
    if value == "None":
        return None
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def save_yaml(cfg: object, path: str) -> None:
    with open(path, "w") as f:
        yaml.safe_dump(to_dict(cfg), f, sort_keys=False)
