"""The Wireshark dissector (tools/wireshark/edgegrasp.lua) under tshark.

1. Golden frames: a pcap written here (tests/wireshark/egpcap.py) with the golden frames of
   tests/data/protocol in one session, a frame split across three TCP segments, several frames in
   one segment, and broken frames (bad magic, framing version, header CRC, payload CRC, type,
   flags, length, payload sizes, field rules, seq order): every field is compared with the values
   of protocol/golden/make_golden.py, and each broken frame carries exactly the expert info it
   should. The port and heuristic preferences and "Decode As" (-d) are exercised too.
2. Live: the real edgegrasp-server (--insecure, one codec point) and the real edgegrasp-edge
   (--insecure, synthetic camera, AUTO) on loopback, captured with dumpcap; the decoded HELLO,
   HELLO_ACK, FRAMEs, GRASPS, PING/PONG and BYE are compared with what the edge's JSON log and the
   server's log say was sent, and the good stream has no expert info at all.
3. TLS: a TLS 1.3 connection (Python's ssl, a key log file) carrying edgegrasp frames on a port
   the dissector is registered for: with tls.keylog_file the frames decode; without, the TLS
   stream is left to TLS (no bad_magic).

Environment: EDGEGRASP_SERVER_BIN, EDGEGRASP_EDGE_BIN, EDGEGRASP_SERVER_BACKEND (torch|opencv);
TSHARK / DUMPCAP override the programs. Skips when tshark is missing, and the capturing tests
skip when dumpcap is missing or may not capture on lo.
"""
import json
import os
import re
import shutil
import signal
import socket
import ssl
import struct
import subprocess
import sys
import threading
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

sys.dont_write_bytecode = True
sys.path.insert(0, str(Path(__file__).resolve().parent))
import egpcap as eg  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
LUA = ROOT / "tools" / "wireshark" / "edgegrasp.lua"
GOLDEN = ROOT / "tests" / "data" / "protocol"


def program(env, name):
    path = os.environ.get(env) or shutil.which(name)
    return path if path and os.access(path, os.X_OK) else None


TSHARK = program("TSHARK", "tshark")
DUMPCAP = program("DUMPCAP", "dumpcap")

pytestmark = pytest.mark.skipif(TSHARK is None, reason="tshark is not installed")


# ---- tshark and its PDML -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def home(tmp_path_factory):
    """A fresh HOME: no personal preferences or plugins (an installed copy of the dissector would
    register the protocol twice)."""
    return tmp_path_factory.mktemp("home")


def run_tshark(home, pcap, *args, timeout=120):
    env = dict(os.environ, HOME=str(home))
    env.pop("XDG_CONFIG_HOME", None)
    env.pop("WIRESHARK_CONFIG_DIR", None)
    cmd = [TSHARK, "-n", "-r", str(pcap), "-X", f"lua_script:{LUA}", *args]
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{cmd}\n{r.stderr}"
    assert "Lua: Error" not in r.stderr and "lua_script" not in r.stderr, r.stderr
    return r.stdout


class Pdu:
    """One edgegrasp frame as tshark dissected it: its fields (name -> shown values in tree
    order) and its expert infos (abbreviation, message, severity)."""

    def __init__(self, elem, packet):
        self.packet = packet
        self.text = elem.get("showname")
        self.fields = {}
        self.raw = {}  # name -> the field's bytes in hex (PDML "value")
        self.experts = []
        self._walk(elem)

    def _walk(self, elem):
        for child in elem:
            name = child.get("name")
            if name == "_ws.expert":
                abbrev = [c.get("name") for c in child
                          if c.get("name", "").startswith("edgegrasp.expert.")]
                message = child.find("field[@name='_ws.expert.message']").get("show")
                severity = child.find("field[@name='_ws.expert.severity']").get("show")
                self.experts.append((abbrev[0] if abbrev else None, message, int(severity)))
                continue
            self.fields.setdefault(name, []).append(child.get("show"))
            self.raw.setdefault(name, []).append(child.get("value"))
            self._walk(child)

    def has(self, name):
        return name in self.fields

    def str(self, name, i=0):
        return self.fields[name][i]

    def int(self, name, i=0):
        return int(self.fields[name][i], 0)

    def ints(self, name):
        return [int(v, 0) for v in self.fields.get(name, [])]

    def floats(self, name):
        """Exact f32 values, from the field's bytes (the shown text has 6 significant digits)."""
        return [struct.unpack("<f", bytes.fromhex(v))[0] for v in self.raw.get(name, [])]

    def expert_names(self):
        return sorted((e[0] or "other").rsplit(".", 1)[-1] for e in self.experts)

    @property
    def type(self):
        return self.int("edgegrasp.type")

    @property
    def seq(self):
        return self.int("edgegrasp.seq")

    def __repr__(self):
        return f"<frame {self.packet.num}: {self.text} {self.experts}>"


class Packet:
    def __init__(self, elem):
        def first(name):
            f = elem.find(f".//field[@name='{name}']")
            return None if f is None else f.get("show")
        self.num = int(first("frame.number"))
        self.sport = int(first("tcp.srcport") or 0)
        self.dport = int(first("tcp.dstport") or 0)
        self.segment_count = first("tcp.segment.count")
        names = ({f.get("name") for f in elem.iter("field")}
                 | {p.get("name") for p in elem.iter("proto")})
        self.lua_errors = [f.get("showname") for f in elem.iter("field")
                           if f.get("name") == "_ws.lua.error"]
        self.malformed = "_ws.malformed" in names
        self.pdus = [Pdu(p, self) for p in elem.iter("proto") if p.get("name") == "edgegrasp"]


