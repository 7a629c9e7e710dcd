"""A skill run for the page's browser test (``hapsuit pbd run --dashboard``'s wiring): the small
skill of python/tests/test_pbd_gate.py, with a long transport, played on the simulated Baxter in
real time through the SkillGate and served by the dashboard (hapsuit.pbd.dashboard.SkillSource).
Prints the dashboard's URLs on its first line, the operator's then a viewer's (each with its
token); runs the skill at the first line read from stdin, then serves until stdin closes.

Usage: skill_server.py OUT_DIR [TRANSPORT_S]   (OUT_DIR is unused; the browser helper passes it)"""

import sys
import threading
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python" / "tests"))
from test_pbd_gate import OBJECT_XY, TARGET_XY, CountingRobot, small_skill  # noqa: E402

from hapsuit.dashboard import Dashboard  # noqa: E402
from hapsuit.pbd.dashboard import SkillSource  # noqa: E402
from hapsuit.pbd.execute import run_skill  # noqa: E402
from hapsuit.pbd.gate import SkillGate  # noqa: E402


def main(transport_s: float) -> None:
    robot = CountingRobot()
    gate = SkillGate(robot, "right")
    gate.command({"name": "engage", "side": "right"})
    source = SkillSource(robot, gate, "small-skill.json", OBJECT_XY, TARGET_XY)
    dash = Dashboard(source, port=0, viewers=True)
    handle = dash.start_in_thread()
    print(dash.url, dash.viewer_url, flush=True)
    sys.stdin.readline()
    run = threading.Thread(target=run_skill, daemon=True, args=(small_skill(transport_s), robot, OBJECT_XY, TARGET_XY,
                                                                robot.table_z_m),
                           kwargs=dict(gate=gate, monitor=source, realtime=True))
    run.start()
    sys.stdin.read()
    handle.stop()


if __name__ == "__main__":
    main(float(sys.argv[2]) if len(sys.argv) > 2 else 8.0)
