#!/usr/bin/env python3
"""Writes the fuzz targets' seed corpora (corpus/<target>/) and the reproducers of the findings the
targets guard (regressions/<target>/), from the project's own examples: the driver replay streams
of tests/drivers/data, the JSON examples of docs/, and the default config of systemd/.

Run from anywhere: python3 tests/fuzz/make_seeds.py. It rewrites only the files it names, so an
input that libFuzzer found and someone added to regressions/ by hand stays.

Session targets read records (tests/fuzz/session_harness.hpp): a header byte whose low 5 bits are
the record's length and whose high 3 bits pick a pause before it (index 1 is none and a read that
returns at once, 3 is 1 ms, 4 is 10 ms, 5 is 100 ms, 6 is 300 ms, 7 is 3 s); the control-request
target reads two bytes of limits first.
"""
import json
import re
import struct
import zlib
from pathlib import Path

here = Path(__file__).resolve().parent
root = here.parent.parent
drivers_data = root / "tests" / "drivers" / "data"
docs = root / "docs"


def write(kind, target, name, data):
    out = here / kind / target
    out.mkdir(parents=True, exist_ok=True)
    (out / name).write_bytes(data if isinstance(data, bytes) else data.encode())


# ---------------------------------------------------------------- driver byte streams
def replay_events(name):
    """The device side of a replay file: ("bytes", b) and ("pause", ms) in order ("wait" is a pause
    of 1 ms: the device waits for the host's next command)."""
    events = []
    for line in (drivers_data / name).read_text().splitlines():
        word, _, rest = line.partition(" ")
        if word == "hex":
            events.append(("bytes", bytes(int(h, 16) for h in rest.split())))
        elif word == "text":
            events.append(("bytes", rest.encode().decode("unicode_escape").encode("latin-1")))
        elif word == "pause":
            events.append(("pause", int(rest)))
        elif word == "wait":
            events.append(("pause", 1))
    return events


def raw_stream(events):
    return b"".join(e[1] for e in events if e[0] == "bytes")


def pause_index(ms):
    """The session header's pause index closest to ms (0 none, 3 1 ms, 4 10 ms, 5 100 ms, 6 300 ms, 7 3 s)."""
    choices = [(0, 0), (3, 1), (4, 10), (5, 100), (6, 300), (7, 3000)]
    return min(choices, key=lambda c: abs(c[1] - ms))[0]


def records(events):
    out = bytearray()
    pause = 0
    for kind, value in events:
        if kind == "pause":
            pause = pause_index(value)
            continue
        for at in range(0, len(value), 31):
            chunk = value[at:at + 31]
            out.append(pause << 5 | len(chunk))
            out += chunk
            pause = 0
    return bytes(out)


def stream_frame(seq, t_us, az, el, status, msg_type=0x01):
    payload = struct.pack("<IQIiH", seq, t_us, az, el, status) if msg_type == 0x01 else b""
    body = bytes([0x01, msg_type, len(payload)]) + payload
    crc = 0xFFFF
    for b in body:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return bytes([0xA5, 0x5A]) + body + struct.pack("<H", crc)