def decode(home, pcap, *args):
    xml = run_tshark(home, pcap, "-T", "pdml", *args)
    packets = [Packet(p) for p in ET.fromstring(xml).iter("packet")]
    for p in packets:
        assert not p.lua_errors, (p.num, p.lua_errors)
    return packets


def pdus_of(packets, port=None):
    return [d for p in packets for d in p.pdus if port is None or port in (p.sport, p.dport)]


def assert_clean(pdu):
    assert pdu.experts == [], pdu
    assert not pdu.packet.malformed, pdu
    if pdu.has("edgegrasp.header_crc.status"):
        assert pdu.int("edgegrasp.header_crc.status") == 1, pdu  # Good
    assert pdu.int("edgegrasp.payload_crc.status") == 1, pdu


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def assert_floats(got, want):
    assert got == [f32(w) for w in want], (got, want)


# ---- 1. golden frames and broken ones ------------------------------------------------------------

def golden(name):
    return eg.read_hex(GOLDEN / f"{name}.hex")


PING = struct.pack("<Q", 42)
ANGLE_AT_HALF_PI = 1.5707963705062866  # f32(pi/2): outside [-pi/2, pi/2)

# port -> (description, the client's frames, the expert names each of its PDUs must carry)
BROKEN = {
    41001: ("bad magic", [eg.frame(eg.PING, 1, PING, magic=b"EGRQ")], [["bad_magic"]]),
    41002: ("bad framing version", [eg.frame(eg.PING, 1, PING, version=2)], [["bad_version"]]),
    41003: ("bad header CRC", [eg.frame(eg.PING, 1, PING, header_crc=0x12345678)],
            [["bad_header_crc"]]),
    41004: ("bad payload CRC", [eg.frame(eg.PING, 1, PING, payload_crc=0x12345678)],
            [["bad_payload_crc"]]),
    41005: ("type 9", [eg.frame(9, 1, PING)], [["bad_type"]]),
    41006: ("reserved flag", [eg.frame(eg.PING, 1, PING, flags=0x8000)], [["bad_flags"]]),
    41007: ("length above 16 MiB", [eg.header(eg.FRAME, 1, b"", length=16 * 1024 * 1024 + 1)],
            [["too_large"]]),
    41008: ("PING of 9 bytes", [eg.frame(eg.PING, 1, PING + b"\0")], [["bad_length"]]),
    41009: ("BYE of 1 byte", [eg.frame(eg.BYE, 1, b"\0")], [["bad_length"]]),
    41010: ("GRASPS count 2 with one grasp",
            [eg.frame(eg.GRASPS, 1, eg.grasps_payload(
                1, [eg.grasp(1, 2, 3, 4, 0.1, 0.5, (0, 0, 5, 5), 0)], count=2))],
            [["bad_length"]]),
    41011: ("FRAME data_length beyond the payload",
            [eg.frame(eg.FRAME, 1, eg.frame_payload(eg.RAW, 3, 2, 2, 2, 2, 1 / 255, bytes(12),
                                                    data_length=13))],
            [["bad_length"]]),
    41012: ("HELLO_ACK reason cut short",
            [eg.frame(eg.HELLO_ACK, 1, struct.pack("<HHIIH", 0, 1, 4 << 20, 0, 7) + b"wel")],
            [["bad_length"]]),
    41013: ("device id with a space",
            [eg.frame(eg.HELLO, 1, eg.hello_payload(device=b"arm 01"))], [["bad_field"]]),
    41014: ("BYE with an unknown code", [eg.frame(eg.BYE, 1, struct.pack("<H", 99))],
            [["bad_field"]]),
    41015: ("RAW data not 3*h*w",
            [eg.frame(eg.FRAME, 1, eg.frame_payload(eg.RAW, 3, 2, 2, 2, 2, 1 / 255, bytes(11)))],
            [["bad_field"]]),
    41016: ("grasp angle at pi/2 and score above 1",
            [eg.frame(eg.GRASPS, 1, eg.grasps_payload(
                1, [eg.grasp(1, 2, 3, 4, ANGLE_AT_HALF_PI, 1.5, (0, 0, 5, 5), 0)]))],
            [["bad_field", "bad_field"]]),
    41017: ("FRAME reserved byte and zero_point",
            [eg.frame(eg.FRAME, 1, eg.frame_payload(eg.JPEG, 3, 8, 8, 8, 8, 1 / 255,
                                                    bytes([0xFF, 0xD8, 0xFF, 0xD9]),
                                                    reserved=1, zero_point=3))],
            [["bad_field", "bad_field"]]),
    41018: ("seq not increasing", [eg.frame(eg.PING, 5, PING), eg.frame(eg.PING, 5, PING)],
            [[], ["seq_order"]]),
    41019: ("ERROR with code 0", [eg.frame(eg.ERROR, 1, struct.pack("<H", 0) + eg.str16(b"x"))],
            [["bad_field"]]),
    41020: ("seq 0", [eg.frame(eg.PING, 0, PING)], [["seq_order"]]),
    41021: ("a second HELLO", [golden("hello"), eg.frame(eg.HELLO, 2, eg.hello_payload())],
            [[], ["unexpected"]]),
}
WARNINGS = ("seq_order", "unexpected", "above_limit")

