"""rsl_rl's PPO, extended to report the paper's value error and to train the critic at its own learning rate."""

from __future__ import annotations

import math
from collections.abc import Callable

import torch
from rsl_rl.algorithms import PPO
from tensordict import TensorDict

from rsl_rl_ext.symmetry import SharedForwardSymmetry
from rsl_rl_ext.value_error import EpisodeValueError


class FixedRateGroupsAdam(torch.optim.Adam):
    """Adam whose param groups with a "fixed_lr" keep that rate, whatever the adaptive schedule writes into them."""

    def step(self, closure: Callable[[], float] | None = None) -> float | None:
        for group in self.param_groups:
            if group.get("fixed_lr") is not None:
                group["lr"] = group["fixed_lr"]
        return super().step(closure)

    def load_state_dict(self, state_dict: dict) -> None:
        """Load the moments and the rates, but keep the fixed rates of this optimiser's config.

        torch restores each group's saved settings, so a resumed run would silently keep the checkpoint's rate.
        """
        fixed = [group.get("fixed_lr") for group in self.param_groups]
        super().load_state_dict(state_dict)
        for group, rate in zip(self.param_groups, fixed):
            group["fixed_lr"] = rate


class FallPPO(PPO):
    """PPO whose env steps also feed an EpisodeValueError (logged as Value/error).

    With critic_learning_rate set, the critic trains at that fixed rate and the adaptive KL schedule drives the
    actor's rate alone. rsl-rl-lib shares one rate: on this task the actor's KL holds it at 1e-5-3e-5, which
    starves the critic of the time-based returns it must track.

    With action_std_cap ({"max": std, "from_iteration": i}), the action distribution's std is clamped to at most
    max from iteration i on; the runner tells it the iteration it resumes at.

    With schedule "fixed", the actor trains at the config's learning_rate also after a resume; rsl-rl-lib would keep
    the rate the checkpoint's optimiser saved (where an adaptive schedule may have left it).

    With mask_disabled_actions, the actions an env reports as without effect (extras["actuated"] == 0: the
    drives were off) get zero advantage, so they do not enter the policy loss; the critic still learns their values.

    With stillness_loss ({"coef": c, "max_pairs": n}), every minibatch's gradient also holds that of c times the mean
    distance between the mean actions of consecutive states the env reports as standing (extras["standing"]), on up
    to n such pairs of the rollout: at the std's 0.7 cap the sampled actions' noise moves a standing robot's fastest
    joint at 7 rad/s (median; benchmarks/noise_stillness.py), 700 times the success test's 0.01 rad/s, so the returns
    cannot tell a mean action that holds still from one that creeps (the temporal term of Mysore et al. 2021's CAPS,
    on the states where the task asks for rest).
    """

    value_error: EpisodeValueError | None = None

    def __init__(self, *args, critic_learning_rate: float | None = None, mask_disabled_actions: bool = False,
                 action_std_cap: dict | None = None, stillness_loss: dict | None = None, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.config_learning_rate = self.learning_rate
        if self.symmetry is not None:
            self.symmetry = SharedForwardSymmetry(**kwargs["symmetry_cfg"])
        self.action_std_cap = action_std_cap
        if action_std_cap is not None:
            distribution = getattr(self.actor, "distribution", None)
            if not hasattr(distribution, "std_range"):
                raise ValueError("algorithm.action_std_cap needs an actor with a Gaussian distribution (std_range); "
                                 "set it to None for others")
            self.uncapped_std_max = float(distribution.std_range[1])
        self.start_iteration(0)
        self.critic_learning_rate = critic_learning_rate
        self.mask_disabled_actions = mask_disabled_actions
        self.actuated: torch.Tensor | None = None  # (T, N, 1) whether each stored action acted
        if critic_learning_rate is not None:
            if not isinstance(self.optimizer, torch.optim.Adam):
                raise ValueError("algorithm.critic_learning_rate needs optimizer='adam'; set it to None for others")
            self.optimizer = FixedRateGroupsAdam(
                [{"params": self.actor.parameters()},
                 {"params": self.critic.parameters(), "fixed_lr": critic_learning_rate}],
                lr=self.learning_rate,
            )
        self.stillness_loss = stillness_loss
        self.standing: torch.Tensor | None = None  # (T, N) whether each stored step ended standing
        self.stillness_pairs: torch.Tensor | None = None  # (P, 2) rollout (step, env) of each pair's first state
        self.stillness_losses: list[float] = []
        if stillness_loss is not None:
            self.optimizer.register_step_pre_hook(self._add_stillness_gradient)

    def start_iteration(self, iteration: int) -> None:
        """Set the iteration about to be collected; from action_std_cap's iteration on, its cap holds."""
        self.iteration = iteration
        cap = self.action_std_cap
        if cap is None:
            return
        std_max = float(cap["max"]) if iteration >= cap["from_iteration"] else self.uncapped_std_max
        distribution = self.actor.distribution
        distribution.std_range[1] = std_max
        distribution.log_std_range[1] = math.log(std_max)

    def load(self, loaded_dict: dict, load_cfg: dict | None, strict: bool) -> bool:
        """Load as rsl-rl-lib does; a fixed schedule then sets the config's rate back on the actor."""
        load_iteration = super().load(loaded_dict, load_cfg, strict)
        if self.schedule == "fixed":
            self.learning_rate = self.config_learning_rate
            for group in self.optimizer.param_groups:
                if group.get("fixed_lr") is None:
                    group["lr"] = self.learning_rate
        return load_iteration

    def update(self) -> dict[str, float]:
        if self.stillness_loss is not None:
            self.stillness_pairs = self.standing_pairs()
            self.stillness_losses = []
        losses = super().update()
        if self.stillness_loss is not None:
            losses["stillness"] = sum(self.stillness_losses) / max(len(self.stillness_losses), 1)
            self.stillness_pairs = None
        self.start_iteration(self.iteration + 1)
        return losses

    def standing_pairs(self) -> torch.Tensor:
        """(P, 2) rollout (step, env) of each pair (t, t + 1) within one episode whose step t ended standing, so that
        state t + 1 stands too."""
        standing = self.standing[:-1] * (1.0 - self.storage.dones[:-1].squeeze(-1))
        return standing.nonzero()

    def _add_stillness_gradient(self, optimizer: torch.optim.Optimizer, args: tuple, kwargs: dict) -> None:
        """Before each of PPO's optimiser steps, add the stillness loss's gradient to the actor's."""
        pairs = self.stillness_pairs
        if pairs is None or len(pairs) == 0:
            return
        n = int(self.stillness_loss["max_pairs"])
        if len(pairs) > n:
            pairs = pairs[torch.randperm(len(pairs), device=pairs.device)[:n]]
        step, env = pairs[:, 0], pairs[:, 1]
        obs = self.storage.observations
        with torch.enable_grad():
            now, after = self.actor(obs[step, env]), self.actor(obs[step + 1, env])
            distance = ((after - now).square().sum(dim=-1) + 1e-12).sqrt()  # its gradient stays finite at rest
            loss = float(self.stillness_loss["coef"]) * distance.mean()
            loss.backward()
        self.stillness_losses.append(float(loss.detach()))

    def process_env_step(
        self, obs: TensorDict, rewards: torch.Tensor, dones: torch.Tensor, extras: dict
    ) -> None:
        if self.value_error is None:
            self.value_error = EpisodeValueError(rewards.shape[0], self.gamma, self.device)
        values = self.transition.values.squeeze(-1)
        truncated = extras.get("time_outs")
        error = self.value_error.add(values, rewards, dones, None if truncated is None else truncated.to(self.device))
        if error is not None:
            extras.setdefault("log", {})["Value/error"] = error
        if self.stillness_loss is not None:
            if "standing" not in extras:
                raise KeyError("algorithm.stillness_loss needs the env to report extras['standing']")
            if self.standing is None:
                self.standing = torch.zeros_like(self.storage.rewards.squeeze(-1))
            self.standing[self.storage.step] = extras["standing"].to(self.device)
        if self.mask_disabled_actions:
            if "actuated" not in extras:
                raise KeyError("algorithm.mask_disabled_actions needs the env to report extras['actuated']")
            if self.actuated is None:
                self.actuated = torch.ones_like(self.storage.rewards)
            self.actuated[self.storage.step] = extras["actuated"].to(self.device).view(-1, 1)
        super().process_env_step(obs, rewards, dones, extras)

    def compute_returns(self, obs: TensorDict) -> None:
        super().compute_returns(obs)
        if self.mask_disabled_actions:
            self.storage.advantages *= self.actuated
