"""spec/vectors/protocol/{packets,replay}.json -> a C header for the host tests (stdlib only).

Each packet vector becomes its bytes, key, expected outcome and, for the valid ones, the decoded
packet as a wire_packet_t initializer, so the tests decode the bytes and compare with the struct,
and encode the struct and compare with the bytes. When the files are absent the header says so
(PROTOCOL_VECTORS_PRESENT 0) and the tests skip, saying why. A malformed file stops the build with
the file, the vector and the field named.
Usage: protocol_vectors_to_c.py VECTOR_DIR OUT_HEADER
"""
import json
import os
import sys

ERRORS = {"ok": "WIRE_OK", "truncated": "WIRE_TRUNCATED", "bad_length": "WIRE_BAD_LENGTH",
          "bad_format": "WIRE_BAD_FORMAT", "unknown_version": "WIRE_UNKNOWN_VERSION", "bad_mac": "WIRE_BAD_MAC"}
REPLAY = {"first": "REPLAY_FIRST", "newer": "REPLAY_NEWER", "late": "REPLAY_LATE",
          "replayed": "REPLAY_REPLAYED", "too_old": "REPLAY_TOO_OLD"}
STREAM = {"accepted": "WIRE_OK", "replayed": "WIRE_REPLAYED", "wrong_session": "WIRE_WRONG_SESSION"}
CAPS = {"imu": 0x01, "haptic": 0x02, "force_sensor": 0x04, "clutch_input": 0x08, "battery_sense": 0x10}
GYRO = {"dps250": 0, "dps500": 1, "dps1000": 2, "dps2000": 3}
ACCEL = {"g2": 0, "g4": 1, "g8": 2, "g16": 3}
MAG = {"bits14": 0, "bits16": 1}
LOOP = {"idle": 0, "coupling": 1, "watchdog": 2, "fault": 3}
MODE = {"free": 0, "couple": 1}
STEP = {"idle": 0, "warm_up": 1, "pose_n": 2, "pose_t": 3, "pose_f": 4, "press_clutch": 5, "teleoperate": 6, "wait": 7}


class VectorError(Exception):
    pass


def get(obj, key, where):
    if not isinstance(obj, dict) or key not in obj:
        raise VectorError(f"{where}: missing field {key!r}")
    return obj[key]


def num(obj, key, where):
    v = get(obj, key, where)
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise VectorError(f"{where}: field {key!r} must be a number, got {v!r}")
    return v


def code(table, obj, key, where):
    v = get(obj, key, where)
    if v not in table:
        raise VectorError(f"{where}: field {key!r} is {v!r}, expected one of {sorted(table)}")
    return table[v]


def c_int(v):
    return f"{int(v)}ull" if int(v) > 0x7FFFFFFF else str(int(v))


def c_float(v):
    return repr(float(v)) + "f"


def arr(vals):
    return "{" + ", ".join(str(int(x)) for x in vals) + "}"


