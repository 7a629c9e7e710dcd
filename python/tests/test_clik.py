"""CLIK through the Python API: the paper's eq. (18) and the damped default."""

import numpy as np
import pytest

import hapsuit
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD


@pytest.fixture(scope="module")
def left():
    return hapsuit.RobotModel.baxter_arm("left")


def test_paper_three_iterations_reach_the_target(left):
    target = left.fk(BAXTER_NEUTRAL_Q_RAD + 0.05)
    q, report = left.clik(BAXTER_NEUTRAL_Q_RAD, target, method="paper", iterations=3)
    assert report["position_error_m"] < 1e-6 and report["rotation_error_rad"] < 1e-6
    np.testing.assert_allclose(left.fk(q)[:3, 3], target[:3, 3], atol=1e-6)


def test_damped_respects_limits_and_converges(left):
    lim = left.limits
    q = BAXTER_NEUTRAL_Q_RAD.copy()
    target = left.fk([0.4, -0.3, -0.5, 1.3, 0.4, 0.5, -0.4])
    for _ in range(300):
        q_new, report = left.clik(q, target, dt_s=0.01)
        assert np.all(np.abs(q_new - q) <= lim.velocity * 0.01 + 1e-12)
        assert np.all(q_new >= lim.lower) and np.all(q_new <= lim.upper)
        q = q_new
    assert report["position_error_m"] < 1e-5


def test_unknown_method_and_bad_target_are_refused(left):
    with pytest.raises(ValueError, match="unknown CLIK method 'newton'"):
        left.clik(BAXTER_NEUTRAL_Q_RAD, np.eye(4), method="newton")
    with pytest.raises(ValueError, match="not a rotation"):
        left.clik(BAXTER_NEUTRAL_Q_RAD, np.diag([2.0, 1, 1, 1]))
