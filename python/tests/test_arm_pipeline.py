"""Simulate → process → evaluate, through the files and the CLI, on short sessions: accuracy,
saved and N-pose re-calibration, and clear errors that leave nothing half-written."""

import json
import shutil

import pytest

from hapsuit import arms
from hapsuit.cli import main

TASK_S = 8.0


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "reach"
    saturated = arms.simulate(path, "reach", seed=4, task_s=TASK_S)
    assert sum(saturated.values()) == 0
    return path


@pytest.fixture(scope="module")
def processed(session, tmp_path_factory):
    out = tmp_path_factory.mktemp("arm") / "out"
    assert main(["process", str(session), "--out", str(out)]) == 0
    return out


def test_processing_meets_the_accuracy_claim(session, processed):
    results = arms.evaluate(session, processed)
    assert {r["side"] for r in results} == {"left", "right"}
    for r in results:
        assert r["samples"] > 0.95 * TASK_S * 100
        assert r["wrist_max_m"] <= 0.02 and r["wrist_rms_m"] <= 0.01, r["side"]
        assert max(r["joint_rmse_rad"]) <= 0.0524, r["side"]  # 3°


@pytest.mark.parametrize("method", ["paper", "hapsuit"])
def test_either_method_processes_a_session_and_a_one_arm_session(session, tmp_path, method):
    """Both methods offline, each with its own offline settings (issue 13: the hapsuit method used
    to be refused for the paper's beta_rad_s), on the whole session and on its left arm alone."""
    r = arms.process(session, tmp_path / "both", method)
    assert all(s["mag_fit"]["trusted"] for s in r["sensors"].values() if s["segment"] != "torso")
    for e in arms.evaluate(session, tmp_path / "both"):
        assert e["wrist_max_m"] <= 0.02 and e["wrist_rms_m"] <= 0.01, (method, e["side"])
    one = tmp_path / "left"
    one.mkdir()
    right = ("rua", "rfa", "rha")
    toml, keep = [], True
    for line in (session / "session.toml").read_text().splitlines():
        if line.startswith("["):
            keep = line not in {f"[device.{n}]" for n in right}
        if keep and not line.split(" = ")[0] in right:
            toml.append(line)
    (one / "session.toml").write_text("\n".join(toml) + "\n")
    rows = (session / "imu.csv").read_text().splitlines()
    (one / "imu.csv").write_text("\n".join(r for r in rows if r.split(",")[1] not in right) + "\n")
    shutil.copy(session / "truth.csv", one / "truth.csv")
    r = arms.process(one, tmp_path / "one", method)
    assert sorted(r["sensors"]) == ["lfa", "lha", "lua", "torso"]
    results = arms.evaluate(one, tmp_path / "one")
    assert [e["side"] for e in results] == ["left"]
    assert results[0]["wrist_max_m"] <= 0.02 and results[0]["wrist_rms_m"] <= 0.01, method