SEVERITY_ERROR, SEVERITY_WARN = 8388608, 6291456


@pytest.fixture(scope="module")
def golden_capture(tmp_path_factory):
    """Writes the pcap; returns (path, what happened where)."""
    pcap = eg.Pcap()
    where = {}

    # The golden frames as one session, each in its own segment.
    s = eg.Stream(pcap, 40000)
    session = [("c", "hello"), ("s", "hello_ack_accepted"), ("c", "frame_latent"),
               ("c", "frame_raw"), ("c", "frame_jpeg"), ("s", "grasps"), ("s", "grasps_empty"),
               ("c", "ping"), ("s", "pong"), ("s", "error"), ("c", "bye")]
    where["session"] = {name: s.send(side, golden(name)) for side, name in session}
    s.close()

    # A refused HELLO.
    s = eg.Stream(pcap, 40001)
    where["refused"] = [s.send("c", golden("hello")), s.send("s", golden("hello_ack_refused"))]
    s.close()

    # One frame across three segments: the header cut after 10 bytes, the payload in two.
    s = eg.Stream(pcap, 40002)
    where["split_request"] = s.send("c", golden("frame_latent"))
    g = golden("grasps")
    where["split"] = [s.send("s", g[:10]), s.send("s", g[10:70]), s.send("s", g[70:])]
    s.close()

    # Two frames in one segment; then three frames over two segments, cut inside the second.
    s = eg.Stream(pcap, 40003)
    where["two_in_one"] = s.send("c", golden("ping") + golden("bye"))
    s.close()
    s = eg.Stream(pcap, 40004)
    raw, jpeg, ping = golden("frame_raw"), golden("frame_jpeg"), golden("ping")
    where["straddle"] = [s.send("c", raw + jpeg[:30]), s.send("c", jpeg[30:] + ping)]
    s.close()

    # The server's announced max_payload, then a FRAME above it.
    s = eg.Stream(pcap, 40005)
    s.send("c", golden("hello"))
    s.send("s", eg.frame(eg.HELLO_ACK, 1, struct.pack("<HHII", 0, 1, 40, 0) + eg.str16(b"")))
    where["above_limit"] = s.send("c", golden("frame_raw"))  # 44-byte payload > 40
    s.close()

    for port, (_, frames, _) in BROKEN.items():
        s = eg.Stream(pcap, port)
        for f in frames:
            s.send("c", f)
        s.close()

    # Not on a registered port: found by the heuristic (or "Decode As").
    s = eg.Stream(pcap, 42000, server_port=42001)
    where["heuristic"] = [s.send("c", golden("ping")), s.send("s", golden("pong"))]
    s.close()
    # Another port, for the port preference.
    s = eg.Stream(pcap, 43000, server_port=43001)
    where["pref_port"] = [s.send("c", golden("ping")), s.send("s", golden("pong"))]
    s.close()

    path = tmp_path_factory.mktemp("golden") / "golden.pcap"
    pcap.write(path)
    return path, where


@pytest.fixture(scope="module")
def golden_decoded(home, golden_capture):
    path, where = golden_capture
    packets = decode(home, path)
    return {p.num: p for p in packets}, where


def header_expectations(data):
    magic, version, msg_type, flags, seq, length, pcrc, hcrc = struct.unpack("<4sBBHIIII",
                                                                            data[:24])
    return {"edgegrasp.magic": magic.hex(":"), "edgegrasp.version": version,
            "edgegrasp.type": msg_type, "edgegrasp.flags": flags, "edgegrasp.seq": seq,
            "edgegrasp.payload_length": length, "edgegrasp.payload_crc": pcrc,
            "edgegrasp.header_crc": hcrc}


