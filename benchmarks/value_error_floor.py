"""How much of a policy's value error (the paper's Table II figure) is return noise that no critic can remove.

Each of --falls falls is rolled out --repeats times with the training's sampled actions and observation noise.
The falls and their model randomisation are identical across the repeats, so every repeat of a fall starts in the
same state, where the critic gives it one value V. The discounted returns G from there differ only by the policy's
noise: their variance across the repeats is a floor under E[(V - G)^2] that no critic reaches. Printed: the value
error over all steps (Value/error's definition) and by time in the episode, and at the start its split into that
floor and the critic's own bias.

    python -m benchmarks.value_error_floor [--checkpoint resources/policies/alma_recover/model.pt]
        [--falls 256] [--repeats 8] [--seed 7]
"""

from __future__ import annotations

import argparse

import torch

from legged_fall.playback import load_policy
from rsl_rl_ext.value_error import discount_matrix

TASK = "alma_recover"


def rollouts(loaded, seed: int, repeats: int) -> dict[str, torch.Tensor]:
    """(repeats, T, falls) values and rewards of sampled-action episodes from the same falls."""
    env, alg = loaded.env, loaded.runner.alg
    steps = int(env.max_episode_length)
    values = torch.zeros(repeats, steps, env.num_envs)
    rewards = torch.zeros(repeats, steps, env.num_envs)
    with torch.inference_mode():
        for k in range(repeats):
            torch.manual_seed(k)
            env.reseed(seed)
            obs = env.reset()
            for t in range(steps):
                values[k, t] = alg.critic(obs).squeeze(-1)
                obs, reward, _, _ = env.step(alg.actor(obs, stochastic_output=True))
                rewards[k, t] = reward
    return {"values": values, "rewards": rewards}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", default="resources/policies/alma_recover/model.pt")
    parser.add_argument("--falls", type=int, default=256)
    parser.add_argument("--repeats", type=int, default=8)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args(argv)
    if args.repeats < 2:
        parser.error("--repeats must be at least 2: the floor is a variance across repeats")

    loaded = load_policy(TASK, args.checkpoint, num_envs=args.falls, noise=True)
    gamma = float(loaded.runner.alg.gamma)
    run = rollouts(loaded, args.seed, args.repeats)
    values, dt = run["values"], loaded.env.dt
    steps = values.shape[1]
    returns = torch.einsum("kt,rkf->rtf", discount_matrix(steps, gamma), run["rewards"])
    sq = (values - returns) ** 2

    print(f"{args.falls} falls of seed {args.seed} x {args.repeats} sampled rollouts, {args.checkpoint}; "
          f"gamma {gamma}, rewards as trained (return_scale {loaded.env.cfg.rewards.return_scale})")
    print(f"undiscounted episode return: mean {float(run['rewards'].sum(1).mean()):.2f}; "
          f"discounted return from the start: mean {float(returns[:, 0].mean()):.2f}")
    print(f"value error over all steps (Value/error): {float(sq.mean()):.4f}")
    edges = list(range(0, steps + 1, int(round(1.0 / dt))))
    print("value error by time in the episode: " + ", ".join(
        f"{a * dt:.0f}-{b * dt:.0f} s {float(sq[:, a:b].mean()):.4f}" for a, b in zip(edges[:-1], edges[1:])))

    v0, g0 = values[:, 0], returns[:, 0]  # (repeats, falls)
    noise = g0.var(dim=0, unbiased=True)
    # (V - mean G)^2 still holds noise / repeats of the noise; what is left estimates the critic's squared bias
    bias = (v0[0] - g0.mean(dim=0)) ** 2 - noise / args.repeats
    print(f"at the start (one critic value per fall: largest difference across repeats "
          f"{float((v0[1:] - v0[0]).abs().max()):.1e}): value error {float(((v0 - g0) ** 2).mean()):.4f} = return "
          f"noise {float(noise.mean()):.4f} (the variance across repeats: no critic removes it) + the critic's "
          f"squared bias {float(bias.mean()):.4f}; return std across repeats {float(noise.sqrt().mean()):.2f}")


if __name__ == "__main__":
    main()
