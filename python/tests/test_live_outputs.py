"""``hapsuit run --lsl`` and ``--foxglove``: the simulated suit over UDP into the live pipeline (a ×5
clock, the operator's saved calibration loaded), its snapshots published by one
``SnapshotPublisher`` to the LSL outlets and the Foxglove server while, in the same process, LSL
inlets (``pylsl``) and a WebSocket client speaking Foxglove's protocol (``aiohttp``, decoding each
message with the ROS 1 library ``mcap_ros1`` from the schema the server advertised) take what is
sent. Checked against the snapshots the publisher was fed (tick by tick: values, channel labels,
timestamps mapped to LSL's clock) and against the run's MCAP recording (the same topics, schema
names and definitions)."""

from __future__ import annotations

import asyncio
import json
import math
import struct
import threading
import time
from pathlib import Path

import aiohttp
import numpy as np
import pylsl
import pytest
from mcap.records import Schema
from mcap.reader import make_reader
from mcap_ros1.decoder import DecoderFactory

from quaternion_check import quat_mul, rotate

from hapsuit import _core, pairing
from hapsuit.cli import main
from hapsuit.commands.demo import scene_objects
from hapsuit.live_out.foxglove import FoxgloveLive, channel_types
from hapsuit.live_out.lsl import STREAMS, LslOutlets
from hapsuit.live_out.publisher import SnapshotPublisher
from hapsuit.recording import read_messages
from hapsuit.robots.model import RobotModel, assets_dir, baxter_urdf_path, read_urdf

KEY = bytes(range(32))
SEGMENTS = ("torso", "left_upperarm", "left_forearm", "left_hand", "right_upperarm", "right_forearm", "right_hand")
SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
MESSAGE_DATA = 0x01  # the protocol's binary opcode: u8 op, u32 subscription id, u64 log time [ns], payload


class SnapshotTap:
    """The pipeline as the publisher sees it, keeping by tick the first snapshot it was given (the
    one it publishes: later snapshots of the same tick are skipped)."""

    def __init__(self, pipe):
        self.pipe, self.by_tick = pipe, {}

    @property
    def now_s(self) -> float:
        return self.pipe.now_s

    def snapshot(self) -> dict:
        s = self.pipe.snapshot()
        self.by_tick.setdefault(s["tick_t_us"], s)
        return s


class Inlets(threading.Thread):
    """One LSL inlet per stream, found by name, pulling until stopped."""

    def __init__(self):
        super().__init__(daemon=True)
        self.inlets = {}
        for name in STREAMS:
            found = pylsl.resolve_byprop("name", name, 1, 10.0)
            assert found, f"LSL stream {name} not found"
            self.inlets[name] = pylsl.StreamInlet(found[0], max_buflen=600, recover=False)
            self.inlets[name].open_stream(timeout=10.0)
        self.samples = {name: [] for name in STREAMS}
        self.labels = {name: self._labels(name) for name in STREAMS}
        self.stop = threading.Event()

    def _labels(self, name: str) -> list[str]:
        ch = self.inlets[name].info(timeout=10.0).desc().child("channels").child("channel")
        out = []
        while not ch.empty():
            out.append(ch.child_value("label"))
            ch = ch.next_sibling()
        return out

    def run(self) -> None:
        while True:
            stopping = self.stop.is_set()
            for name, inlet in self.inlets.items():
                data, stamps = inlet.pull_chunk(timeout=0.05)
                self.samples[name] += list(zip(stamps, data))
            if stopping:
                return


class FoxgloveClient(threading.Thread):
    """Connects, reads the advertised channels, subscribes to all, decodes every message."""

    def __init__(self, port: int):
        super().__init__(daemon=True)
        self.url, self.stop = f"ws://127.0.0.1:{port}", threading.Event()
        self.protocol, self.channels, self.messages, self.error = None, {}, [], None
        self.subscribed = threading.Event()

    async def _main(self) -> None:
        async with aiohttp.ClientSession() as http, http.ws_connect(self.url, protocols=SUBPROTOCOLS) as ws:
            self.protocol = ws.protocol
            decoders, factory = {}, DecoderFactory()
            while not self.stop.is_set():
                try:
                    msg = await ws.receive(timeout=0.2)
                except asyncio.TimeoutError:
                    continue
                if msg.type == aiohttp.WSMsgType.TEXT:
                    m = json.loads(msg.data)
                    if m["op"] == "advertise":
                        subs = []
                        for c in m["channels"]:
                            self.channels[c["id"]] = c
                            schema = Schema(id=c["id"], name=c["schemaName"], encoding=c["schemaEncoding"], data=c["schema"].encode())
                            decoders[c["id"]] = factory.decoder_for(c["encoding"], schema)
                            subs.append({"id": c["id"], "channelId": c["id"]})
                        await ws.send_str(json.dumps({"op": "subscribe", "subscriptions": subs}))
                        self.subscribed.set()
                elif msg.type == aiohttp.WSMsgType.BINARY and msg.data[0] == MESSAGE_DATA:
                    sub, log_ns = struct.unpack_from("<IQ", msg.data, 1)
                    self.messages.append((self.channels[sub]["topic"], log_ns, decoders[sub](msg.data[13:])))
                elif msg.type in (aiohttp.WSMsgType.CLOSED, aiohttp.WSMsgType.ERROR):
                    return

    def run(self) -> None:
        try:
            asyncio.run(self._main())
        except Exception as e:  # reported by the test
            self.error = e