# Field values of protocol/golden/make_golden.py (beyond the header).
GOLDEN_FIELDS = {
    "hello": {"edgegrasp.hello.version_min": 1, "edgegrasp.hello.version_max": 1,
              "edgegrasp.hello.device_id_length": 6, "edgegrasp.hello.device_id": "arm-01",
              "edgegrasp.hello.model_id": 0x0123456789ABCDEF, "edgegrasp.hello.schemes": 0x6,
              "edgegrasp.hello.schemes.latent": 1, "edgegrasp.hello.schemes.jpeg": 1,
              "edgegrasp.hello.schemes.raw": 0, "edgegrasp.hello.latent_channels": 16,
              "edgegrasp.hello.downsample": 8},
    "hello_ack_accepted": {"edgegrasp.hello_ack.status": 0, "edgegrasp.hello_ack.version": 1,
                           "edgegrasp.hello_ack.max_payload": 4 << 20,
                           "edgegrasp.hello_ack.idle_timeout_ms": 10000,
                           "edgegrasp.hello_ack.reason_length": 7,
                           "edgegrasp.hello_ack.reason": "welcome"},
    "hello_ack_refused": {"edgegrasp.hello_ack.status": 10, "edgegrasp.hello_ack.version": 0,
                          "edgegrasp.hello_ack.max_payload": 0,
                          "edgegrasp.hello_ack.idle_timeout_ms": 0,
                          "edgegrasp.hello_ack.reason": "unknown model"},
    "frame_latent": {"edgegrasp.frame.capture_us": 1_700_000_000_000_000,
                     "edgegrasp.frame.scheme": 1, "edgegrasp.frame.reserved": 0,
                     "edgegrasp.frame.channels": 16, "edgegrasp.frame.height": 30,
                     "edgegrasp.frame.width": 40, "edgegrasp.frame.image_height": 240,
                     "edgegrasp.frame.image_width": 320, "edgegrasp.frame.scale": [0.5],
                     "edgegrasp.frame.zero_point": 0, "edgegrasp.frame.data_length": 8,
                     "edgegrasp.frame.data": "00:01:02:03:fc:fd:fe:ff",
                     "edgegrasp.frame.shape": "16x30x40", "edgegrasp.frame.image_size": "240x320"},
    "frame_raw": {"edgegrasp.frame.capture_us": 5, "edgegrasp.frame.scheme": 3,
                  "edgegrasp.frame.channels": 3, "edgegrasp.frame.height": 2,
                  "edgegrasp.frame.width": 2, "edgegrasp.frame.image_height": 2,
                  "edgegrasp.frame.image_width": 2, "edgegrasp.frame.scale": [1 / 255],
                  "edgegrasp.frame.zero_point": 0, "edgegrasp.frame.data_length": 12,
                  "edgegrasp.frame.data": bytes(range(12)).hex(":"),
                  "edgegrasp.frame.shape": "3x2x2"},
    "frame_jpeg": {"edgegrasp.frame.capture_us": 6, "edgegrasp.frame.scheme": 2,
                   "edgegrasp.frame.channels": 3, "edgegrasp.frame.height": 8,
                   "edgegrasp.frame.width": 8, "edgegrasp.frame.scale": [1 / 255],
                   "edgegrasp.frame.data_length": 6, "edgegrasp.frame.data": "ff:d8:ff:e0:ff:d9",
                   "edgegrasp.frame.shape": "3x8x8", "edgegrasp.frame.image_size": "8x8"},
    "grasps": {"edgegrasp.grasps.frame_seq": 2, "edgegrasp.grasps.queue_us": 120,
               "edgegrasp.grasps.decode_us": 9000, "edgegrasp.grasps.detect_us": 21000,
               "edgegrasp.grasps.count": 2, "edgegrasp.grasps.reserved": 0,
               "edgegrasp.grasp.index": [0, 1],
               "edgegrasp.grasp.cx": [160.0, 10.5], "edgegrasp.grasp.cy": [120.0, 20.25],
               "edgegrasp.grasp.width": [40.0, 8.0], "edgegrasp.grasp.height": [20.0, 4.0],
               "edgegrasp.grasp.angle": [0.5, -1.5], "edgegrasp.grasp.score": [0.75, 0.125],
               "edgegrasp.grasp.box_x0": [120.0, 0.0], "edgegrasp.grasp.box_y0": [90.0, 0.0],
               "edgegrasp.grasp.box_x1": [200.0, 30.0], "edgegrasp.grasp.box_y1": [150.0, 40.0],
               "edgegrasp.grasp.object_id": [0, 1], "edgegrasp.grasp.reserved": [0, 0]},
    "grasps_empty": {"edgegrasp.grasps.frame_seq": 3, "edgegrasp.grasps.queue_us": 0,
                     "edgegrasp.grasps.decode_us": 0, "edgegrasp.grasps.detect_us": 0,
                     "edgegrasp.grasps.count": 0},
    "ping": {"edgegrasp.ping.sent_us": 42},
    "pong": {"edgegrasp.pong.echo_us": 42, "edgegrasp.pong.server_us": 77},
    "error": {"edgegrasp.error.code": 8, "edgegrasp.error.text_length": 11,
              "edgegrasp.error.text": "frame.shape"},
    "bye": {"edgegrasp.bye.reason": 0},
}


def assert_fields(pdu, expected):
    for name, want in expected.items():
        assert pdu.has(name), (name, pdu)
        if isinstance(want, list):
            if want and isinstance(want[0], float):
                assert_floats(pdu.floats(name), want)
            else:
                assert pdu.ints(name) == want, (name, pdu.fields[name])
        elif isinstance(want, str):
            assert pdu.str(name) == want, (name, pdu.fields[name])
        else:
            assert pdu.ints(name) == [want], (name, pdu.fields[name])


def test_golden_session_every_field(golden_decoded):
    packets, where = golden_decoded
    for name, num in where["session"].items():
        pdus = packets[num].pdus
        assert len(pdus) == 1, (name, pdus)
        pdu = pdus[0]
        assert_clean(pdu)
        assert_fields(pdu, header_expectations(golden(name)))
        assert_fields(pdu, GOLDEN_FIELDS[name])
    # The answers name their requests.
    grasps = packets[where["session"]["grasps"]].pdus[0]
    assert grasps.int("edgegrasp.request_in") == where["session"]["frame_latent"]
    empty = packets[where["session"]["grasps_empty"]].pdus[0]
    assert empty.int("edgegrasp.request_in") == where["session"]["frame_raw"]
    pong = packets[where["session"]["pong"]].pdus[0]
    assert pong.int("edgegrasp.request_in") == where["session"]["ping"]
    # Names in the tree: type, scheme and error codes.
    assert "GRASPS seq=2 frame_seq=2 2 grasps" in grasps.text
    assert "ERROR seq=9 bad_field" in packets[where["session"]["error"]].pdus[0].text
    assert "FRAME seq=2 LATENT 16x30x40" in packets[where["session"]["frame_latent"]].pdus[0].text


def test_golden_refused_hello_ack(golden_decoded):
    packets, where = golden_decoded
    hello, ack = (packets[n].pdus for n in where["refused"])
    assert_clean(ack[0])
    assert_fields(ack[0], GOLDEN_FIELDS["hello_ack_refused"])
    assert "refused: unknown_model" in ack[0].text


