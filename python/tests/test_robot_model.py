"""hapsuit.RobotModel on Baxter's URDF against the reference values of
../shared/robots/baxter/README.md (pinocchio, roboticstoolbox and MuJoCo agree on them)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import hapsuit
from hapsuit.robots.model import BAXTER_NEUTRAL_Q_RAD, baxter_urdf_path

J_NEUTRAL = np.array([
    [-0.571858, -0.145290, -0.397264, -0.238383, -0.178425, -0.178872, 0],
    [0.571856, -0.145291, 0.397263, -0.238384, 0.178424, -0.178873, 0],
    [0, -0.739728, 0, -0.392985, 0, -0.028143, 0],
    [0, -0.707108, 0.602825, -0.707108, 0.693010, -0.707108, 0.078184],
    [0, 0.707105, 0.602827, 0.707105, 0.693013, 0.707105, 0.078185],
    [1, 0, 0.522687, 0, -0.198669, 0, -0.993868],
])


@pytest.fixture(scope="module")
def left():
    return hapsuit.RobotModel.from_urdf(baxter_urdf_path(), base="base", tip="left_gripper")


def test_joint_names_and_limits(left):
    assert left.joint_names == [f"left_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")]
    lim = left.limits
    np.testing.assert_allclose(lim.lower, [-1.70168, -2.147, -3.05418, -0.05, -3.059, -1.5708, -3.059], atol=1e-5)
    np.testing.assert_allclose(lim.upper, [1.70168, 1.047, 3.05418, 2.618, 3.059, 2.094, 3.059], atol=1e-5)
    np.testing.assert_allclose(lim.velocity, [1.5] * 4 + [4.0] * 3)


@pytest.mark.parametrize("q, p, quat_xyzw", [
    (np.zeros(7), [0.815139, 1.010142, 0.320976], [-0.270599, 0.653281, 0.270599, 0.653281]),
    (BAXTER_NEUTRAL_Q_RAD, [0.635883, 0.830885, 0.194505], [-0.382097, 0.922462, 0.021189, 0.051155]),
])
def test_fk_matches_reference(left, q, p, quat_xyzw):
    T = left.fk(q)
    assert T.shape == (4, 4)
    np.testing.assert_allclose(T[:3, 3], p, atol=1e-6)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1])
    ref = Rotation.from_quat(quat_xyzw).as_matrix()
    np.testing.assert_allclose(T[:3, :3], ref, atol=2e-6)


def test_jacobian_matches_reference_at_neutral(left):
    J = left.jacobian(BAXTER_NEUTRAL_Q_RAD)
    assert J.shape == (6, 7)
    np.testing.assert_allclose(J, J_NEUTRAL, atol=1e-6)


def test_fingertip_chain_adds_the_tool_offset():
    tip = hapsuit.RobotModel.baxter_arm("left", fingertip=True)
    grip = hapsuit.RobotModel.baxter_arm("left", fingertip=False)
    q = BAXTER_NEUTRAL_Q_RAD
    Tg, Tt = grip.fk(q), tip.fk(q)
    np.testing.assert_allclose(Tt[:3, 3], Tg[:3, 3] + 0.1327 * Tg[:3, 2], atol=1e-12)


def test_bad_input_is_named(left, tmp_path):
    with pytest.raises(ValueError, match=r"shape \(7,\)"):
        left.fk(np.zeros(6))
    with pytest.raises(ValueError, match="no link named 'hand'"):
        hapsuit.RobotModel.from_urdf(baxter_urdf_path(), tip="hand")
    with pytest.raises(FileNotFoundError, match="nope.urdf"):
        hapsuit.RobotModel.from_urdf(tmp_path / "nope.urdf")
    with pytest.raises(ValueError, match="not finite"):
        left.jacobian([0, 0, 0, float("nan"), 0, 0, 0])