def test_calibration_report_and_eval_cli(session, processed, tmp_path, capsys):
    report = json.loads((processed / "calibration.json").read_text())
    assert report["format"] == arms.CALIBRATION_FORMAT
    assert len(report["mountings"]) == 7 and len(report["residuals"]) == 7
    assert all(r["rms_deg"] < 5.0 for r in report["residuals"].values())
    assert all(s["mag_cal_converged"] for s in report["sensors"].values())
    header = (processed / "arms.csv").read_text().splitlines()[0]
    assert header == "t_us,side,wx,wy,wz,q1,q2,q3,q4,q5,q6,q7,flags"
    png = tmp_path / "arms.png"
    assert main(["eval", "arms", str(session), str(processed), "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000
    assert "RMS" in capsys.readouterr().out


def test_saved_and_n_pose_recalibration_reproduce_the_result(session, processed, tmp_path):
    saved = processed / "calibration.json"
    again = arms.process(session, tmp_path / "saved", calibration=saved)
    assert (tmp_path / "saved" / "arms.csv").read_text() == (processed / "arms.csv").read_text()
    re = arms.process(session, tmp_path / "n", calibration=saved, recalibrate_n=True)
    assert re["calibration"]["heading_rad"] == again["calibration"]["heading_rad"]
    for r in arms.evaluate(session, tmp_path / "n"):
        assert r["wrist_max_m"] <= 0.03, r["side"]


def test_without_hard_iron_removal_calibration_refuses_or_the_wrist_is_far_off(session, tmp_path):
    # Neither the whole-session fit nor the method's online calibration.
    raw = {"settings": {"mag_cal": False}, "offline": {"mag_whole_session": False}}
    with pytest.raises(ValueError, match=r"^calibration refused: \w+: the [NTF]-pose differs from the"):
        arms.process(session, tmp_path / "raw", "paper", **raw)
    arms.process(session, tmp_path / "raw", "paper", **raw, max_pose_misfit_deg=180.0)
    worst = max(r["wrist_rms_m"] for r in arms.evaluate(session, tmp_path / "raw"))
    assert worst > 0.05


def test_malformed_input_names_file_line_and_field_and_writes_nothing(session, tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(session, bad)
    lines = (bad / "imu.csv").read_text().splitlines()
    fields = lines[500].split(",")
    fields[6] = "1.2.3"
    lines[500] = ",".join(fields)
    (bad / "imu.csv").write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    with pytest.raises(ValueError, match=r"^imu\.csv line 501, field ay: expected a number, found \"1\.2\.3\""):
        arms.process(bad, out)
    assert not (out / "arms.csv").exists()
    assert main(["process", str(bad), "--out", str(out)]) == 1
    (bad / "session.toml").write_text((session / "session.toml").read_text().replace('lua = "left_upperarm"', 'lua = "left_wing"'))
    with pytest.raises(ValueError, match=r"^session\.toml line \d+, field sensors\.lua: unknown segment \"left_wing\""):
        arms.process(bad, out)


def test_the_functional_geometry_runs_from_the_cli_and_needs_a_warmup(session, tmp_path):
    """``--geometry functional`` learns both arms' segment vectors (scaled to the subject's
    stated lengths; without that step their own lengths near the stated ones, in the same
    directions) and the girdle's gains, saved in calibration.json; a session without a warm-up
    phase is refused with the phase named, and the geometry's name is checked."""
    out = tmp_path / "f"
    assert main(["process", str(session), "--out", str(out), "--geometry", "functional"]) == 0
    report = json.loads((out / "calibration.json").read_text())
    assert report["geometry"] == "functional"
    import tomllib

    import numpy as np

    subject = tomllib.loads((session / "session.toml").read_text())["subject"]
    fitted = arms.process(session, tmp_path / "unscaled", geometry="functional", offline={"stated_lengths": False})
    for side in ("left", "right"):
        v, own = report["arm_vectors"][side], fitted["arm_vectors"][side]
        for key, length in (("upperarm_sensor_m", subject["upperarm_length_m"]), ("forearm_sensor_m", subject["forearm_length_m"])):
            scaled, unscaled = np.array(v[key]), np.array(own[key])
            assert abs(np.linalg.norm(scaled) - length) < 1e-9, (side, key, scaled)
            assert 1e-5 < abs(np.linalg.norm(unscaled) - length) < 0.05, (side, key, unscaled)
            assert np.linalg.norm(np.cross(scaled, unscaled)) < 1e-9 * length * length and scaled @ unscaled > 0
        assert len(v["girdle_gains"]) == 3
    assert len(arms.evaluate(session, out)) == 2
    bare = tmp_path / "bare"
    bare.mkdir()
    text = (session / "session.toml").read_text()
    start = text.index('name = "warmup"')
    block_start = text.rindex("[[phase]]", 0, start)
    block_end = text.find("[[phase]]", start)
    (bare / "session.toml").write_text(text[:block_start] + text[block_end:])
    shutil.copy(session / "imu.csv", bare / "imu.csv")
    with pytest.raises(ValueError, match="no warmup phase"):
        arms.process(bare, tmp_path / "bare_out", geometry="functional")
    with pytest.raises(ValueError, match="expected poses or functional"):
        arms.process(session, tmp_path / "x", geometry="straight")
