#!/usr/bin/env python3
"""Writes tiny_rgl.bsdf: an RGL tensor file with the field order, names, types and ranks of
the database's *_rgb.bsdf files (version, description, phi_i, theta_i, sigma, ndf, vndf,
luminance, rgb, jacobian, valid), but made-up values small enough to check by hand:
constant ndf, sigma and vndf (the warp is then the identity, s = u_m), rgb value
(channel + 1) + 0.1 ix + 0.01 iy + theta_i index on a 3 x 3 grid, and a last theta_i slice
(90 deg) that copies the one before it, as the database pads its files."""
import math
import struct
import sys


def field_bytes(fields):
    header = 12 + 2 + 4 + sum(2 + len(n) + 2 + 1 + 8 + 8 * len(s) for n, _, s, _ in fields)
    align = lambda x: (x + 7) // 8 * 8
    out = bytearray(b"tensor_file\0" + struct.pack("<BBI", 1, 0, len(fields)))
    offset = align(header)
    for name, code, shape, data in fields:
        out += struct.pack("<H", len(name)) + name.encode() + struct.pack("<HBQ", len(shape), code, offset)
        out += b"".join(struct.pack("<Q", d) for d in shape)
        offset = align(offset + len(data))
    for _, _, _, data in fields:
        out += b"\0" * (align(len(out)) - len(out)) + data
    return bytes(out)


def f32(values):
    return b"".join(struct.pack("<f", v) for v in values)


theta_i = [0.0, 0.5, math.pi / 2]
rgb = []
for t in range(3):
    source = min(t, 1)  # the 90 deg slice repeats the 0.5 rad one
    for c in range(3):
        for iy in range(3):
            for ix in range(3):
                rgb.append(c + 1 + 0.1 * ix + 0.01 * iy + source)
fields = [
    ("version", 5, [2], struct.pack("<II", 1, 0)),
    ("description", 1, [9], b"tiny test"),
    ("phi_i", 10, [1], f32([0.0])),
    ("theta_i", 10, [3], f32(theta_i)),
    ("sigma", 10, [2, 4], f32([1.0] * 8)),
    ("ndf", 10, [2, 4], f32([1.0] * 8)),
    ("vndf", 10, [1, 3, 4, 4], f32([1.0] * 48)),
    ("luminance", 10, [1, 3, 3, 3], f32([1.0] * 27)),
    ("rgb", 10, [1, 3, 3, 3, 3], f32(rgb)),
    ("jacobian", 1, [1], b"\1"),
    ("valid", 1, [9], b"\xff" * 9),
]
with open(sys.argv[1] if len(sys.argv) > 1 else "tiny_rgl.bsdf", "wb") as out:
    out.write(field_bytes(fields))
