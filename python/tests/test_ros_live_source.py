"""The bridge's live source: a live pipeline snapshot turned into the bridge's SuitSnapshot
(hapsuit.ros.live.suit_snapshot), checked against the arm model's geometry."""

from __future__ import annotations

import numpy as np
import pytest

from hapsuit.dashboard.scene_state import Subject
from hapsuit.ros.bridge import snapshot_frame
from hapsuit.ros.live import suit_snapshot

SUBJECT = Subject(upperarm_length_m=0.31, forearm_length_m=0.27, hand_length_m=0.18, shoulder_width_m=0.40)
Q_RIGHT = [0.3, -0.2, 0.4, 1.1, 0.2, -0.1, 0.3]


def _arm(q=None, target=None, pinch=None):
    return {"engaged": target is not None, "q_human_rad": q, "wrist_torso_m": None,
            "target_base_m": None if target is None else target[0],
            "target_base_wxyz": None if target is None else target[1],
            "pinch_x_f_m": pinch, "pinch_force_n": 1.25 if pinch is not None else 0.0}


def _snapshot():
    return {"t_s": 12.5,
            "sensors": [{"segment": "torso", "q_earth_sensor": [1.0, 0.0, 0.0, 0.0]},
                        {"segment": "right_hand", "q_earth_sensor": None}],
            "arms": {"left": _arm(), "right": _arm(Q_RIGHT, ([0.7, -0.3, 0.1], [0.0, 1.0, 0.0, 0.0]), 0.04)}}


def test_a_live_snapshot_becomes_the_suit_topics_content():
    s = suit_snapshot(_snapshot(), SUBJECT)
    assert s.t_us == 12_500_000
    assert list(s.imus) == ["torso"]  # a sensor with no estimate yet is left out
    assert s.imus["torso"].gyr_rad_s is None and s.imus["torso"].acc_m_s2 is None
    np.testing.assert_array_equal(s.arm_q_rad["right"], Q_RIGHT)
    assert "left" not in s.arm_q_rad  # not solved yet
    assert s.hand_targets_base["right"].p_m.tolist() == [0.7, -0.3, 0.1]
    assert s.pinch_x_f_m == {"right": 0.04} and s.haptic_force_n == {"right": 1.25}
    frame = snapshot_frame(s)  # what goes to the ROS side: rate and acceleration "not given"
    assert frame["imus"]["torso"]["gyr"] is None and frame["imus"]["torso"]["acc"] is None


def test_segment_frames_follow_the_arm_model():
    seg = suit_snapshot(_snapshot(), SUBJECT).segments_torso
    assert set(seg) == {"torso", "right_upperarm", "right_forearm", "right_hand"}
    np.testing.assert_allclose(seg["right_upperarm"].p_m, [0.0, -0.20, 0.0])  # the right shoulder
    elbow, wrist = seg["right_forearm"].p_m, seg["right_hand"].p_m
    assert np.linalg.norm(elbow - seg["right_upperarm"].p_m) == pytest.approx(SUBJECT.upperarm_length_m)
    assert np.linalg.norm(wrist - elbow) == pytest.approx(SUBJECT.forearm_length_m)
    for pose in seg.values():
        assert np.linalg.norm(pose.q_wxyz) == pytest.approx(1.0)
