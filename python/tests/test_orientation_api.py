"""hapsuit.estimate_orientation and hapsuit.OrientationFilter: shapes, errors, and that the
batch and online paths compute the same thing."""

import numpy as np
import pytest

import hapsuit

RATE_HZ = 200.0
B_EARTH_UT = np.array([20.0, 0.0, -40.0])  # NWU: north and down


def rotate(q, v):
    """v rotated by the unit quaternion q = [w, x, y, z] (sensor to earth)."""
    w, u, v = q[0], np.asarray(q[1:]), np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


def synthetic(n=2000, offset_ut=(0.0, 0.0, 0.0), seed=1):
    """Readings of a sensor turning about a wandering axis, with a hard-iron offset."""
    rng = np.random.default_rng(seed)
    dt = 1.0 / RATE_HZ
    q = np.array([1.0, 0.0, 0.0, 0.0])
    gyr, acc, mag, truth = [], [], [], []
    for i in range(n):
        t = i * dt
        w = np.array([2.0 * np.sin(0.7 * t), 1.5 * np.cos(0.31 * t), 1.0])
        q_inv = q * [1, -1, -1, -1]
        gyr.append(w)
        acc.append(rotate(q_inv, [0.0, 0.0, 9.81]) + rng.normal(0, 0.02, 3))
        mag.append(rotate(q_inv, B_EARTH_UT) + offset_ut + rng.normal(0, 0.3, 3))
        truth.append(q.copy())
        # q ⊗ exp(w dt / 2)
        a = np.linalg.norm(w) * dt
        dq = np.concatenate([[np.cos(a / 2)], np.sin(a / 2) * w / np.linalg.norm(w)])
        q = np.array([
            q[0] * dq[0] - q[1:] @ dq[1:],
            *(q[0] * dq[1:] + dq[0] * q[1:] + np.cross(q[1:], dq[1:])),
        ])
    return np.array(gyr), np.array(acc), np.array(mag), np.array(truth)


def angle_deg(q1, q2):
    return np.degrees(2 * np.arccos(np.clip(np.abs(np.sum(q1 * q2, axis=-1)), 0, 1)))


def test_batch_follows_the_motion_and_returns_unit_quaternions_with_w_nonnegative():
    gyr, acc, mag, truth = synthetic()
    q = hapsuit.estimate_orientation(gyr, acc, mag, RATE_HZ)
    assert q.shape == (len(gyr), 4) and q.dtype == np.float64
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert np.all(q[:, 0] >= 0)
    # Eq. (15) as printed (R = 1/min(‖ω‖, l) µT⁴, far below a reading's real variance) claims
    # convergence after a short arc and uses an early offset: within 5°; our gated law within 3°.
    assert np.max(angle_deg(q, truth)) < 5.0
    q_gated = hapsuit.estimate_orientation(gyr, acc, mag, RATE_HZ, mag_cal_gated=True)
    assert np.max(angle_deg(q_gated, truth)) < 3.0


def test_online_computes_exactly_what_batch_computes():
    gyr, acc, mag, _ = synthetic(n=1500, offset_ut=(5.0, -3.0, 2.0))
    q_batch = hapsuit.estimate_orientation(gyr, acc, mag, RATE_HZ, beta_rad_s=0.05)
    f = hapsuit.OrientationFilter(method="paper", rate_hz=RATE_HZ, beta_rad_s=0.05)
    for i in range(len(gyr)):
        f.update(gyr[i], acc[i], mag[i])
        np.testing.assert_array_equal(f.quaternion, q_batch[i])
    assert f.samples == len(gyr) and f.method == "paper"


@pytest.mark.parametrize("method", ["paper", "hapsuit"])
def test_a_filter_given_another_s_state_continues_as_it_does_to_the_bit(method):
    """get_state/set_state/reset (the core's state API): 600 samples, the state (a dict, through
    JSON) into a new filter, then 600 more in both; another method's state is refused."""
    import json

    gyr, acc, mag, _ = synthetic(n=1200, offset_ut=(5.0, -3.0, 2.0))
    a = hapsuit.OrientationFilter(method=method, rate_hz=RATE_HZ)
    b = hapsuit.OrientationFilter(method=method, rate_hz=RATE_HZ)
    for i in range(600):
        a.update(gyr[i], acc[i], mag[i])
    state = a.get_state()
    assert state["method"] == method and isinstance(state, dict)
    b.set_state(json.loads(json.dumps(state)))
    assert b.get_state() == state
    for i in range(600, 1200):
        a.update(gyr[i], acc[i], mag[i])
        b.update(gyr[i], acc[i], mag[i])
        np.testing.assert_array_equal(a.quaternion, b.quaternion)
    assert a.get_state() == b.get_state() and a.diagnostics == b.diagnostics
    other = hapsuit.OrientationFilter(method="paper" if method == "hapsuit" else "hapsuit", rate_hz=RATE_HZ)
    with pytest.raises(ValueError, match="does not fit"):
        a.set_state(other.get_state())
    with pytest.raises(ValueError, match="state"):
        a.set_state({**state, "extra_s": 1.0})
    a.reset()
    assert a.get_state() == hapsuit.OrientationFilter(method=method, rate_hz=RATE_HZ).get_state()