@pytest.fixture(scope="module")
def live(tmp_path_factory) -> dict:
    work = tmp_path_factory.mktemp("live_outputs")
    scene = assets_dir() / "scenes" / "pick_place.toml"
    urdf = read_urdf(baxter_urdf_path())
    pipe = _core.LivePipeline(urdf, KEY, port=0, clock_scale=5.0, objects=scene_objects(scene),
                              lengths_m=_core.sim_suit_subject_lengths(1), host="127.0.0.1")
    pipe.record(work / "live.mcap")
    # The operator's calibration, made by the same simulated subject (seed 1) on a stepped clock and
    # loaded once the boards are heard (as a user loads a saved one), then engaged: the arms are
    # solved at the ticks from then on, whatever the machine's load does to the live calibration.
    stepped = _core.record_stepped_run(work / "stepped.mcap", KEY, urdf, seed=1, task_s=0.5)["recording"]
    done = [json.loads(m.decoded.data) for m in read_messages(stepped, topics=["/hapsuit/calibration"], decode=True)]
    calibration = next(e["calibration"] for e in done if e["event"] == "done")
    loaded, finished = threading.Event(), threading.Event()

    def operator() -> None:
        """Loads the calibration once every sensor is heard, then presses the clutch whenever the
        robot waits for it (after any hold, e.g. a sensor's data late on a loaded machine)."""
        while not finished.wait(0.1):
            s = pipe.snapshot()
            if not loaded.is_set():
                if s["calibration"]["stage"] == "warm_up" and all(x["q_earth_sensor"] is not None for x in s["sensors"]):
                    assert pipe.command({"type": "command", "name": "load_calibration", "calibration": calibration})["ok"]
                    loaded.set()
            elif s["hold"] == "press the clutch to resume":
                pipe.command({"type": "command", "name": "engage"})

    tap = SnapshotTap(pipe)
    lsl_clock_minus_pipe_s = pylsl.local_clock() - pipe.now_s
    lsl, fox = LslOutlets(tap), FoxgloveLive(pipe.lengths_m, host="127.0.0.1", port=0)
    inlets, client = Inlets(), FoxgloveClient(fox.port)
    inlets.start()
    client.start()
    assert client.subscribed.wait(20.0), client.error
    publisher = SnapshotPublisher(tap, [lsl, fox], rate_hz=50.0)
    pipe.start(None)
    helper = threading.Thread(target=operator, daemon=True)
    helper.start()
    try:
        _core.sim_suit(host="127.0.0.1", port=pipe.port, key=KEY, scene_toml=scene.read_text(), urdf_text=urdf,
                       seed=1, clock_scale=5.0, duration_s=30.0)
    finally:
        finished.set()
        helper.join(10.0)
        pipe.stop()
        time.sleep(0.5)  # the publisher's last tick reaches the clients
        inlets.stop.set()
        client.stop.set()
        inlets.join(10.0)
        client.join(10.0)
        for inlet in inlets.inlets.values():
            inlet.close_stream()
        publisher.close()
    assert loaded.is_set(), "the boards were never all heard"
    assert not publisher.errors and client.error is None, (publisher.errors, client.error)
    return {"tap": tap, "lsl": lsl, "inlets": inlets, "client": client, "recording": pipe.recording, "lengths_m": pipe.lengths_m,
            "lsl_clock_minus_pipe_s": lsl_clock_minus_pipe_s}


