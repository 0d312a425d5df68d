#!/usr/bin/env python3
"""Generates the replay streams and their golden decodes for tests/drivers/test_replay.cpp.

Each protocol gets <name>.replay (what the fake device writes, line by line) and <name>.golden
(what the driver must deliver). The golden files come from this independent model of the
protocols, not from the driver's own output. Run from this directory: python3 make_replays.py

Replay lines:  # comment | wait (for one host command) | pause <ms> | hex <bytes> | text <escaped>
Golden lines:  one sample per line, then one "counters" line.
  stream:  seq device_us az_deg el_deg status
  polled:  az_lo az_hi el_lo el_hi   (an axis interpolated between two readings is a range)
"""
import random
import struct

rng = random.Random(20261213)


def crc16(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def hexline(bs):
    return "hex " + " ".join("%02x" % b for b in bs)


def garbage(n, avoid):
    out = []
    while len(out) < n:
        b = rng.randrange(256)
        if b not in avoid:
            out.append(b)
    return out


def wrap180(d):
    d = (d + 180.0) % 360.0 - 180.0
    return 180.0 if d == -180.0 else d


# ---------------------------------------------------------------- streaming protocol
def stream_frame(seq, t_us, az, el, status):
    body = bytes([0x01, 0x01, 22]) + struct.pack("<IQIiH", seq, t_us, az, el, status)
    return bytes([0xA5, 0x5A]) + body + struct.pack("<H", crc16(body))


def make_stream():
    lines = ["# streaming protocol: leading garbage, split frames, bad CRCs, a bad length, garbage bursts"]
    golden = []
    lines.append(hexline(garbage(37, {0xA5})))
    skipped, ok, crc_err, framing = 37, 0, 0, 0
    seq = 500
    for i in range(60):
        t_us = 9_000_000 + i * 1000
        az = (0x10000000 + i * 0x00123456) & 0xFFFFFFFF
        el = -0x02000000 + i * 0x00010001
        status = 0x8001 if i % 2 else 0x8000
        f = bytearray(stream_frame(seq, t_us, az, el, status))
        kind = "good"
        if i in (7, 23, 41):
            f[5 + rng.randrange(22)] ^= 0x5A  # payload byte: CRC fails
            if 0xA5 in f[2:]:
                f = bytearray(stream_frame(seq, t_us, az, el, status)); f[6] ^= 0x01
            kind = "crc"
        elif i == 30:
            f[4] = 23  # wrong length for a sample
            kind = "len"
        if kind == "good":
            golden.append("%d %d %.9f %.9f %d" % (seq, t_us, wrap180(az * 360.0 / 2**32), el * 360.0 / 2**32, status))
            ok += 1
        elif kind == "crc":
            crc_err += 1
            skipped += len(f)
        else:
            framing += 1
            skipped += len(f)
        if i % 9 == 4:
            cut = rng.randrange(1, len(f))
            lines += [hexline(f[:cut]), "pause 3", hexline(f[cut:])]
        else:
            lines.append(hexline(f))
        if i % 13 == 6:
            g = rng.randrange(1, 12)
            lines.append(hexline(garbage(g, {0xA5})))
            skipped += g
        seq += 1
    golden.append("counters frames_ok=%d checksum_errors=%d framing_errors=%d bytes_skipped=%d samples=%d"
                  % (ok, crc_err, framing, skipped, ok))
    return lines, golden


# ---------------------------------------------------------------- polled pairing model
def pair(readings):
    """readings: list of (axis, value or None) in time order; mirrors drivers/src/polled_pairing.hpp."""
    out = []
    last = {"P": None, "T": None}  # index, value
    for k, (axis, v) in enumerate(readings):
        if v is None:
            continue
        other_axis = "T" if axis == "P" else "P"
        prev, other = last[axis], last[other_axis]
        last[axis] = (k, v)
        if prev is None or other is None or not (prev[0] < other[0] < k):
            continue
        lo, hi = min(prev[1], v), max(prev[1], v)
        if axis == "P":
            out.append((lo, hi, other[1], other[1]))
        else:
            out.append((other[1], other[1], lo, hi))
    return out


def fmt_polled(samples):
    return ["%.6f %.6f %.6f %.6f" % s for s in samples]


# ---------------------------------------------------------------- Pelco-D
def pelco(addr, cmd2, word):
    b = [0xFF, addr, 0x00, cmd2, word >> 8, word & 0xFF]
    return b + [sum(b[1:]) & 0xFF]


def make_pelco():
    lines = ["# Pelco-D at address 1: leading garbage, split replies, bad checksums, garbage bursts",
             "# tilt passes the horizon (words 300 .. 0 .. 35800); pan stays within +-180"]
    readings = []
    skipped, ok, bad = 0, 0, 0
    lines.append("wait")
    lines.append(hexline(garbage(11, {0xFF})))
    skipped += 11
    axis, retry = "T", False
    for k in range(40):
        # Polls alternate, except that the axis whose reply was lost is asked again.
        axis = axis if retry else ("T" if axis == "P" else "P")
        retry = False
        if axis == "P":
            deg = (350.0 + 1.25 * k) % 360.0
            word = round(deg * 100)
            value = wrap180(-word / 100.0)  # pelco.pan_clockwise (the default): geometry azimuth = -pan
        else:
            el = -3.0 + 0.2 * k
            word = round(-el * 100) if el <= 0 else 36000 - round(el * 100)
            value = -word / 100.0 if word <= 9000 else 360.0 - word / 100.0
        f = pelco(1, 0x59 if axis == "P" else 0x5B, word)
        if k > 0:
            lines.append("wait")
        if k in (9, 22):
            f[2 + rng.randrange(4)] ^= 0x21
            if 0xFF in f[1:]:
                f[3] ^= 0x02
            readings.append((axis, None))
            retry = True
            bad += 1
            skipped += 7
        else:
            readings.append((axis, value))
            ok += 1
        if k % 7 == 3:
            cut = rng.randrange(1, 7)
            lines += [hexline(f[:cut]), "pause 4", hexline(f[cut:])]
        else:
            lines.append(hexline(f))
        if k % 11 == 5:
            lines.append(hexline(garbage(5, {0xFF})))
            skipped += 5
    samples = pair(readings)
    golden = fmt_polled(samples)
    golden.append("counters frames_ok=%d checksum_errors=%d framing_errors=0 bytes_skipped=%d samples=%d"
                  % (ok, bad, skipped, len(samples)))
    return lines, golden


# ---------------------------------------------------------------- FLIR PTU
def make_flir():
    res = 46.2857
    lines = ["# FLIR PTU: echo and noise before the first reply, limit messages, a garbled number,",
             "# split lines; FT, ED, PR, TR are answered first, then PP / TP alternate"]
    skipped, ok, framing = 0, 0, 0
    lines += ["wait", "text ft \\x13\\x07*\\r\\n"]  # echo of "ft " and two noise bytes
    skipped += 2 + 2
    ok += 1
    lines += ["wait", "text *\\r\\n", "wait", "text * %.4f\\r\\n" % res, "wait", "text * %.4f\\r\\n" % res]
    ok += 3
    readings = []
    axis, retry = "T", False
    for k in range(36):
        axis = axis if retry else ("T" if axis == "P" else "P")
        retry = False
        counts = (-1500 + 97 * k) if axis == "P" else (300 - 41 * k)
        value = counts * res / 3600.0
        text = "* %d" % counts
        lines.append("wait")
        if k == 12:
            text = "* 1x%d" % abs(counts)  # garbled digit: rejected, counted as a framing error
            readings.append((axis, None))
            retry = True
            framing += 1
        else:
            readings.append((axis, value))
            ok += 1
        if k == 17:
            lines.append("text !P!P")  # limit messages run into the next reply
            ok += 2
        if k % 8 == 5:
            cut = 3
            lines += ["text " + text[:cut], "pause 4", "text " + text[cut:] + "\\r\\n"]
        else:
            lines.append("text " + text + "\\r\\n")
        if k % 10 == 7:
            lines.append("text ~~noise~~\\r\\n")
            skipped += len("~~noise~~")
    samples = pair(readings)
    golden = fmt_polled(samples)
    golden.append("counters frames_ok=%d checksum_errors=0 framing_errors=%d bytes_skipped=%d samples=%d"
                  % (ok, framing, skipped, len(samples)))
    return lines, golden


for name, maker in (("stream", make_stream), ("pelco_d", make_pelco), ("flir_ptu", make_flir)):
    lines, golden = maker()
    with open(name + ".replay", "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(name + ".golden", "w") as f:
        f.write("\n".join(golden) + "\n")