def test_frame_split_across_three_segments(golden_decoded):
    packets, where = golden_decoded
    first, second, third = where["split"]
    assert packets[first].pdus == [] and packets[second].pdus == []
    assert packets[third].segment_count == "3"
    (pdu,) = packets[third].pdus
    assert_clean(pdu)
    assert_fields(pdu, header_expectations(golden("grasps")))
    assert_fields(pdu, GOLDEN_FIELDS["grasps"])
    assert pdu.int("edgegrasp.request_in") == where["split_request"]


def test_several_frames_in_one_segment(golden_decoded):
    packets, where = golden_decoded
    ping, bye = packets[where["two_in_one"]].pdus
    for pdu, name in ((ping, "ping"), (bye, "bye")):
        assert_clean(pdu)
        assert_fields(pdu, header_expectations(golden(name)))
        assert_fields(pdu, GOLDEN_FIELDS[name])
    first, second = (packets[n].pdus for n in where["straddle"])
    assert [p.type for p in first] == [eg.FRAME]
    assert [p.type for p in second] == [eg.FRAME, eg.PING]
    for pdu, name in ((first[0], "frame_raw"), (second[0], "frame_jpeg"), (second[1], "ping")):
        assert_clean(pdu)
        assert_fields(pdu, GOLDEN_FIELDS[name])


def test_frame_above_the_announced_max_payload(golden_decoded):
    packets, where = golden_decoded
    (pdu,) = packets[where["above_limit"]].pdus
    assert pdu.expert_names() == ["above_limit"], pdu
    assert pdu.experts[0][2] == SEVERITY_WARN
    assert "max_payload 40" in pdu.experts[0][1]


@pytest.mark.parametrize("port", sorted(BROKEN))
def test_broken_frame_expert_info(golden_decoded, port):
    packets, _ = golden_decoded
    description, frames, expected = BROKEN[port]
    pdus = pdus_of(packets.values(), port)
    assert [p.expert_names() for p in pdus] == expected, (description, pdus)
    for pdu in pdus:
        for name, message, severity in pdu.experts:
            want = SEVERITY_WARN if name.rsplit(".", 1)[1] in WARNINGS else SEVERITY_ERROR
            assert severity == want, (description, pdu)
            # Every message names the error code a receiver would answer with.
            assert re.search(r": [a-z_]+$", message), message


def test_broken_frames_keep_their_readable_fields(golden_decoded):
    packets, _ = golden_decoded
    # Bad header CRC: the header is shown with the CRC it should have had, the PING still read.
    (pdu,) = pdus_of(packets.values(), 41003)
    assert pdu.int("edgegrasp.header_crc.status") == 0  # Bad
    want = eg.crc32c(eg.frame(eg.PING, 1, PING)[:20])
    assert pdu.int("edgegrasp.header_crc.computed") == want
    assert pdu.int("edgegrasp.ping.sent_us") == 42
    # Bad payload CRC.
    (pdu,) = pdus_of(packets.values(), 41004)
    assert pdu.int("edgegrasp.payload_crc.status") == 0
    assert pdu.int("edgegrasp.payload_crc.computed") == eg.crc32c(PING)
    # Bad magic: nothing decoded past the magic.
    (pdu,) = pdus_of(packets.values(), 41001)
    assert not pdu.has("edgegrasp.type") and pdu.has("edgegrasp.undecoded")


def test_every_single_bit_flip_of_a_golden_frame_is_flagged(home, tmp_path):
    """SPEC.md §3: both CRCs come before any field is trusted, so any single corrupted byte of a
    valid frame is detected. Each golden frame with each of its bytes' lowest bit flipped, one
    TCP stream each: the first frame of every stream carries an error, and the dissector never
    fails (no Lua error, nothing left waiting for reassembly)."""
    pcap = eg.Pcap()
    cases = {}
    port = 20000
    for path in sorted(GOLDEN.glob("*.hex")):
        data = eg.read_hex(path)
        for i in range(len(data)):
            bad = bytearray(data)
            bad[i] ^= 0x01
            s = eg.Stream(pcap, port)
            cases[port] = (path.stem, i, s.send("c", bytes(bad)))
            s.close()
            port += 1
    pcap_path = tmp_path / "flips.pcap"
    pcap.write(pcap_path)
    # -T fields: PDML of some 4000 packets takes long to write and parse on a loaded machine.
    out = run_tshark(home, pcap_path, "-Y", "edgegrasp || _ws.lua.error", "-T", "fields",
                     "-E", "aggregator=;", "-e", "frame.number", "-e", "_ws.lua.error",
                     "-e", "_ws.expert.severity")
    rows = {}
    for line in out.splitlines():
        num, lua_error, severities = line.split("\t")
        rows[int(num)] = (lua_error, [int(v) for v in severities.split(";") if v])
    for port, (name, i, num) in cases.items():
        assert num in rows, (name, i, "not dissected in its own segment")
        lua_error, severities = rows[num]
        assert lua_error == "", (name, i, lua_error)
        assert SEVERITY_ERROR in severities, (name, i, severities)
    assert all(r[0] == "" for r in rows.values())