def _nan_equal(a, b) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def test_lsl_inlets_get_the_snapshots_values_at_their_ticks_on_lsl_clock(live):
    inlets, lsl, tap = live["inlets"], live["lsl"], live["tap"]
    # The mapping read once at the start: LSL's clock minus the pipeline's, as measured here.
    assert lsl.offset_s == pytest.approx(live["lsl_clock_minus_pipe_s"], abs=0.5)
    labels = inlets.labels
    assert labels["hapsuit_orientations"][:5] == ["torso_qw", "torso_qx", "torso_qy", "torso_qz", "left_upperarm_qw"]
    solved = 0
    for name, samples in inlets.samples.items():
        assert len(samples) > 100, (name, len(samples))
        stamps = [ts for ts, _ in samples]
        assert all(b > a for a, b in zip(stamps, stamps[1:])), f"{name}: timestamps not increasing"
        for ts, values in samples:
            tick_us = round((ts - lsl.offset_s) * 1e6)
            s = tap.by_tick[tick_us]  # the snapshot this sample was made of: its tick, exactly
            got = dict(zip(labels[name], values))
            for seg in SEGMENTS if name == "hapsuit_orientations" else ():
                q = next(x["q_earth_sensor"] for x in s["sensors"] if x["segment"] == seg)
                assert _nan_equal([got[f"{seg}_q{c}"] for c in "wxyz"], q if q is not None else [math.nan] * 4)
            for side in ("left", "right") if name == "hapsuit_arms" else ():
                a = s["arms"][side]
                q = a["q_human_rad"]
                assert _nan_equal([got[f"{side}_theta{i}"] for i in range(1, 8)], q if q is not None else [math.nan] * 7)
                w = a["wrist_torso_m"]
                assert _nan_equal([got[f"{side}_wrist_{c}"] for c in "xyz"], w if w is not None else [math.nan] * 3)
                solved += q is not None
            for side in ("left", "right") if name == "hapsuit_pinch" else ():
                a = s["arms"][side]
                if a["pinch_x_f_m"] is not None:
                    assert (got[f"{side}_force"], got[f"{side}_x_f"]) == (a["pinch_force_n"], a["pinch_x_f_m"])
    holds = {}
    for s in tap.by_tick.values():
        holds[s["hold"]] = holds.get(s["hold"], 0) + 1
    assert solved > 100, f"the arms were solved in only {solved} samples; ticks held: {holds}"
    print(f"LSL: {', '.join(f'{n} {len(s)}' for n, s in inlets.samples.items())} samples; {solved} with an arm solved")


ROBOT_CHAINS = {f"{side}_{link}": RobotModel.from_urdf(baxter_urdf_path(), base="base", tip=f"{side}_{link}")
                for side in ("left", "right") for link in ("gripper", "lower_elbow")}


def _check_tf(m, s: dict, lengths_m) -> int:
    """/tf: every sensor as the snapshot has it; the torso such that torso ⊗ q_torso_sensor is the
    torso sensor; each arm segment where the arm model puts it (its proximal joint, its DH frame).
    Returns 1 if the message carried the human segments."""
    sensors = {x["segment"]: x for x in s["sensors"]}
    tf = {t.child_frame_id: t for t in m.transforms}
    for child, t in tf.items():
        r, p = t.transform.rotation, t.transform.translation
        q, p = np.array([r.w, r.x, r.y, r.z]), np.array([p.x, p.y, p.z])
        if child.endswith("_sensor"):
            assert t.header.frame_id == "earth" and list(q) == sensors[child.removesuffix("_sensor")]["q_earth_sensor"]
        elif child == "torso":
            assert t.header.frame_id == "earth"
            got = quat_mul(q, sensors["torso"]["q_torso_sensor"])
            assert abs(abs(np.dot(got, sensors["torso"]["q_earth_sensor"])) - 1.0) < 1e-9
        elif t.header.frame_id == "base":
            side = child.split("_")[0]
            if child in (f"{side}_gripper", f"{side}_lower_elbow"):
                chain = ROBOT_CHAINS[child]
                fk = chain.fk(np.asarray(s["arms"][side]["q_rad"][:chain.dof]))
                assert p == pytest.approx(fk[:3, 3], abs=1e-9), child
                assert rotate(q, [1.0, 0.0, 0.0]) == pytest.approx(fk[:3, 0], abs=1e-9), child
                assert rotate(q, [0.0, 1.0, 0.0]) == pytest.approx(fk[:3, 1], abs=1e-9), child
        else:
            side, link = child.split("_")
            assert t.header.frame_id == "torso"
            lua, lfa, lh, width = lengths_m
            wrist, _, segs = _core.arm_forward_kinematics(s["arms"][side]["q_human_rad"], side, lua, lfa, lh)
            shoulder = np.array([0.0, (1 if side == "left" else -1) * width / 2, 0.0])
            k = ("upperarm", "forearm", "hand").index(link)
            at = [shoulder, shoulder + rotate(segs[0], [lua, 0.0, 0.0]), shoulder + np.asarray(wrist)][k]
            assert p == pytest.approx(at, abs=1e-9) and abs(abs(np.dot(q, segs[k])) - 1.0) < 1e-9, child
    robot = [c for c, t in tf.items() if t.header.frame_id == "base"]
    assert len(robot) in (0, 39), robot  # every link a joint chain reaches, once the robot is read
    return int("left_hand" in tf or "right_hand" in tf)


