"""Fast motion that clips the MPU-9250 (issue 13, item 3): a MuJoCo tuning subject's fast session
with the paper's ranges (±250 °/s, ±2 g; the arm boards clip in a few percent of their samples)
and its twin with the wide ranges (±2000 °/s, ±16 g, the same motion), through
``hapsuit process --method hapsuit``, scored against every board's true orientation
(``truth_sensors.csv``). Tuning subject 0 with an 8 s task, to keep this to seconds."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from hapsuit import arms  # noqa: E402
from hapsuit.mujoco_body import session  # noqa: E402
from hapsuit.orientation import error_deg  # noqa: E402


@pytest.fixture(scope="module")
def fast(tmp_path_factory):
    root = tmp_path_factory.mktemp("fast")
    return {dev: session.write(session.SessionSpec(0, "fast", dev, 8.0), root) for dev in ("paper", "wide")}


def _errors_deg(folder, out, settings=None) -> tuple[np.ndarray, dict]:
    """Every board's orientation error over the session [°], and the core's result (the
    calibration at its default limit, which refuses by raising)."""
    r = arms.process(folder, out, "hapsuit", settings=settings)
    truth: dict[str, list] = {}
    for line in (folder / "truth_sensors.csv").read_text(encoding="utf-8").splitlines()[1:]:
        p = line.split(",")
        truth.setdefault(p[1], []).append([float(x) for x in (p[0], *p[2:])])
    errors = []
    for name, (t_us, q) in r["tracks"].items():
        ref = np.array(truth[name])
        at = np.clip(np.searchsorted(t_us, ref[:, 0]), 0, len(t_us) - 1)
        errors.append(error_deg(q[at], ref[:, 1:5]))
    return np.concatenate(errors), r


def test_clipped_sessions_calibrate_and_the_recovery_bounds_the_error(fast, tmp_path):
    e, r = _errors_deg(fast["paper"], tmp_path / "paper")
    clipped = {k: v["gyro_saturated"] for k, v in r["sensors"].items()}
    assert sum(clipped.values()) > 500, clipped
    # Measured 12.2° (p95 over all boards and samples); without the recovery 17.1°.
    assert np.percentile(e, 95) < 15.0, np.percentile(e, 95)
    off, _ = _errors_deg(fast["paper"], tmp_path / "paper_off", {"recovery_enabled": False})
    assert np.percentile(off, 95) > 1.25 * np.percentile(e, 95), (np.percentile(off, 95), np.percentile(e, 95))


def test_the_wide_ranges_do_better_on_the_same_motion(fast, tmp_path):
    e, r = _errors_deg(fast["wide"], tmp_path / "wide")
    assert sum(v["gyro_saturated"] for v in r["sensors"].values()) == 0
    paper, _ = _errors_deg(fast["paper"], tmp_path / "paper")
    # Measured 9.0° against 12.2°.
    assert np.percentile(e, 95) < 11.0 and np.percentile(e, 95) < np.percentile(paper, 95)
    assert np.median(e) < 4.0


def test_error_deg_is_the_angle_between_orientations():
    q = np.array([[1.0, 0.0, 0.0, 0.0], [np.cos(0.25), 0.0, 0.0, np.sin(0.25)]])
    assert np.allclose(error_deg(q, q[::-1]), [np.degrees(0.5)] * 2)
    assert np.allclose(error_deg(q, -q), 0.0, atol=1e-6)
    with pytest.raises(ValueError, match=r"\(N, 4\)"):
        error_deg(q, q[:1])
