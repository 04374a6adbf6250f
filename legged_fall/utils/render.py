"""Offscreen MuJoCo rendering with a camera that follows the robot, and MP4 writing."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def use_headless_gl() -> None:
    """Pick Mesa's EGL (renders on the CPU) when there is no display; must run before mujoco is imported."""
    if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
        os.environ["MUJOCO_GL"] = "egl"


class TrackingRenderer:
    """Renders one environment of a BatchedSim from a camera that tracks the base."""

    def __init__(self, sim, env_id: int = 0, width: int = 640, height: int = 360, distance: float = 3.0) -> None:
        import mujoco

        self.sim = sim
        self.env_id = env_id
        try:
            self.renderer = mujoco.Renderer(sim.model, height, width)
        except Exception as err:
            raise RuntimeError(
                f"offscreen rendering failed ({err}). On a headless CPU machine install Mesa's EGL "
                f"(apt-get install libegl-mesa0 libgl1-mesa-dri) or set MUJOCO_GL=osmesa with libosmesa6."
            ) from err
        self.data = mujoco.MjData(sim.model)
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        self.camera.trackbodyid = sim.model.body("base").id
        self.camera.distance = distance
        self.camera.elevation = -20.0
        self.camera.azimuth = 135.0

    def render(self) -> np.ndarray:
        self.sim.get_data(self.env_id, self.data)
        self.renderer.update_scene(self.data, camera=self.camera)
        return self.renderer.render().copy()

    def close(self) -> None:
        self.renderer.close()


def write_mp4(frames: list[np.ndarray], path: Path, fps: float) -> Path:
    """Write frames as an H.264 MP4 through the ffmpeg binary that imageio-ffmpeg ships."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".partial.mp4")
    with imageio.get_writer(tmp, fps=fps, codec="libx264", quality=7, macro_block_size=8) as writer:
        for frame in frames:
            writer.append_data(frame)
    tmp.replace(path)
    return path
