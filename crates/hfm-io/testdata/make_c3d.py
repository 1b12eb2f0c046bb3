#!/usr/bin/env python3
"""Write the C3D test files of hfm-io with an independent writer.

The files are written by the `c3d` package from PyPI (EmbodiedCognition,
https://github.com/EmbodiedCognition/py-c3d), not by hfm. Next to each file
the script writes `NAME.expected.csv`: the coordinates the writer was given,
in the file's own units, `NaN` where a marker was handed to the writer as
invalid (negative residual). Its first line is a comment with the metadata
(`# rate=... scale=... units=... frames=... analog_channels=...
analog_per_frame=...`).

Note: for int16 files c3d 0.6.0 stores `v / scale` cast to int16, which
truncates toward zero, so a stored coordinate is within one |scale| (not
|scale|/2) of what the writer was given; the Rust test checks both that bound
and the exact stored value `trunc(v / scale) * scale`.

The writer only writes Intel (little-endian) files. The script derives the
MIPS (big-endian) and DEC (VAX float) variants from its Intel bytes by
walking the header, the parameter section and the frames and re-encoding
every 16-bit word and float; those are this script's own encoding, checked
by the Rust tests to decode to the same numbers as the Intel originals.

Setup and run (from this folder):

    python3 -m venv /tmp/c3dvenv
    /tmp/c3dvenv/bin/pip install c3d==0.6.0 numpy
    /tmp/c3dvenv/bin/python make_c3d.py

Files written: tcp_int.c3d, tcp_float.c3d, tcp_int_mips.c3d,
tcp_float_mips.c3d, tcp_float_dec.c3d and the two *.expected.csv.
"""

import io
import math
import os
import struct

import c3d
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
LABELS = ["TCP", "BASE1", "BASE2", "BASE3"]


def coordinates(frames, rate, unit):
    """Analytic marker coordinates, shape (frames, 4 markers, 3), in `unit`
    per metre (1000 for mm, 1 for m)."""
    t = np.arange(frames) / rate
    w = 2.0 * math.pi * 1.3  # the TCP swings around the motor axis
    out = np.zeros((frames, len(LABELS), 3))
    # TCP: a spiral-ish path around the base, about 0.1-0.18 m from it.
    r = 0.12 + 0.05 * np.sin(2.0 * math.pi * 0.7 * t)
    out[:, 0, 0] = r * np.sin(w * t)
    out[:, 0, 1] = -r * np.cos(w * t)
    out[:, 0, 2] = 0.004 * np.sin(2.0 * math.pi * 3.1 * t) + 0.0105
    # Base markers: fixed triangle with a small vibration.
    base = [(-0.031, 0.022, 0.0), (0.027, 0.019, 0.0012), (0.0, -0.0335, 0.0024)]
    for k, (bx, by, bz) in enumerate(base):
        phase = 0.9 * k
        out[:, k + 1, 0] = bx + 0.0006 * np.sin(2.0 * math.pi * 11.0 * t + phase)
        out[:, k + 1, 1] = by - 0.0004 * np.cos(2.0 * math.pi * 7.0 * t + phase)
        out[:, k + 1, 2] = bz + 0.0002 * k * t
    return out * unit


def invalid_mask(frames):
    """Which (frame, marker) the writer is told are occluded."""
    mask = np.zeros((frames, len(LABELS)), dtype=bool)
    for f in list(range(50, 56)) + [120, frames - 1]:
        mask[f, 0] = True  # TCP occluded: a run of 6 frames, one frame, the last frame
    mask[0, 3] = True  # BASE3 missing in the first frame
    mask[77, 1] = True  # BASE1 missing once
    return mask


def write(name, *, frames, rate, scale, units, unit_per_m, analog_channels, analog_per_frame):
    xyz = coordinates(frames, rate, unit_per_m)
    invalid = invalid_mask(frames)
    writer = c3d.Writer(point_rate=rate, analog_rate=rate * analog_per_frame,
                        point_scale=scale, point_units=units)
    writer.set_point_labels(LABELS)
    if analog_channels:
        writer.set_analog_labels(["CH%d" % (i + 1) for i in range(analog_channels)])
    for f in range(frames):
        points = np.zeros((len(LABELS), 5), dtype=np.float64)
        points[:, :3] = xyz[f]
        points[:, 3] = 0.5 * abs(scale) * (1 + np.arange(len(LABELS)))  # residuals
        points[:, 4] = 0b0101  # camera mask
        points[invalid[f], 3] = -1.0
        # Analog samples: a recognisable ramp, never looked at by hfm but
        # placed between the frames so that a reader must skip them.
        analog = np.zeros((analog_channels, analog_per_frame), dtype=np.float64)
        for c in range(analog_channels):
            analog[c, :] = 100 * (c + 1) + (f % 50) + np.arange(analog_per_frame)
        writer.add_frames([(points, analog)])
    buf = io.BytesIO()
    writer.write(buf)
    data = buf.getvalue()
    with open(os.path.join(HERE, name + ".c3d"), "wb") as fh:
        fh.write(data)

    # What the writer was given, in its units; NaN where invalid.
    with open(os.path.join(HERE, name + ".expected.csv"), "w") as fh:
        fh.write("# rate=%r scale=%r units=%s frames=%d analog_channels=%d analog_per_frame=%d\n"
                 % (rate, scale, units.strip(), frames, analog_channels, analog_per_frame))
        cols = ["frame"] + ["%s_%s" % (l, a) for l in LABELS for a in "xyz"]
        fh.write(",".join(cols) + "\n")
        for f in range(frames):
            row = [str(f)]
            for k in range(len(LABELS)):
                for a in range(3):
                    row.append("NaN" if invalid[f, k] else repr(float(xyz[f, k, a])))
            fh.write(",".join(row) + "\n")
    return data


