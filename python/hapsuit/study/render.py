"""Pictures of a trial from MuJoCo's own offscreen renderer (headless through EGL: set
``MUJOCO_GL=egl``; OSMesa is not installed here): the scene seen from beside the operator."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco  # noqa: E402  (after MUJOCO_GL: the renderer's back end is chosen at import)


def frame(model: mujoco.MjModel, data: mujoco.MjData, width: int = 480, height: int = 360) -> np.ndarray:
    """One RGB image (height × width × 3) of the table, the objects and Baxter's arms."""
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (0.65, -0.45, -0.2)
    cam.distance, cam.azimuth, cam.elevation = 1.9, -40.0, -25.0
    with mujoco.Renderer(model, height, width) as r:
        r.update_scene(data, camera=cam)
        return r.render()


def save_frames(frames: list[np.ndarray], path: Path) -> None:
    """The frames side by side as one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(Path(path), np.hstack(frames))
