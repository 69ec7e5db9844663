#!/usr/bin/env python3
"""Writes the protocol v1 golden frames (tests/data/protocol/*.hex) from SPEC.md alone.

This is an independent implementation of the byte layout (struct + a bitwise CRC-32C), so the
C++ encoder and parser are checked against the spec, not against themselves. The messages here
are mirrored field by field in tests/protocol/golden_test.cpp.

Usage: python3 protocol/golden/make_golden.py [OUT_DIR]   (default tests/data/protocol)
"""
import os
import struct
import sys


def crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


assert crc32c(b"123456789") == 0xE3069283


def frame(msg_type: int, seq: int, payload: bytes) -> bytes:
    head = b"EGRP" + struct.pack("<BBHIII", 1, msg_type, 0, seq, len(payload), crc32c(payload))
    return head + struct.pack("<I", crc32c(head)) + payload


def str8(s: bytes) -> bytes:
    return struct.pack("<B", len(s)) + s


def str16(s: bytes) -> bytes:
    return struct.pack("<H", len(s)) + s


def grasp(cx, cy, w, h, angle, score, box, object_id) -> bytes:
    return struct.pack("<10fHH", cx, cy, w, h, angle, score, *box, object_id, 0)


LATENT, JPEG, RAW = 1, 2, 3

VECTORS = {
    "hello": frame(1, 1, struct.pack("<HH", 1, 1) + str8(b"arm-01") +
                   struct.pack("<QIHH", 0x0123456789ABCDEF, (1 << LATENT) | (1 << JPEG), 16, 8)),
    "hello_ack_accepted": frame(2, 1, struct.pack("<HHII", 0, 1, 4 << 20, 10000) + str16(b"welcome")),
    "hello_ack_refused": frame(2, 1, struct.pack("<HHII", 10, 0, 0, 0) + str16(b"unknown model")),
    "frame_latent": frame(3, 2, struct.pack("<QBBHHHHHfiI", 1_700_000_000_000_000, LATENT, 0,
                                            16, 30, 40, 240, 320, 0.5, 0, 8) +
                          bytes([0x00, 0x01, 0x02, 0x03, 0xFC, 0xFD, 0xFE, 0xFF])),
    "frame_raw": frame(3, 3, struct.pack("<QBBHHHHHfiI", 5, RAW, 0, 3, 2, 2, 2, 2,
                                         1.0 / 255.0, 0, 12) + bytes(range(12))),
    "frame_jpeg": frame(3, 4, struct.pack("<QBBHHHHHfiI", 6, JPEG, 0, 3, 8, 8, 8, 8,
                                          1.0 / 255.0, 0, 6) + bytes([0xFF, 0xD8, 0xFF, 0xE0, 0xFF, 0xD9])),
    "grasps": frame(4, 2, struct.pack("<IIIIHH", 2, 120, 9000, 21000, 2, 0) +
                    grasp(160.0, 120.0, 40.0, 20.0, 0.5, 0.75, (120.0, 90.0, 200.0, 150.0), 0) +
                    grasp(10.5, 20.25, 8.0, 4.0, -1.5, 0.125, (0.0, 0.0, 30.0, 40.0), 1)),
    "grasps_empty": frame(4, 3, struct.pack("<IIIIHH", 3, 0, 0, 0, 0, 0)),
    "ping": frame(5, 7, struct.pack("<Q", 42)),
    "pong": frame(6, 7, struct.pack("<QQ", 42, 77)),
    "error": frame(7, 9, struct.pack("<H", 8) + str16(b"frame.shape")),
    "bye": frame(8, 10, struct.pack("<H", 0)),
}


def main() -> None:
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "tests", "data", "protocol")
    os.makedirs(out, exist_ok=True)
    for name, data in VECTORS.items():
        with open(os.path.join(out, name + ".hex"), "w") as f:
            for i in range(0, len(data), 16):
                f.write(" ".join(f"{b:02x}" for b in data[i:i + 16]) + "\n")
    print(f"wrote {len(VECTORS)} golden frames to {os.path.normpath(out)}")


if __name__ == "__main__":
    main()
