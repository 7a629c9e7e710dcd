"""Pictures of a trial from MuJoCo's own offscreen renderer, headless through EGL: ``MUJOCO_GL=egl``
must be set before ``mujoco`` is first imported (``hapsuit study --render`` does; OSMesa is not
installed here, GLFW needs a display): the table, the object and Baxter's arms."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np


def frame(model: mujoco.MjModel, data: mujoco.MjData, width: int = 480, height: int = 360) -> np.ndarray:
    """One RGB image (height × width × 3) of the table, the objects and Baxter's arms."""
    cam = mujoco.MjvCamera()
    cam.lookat[:] = (0.65, -0.45, -0.2)
    cam.distance, cam.azimuth, cam.elevation = 1.8, 150.0, -30.0  # from in front, right of the robot
    with mujoco.Renderer(model, height, width) as r:
        r.update_scene(data, camera=cam)
        return r.render()


def save_frames(frames: list[np.ndarray], path: Path) -> None:
    """The frames side by side as one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.imsave(Path(path), np.hstack(frames))