def test_ports_heuristic_and_decode_as(home, golden_capture, golden_decoded):
    packets, where = golden_decoded
    # Default: 7443 by port, 42001 by the heuristic, 43001 likewise.
    for num in where["heuristic"] + where["pref_port"]:
        assert len(packets[num].pdus) == 1
    path, _ = golden_capture
    # Heuristic off, the port preference moved to 43001, "Decode As" for 42001.
    other = {p.num: p for p in decode(home, path, "-o", "edgegrasp.heuristic:FALSE",
                                      "-o", "edgegrasp.ports:43001",
                                      "-d", "tcp.port==42001,edgegrasp")}
    for num in where["heuristic"] + where["pref_port"]:
        (pdu,) = other[num].pdus
        assert_clean(pdu)
    assert other[where["session"]["hello"]].pdus == []  # 7443 no longer registered
    none = {p.num: p for p in decode(home, path, "-o", "edgegrasp.heuristic:FALSE",
                                     "-o", "edgegrasp.ports:43001")}
    assert none[where["heuristic"][0]].pdus == []


def test_fields_output(home, golden_capture, golden_decoded):
    """The plain `tshark -T fields` view: one line per packet, a value per frame."""
    path, where = golden_capture
    out = run_tshark(home, path, "-Y", "tcp.port==40000 && edgegrasp", "-T", "fields",
                     "-e", "frame.number", "-e", "edgegrasp.type", "-e", "edgegrasp.seq",
                     "-e", "edgegrasp.grasps.frame_seq", "-e", "edgegrasp.grasps.count")
    rows = [line.split("\t") for line in out.splitlines()]
    session = where["session"]
    assert [int(r[0]) for r in rows] == sorted(session.values())
    assert [(int(r[1]), int(r[2])) for r in rows] == [
        (1, 1), (2, 1), (3, 2), (3, 3), (3, 4), (4, 2), (4, 3), (5, 7), (6, 7), (7, 9), (8, 10)]
    assert [(r[3], r[4]) for r in rows if r[1] == "4"] == [("2", "2"), ("3", "0")]


# ---- capturing on lo -----------------------------------------------------------------------------

class Capture:
    """dumpcap on lo with a port filter, stopped by SIGTERM."""

    def __init__(self, path, port, workdir):
        if DUMPCAP is None:
            pytest.skip("dumpcap is not installed")
        self.path = path
        self.err = workdir / f"dumpcap-{port}.err"
        self.proc = subprocess.Popen(
            [DUMPCAP, "-i", "lo", "-f", f"tcp port {port}", "-w", str(path), "-q",
             "-a", "duration:240"],
            stdout=subprocess.DEVNULL, stderr=open(self.err, "w"))
        deadline = time.monotonic() + 30
        while "File:" not in self.err.read_text():
            if self.proc.poll() is not None:
                why = " ".join(line.strip() for line in self.err.read_text().splitlines()
                               if line.strip() and not line.startswith("Capturing on"))
                pytest.skip(f"cannot capture on lo: {why[:300]}")
            if time.monotonic() > deadline:
                self.stop()
                pytest.fail("dumpcap did not start")
            time.sleep(0.05)
        time.sleep(0.5)  # the filter is attached when it says so; a margin for a loaded machine

    def stop(self):
        if self.proc.poll() is None:
            time.sleep(0.3)  # the last FIN/ACK
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def stop_process(proc, sig=signal.SIGTERM, timeout=60):
    if proc is None or proc.poll() is not None:
        return proc.returncode if proc else None
    proc.send_signal(sig)
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
        return None


# ---- 2. live capture of the real server and edge -------------------------------------------------

SERVER = os.environ.get("EDGEGRASP_SERVER_BIN")
EDGE = os.environ.get("EDGEGRASP_EDGE_BIN")
BACKEND = os.environ.get("EDGEGRASP_SERVER_BACKEND", "torch")
POINT = 1
IMAGE_H, IMAGE_W = 240, 320
LIVE_FRAMES = 4


@pytest.fixture(scope="module")
def live(tmp_path_factory, home):
    if not (SERVER and EDGE):
        pytest.skip("EDGEGRASP_SERVER_BIN and EDGEGRASP_EDGE_BIN are not set")
    work = tmp_path_factory.mktemp("live")
    codec = ROOT / "models" / "codec"
    decoder = codec / f"decoder_{POINT}{'.onnx' if BACKEND == 'opencv' else '.pt'}"
    port_file = work / "ports"
    server_log = work / "server.log"
    server = edge = capture = None
    started = time.monotonic()
    try:
        server = subprocess.Popen(
            [SERVER, "--insecure", "--host", "127.0.0.1", "--port", "0", "--metrics-port", "0",
             "--port-file", str(port_file), "--backend", BACKEND,
             "--detector-dir", str(ROOT / "models" / "detector"), "--threads", "2",
             "--max-delay-ms", "5", "--max-queue-ms", "0",
             "--codec", f"{codec / f'encoder_{POINT}.egm'}={decoder}"],
            stdout=open(server_log, "w"), stderr=subprocess.STDOUT)
        # LibTorch and the models under ASan on a loaded machine: tens of seconds.
        deadline = time.monotonic() + 180
        while not port_file.exists():
            assert server.poll() is None, "server exited:\n" + server_log.read_text()
            assert time.monotonic() < deadline, "server start timed out:\n" + server_log.read_text()
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        server_ready = time.monotonic() - started
        capture = Capture(work / "live.pcapng", port, work)
        edge_log = work / "edge.jsonl"
        edge_err = work / "edge.err"
        edge = subprocess.Popen(
            [EDGE, "--insecure", "--host", "127.0.0.1", "--port", str(port), "--device", "robot-1",
             "--models", str(codec), "--point", str(POINT), "--scheme", "auto",
             "--frames", str(LIVE_FRAMES), "--objects", "1-3",
             "--calibration", str(ROOT / "edge_fw" / "app" / "config" / "sim_camera.json"),
             "--accuracy-table", str(codec / "grasp_accuracy" / "results.json"),
             # The sanitizer build's server takes seconds a frame: behaviour, not speed.
             "--max-age-ms", "60000", "--answer-timeout-ms", "120000", "--log", str(edge_log)],
            stdout=subprocess.DEVNULL, stderr=open(edge_err, "w"))
        rc = edge.wait(timeout=180)
        assert rc == 0, edge_err.read_text()
        capture.stop()
        assert stop_process(server) == 0, server_log.read_text()
        lines = [json.loads(line) for line in edge_log.read_text().splitlines() if line.strip()]
        yield {"pcap": capture.path, "port": port, "log": lines,
               "server_log": server_log.read_text(), "server_ready_s": server_ready}
    finally:
        if edge is not None and edge.poll() is None:
            stop_process(edge, signal.SIGKILL)
        if capture is not None:
            capture.stop()
        stop_process(server, signal.SIGKILL)


