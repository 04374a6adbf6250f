"""The episodes in flight: the per-env state a resumed training needs to go on exactly where its run stopped."""

from __future__ import annotations

import torch


class InFlightMismatch(ValueError):
    """Saved episodes that do not fit the env they are loaded into (other num_envs, drive models or configs)."""


def snapshot(value, like=None):
    """A copy of a state value (tensor, nested dict of them, or a Python scalar) that later steps cannot change, on
    the devices of `like` (a value of the same structure) when given."""
    if torch.is_tensor(value):
        return value.detach().clone().to(like.device if like is not None else value.device)
    if isinstance(value, dict):
        return {k: snapshot(v, None if like is None else like[k]) for k, v in value.items()}
    return value


def check_fits(saved, current, where: str = "episodes") -> None:
    """Raise InFlightMismatch naming the first field of saved whose kind, keys, shape or dtype differ from current."""
    if torch.is_tensor(current):
        if not torch.is_tensor(saved) or saved.shape != current.shape or saved.dtype != current.dtype:
            got = f"{tuple(saved.shape)} {saved.dtype}" if torch.is_tensor(saved) else type(saved).__name__
            raise InFlightMismatch(f"{where} is {got} in the checkpoint but {tuple(current.shape)} {current.dtype} "
                                   f"in this env")
    elif isinstance(current, dict):
        if not isinstance(saved, dict) or saved.keys() != current.keys():
            raise InFlightMismatch(f"{where} holds {sorted(saved) if isinstance(saved, dict) else saved!r} in the "
                                   f"checkpoint but {sorted(current)} in this env")
        for key in current:
            check_fits(saved[key], current[key], f"{where}.{key}")
    elif type(saved) is not type(current):
        raise InFlightMismatch(f"{where} is a {type(saved).__name__} in the checkpoint but a "
                               f"{type(current).__name__} in this env")


class InFlight:
    """Saves and restores the attributes named in `in_flight`: what the coming steps read of the steps before."""

    in_flight: tuple[str, ...] = ()

    def in_flight_state(self) -> dict:
        return {name: snapshot(getattr(self, name)) for name in self.in_flight}

    def load_in_flight_state(self, state: dict) -> None:
        """Restore in_flight_state()'s values; the caller check_fits the whole state first (FallRecoveryEnv does), so
        that a failed load leaves no half-restored env."""
        for name in self.in_flight:
            setattr(self, name, snapshot(state[name], getattr(self, name)))
