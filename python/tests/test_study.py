"""The study (hapsuit.study): operators drawn inside the stated ranges, and two trials through the
whole chain (operator → SteppedSuit's IMU and pinch packets → live pipeline → MujocoRobot) on the
stepped clock: each operator is calibrated by the live N/T/F protocol, engages, grips the object
within the gripper's force limit and places it as the paper's success asks."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit.robots.mujoco_model import GRIPPER
from hapsuit.study.operators import draw_operator
from hapsuit.study.study import run_study, summary


def test_operators_are_drawn_inside_the_stated_ranges_and_differ():
    ops = [draw_operator(s) for s in range(1, 31)]
    for o in ops:
        assert 0.0 <= o.fitts_a_s <= 0.2 and 0.1 <= o.fitts_b_s_per_bit <= 0.2
        assert 0.10 <= o.visual_delay_s <= 0.20 and 0.18 <= o.reaction_s <= 0.35
        assert 2.0 <= o.sigma_depth_m / o.sigma_across_m <= 3.0
    assert len({o.reaction_s for o in ops}) == 30
    o = ops[0]
    # Fitts' law, Shannon form: one bit more (D/W + 1 doubled) costs b.
    assert o.movement_time_s(0.3, 0.1) - o.movement_time_s(0.1, 0.1) == pytest.approx(o.fitts_b_s_per_bit)


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    return tmp_path_factory.mktemp("study")


@pytest.fixture(scope="module")
def two_trials(recordings):
    return run_study(2, workers=2, record_dir=recordings)


def test_two_trials_go_through_the_whole_chain_and_place_their_objects(two_trials):
    for r in two_trials:
        assert r.calibrated, f"seed {r.seed}: the live calibration did not complete"
        assert 0.0 < r.peak_grip_force_n <= GRIPPER.max_force_n + 1e-9
        # The paper's success: moved 50 cm, within 5 cm of the target, never dropped.
        assert r.success and r.drops == 0, r
        assert r.moved_m >= 0.5 and r.placement_error_m <= 0.05
        assert 5.0 < r.completion_time_s < r.sim_time_s
    assert [r.object for r in two_trials] == ["tennis_ball", "small_plastic_bottle"]


def test_the_pinch_device_feels_the_mujoco_grip_as_issue_14_asks(two_trials, recordings):
    """The whole chain's haptics on MuJoCo's contact truth (``hapsuit eval haptics`` on each
    trial's recording): next to nothing and no chatter in free motion, the gripper's force (its
    holding force, the finger's) within 1 N RMS in contact, never net energy to the finger."""
    from hapsuit.commands.eval_haptics import evaluate_recording

    for r in two_trials:
        m = evaluate_recording(recordings / f"trial_{r.seed:02d}.mcap")["right"]
        print(r.seed, r.object, m)
        assert m["contacts"] >= 1 and m["contact_s"] > 1.0, m
        assert m["free_force_rms_n"] <= 0.3 and m["free_reversals_per_s"] <= 1.0, m
        assert m["contact_error_rms_n"] <= 1.0, m
        assert m["energy_max_j"] <= 0.0, m
        assert r.peak_grip_force_n <= 20.0 + 0.5, "the gripper squeezes with the finger's force (at most f_max)"


def test_the_summary_has_table_3s_columns(two_trials):
    s = summary(two_trials)
    assert s["engine"] == "mujoco" and s["trials"] == 2
    assert s["successes"] == sum(r.success for r in two_trials)
    assert len(s["completion_time_s"]) == s["successes"]
    assert set(s["per_object"]) == {"tennis_ball", "small_plastic_bottle"}
    assert np.isclose(s["paper"]["completion_time_mean_s"], 67.4)


def test_the_mujoco_world_shows_its_objects_to_the_pipeline_and_the_dashboard():
    """MujocoRobot.objects() goes through the Python back end adapter into the pipeline's snapshot,
    and the dashboard's state carries the table and each object's shape where MuJoCo has them."""
    import os

    from hapsuit import _core
    from hapsuit.dashboard.scene_state import scene_objects
    from hapsuit.robots.model import baxter_urdf_path, read_urdf
    from hapsuit.robots.mujoco import MujocoRobot
    from hapsuit.robots.mujoco_model import OBJECTS, TABLE

    robot = MujocoRobot(objects=[("glass", 0.65, -0.60), ("tennis_ball", 0.70, -0.70)])
    pipe = _core.LivePipeline(read_urdf(baxter_urdf_path()), os.urandom(32), port=0, host="127.0.0.1", robot=robot)
    objects = pipe.snapshot()["objects"]
    assert [o["name"] for o in objects] == ["glass", "tennis_ball"] and all(o["held_by"] is None for o in objects)
    np.testing.assert_allclose(objects[0]["position_m"], [0.65, -0.60, TABLE.top_z_m + OBJECTS["glass"].height_m / 2],
                               atol=2e-3)
    state = scene_objects(objects)
    assert state["table"]["top_z_m"] == TABLE.top_z_m
    assert [(o["name"], o["shape"]) for o in state["objects"]] == [("glass", "cylinder"), ("tennis_ball", "sphere")]
    assert scene_objects([]) == {}


def test_the_recording_carries_the_table_and_the_object_as_markers(two_trials, recordings):
    """Each trial's recording has the scene on ``/scene/markers`` (visualization_msgs/MarkerArray,
    decoded from the definition the file carries, as Foxglove does): the table at the MuJoCo
    table's top, the object's marker starting where the scene puts it and ending where MuJoCo
    left it (its distance to the target is the trial's placement error)."""
    from hapsuit.recording import read_messages
    from hapsuit.robots.mujoco_model import OBJECTS, TABLE
    from hapsuit.study.trial import scene_placements

    for r, placement in zip(two_trials, scene_placements()):
        msgs = list(read_messages(recordings / f"trial_{r.seed:02d}.mcap", topics=["/scene/markers"], decode=True))
        assert msgs and msgs[0].schema == "visualization_msgs/MarkerArray"
        assert len(msgs) > r.sim_time_s * 20 * 0.9, "20 Hz over the trial"
        table, obj = msgs[0].decoded.markers
        assert table.type == 1 and table.header.frame_id == "base"
        assert table.pose.position.z + table.scale.z / 2 == pytest.approx(TABLE.top_z_m)
        spec = OBJECTS[placement.name]
        assert obj.type == (2 if spec.shape == "sphere" else 3) and obj.scale.x == pytest.approx(2 * spec.radius_m)
        start = obj.pose.position
        assert [start.x, start.y] == pytest.approx(list(placement.start_xy_m), abs=2e-3)
        end = msgs[-1].decoded.markers[1].pose.position
        error = np.hypot(end.x - placement.target_xy_m[0], end.y - placement.target_xy_m[1])
        assert error == pytest.approx(r.placement_error_m, abs=2e-3)
        held = [m.decoded.markers[1].color.g for m in msgs]
        assert min(held) < obj.color.g, "drawn in the held colour while carried"


@pytest.mark.parametrize("seed", [7, 13, 28])
def test_the_operator_brings_the_gripper_over_the_ball_before_coming_down(seed):
    """The approach of seeds 7, 13 and 28, which once swept the open fingers across the table into
    the tennis ball (docs/study.md), on a robot that moves the fingertip 1.6× the hand's way at
    once (the motion scale the operator, starting at a 1:1 gain, does not know): the fingertip
    stays at least near the height 10 cm over the ball until it is over it, and ends there."""
    from hapsuit.robots.mujoco_model import OBJECTS, TABLE
    from hapsuit.study.operator import ABOVE_M, READY_Q_RAD, OperatorModel, Seen

    ball = OBJECTS["tennis_ball"]
    obj = np.array([0.62, -0.70, TABLE.top_z_m + ball.height_m / 2])
    model = OperatorModel(draw_operator(seed), (0.30, 0.26, 0.18, 0.38), "right", ball, TABLE.top_z_m, (0.75, -0.15))
    model.q["right"] = READY_Q_RAD.copy()
    hand = model.hands["right"]
    p0, tip0 = hand.pose(model.q["right"])[0], np.array([0.646, -0.841, 0.063])  # the neutral pose's

    def seen():
        return Seen(tip_m=tip0 + 1.6 * (hand.pose(model.q["right"])[0] - p0), object_m=obj, opening_m=0.084)

    model.seen = seen()
    lowest_far = np.inf
    for _ in model.over_object():
        model.seen = seen()
        tip = model.seen.tip_m
        if np.hypot(*(tip[:2] - obj[:2])) > 0.03:  # not yet over the ball
            lowest_far = min(lowest_far, tip[2])
    assert lowest_far > obj[2] + ABOVE_M - 0.03, f"the fingertip came down to {lowest_far:.3f} m beside the ball"
    assert np.hypot(*(model.seen.tip_m[:2] - obj[:2])) < 0.03 and model.seen.tip_m[2] > obj[2] + ABOVE_M - 0.03
