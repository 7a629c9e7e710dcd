"""The real chain for the page's browser tests: the simulated suit (``hapsuit._core.sim_suit``, its
nine boards on UDP in the wire format) streaming to the live pipeline (``LivePipeline``, the
simulated Baxter), served by the dashboard, all on one scaled clock. Prints the dashboard's URLs
on its first line, the operator's then a viewer's (each with its token); starts the pipeline and
the suit at the first line read from stdin (so the page sees the whole protocol), then serves
until stdin closes.

Usage: live_server.py OUT_DIR [CLOCK_SCALE [MAX_POSE_MISFIT_DEG]]   (recordings and calibrations go
in OUT_DIR; a strict misfit limit makes the calibration refuse a pose)"""

import os
import sys
import threading
from pathlib import Path

from hapsuit import _core
from hapsuit.commands.demo import scene_objects
from hapsuit.dashboard import Dashboard
from hapsuit.dashboard.live_source import LiveSource
from hapsuit.robots.model import assets_dir, baxter_urdf_path, read_urdf

SEED = 1


def main(out: Path, clock_scale: float, max_pose_misfit_deg: float | None) -> None:
    key = os.urandom(32)
    urdf = read_urdf(baxter_urdf_path())
    scene = assets_dir() / "scenes" / "pick_place.toml"
    pipe = _core.LivePipeline(urdf, key, port=0, clock_scale=clock_scale, objects=scene_objects(scene),
                              lengths_m=_core.sim_suit_subject_lengths(SEED), host="127.0.0.1",
                              max_pose_misfit_deg=max_pose_misfit_deg)
    dash = Dashboard(LiveSource(pipe, record_dir=out / "recordings", calibration_dir=out / "calibrations"), port=0,
                     viewers=True)
    handle = dash.start_in_thread()
    print(dash.url, dash.viewer_url, flush=True)
    sys.stdin.readline()
    pipe.start(None)
    suit = threading.Thread(target=_core.sim_suit, daemon=True, kwargs=dict(
        host="127.0.0.1", port=pipe.port, key=key, scene_toml=scene.read_text(), urdf_text=urdf, seed=SEED,
        clock_scale=clock_scale))
    suit.start()
    sys.stdin.read()
    handle.stop()
    pipe.stop()


if __name__ == "__main__":
    main(Path(sys.argv[1]), float(sys.argv[2]) if len(sys.argv) > 2 else 4.0,
         float(sys.argv[3]) if len(sys.argv) > 3 else None)