def test_live_capture_matches_what_was_sent(home, live):
    port = live["port"]
    # "Decode As" on the server's port (heuristic off: the port alone decides).
    packets = decode(home, live["pcap"], "-o", "edgegrasp.heuristic:FALSE",
                     "-d", f"tcp.port=={port},edgegrasp")
    pdus = pdus_of(packets)
    for pdu in pdus:
        assert_clean(pdu)
    up = [p for p in pdus if p.packet.dport == port]      # edge -> server
    down = [p for p in pdus if p.packet.sport == port]    # server -> edge
    for direction in (up, down):
        seqs = [p.seq for p in direction]
        assert seqs == sorted(set(seqs)), seqs  # strictly increasing (SPEC.md §7.3)

    # "codec 0x… (v1 model file): 64 latent channels, f = 8, …" (the kind in brackets since codec v2)
    m = re.search(r"codec (0x[0-9a-f]+)(?: \([^)]*\))?: (\d+) latent channels, f = (\d+)",
                  live["server_log"])
    assert m, live["server_log"]
    model_id, channels, downsample = int(m.group(1), 16), int(m.group(2)), int(m.group(3))
    log = live["log"]
    connected = [l for l in log if l["event"] == "connected"]
    frames = [l for l in log if l["event"] == "frame"]
    assert len(connected) == 1 and len(frames) == LIVE_FRAMES, log

    # HELLO / HELLO_ACK.
    hello, ack = up[0], down[0]
    assert hello.type == eg.HELLO and ack.type == eg.HELLO_ACK
    assert hello.str("edgegrasp.hello.device_id") == "robot-1"
    assert hello.int("edgegrasp.hello.model_id") == model_id
    assert hello.int("edgegrasp.hello.latent_channels") == channels
    assert hello.int("edgegrasp.hello.downsample") == downsample
    options = {o["scheme"] for o in frames[0]["decision"]["options"]}
    bits = {"LATENT": 2, "JPEG": 4, "RAW": 8}
    assert hello.int("edgegrasp.hello.schemes") == sum(bits[s] for s in options)
    assert ack.int("edgegrasp.hello_ack.status") == 0
    assert ack.int("edgegrasp.hello_ack.version") == 1
    assert ack.int("edgegrasp.hello_ack.max_payload") == connected[0]["max_payload"]

    # Each FRAME and its GRASPS as the edge logged them.
    wire_frames = {p.seq: p for p in up if p.type == eg.FRAME}
    answers = {p.int("edgegrasp.grasps.frame_seq"): p for p in down if p.type == eg.GRASPS}
    assert len(wire_frames) == len([f for f in frames if f["wire_bytes"] > 0])
    for f in frames:
        assert "seq" in f, f  # answered
        frame = wire_frames[f["seq"]]
        scheme = frame.int("edgegrasp.frame.scheme")
        assert {1: "LATENT", 2: "JPEG", 3: "RAW"}[scheme] == f["scheme"]
        assert frame.int("edgegrasp.frame.data_length") == f["bytes"]
        assert frame.int("edgegrasp.payload_length") + 24 == f["wire_bytes"]
        assert frame.int("edgegrasp.frame.capture_us") == f["t_capture_us"]
        if scheme == 1:
            shape = f"{channels}x{-(-IMAGE_H // downsample)}x{-(-IMAGE_W // downsample)}"
        else:
            shape = f"3x{IMAGE_H}x{IMAGE_W}"
        assert frame.str("edgegrasp.frame.shape") == shape
        assert frame.str("edgegrasp.frame.image_size") == f"{IMAGE_H}x{IMAGE_W}"

        grasps = answers[f["seq"]]
        assert grasps.int("edgegrasp.request_in") == frame.packet.num
        assert grasps.int("edgegrasp.grasps.count") == f["grasps"]
        assert len(grasps.floats("edgegrasp.grasp.cx")) == f["grasps"]
        for name in ("queue", "decode", "detect"):
            us = grasps.int(f"edgegrasp.grasps.{name}_us")
            assert abs(us / 1000 - f["server"][f"{name}_ms"]) < 0.0006, (name, us, f)
        if f["grasps"] > 0:
            best = f["best_px"]
            for name, places in (("cx", 2), ("cy", 2), ("width", 2), ("height", 2),
                                 ("angle", 4), ("score", 4)):
                got = grasps.floats(f"edgegrasp.grasp.{name}")[0]
                assert abs(got - best[name]) <= 0.6 * 10 ** -places, (name, got, best)

    # PING/PONG: each PONG echoes a PING of this capture.
    pings = {p.int("edgegrasp.ping.sent_us"): p for p in up if p.type == eg.PING}
    pongs = [p for p in down if p.type == eg.PONG]
    assert pongs, "no PONG in the capture"
    for pong in pongs:
        ping = pings[pong.int("edgegrasp.pong.echo_us")]
        assert pong.int("edgegrasp.request_in") == ping.packet.num

    # Orderly close both ways (SPEC.md §5.7).
    assert up[-1].type == eg.BYE and up[-1].int("edgegrasp.bye.reason") == 0
    assert down[-1].type == eg.BYE and down[-1].int("edgegrasp.bye.reason") == 0

    # The same through -T fields: a type and a seq per frame, in order.
    out = run_tshark(home, live["pcap"], "-o", "edgegrasp.heuristic:FALSE",
                     "-d", f"tcp.port=={port},edgegrasp", "-Y", "edgegrasp", "-T", "fields",
                     "-E", "aggregator=;", "-e", "edgegrasp.type", "-e", "edgegrasp.seq")
    pairs = []
    for line in out.splitlines():
        types, seqs = line.split("\t")
        pairs += list(zip(map(int, types.split(";")), map(int, seqs.split(";"))))
    assert pairs == [(p.type, p.seq) for p in pdus]