def test_six_axis_gets_inclination_right():
    gyr, acc, _, truth = synthetic()
    q = hapsuit.estimate_orientation(gyr, acc, None, RATE_HZ)
    up = np.array([rotate(qi, a / np.linalg.norm(a)) for qi, a in zip(q, acc)])
    assert np.max(np.degrees(np.arccos(np.clip(up[:, 2], -1, 1)))) < 2.0


def test_online_calibration_learns_a_30_ut_offset_and_reports_it():
    offset = np.array([20.0, -20.0, 10.0])  # 30 µT
    gyr, acc, mag, _ = synthetic(n=int(30 * RATE_HZ), offset_ut=offset)
    f = hapsuit.OrientationFilter(method="paper", rate_hz=RATE_HZ)
    assert not f.mag_cal_converged
    for i in range(len(gyr)):
        f.update(gyr[i], acc[i], mag[i])
    assert f.mag_cal_converged
    assert np.linalg.norm(f.mag_offset_ut - offset) < 0.5
    cov = f.mag_cal_covariance
    assert cov.shape == (4, 4) and np.all(np.diag(cov)[:3] < 1.0)
    d = f.diagnostics
    assert d["mag_cal"]["updates"] > 0.9 * len(gyr) and d["acc_rejected"] == 0
    off = hapsuit.OrientationFilter(method="paper", rate_hz=RATE_HZ, mag_cal=False)
    off.update(gyr[0], acc[0], mag[0])
    assert off.mag_offset_ut is None and off.diagnostics["mag_cal"] is None


@pytest.mark.parametrize("change, message", [
    (dict(gyr=np.zeros((10, 4))), r"gyr must have shape \(N, 3\)"),
    (dict(acc=np.zeros((9, 3))), "acc has 9 samples, gyr has 10"),
    (dict(mag=np.zeros(3)), r"mag must have shape \(N, 3\)"),
    (dict(rate_hz=0.0), "rate_hz must be positive"),
    (dict(rate_hz=float("nan")), "rate_hz must be positive"),
    (dict(method="kalman"), "unknown orientation method 'kalman'; known methods: paper"),
    (dict(beta=0.1), "method 'paper' has no parameter 'beta'"),
    (dict(beta_rad_s=-0.1), "parameter 'beta_rad_s' of method 'paper'"),
    (dict(beta_rad_s="fast"), "parameter 'beta_rad_s': expected a number or True/False, got str"),
    (dict(mag_cal=1.0), "expected true or false"),
])
def test_bad_input_raises_a_clear_value_error(change, message):
    args = dict(gyr=np.zeros((10, 3)), acc=np.tile([0.0, 0.0, 9.8], (10, 1)),
                mag=np.tile(B_EARTH_UT, (10, 1)), rate_hz=100.0)
    args.update(change)
    with pytest.raises(ValueError, match=message):
        hapsuit.estimate_orientation(**args)


def test_non_finite_samples_are_named():
    acc = np.tile([0.0, 0.0, 9.8], (10, 1))
    acc[7, 1] = np.nan
    with pytest.raises(ValueError, match="acc is not finite at sample 7, axis y"):
        hapsuit.estimate_orientation(np.zeros((10, 3)), acc, None, 100.0)


def test_online_filter_checks_its_time_step():
    f = hapsuit.OrientationFilter(method="paper")
    with pytest.raises(ValueError, match="dt is needed"):
        f.update([0, 0, 0], [0, 0, 9.8], None)
    with pytest.raises(ValueError, match="dt must be positive"):
        f.update([0, 0, 0], [0, 0, 9.8], None, -0.01)
    with pytest.raises(ValueError, match="rate_hz must be positive"):
        hapsuit.OrientationFilter(rate_hz=-5.0)
    f.update([0, 0, 0], [0, 0, 9.8], [20, 0, -40], 0.01)
    np.testing.assert_allclose(f.quaternion, [1, 0, 0, 0], atol=1e-9)


def test_methods_and_their_parameters_are_listed():
    assert "paper" in hapsuit.METHODS
    params = hapsuit.method_parameters("paper")
    assert params["mag_cal"][0] is True
    assert params["mag_cal_offset_walk_ut_sqrt_s"][0] == 0.0  # the paper never forgets
    assert abs(params["beta_rad_s"][0] - np.sqrt(0.75) * np.radians(5.0)) < 1e-12
    with pytest.raises(ValueError, match="unknown orientation method"):
        hapsuit.method_parameters("nope")