def payload_init(p, w):
    kind = get(p, "kind", w)
    if kind == "hello":
        fw = get(p, "firmware", w)
        caps = 0
        for c in get(p, "capabilities", w):
            if c not in CAPS:
                raise VectorError(f"{w}: unknown capability {c!r}")
            caps |= CAPS[c]
        return "WIRE_HELLO", (f".hello = {{{c_int(num(p, 'board_nonce', w))}, {num(fw, 'major', w)}, "
                              f"{num(fw, 'minor', w)}, {num(fw, 'patch', w)}, {caps}u}}")
    if kind == "welcome":
        return "WIRE_WELCOME", (f".welcome = {{{c_int(num(p, 'board_nonce', w))}, "
                                f"{num(p, 'heartbeat_interval_ms', w)}, {num(p, 'link_timeout_ms', w)}}}")
    if kind == "heartbeat":
        f = [num(p, k, w) for k in ("battery_mv", "inputs", "status", "rx_ok", "rx_rejected", "config_seq")]
        return "WIRE_HEARTBEAT", ".heartbeat = {" + ", ".join(c_int(x) for x in f) + "}"
    if kind == "ping":
        return "WIRE_PING", f".ping = {{{c_int(num(p, 'ping_id', w))}}}"
    if kind == "pong":
        f = [num(p, k, w) for k in ("ping_id", "t_host_ping_us", "t_board_rx_us")]
        return "WIRE_PONG", ".pong = {" + ", ".join(c_int(x) for x in f) + "}"
    if kind == "imu":
        s = get(p, "settings", w)
        samples = get(p, "samples", w)
        body = [f"{{{code(GYRO, s, 'gyro_range', w)}, {code(ACCEL, s, 'accel_range', w)}, "
                f"{code(MAG, s, 'mag_resolution', w)}, {arr(get(s, 'asa', w))}}}", str(len(samples))]
        rows = []
        for i, x in enumerate(samples):
            wi = f"{w} sample {i}"
            rows.append(f"{{{c_int(num(x, 't_us', wi))}, {arr(get(x, 'gyr', wi))}, {arr(get(x, 'acc', wi))}, "
                        f"{arr(get(x, 'mag', wi))}, {num(x, 'temp', wi)}, {num(x, 'flags', wi)}}}")
        return "WIRE_IMU", ".imu = {" + ", ".join(body) + ", {" + ", ".join(rows) + "}}"
    if kind == "haptic":
        samples = get(p, "samples", w)
        rows = []
        for i, x in enumerate(samples):
            wi = f"{w} sample {i}"
            f = [num(x, k, wi) for k in ("t_us", "encoder_counts", "x_f_um", "motor_current_ma", "force_cmd_mn",
                                         "force_raw", "flags")]
            rows.append("{" + ", ".join(c_int(v) for v in f) + "}")
        return "WIRE_HAPTIC", (f".haptic = {{{num(p, 'loop_rate_hz', w)}, {code(LOOP, p, 'loop_state', w)}, "
                               f"{len(samples)}, {c_int(num(p, 'setpoint_seq', w))}, {{" + ", ".join(rows) + "}}")
    if kind == "setpoint":
        return "WIRE_SETPOINT", (f".setpoint = {{{c_int(num(p, 't_board_us', w))}, {num(p, 'x_g_um', w)}, "
                                 f"{num(p, 'v_g_um_s', w)}, {c_float(num(p, 'stiffness_n_per_m', w))}, "
                                 f"{c_float(num(p, 'damping_n_s_per_m', w))}, {c_float(num(p, 'force_max_n', w))}, "
                                 f"{code(MODE, p, 'mode', w)}}}")
    if kind == "config":
        return "WIRE_CONFIG", (f".config = {{{num(p, 'imu_rate_hz', w)}, {code(GYRO, p, 'gyro_range', w)}, "
                               f"{code(ACCEL, p, 'accel_range', w)}, {code(MAG, p, 'mag_resolution', w)}, "
                               f"{num(p, 'dlpf_cfg', w)}, {num(p, 'window', w)}, {num(p, 'haptic_report_hz', w)}, "
                               f"{num(p, 'heartbeat_interval_ms', w)}}}")
    if kind == "prompt":
        return "WIRE_PROMPT", (f".prompt = {{{code(STEP, p, 'step', w)}, {num(p, 'attempt', w)}, {num(p, 'sides', w)}}}")
    raise VectorError(f"{w}: unknown payload kind {kind!r}")


def hex_bytes(text, where):
    try:
        return bytes.fromhex(text)
    except (ValueError, TypeError):
        raise VectorError(f"{where}: 'hex' is not hex digits") from None


def c_bytes(name, data):
    return f"static const uint8_t {name}[{max(len(data), 1)}] = {{{', '.join(str(b) for b in data) or '0'}}};"