def test_live_capture_found_by_the_heuristic(home, live):
    """No port given: the heuristic finds the stream on the server's random port."""
    types = [p.type for p in pdus_of(decode(home, live["pcap"]))]
    assert types[:2] == [eg.HELLO, eg.HELLO_ACK] and types.count(eg.FRAME) == LIVE_FRAMES


# ---- 3. TLS with a key log -----------------------------------------------------------------------

@pytest.fixture(scope="module")
def tls_capture(tmp_path_factory):
    openssl = shutil.which("openssl")
    if openssl is None:
        pytest.skip("openssl is not installed")
    work = tmp_path_factory.mktemp("tls")
    key, cert, keylog = work / "key.pem", work / "cert.pem", work / "keys.txt"
    subprocess.run([openssl, "req", "-x509", "-newkey", "ec", "-pkeyopt",
                    "ec_paramgen_curve:P-256", "-nodes", "-keyout", str(key), "-out", str(cert),
                    "-days", "1", "-subj", "/CN=localhost"], check=True, capture_output=True)
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    listener.settimeout(60)
    port = listener.getsockname()[1]
    raw = eg.frame(eg.FRAME, 2, eg.frame_payload(eg.RAW, 3, IMAGE_H, IMAGE_W, IMAGE_H, IMAGE_W,
                                                 1 / 255, bytes(3 * IMAGE_H * IMAGE_W)))
    up = golden("hello") + raw + golden("ping") + golden("bye")
    down = golden("hello_ack_accepted") + golden("grasps") + golden("pong")
    received = []

    def serve():
        sctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
        sctx.minimum_version = ssl.TLSVersion.TLSv1_3
        sctx.load_cert_chain(cert, key)
        conn, _ = listener.accept()
        with sctx.wrap_socket(conn, server_side=True) as s:
            data = b""
            while len(data) < len(up):
                chunk = s.recv(65536)
                if not chunk:
                    break
                data += chunk
            received.append(data)
            s.sendall(down)

    capture = Capture(work / "tls.pcapng", port, work)
    try:
        server = threading.Thread(target=serve, daemon=True)
        server.start()
        cctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
        cctx.minimum_version = ssl.TLSVersion.TLSv1_3
        cctx.load_verify_locations(cert)
        cctx.keylog_filename = str(keylog)
        with socket.create_connection(("127.0.0.1", port), timeout=60) as sock:
            with cctx.wrap_socket(sock, server_hostname="localhost") as s:
                s.sendall(up)
                got = b""
                while len(got) < len(down):
                    chunk = s.recv(65536)
                    if not chunk:
                        break
                    got += chunk
        server.join(timeout=60)
        assert received == [up] and got == down
    finally:
        capture.stop()
        listener.close()
    return capture.path, port, keylog


def test_tls_capture_decrypted_with_the_key_log(home, tls_capture):
    path, port, keylog = tls_capture
    packets = decode(home, path, "-o", f"tls.keylog_file:{keylog}",
                     "-o", f"edgegrasp.ports:{port}", "-o", "edgegrasp.heuristic:FALSE")
    pdus = pdus_of(packets)
    for pdu in pdus:
        assert_clean(pdu)
    assert [(p.type, p.seq) for p in pdus if p.packet.dport == port] == [
        (eg.HELLO, 1), (eg.FRAME, 2), (eg.PING, 7), (eg.BYE, 10)]
    assert [(p.type, p.seq) for p in pdus if p.packet.sport == port] == [
        (eg.HELLO_ACK, 1), (eg.GRASPS, 2), (eg.PONG, 7)]
    frame = [p for p in pdus if p.type == eg.FRAME][0]
    assert frame.int("edgegrasp.frame.data_length") == 3 * IMAGE_H * IMAGE_W

    # Without the keys the stream stays TLS: nothing is taken for a broken edgegrasp frame.
    packets = decode(home, path, "-o", f"edgegrasp.ports:{port}")
    assert pdus_of(packets) == []