def test_foxglove_serves_the_recordings_channels_and_each_decodes(live):
    client, tap = live["client"], live["tap"]
    assert client.protocol in SUBPROTOCOLS
    advertised = {c["topic"]: c for c in client.channels.values()}
    assert set(advertised) == set(channel_types())
    with open(live["recording"], "rb") as f:
        summary = make_reader(f).get_summary()
    recorded = {c.topic: (c.message_encoding, summary.schemas[c.schema_id]) for c in summary.channels.values()}
    for topic, c in advertised.items():
        encoding, schema = recorded[topic]
        assert (c["encoding"], c["schemaName"], c["schemaEncoding"]) == (encoding, schema.name, schema.encoding), topic
        assert c["schema"] == schema.data.decode(), topic
    got = {}
    for topic, log_ns, m in client.messages:
        got.setdefault(topic, []).append((log_ns, m))
    assert set(got) == set(channel_types()), set(channel_types()) - set(got)
    urdf = got["/robot_description"][0][1].data
    assert urdf.startswith("<?xml") or "<robot" in urdf[:500]
    checked = human = 0
    for topic, messages in got.items():
        for log_ns, m in messages if topic == "/tf" else messages[:: max(1, len(messages) // 50)]:
            s = tap.by_tick[log_ns // 1000]
            if topic != "/tf" and topic != "/robot_description":
                assert m.header.stamp.secs * 1_000_000 + m.header.stamp.nsecs // 1000 == log_ns // 1000
            if topic == "/tf":
                human += _check_tf(m, s, live["lengths_m"])
            elif topic.startswith("/human/") and topic.endswith("joint_states"):
                assert list(m.position) == s["arms"][topic.split("/")[2]]["q_human_rad"]
                assert list(m.name) == [f"theta{i}" for i in range(1, 8)]
            elif topic.startswith("/human/"):
                assert [m.point.x, m.point.y, m.point.z] == list(s["arms"][topic.split("/")[2]]["wrist_torso_m"])
                assert m.header.frame_id == "torso"
            elif topic.endswith("/gripper"):
                a = s["arms"][topic.split("/")[2]]
                assert (list(m.position), list(m.effort)) == ([a["gripper_opening_m"]], [a["gripper_force_n"]])
            elif topic.startswith("/robot/"):
                assert list(m.position) == s["arms"][topic.split("/")[2]]["q_rad"]
            elif topic.startswith("/haptic/"):
                a = s["arms"][m.side]
                assert (m.force_n, m.x_f_m) == (a["pinch_force_n"], a["pinch_x_f_m"]) and math.isnan(m.x_g_m)
            checked += 1
    # The robot's joint names as the recording names them.
    first = next(read_messages(live["recording"], topics=["/robot/left/joint_states"], decode=True))
    assert list(got["/robot/left/joint_states"][0][1].name) == list(first.decoded.name)
    assert human > 50, f"only {human} /tf messages carried the human segments"
    print(f"Foxglove ({client.protocol}): {len(client.messages)} messages on {len(got)} channels, {checked} checked, {human} with the human segments on /tf")


def test_run_with_lsl_and_foxglove_starts_and_names_its_outputs(tmp_path, capsys):
    key_file = tmp_path / "suit.key"
    pairing.write_key(key_file, pairing.new_key())
    rc = main(["run", "--robot", "sim", "--port", "0", "--key", str(key_file), "--clock-scale", "20",
               "--duration-s", "1", "--lsl", "--foxglove", "0"])
    out = capsys.readouterr().out
    assert rc == 0
    assert "LSL outlets: hapsuit_orientations, hapsuit_arms, hapsuit_pinch" in out
    assert "Foxglove: ws://127.0.0.1:" in out