def driver_seeds():
    for proto, parser, session in [("pelco_d", "pelco_parser", "pelco_session"),
                                   ("flir_ptu", "flir_parser", "flir_session"),
                                   ("stream", "stream_parser", "stream_session")]:
        events = replay_events(proto + ".replay")
        write("corpus", parser, "replay", raw_stream(events))
        write("corpus", parser, "replay_first_quarter", raw_stream(events[:len(events) // 4]))
        write("corpus", session, "replay", records(events))
        write("corpus", session, "replay_first_quarter", records(events[:len(events) // 4]))
    # A FLIR PTU handshake that answers FT, ED, PR and TR, then PP / TP, and a limit message.
    flir = [("bytes", b"*\r\n"), ("pause", 1), ("bytes", b"*\r\n"), ("pause", 1),
            ("bytes", b"* 185.1428\r\n"), ("pause", 1), ("bytes", b"* 46.2857\r\n"), ("pause", 1),
            ("bytes", b"* -1234\r\n"), ("pause", 1), ("bytes", b"* 56\r\n"), ("pause", 1),
            ("bytes", b"!P"), ("bytes", b"! Illegal position\r\n"), ("pause", 300), ("bytes", b"* 7\r\n")]
    write("corpus", "flir_session", "handshake", records(flir))
    # The simulator's side of the FLIR protocol: host command words.
    write("corpus", "flir_parser", "commands", b"FT ED PR TR PP TP PP-1200 TP300 H ")

    # The streaming protocol's device time beyond 64-bit nanoseconds (2^54 us, a CRC-valid frame):
    # undefined behaviour when converted, before the session counted it in bad_device_times.
    overflow = bytes.fromhex("a55a01011601000000000000000000400000000000000000000000833a")
    assert overflow == stream_frame(1, 1 << 54, 0, 0, 0)
    write("regressions", "stream_parser", "device_time_overflow", overflow)
    largest = 9_223_372_036_854_775  # floor((2^63 - 1) / 1000) us: the largest that converts
    frames = [overflow, stream_frame(2, largest + 1, 0, 0, 0), stream_frame(3, largest, 0, 0, 0),
              stream_frame(4, 0, 0, 0, 0)]
    write("regressions", "stream_session", "device_time_overflow",
          records([("bytes", f) for f in frames]))
    # A device clock that leaps to the end of its range, read at once after a read that returned
    # late: host - device overflowed 64 bits in the clock tracker (undefined behaviour).
    write("regressions", "stream_session", "device_time_leap_after_late_read",
          bytes([29]) + stream_frame(1, 0, 0, 0, 0) + bytes([1 << 5 | 31]) +
          stream_frame(2, largest, 0, 0, 0) + b"\x00\x00")
    # A command frame from the device (a framing error for the session) between two samples.
    write("corpus", "stream_session", "command_from_device",
          records([("bytes", stream_frame(10, 5_000_000, 1 << 30, 1 << 20, 0x8001)),
                   ("bytes", stream_frame(0, 0, 0, 0, 0, msg_type=0x11)),
                   ("pause", 10), ("bytes", stream_frame(12, 5_010_000, 1 << 30, 1 << 20, 0x8001))]))


# ---------------------------------------------------------------- datagrams
def json_blocks(path):
    """The ```json blocks of a markdown file, each joined to one line."""
    text = path.read_text()
    return [" ".join(b.split("\n")).strip() for b in re.findall(r"```json\n(.*?)```", text, re.S)]


def datagram_seeds():
    blocks = json_blocks(docs / "datagrams.md")
    for i, block in enumerate(blocks):
        write("corpus", "datagram", "datagrams_md_%d" % i, block)
    write("corpus", "datagram", "watch", '{"class":"WATCH","enable":true,"cookie":"c0ffee"}')
    write("corpus", "datagram", "watch_off", '{"class":"WATCH","enable":false}')
    write("corpus", "datagram", "challenge", '{"class":"CHALLENGE","cookie":"c0ffee"}')
    write("corpus", "datagram", "version",
          '{"class":"VERSION","release":"0.1.0","proto_major":1,"proto_minor":0,"lease_s":30.0}')
    write("corpus", "datagram", "error", '{"class":"ERROR","message":"subscriber limit reached"}')
    # The findings: a class that forges a log line, text that is not JSON counted not_object, and
    # "seq": -0 refused with a message that said 0.
    write("regressions", "datagram", "log_injection_class",
          '{"class":"X\\n2026-12-15T00:00:00.000 info  ","target":"A1","seq":1,"t_ns":1,'
          '"position_m":[0,0,0]}')
    write("regressions", "datagram", "class_not_utf8", b'{"class":"\xff\xfe","target":"A1"}')
    write("regressions", "datagram", "not_json_scalar_prefix", '"point": "P1", "seconds": 10}')
    write("regressions", "datagram", "seq_minus_zero",
          '{"class":"POSE","target":"x","seq":-0,"t_ns":1,"position_m":[0,0,0]}')


# ---------------------------------------------------------------- control requests
def control_seeds():
    text = (docs / "protocol.md").read_text()
    commands = re.findall(r"^### 9\.\d+ (.*)$", text, re.M)
    names = [n for line in commands for n in re.findall(r"`([a-z.]+)`", line)]
    lines = [json.dumps({"id": i + 1, "cmd": name}) for i, name in enumerate(names)]
    lines += [l for l in re.findall(r'^(\{"id": ?\d+, ?"cmd".*\})$', text, re.M)]
    lines.append('{"id":"tag","cmd":"calib.start","args":{"points":[{"id":"P1","x":0,"y":260,"z":0},'
                 '{"id":"P2","x":0,"y":350,"z":-1.5}]}}')
    limits = bytes([255, 16])  # lines up to 1021 bytes, nesting up to 17 levels
    write("corpus", "control_request", "protocol_md", limits + ("\n".join(lines) + "\n").encode())
    write("corpus", "control_request", "crlf_and_partial",
          bytes([8, 4]) + b'{"id":1,"cmd":"status"}\r\n{"id":2,"cmd":"calib.show","args":{}}\n{"id":3,')


# ---------------------------------------------------------------- config
def config_seeds():
    write("corpus", "config", "fieldtrackd_json", (root / "systemd" / "fieldtrackd.json").read_text())
    # Every key of docs/config.md at its documented default.
    config = {}
    for key, default in re.findall(r"^\| `([a-z_.]+)` \| `([^`]*)` \|", (docs / "config.md").read_text(), re.M):
        try:
            value = json.loads(default)
        except json.JSONDecodeError:
            continue
        node = config
        *path, last = key.split(".")
        for part in path:
            node = node.setdefault(part, {})
        node[last] = value
    config.setdefault("device", {}).setdefault("serial", {})["device_path"] = "/dev/turntable"
    config.setdefault("publish", {})["destinations"] = [{"address": "127.0.0.1", "port": 47802}]
    write("corpus", "config", "config_md_defaults", json.dumps(config, indent=2))
    for proto in ("pelco-d", "flir-ptu"):
        write("corpus", "config", proto, json.dumps(
            {"device": {"protocol": proto, "serial": {"device_path": "/dev/ttyUSB0", "baud": 9600}}}))


# ---------------------------------------------------------------- solve problems
def solve_seeds():
    for example in sorted((docs / "examples").glob("*.json")):
        write("corpus", "solve_problem", example.stem, example.read_text())


# ---------------------------------------------------------------- calibration records
def record_file(record):
    """The store's file: the CRC-32 is over the record dumped compactly with sorted keys, which is
    what the reader recomputes (calibration_record.hpp)."""
    canonical = json.dumps(record, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    doc = {"format": "fieldtrack-calibration", "version": 1,
           "crc32": "%08x" % (zlib.crc32(canonical.encode()) & 0xFFFFFFFF), "record": record}
    return json.dumps(doc, indent=2) + "\n"


def six_point_record(residual_count):
    points = [("P1", 0.0, 260.0, 0.0), ("P2", 0.0, 350.0, -1.5), ("P3", 40.0, 300.0, 0.0),
              ("P4", -35.0, 420.0, 2.0), ("P5", 60.0, 500.0, 1.0), ("P6", -20.0, 600.0, 3.5)]
    sightings = [{"point": p[0], "azimuth_rad": -1.71 + 0.4 * i, "elevation_rad": -0.059 + 0.01 * i}
                 for i, p in enumerate(points)]
    residuals = [{"point": points[i % 6][0], "azimuth_rad": 1.5e-6 * (i - 3), "elevation_rad": -2e-6 * i,
                  "normalized": 0.1 * i, "outlier": False} for i in range(residual_count)]
    zero = {"x_m": 0.0, "y_m": 0.0, "z_m": 0.0, "heading_rad": 0.0, "tilt_x_rad": 0.0, "tilt_y_rad": 0.0,
            "elevation_index_rad": 0.0}
    return {
        "id": "cal-20251213T114502Z-3f2a", "created_ns": 1765626302123456789,
        "created_utc": "2025-12-13T11:45:02.123456789Z", "note": "seed", "rollback_of": "",
        "problem": {"model": "level", "sigma_rad": 9.69627362123e-05,
                    "control_points": [{"id": p[0], "x_m": p[1], "y_m": p[2], "z_m": p[3]} for p in points],
                    "sightings": sightings},
        "solution": {"model": "level", "method": "least_squares",
                     "station": dict(zero, x_m=-48.2, y_m=305.0, z_m=3.9, heading_rad=0.7390851332151607),
                     "covariance": [[1e-4 if r == c else 1e-7 for c in range(4)] for r in range(4)],
                     "sigma": dict(zero, x_m=0.01, y_m=0.01, z_m=0.01, heading_rad=0.01),
                     "rms_rad": 2.5e-6, "residuals": residuals, "warnings": ["seed warning"],
                     "iterations": 4}}


def record_seeds():
    write("corpus", "calibration_record", "six_points_level", record_file(six_point_record(6)))
    # The finding: a CRC-valid record with 10 residuals for 6 sightings was loaded as live.
    write("regressions", "calibration_record", "ten_residuals_for_six_sightings", record_file(six_point_record(10)))


driver_seeds()
datagram_seeds()
control_seeds()
config_seeds()
solve_seeds()
record_seeds()
