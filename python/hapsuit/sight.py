"""What the simulated operator sees of the robot: the pipeline's snapshot of the simulated Baxter
(each arm's measured joints, the objects and which arm holds them) written as one line of JSON on
``hapsuit sim-suit --see-stdin``'s standard input (spec/sim-suit.md, "Sight"), as a person watching
the robot sees it."""

from __future__ import annotations

import json
import subprocess
import time

SIDES = ("left", "right")
# How often the operator looks [s of real time]: a glance every 50 ms, far quicker than it reacts
# (0.25-1 s), so what it sees when it decides is at most this old.
LOOK_PERIOD_S = 0.05


def robot_view(snapshot: dict) -> dict:
    """The robot as the operator sees it in a pipeline snapshot (``LivePipeline.snapshot()``)."""
    return {"q_rad": [snapshot["arms"][side].get("q_rad") for side in SIDES],
            "objects": [{"name": o["name"], "position_m": list(o["position_m"]), "held_by": o["held_by"]}
                        for o in snapshot["objects"]]}


class Eyes:
    """Shows `suit` (a ``hapsuit sim-suit --see-stdin`` process, stdin a text pipe) the robot of
    each snapshot given to `look`, at most every LOOK_PERIOD_S."""

    def __init__(self, suit: subprocess.Popen):
        self.suit = suit
        self.next_s = 0.0

    def look(self, snapshot: dict) -> None:
        now = time.monotonic()
        if now < self.next_s or self.suit.stdin is None or self.suit.stdin.closed:
            return
        self.next_s = now + LOOK_PERIOD_S
        try:
            self.suit.stdin.write(json.dumps(robot_view(snapshot)) + "\n")
            self.suit.stdin.flush()
        except (BrokenPipeError, ValueError):
            # The suit has ended (its standard input closed): nobody to show.
            pass
