"""The live pipeline as the dashboard's :class:`~hapsuit.dashboard.StateSource`: its snapshot
(``hapsuit._core.LivePipeline.snapshot()``) turned into spec/dashboard.md's state, and the page's
commands passed on. Files are handled here: recordings (start, stop, list) and a subject's saved
calibration (spec/session.md's ``calibration.json``, read and written by :mod:`hapsuit.arms`)."""

from __future__ import annotations

import re
import time
from pathlib import Path

from hapsuit import _core
from hapsuit.arms import load_calibration, save_calibration
from hapsuit.dashboard.scene_state import BaxterLinks, Subject, human_points_torso_m, scene_objects, sensors_torso
from hapsuit.recording import list_recordings

#: The suit's boards, {id: (name, kind)}: hapsuit-runtime's table (pipeline/boards.rs).
BOARD_NAMES = {board_id: (name, kind) for board_id, name, kind in _core.suit_boards()}
BAXTER_JOINTS = ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
SUBJECT_NAME = re.compile(r"[A-Za-z0-9_-]{1,64}")
BAD_SUBJECT = "subject {!r}: expected a name of letters, digits, '_' or '-' (1 to 64)"


class LiveSource:
    """Adapts a running ``LivePipeline`` (and where it records and keeps calibrations)."""

    def __init__(self, pipeline, record_dir: Path | None = None, calibration_dir: Path | None = None):
        self.pipe = pipeline
        self.record_dir = Path(record_dir) if record_dir else Path("recordings")
        self.calibration_dir = Path(calibration_dir) if calibration_dir else Path("calibrations")
        upperarm, forearm, hand, shoulders = pipeline.lengths_m
        self.subject = Subject(upperarm, forearm, hand, shoulders)
        self.links = BaxterLinks()
        self.recording_path: Path | None = None
        self._files: list[str] = []
        self._files_read_at = float("-inf")

    def _recording_files(self) -> list[str]:
        """The recordings folder's files, read at most every 2 s (reading headers costs I/O)."""
        now = time.monotonic()
        if now - self._files_read_at > 2.0:
            self._files_read_at = now
            self._files = ([i.path.name for i in list_recordings(self.record_dir)]
                           if self.record_dir.is_dir() else [])
        return self._files

    def _boards(self, s: dict) -> list[dict]:
        """One row per board of the suit (never heard: not connected), then any other board heard."""
        heard = {b["id"]: b for b in s["boards"]}
        out = []
        for board_id in [*BOARD_NAMES, *(i for i in heard if i not in BOARD_NAMES)]:
            name, kind = BOARD_NAMES.get(board_id, (f"board {board_id}", "unknown"))
            b = heard.get(board_id)
            if b is None:
                out.append({"id": name, "kind": kind, "connected": False, "rate_hz": None, "loss_pct": None,
                            "rejected": 0, "battery_v": None, "clock_bound_ms": None, "clock_drift_ppm": None,
                            "last_seen_ms": None})
                continue
            total = b["accepted"] + b["lost"]
            seen = b.get("last_seen_s")
            out.append({"id": name, "kind": kind, "connected": b["state"] == "connected",
                        "rate_hz": b["rate_hz"], "loss_pct": 100.0 * b["lost"] / total if total else 0.0,
                        "rejected": b["rejected"], "battery_v": b.get("battery_v"),
                        "clock_bound_ms": b["clock_bound_us"] * 1e-3 if b["clock_bound_us"] is not None else None,
                        "clock_drift_ppm": b["clock_drift_ppm"],
                        "last_seen_ms": (s["t_s"] - seen) * 1e3 if seen is not None else None})
        return out

    @staticmethod
    def _warnings(s: dict, boards: list[dict]) -> list[str]:
        out = [f"{x['segment']}: magnetic field disturbed"
               + (f" ({x['mag_norm_ut']:.0f} µT)" if x["mag_norm_ut"] is not None else " (overflow)")
               for x in s["sensors"] if x["mag_disturbed"]]
        out += [f"{b['id']}: link lost" for b in boards if b["rate_hz"] is not None and not b["connected"]]
        return out

    def snapshot(self) -> dict:
        s = self.pipe.snapshot()
        q_human = {side: a["q_human_live_rad"] for side, a in s["arms"].items() if a["q_human_live_rad"] is not None}
        joints = {f"{side}_{j}": float(v) for side, a in s["arms"].items()
                  for j, v in zip(BAXTER_JOINTS, a["q_rad"])}
        points = human_points_torso_m(q_human, self.subject) if q_human else {}
        cal = s["calibration"]
        boards = self._boards(s)
        return {
            "t_us": int(s["t_s"] * 1e6),
            "boards": boards,
            "human": {"points_torso_m": points,
                      "sensors": sensors_torso({x["segment"]: x["q_torso_sensor"] for x in s["sensors"]
                                                if x["q_torso_sensor"] is not None}, points)},
            "robot": {"joints": joints, "links_m": self.links.positions_m(joints),
                      "targets": {side: a["target_base_m"] for side, a in s["arms"].items()
                                  if a["target_base_m"] is not None},
                      "enabled": s["robot"]["enabled"], "error": s["robot"]["error"],
                      **scene_objects(s["objects"])},
            "haptics": {side: {"x_f_m": a["pinch_x_f_m"], "x_g_m": a["gripper_opening_m"],
                               "force_n": a["pinch_force_n"]}
                        for side, a in s["arms"].items() if a["pinch_x_f_m"] is not None},
            "teleop": s["teleop"],
            "calibration": {"stage": cal["stage"], "countdown_s": cal["countdown_s"], "progress": cal["progress"],
                            "magcal": {x["segment"]: x["magcal_progress"] for x in s["sensors"]
                                       if x["magcal_progress"] is not None and x["samples"] > 0},
                            "residuals_deg": dict(cal["residual_rms_deg"]),
                            "message": cal["message"] or ""},
            "warnings": self._warnings(s, boards),
            "recording": {"active": self.recording_path is not None,
                          "path": str(self.recording_path) if self.recording_path else None,
                          "files": self._recording_files()},
        }

    def _calibration_path(self, cmd: dict) -> Path | None:
        """The subject's calibration file, None for a name that is not one (no paths)."""
        subject = cmd.get("subject")
        if not isinstance(subject, str) or not SUBJECT_NAME.fullmatch(subject):
            return None
        return self.calibration_dir / f"{subject}.json"

    def command(self, cmd: dict) -> dict:
        """One command of spec/dashboard.md: ``{"ok", "changed", "message"}``. The files' commands
        are done here (one that was done changed something), the others by the pipeline."""
        reply = self._file_command(cmd)
        if reply is not None:
            return {**reply, "changed": reply["ok"]}
        reply = self.pipe.command(cmd)
        return {"ok": reply["ok"], "changed": reply["changed"], "message": reply["message"]}

    def _file_command(self, cmd: dict) -> dict | None:
        """A recording's or a saved calibration's command (None for any other)."""
        name = cmd["name"]
        if name == "record_start":
            if self.recording_path is not None:
                return {"ok": False, "message": f"already recording to {self.recording_path}"}
            self.record_dir.mkdir(parents=True, exist_ok=True)
            path = self.record_dir / time.strftime("run-%Y%m%d-%H%M%S.mcap")
            self.pipe.record(str(path))
            self.recording_path = path
            return {"ok": True, "message": f"recording to {path}"}
        if name == "record_stop":
            path = self.pipe.stop_recording()
            self.recording_path = None
            self._files_read_at = float("-inf")
            return {"ok": path is not None, "message": f"recorded {path}" if path else "not recording"}
        if name == "save_calibration":
            calibration = self.pipe.calibration()
            if calibration is None:
                return {"ok": False, "message": "no calibration to save yet"}
            path = self._calibration_path(cmd)
            if path is None:
                return {"ok": False, "message": BAD_SUBJECT.format(cmd.get("subject"))}
            save_calibration(calibration, path)
            return {"ok": True, "message": f"saved {path}"}
        if name == "load_calibration":
            path = self._calibration_path(cmd)
            if path is None:
                return {"ok": False, "message": BAD_SUBJECT.format(cmd.get("subject"))}
            if not path.is_file():
                return {"ok": False, "message": f"{path}: no saved calibration for this subject"}
            try:
                reply = self.pipe.command({"type": "command", "name": name, "calibration": load_calibration(path)})
            except ValueError as e:  # a file that is not a calibration: say what is wrong with it
                return {"ok": False, "message": f"{path}: {e}"}
            return {"ok": reply["ok"], "message": f"{path}: {reply['message']}"}
        return None
