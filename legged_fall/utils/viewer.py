"""MuJoCo's interactive viewer on environment 0 of a loaded policy (needs a display)."""

from __future__ import annotations

import time

import torch


def view(loaded) -> None:
    """Run the policy in real time and show env 0 until the window closes."""
    import mujoco.viewer

    env = loaded.env
    data = env.sim.get_data(0)
    obs = env.reset()
    with mujoco.viewer.launch_passive(env.sim.model, data) as viewer:
        while viewer.is_running():
            start = time.time()
            with torch.inference_mode():
                obs, *_ = env.step(loaded.policy(obs))
            env.sim.get_data(0, data)
            viewer.sync()
            time.sleep(max(0.0, env.dt - (time.time() - start)))
