"""``hapsuit eval haptics`` on recordings written by the pipeline's recorder: the measures (the
core's) come out of the recorded topics as the issue defines them: free motion and contact from
the simulator's contact truth, the rendered force against the gripper's estimate at its lag."""

import json
import math

from hapsuit import _core
from hapsuit.cli import main
from hapsuit.commands.eval_haptics import evaluate_recording

T0_US = 1_765_000_000_000_000


def write(path, force_in_air, lag_ticks=3):
    """10 s at 100 Hz, the right side only: free for 4 s, then the gripper on an object
    (its force 5 N + 1 N/s), the rendered force its copy `lag_ticks` late."""
    rec = _core.Recorder(path)
    grip = lambda k: 5.0 + 0.01 * (k - 400) if k >= 400 else 0.0
    for k in range(1000):
        t = T0_US + k * 10_000
        contact = k >= 400
        f = grip(k - lag_ticks) if contact else force_in_air(k * 0.01)
        rec.haptic("/haptic/right", t, "right", f, 0.05, 0.05)
        rec.joint_state("/robot/right/gripper", t, ["gripper"], [0.05], [], [grip(k)])
        rec.joint_state("/sim/right/gripper_contact", t, ["gripper"], [], [], [grip(k) if contact else 0.0])
        # The left device reports, but its robot arm has no truth recorded: not evaluated.
        rec.haptic("/haptic/left", t, "left", 0.0, 0.08, 0.08)
    return rec.finish()


def test_the_measures_read_the_recorded_topics(tmp_path):
    calm = evaluate_recording(write(tmp_path / "calm.mcap", lambda t: 0.0))
    assert list(calm) == ["right"]
    m = calm["right"]
    assert m["free_force_rms_n"] == 0.0 and m["free_reversals_per_s"] == 0.0
    assert m["contacts"] == 1 and abs(m["contact_lag_s"] - 0.03) < 1e-9 and m["contact_error_rms_n"] < 1e-9
    # ±4 N at 6 Hz in free air, as issue 14 saw: RMS 4/√2, 12 reversals a second.
    buzz = evaluate_recording(write(tmp_path / "buzz.mcap", lambda t: 4.0 * math.sin(2 * math.pi * 6 * t + 0.1)))["right"]
    assert abs(buzz["free_force_rms_n"] - 4 / math.sqrt(2)) < 0.1
    assert abs(buzz["free_reversals_per_s"] - 12) < 0.6


def test_the_command_prints_and_writes_the_measures(tmp_path, capsys):
    path = write(tmp_path / "run.mcap", lambda t: 0.0)
    out = tmp_path / "haptics.json"
    assert main(["eval", "haptics", str(path), "--json", str(out), "--plot", str(tmp_path / "h.png")]) == 0
    assert "RMS of F" in capsys.readouterr().out
    assert json.loads(out.read_text())["right"]["contacts"] == 1
    # At a fixed lag off the recorded 30 ms (20 ms: one tick of 1 N/s short, 0.01 N) beside the best.
    assert main(["eval", "haptics", str(path), "--json", str(out), "--at-lag-ms", "20"]) == 0
    assert "the same at 20 ms lag" in capsys.readouterr().out
    m = json.loads(out.read_text())["right"]
    assert abs(m["contact_error_rms_n"]) < 1e-9 and abs(m["contact_error_at_lag_rms_n"] - 0.01) < 1e-6, m
    assert main(["eval", "haptics", str(path), "--at-lag-ms", "-5"]) == 2
    assert (tmp_path / "h.png").stat().st_size > 0
    assert main(["eval", "haptics", str(tmp_path / "none.mcap")]) == 2