# --- re-encoding Intel bytes as MIPS (big-endian) or DEC (VAX F float) ---

def ieee_to_dec(b4):
    """4 little-endian IEEE float32 bytes -> 4 DEC F-float bytes."""
    (bits,) = struct.unpack("<I", b4)
    exp = (bits >> 23) & 0xFF
    if exp == 0:
        return b"\0\0\0\0"  # zero (denormals flushed)
    if exp >= 254:
        raise ValueError("float out of DEC range")
    bits += 2 << 23  # DEC: 0.1f * 2^(e-128) == IEEE 1.f * 2^(e-127) / 4
    return struct.pack("<HH", bits >> 16, bits & 0xFFFF)


def conv_i16(b2, target):
    (v,) = struct.unpack("<h", b2)
    return struct.pack(">h", v) if target == "mips" else b2


def conv_f32(b4, target):
    if target == "mips":
        (v,) = struct.unpack("<f", b4)
        return struct.pack(">f", v)
    return ieee_to_dec(b4)


def convert(data, target):
    """An Intel C3D file's bytes re-encoded for `target` ("mips" or "dec")."""
    out = bytearray(data)

    def i16(pos):
        out[pos:pos + 2] = conv_i16(data[pos:pos + 2], target)

    def f32(pos):
        out[pos:pos + 4] = conv_f32(data[pos:pos + 4], target)

    # Header: words 2-6 and 9-10 int16, 7-8 and 11-12 float (1-based words).
    for w in (2, 3, 4, 5, 6, 9, 10, 148, 149):
        i16(2 * (w - 1))
    for w in (7, 11):
        f32(2 * (w - 1))
    for e in range(18):  # event times, words 151-186
        f32(2 * (151 - 1) + 4 * e)

    param = (data[0] - 1) * 512
    out[param + 3] = 86 if target == "mips" else 85
    pos = param + 4
    while True:
        n = struct.unpack("b", data[pos:pos + 1])[0]
        gid = struct.unpack("b", data[pos + 1:pos + 2])[0]
        if n == 0:
            break
        n = abs(n)
        off = pos + 2 + n
        (nxt,) = struct.unpack("<h", data[off:off + 2])
        i16(off)
        if gid > 0:
            typ = struct.unpack("b", data[off + 2:off + 3])[0]
            nd = data[off + 3]
            dims = list(data[off + 4:off + 4 + nd])
            count = int(np.prod(dims)) if nd else 1
            start = off + 4 + nd
            for i in range(count):
                p = start + i * abs(typ)
                if typ == 2:
                    i16(p)
                elif typ == 4:
                    f32(p)
        if nxt == 0:
            break
        pos = off + nxt

    (start_block,) = struct.unpack("<H", data[16:18])
    (points,) = struct.unpack("<H", data[2:4])
    (analog_words,) = struct.unpack("<H", data[4:6])
    (first, last) = struct.unpack("<HH", data[6:10])
    (scale,) = struct.unpack("<f", data[12:16])
    frames = last - first + 1
    size = 4 if scale < 0 else 2
    words = frames * (4 * points + analog_words)
    base = (start_block - 1) * 512
    for i in range(words):
        p = base + i * size
        if size == 2:
            i16(p)
        else:
            f32(p)
    return bytes(out)


def main():
    # int16 data, positive scale, mm, 1000 Hz, 2 analog channels x 10 samples per frame.
    intel_int = write("tcp_int", frames=200, rate=1000.0, scale=0.02, units="mm",
                      unit_per_m=1000.0, analog_channels=2, analog_per_frame=10)
    # float data (negative scale), metres, 250 Hz, 3 analog channels x 4 samples per frame.
    intel_float = write("tcp_float", frames=150, rate=250.0, scale=-0.0001, units="m",
                        unit_per_m=1.0, analog_channels=3, analog_per_frame=4)
    for name, data, target in [("tcp_int_mips", intel_int, "mips"),
                               ("tcp_float_mips", intel_float, "mips"),
                               ("tcp_float_dec", intel_float, "dec")]:
        with open(os.path.join(HERE, name + ".c3d"), "wb") as fh:
            fh.write(convert(data, target))
    print("c3d", getattr(c3d, "__version__", "?"), "numpy", np.__version__)


if __name__ == "__main__":
    main()
