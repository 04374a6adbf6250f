"""Where a policy explores: the std its actions would be sampled with, by phase of the fall, on its mean-action path.

On the given falls (no observation noise, mean actions, as evaluate.py), the actor's std in each state is read beside
its mean action, and averaged over the steps of each phase (PHASES: drives off; on the ground; the base above the
success height before the task window and in it), also per drive group. A state-independent std (rsl-rl-lib's
GaussianDistribution) gives one number everywhere; a state-dependent one (rsl_rl_ext.state_dependent_std) shows
whether the policy has learnt to stop exploring where it stands, which the success test's 0.01 rad/s asks.

    python -m benchmarks.action_std_by_state [--checkpoint resources/policies/alma_recover/model.pt]
        [--episodes 256] [--seed 7]
"""

from __future__ import annotations

import torch
from tensordict import TensorDict

from benchmarks.common import episode_peaks, parse_and_load, policy_analysis_parser
from legged_fall.evaluation.controllers import PolicyController

PHASES = ("drives off", "drives on, base below the success height", "base above it, before the task window",
          "base above it, in the task window")


class StdLoggingController(PolicyController):
    """The policy's mean action; records the std it would sample with and the state it acts in."""

    def __init__(self, policy: torch.nn.Module) -> None:
        super().__init__(policy)
        self.std: list[torch.Tensor] = []
        self.phase: list[torch.Tensor] = []  # an index into PHASES

    def act(self, env, obs: TensorDict) -> torch.Tensor:
        actions = self.policy(obs)
        self.policy(obs, stochastic_output=True)
        self.std.append(self.policy.output_std.expand_as(actions).cpu().clone())
        up = (env.base_height > env.cfg.success.min_base_height).long()
        phase = (1 + up + up * env.rewards.in_task_window().long()) * env.actuators_enabled.long()
        self.phase.append(phase.cpu())
        return actions


def main(argv: list[str] | None = None) -> None:
    parser = policy_analysis_parser(__doc__, episodes=256)
    args, loaded = parse_and_load(parser, argv)
    env = loaded.env
    controller = StdLoggingController(loaded.policy)
    episode_peaks(env, controller, args.seed)
    std, phase = torch.stack(controller.std), torch.stack(controller.phase)  # (steps, envs, actions), (steps, envs)
    print(f"{args.episodes} falls of seed {args.seed}, {args.checkpoint}: the actor's std, mean over the steps of each "
          f"phase (share of steps)")
    for k, name in enumerate(PHASES):
        steps = std[phase == k]
        if not len(steps):
            print(f"  {name}: no steps")
            continue
        groups = ", ".join(f"{g} {steps[:, env.robot.columns(g)].mean():.3f}" for g in env.robot.joint_groups)
        print(f"  {name} ({(phase == k).float().mean():.2f} of the steps): {steps.mean():.3f} ({groups})")


if __name__ == "__main__":
    main()
