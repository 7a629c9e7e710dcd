"""``hapsuit run --robot baxter`` against a real rosmaster and the simulated Baxter node: its clear
errors and its settings (the full chain with a suit is test_ros_end_to_end.py)."""

from __future__ import annotations

import re

import pytest
from ros_harness import free_port, ros  # noqa: F401 - ros is a fixture

from hapsuit import pairing
from hapsuit.cli import main


@pytest.fixture
def key_file(tmp_path):
    path = tmp_path / "suit.key"
    pairing.write_key(path, pairing.new_key())
    return str(path)


@pytest.fixture
def ros_env(ros, monkeypatch):
    monkeypatch.setenv("ROS_HOME", str(ros.home))
    monkeypatch.setenv("ROS_LOG_DIR", str(ros.home / "log"))
    monkeypatch.delenv("ROS_HOSTNAME", raising=False)
    return ros


def test_no_master_is_a_clear_error(key_file, ros_env, capsys):
    uri = f"http://127.0.0.1:{free_port()}"
    rc = main(["run", "--robot", "baxter", "--master-uri", uri, "--ros-ip", "127.0.0.1", "--key", key_file,
               "--port", "0", "--duration-s", "1"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "no_master" in err and uri in err, err


def test_a_mismatching_message_is_a_clear_error(key_file, ros_env, capsys):
    ros_env.start_sim("--mismatch", "JointCommand")
    rc = main(["run", "--robot", "baxter", "--master-uri", ros_env.uri, "--ros-ip", "127.0.0.1",
               "--key", key_file, "--port", "0", "--duration-s", "1"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "message_mismatch" in err and "JointCommand" in err, err


def test_a_robot_that_cannot_be_enabled_is_a_clear_error(key_file, ros_env, capsys):
    ros_env.start_sim("--estop")
    rc = main(["run", "--robot", "baxter", "--master-uri", ros_env.uri, "--ros-ip", "127.0.0.1",
               "--key", key_file, "--port", "0", "--duration-s", "1"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "not_enabled" in err and "e-stop" in err, err


def test_run_with_one_arm_holds_without_a_suit(key_file, ros_env, capsys):
    ros_env.start_sim()
    rc = main(["run", "--robot", "baxter", "--master-uri", ros_env.uri, "--ros-ip", "127.0.0.1",
               "--arms", "left", "--rate-hz", "50", "--key", key_file, "--port", "0", "--duration-s", "3",
               "--ros-bridge", "--ros-bridge-rate", "20"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert "Baxter ready: arms left, JointCommand at 50 Hz" in out
    assert "suit on ROS topics (/hapsuit/...) at up to 20 Hz" in out
    held, ticks = re.search(r"held (\d+) of (\d+) ticks", out).groups()
    assert held == ticks and int(ticks) > 200  # no suit: no calibration, every tick held


def test_settings_that_do_not_fit_a_real_robot_are_refused(key_file, capsys):
    assert main(["run", "--robot", "baxter", "--key", key_file, "--port", "0", "--objects", "glass@0.7,0.0"]) == 2
    assert "--objects and --targets set the simulated robot's table" in capsys.readouterr().err
    assert main(["run", "--robot", "baxter", "--key", key_file, "--arms", "left,middle"]) == 2
    assert "--arms must be left, right or left,right; got 'left,middle'" in capsys.readouterr().err
    assert main(["run", "--robot", "baxter", "--key", key_file, "--rate-hz", "2"]) == 2
    assert "rate_hz must be in 5..1000" in capsys.readouterr().err