def packet_vectors(path, out):
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    rows = []
    for i, v in enumerate(get(doc, "vectors", path)):
        w = f"{path}: vector {i} ({v.get('name', '?')})"
        data = hex_bytes(get(v, "hex", w), w)
        key = hex_bytes(get(v, "key_hex", w), w)
        if len(key) != 32:
            raise VectorError(f"{w}: key_hex must be 32 bytes")
        if get(v, "len", w) != len(data):
            raise VectorError(f"{w}: 'len' is {v['len']}, the hex has {len(data)} bytes")
        expect = get(v, "expect", w)
        if expect not in ERRORS:
            raise VectorError(f"{w}: 'expect' is {expect!r}, expected one of {sorted(ERRORS)}")
        out.append(c_bytes(f"PV_BYTES_{i}", data))
        out.append(c_bytes(f"PV_KEY_{i}", key))
        packet = "{0}"
        if expect == "ok":
            d = get(v, "decoded", w)
            h = get(d, "header", w)
            kind, init = payload_init(get(d, "payload", w), w)
            packet = (f"{{{kind}, {{{num(h, 'board_id', w)}, {c_int(num(h, 'session', w))}, "
                      f"{c_int(num(h, 'seq', w))}, {c_int(num(h, 't_us', w))}}}, {{{init}}}}}")
        rows.append(f'    {{"{v["name"]}", {ERRORS[expect]}, PV_BYTES_{i}, {len(data)}, PV_KEY_{i}, {packet}}},')
    out.append("static const protocol_vector_t PROTOCOL_VECTORS[] = {")
    out.extend(rows)
    out.append("};")


def replay_vectors(path, out):
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    steps = []
    for wi, win in enumerate(get(doc, "windows", path)):
        for si, s in enumerate(get(win, "steps", f"{path}: window {wi}")):
            w = f"{path}: window {wi} step {si}"
            gap = s.get("skipped", s.get("behind", 0))
            steps.append(f'    {{"{win["name"]}", {wi}, {c_int(num(s, "seq", w))}, '
                         f'{code(REPLAY, s, "expect", w)}, {gap}}},')
    out.append("static const replay_step_t REPLAY_STEPS[] = {")
    out.extend(steps)
    out.append("};")
    packets = []
    for si, stream in enumerate(get(doc, "streams", path)):
        w = f"{path}: stream {si}"
        key = hex_bytes(get(stream, "key_hex", w), w)
        out.append(c_bytes(f"RS_KEY_{si}", key))
        for pi, p in enumerate(get(stream, "packets", w)):
            wp = f"{w} packet {pi}"
            data = hex_bytes(get(p, "hex", wp), wp)
            out.append(c_bytes(f"RS_BYTES_{si}_{pi}", data))
            packets.append(f'    {{"{stream["name"]}", {si}, {c_int(num(stream, "session", w))}, RS_KEY_{si}, '
                           f'RS_BYTES_{si}_{pi}, {len(data)}, {code(STREAM, p, "expect", wp)}}},')
    out.append("static const stream_packet_t STREAM_PACKETS[] = {")
    out.extend(packets)
    out.append("};")


def main(vector_dir, out_path):
    packets = os.path.join(vector_dir, "packets.json")
    replay = os.path.join(vector_dir, "replay.json")
    out = ["/* generated by tools/protocol_vectors_to_c.py from spec/vectors/protocol: do not edit */",
           '#include "replay.h"', '#include "wire.h"',
           "typedef struct { const char *name; wire_error_t expect; const uint8_t *bytes; size_t len;",
           "                 const uint8_t *key; wire_packet_t packet; } protocol_vector_t;",
           "typedef struct { const char *window; int window_index; uint32_t seq; replay_status_t expect;",
           "                 uint32_t gap; } replay_step_t;",
           "typedef struct { const char *stream; int stream_index; uint32_t session; const uint8_t *key;",
           "                 const uint8_t *bytes; size_t len; wire_error_t expect; } stream_packet_t;"]
    present = os.path.exists(packets) and os.path.exists(replay)
    out.append(f"#define PROTOCOL_VECTORS_PRESENT {int(present)}")
    if present:
        try:
            packet_vectors(packets, out)
            replay_vectors(replay, out)
        except json.JSONDecodeError as e:
            sys.exit(f"{vector_dir}: line {e.lineno}: not JSON: {e.msg}")
        except VectorError as e:
            sys.exit(str(e))
    text = "\n".join(out) + "\n"
    if os.path.exists(out_path):
        with open(out_path, encoding="utf-8") as f:
            if f.read() == text:
                return
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    tmp = out_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, out_path)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
