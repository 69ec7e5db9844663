"""Frames of protocol/SPEC.md and a small pcap writer for the dissector's tests.

The frames are built here from SPEC.md (struct and a bitwise CRC-32C), independently of both the
C++ encoder and the Lua dissector; the pcap holds Ethernet/IPv4/TCP packets with real sequence
numbers, a three-way handshake per stream and valid IPv4 and TCP checksums.
"""
import struct

HEADER_SIZE = 24
HELLO, HELLO_ACK, FRAME, GRASPS, PING, PONG, ERROR, BYE = range(1, 9)
LATENT, JPEG, RAW = 1, 2, 3


def crc32c(data: bytes) -> int:
    crc = 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


assert crc32c(b"123456789") == 0xE3069283


def header(msg_type, seq, payload, *, magic=b"EGRP", version=1, flags=0, length=None,
           payload_crc=None, header_crc=None) -> bytes:
    """The 24-byte header; every argument after `payload` overrides a correct value."""
    head = magic + struct.pack("<BBHIII", version, msg_type, flags, seq,
                               len(payload) if length is None else length,
                               crc32c(payload) if payload_crc is None else payload_crc)
    return head + struct.pack("<I", crc32c(head) if header_crc is None else header_crc)


def frame(msg_type, seq, payload, **overrides) -> bytes:
    return header(msg_type, seq, payload, **overrides) + payload


def str8(s: bytes) -> bytes:
    return struct.pack("<B", len(s)) + s


def str16(s: bytes) -> bytes:
    return struct.pack("<H", len(s)) + s


def hello_payload(device=b"arm-01", model_id=0x0123456789ABCDEF,
                  schemes=(1 << LATENT) | (1 << JPEG), channels=16, downsample=8,
                  vmin=1, vmax=1) -> bytes:
    return (struct.pack("<HH", vmin, vmax) + str8(device)
            + struct.pack("<QIHH", model_id, schemes, channels, downsample))


def frame_payload(scheme, channels, height, width, image_h, image_w, scale, data, *,
                  capture_us=0, zero_point=0, reserved=0, data_length=None) -> bytes:
    return struct.pack("<QBBHHHHHfiI", capture_us, scheme, reserved, channels, height, width,
                       image_h, image_w, scale, zero_point,
                       len(data) if data_length is None else data_length) + data


def grasp(cx, cy, w, h, angle, score, box, object_id, reserved=0) -> bytes:
    return struct.pack("<10fHH", cx, cy, w, h, angle, score, *box, object_id, reserved)


def grasps_payload(frame_seq, grasps, *, queue_us=0, decode_us=0, detect_us=0, count=None):
    return struct.pack("<IIIIHH", frame_seq, queue_us, decode_us, detect_us,
                       len(grasps) if count is None else count, 0) + b"".join(grasps)


def read_hex(path) -> bytes:
    with open(path) as f:
        return bytes.fromhex(f.read())


# ---- pcap ----------------------------------------------------------------------------------------

def _checksum(data: bytes) -> int:
    if len(data) % 2:
        data += b"\0"
    s = sum(struct.unpack(f"!{len(data) // 2}H", data))
    while s >> 16:
        s = (s & 0xFFFF) + (s >> 16)
    return ~s & 0xFFFF


def _ip(addr: str) -> bytes:
    return bytes(int(x) for x in addr.split("."))


class Pcap:
    """Classic libpcap file, Ethernet link type, microsecond timestamps."""

    def __init__(self):
        self.records = []
        self.usec = 1_700_000_000 * 1_000_000

    def packet(self, src, dst, sport, dport, seq, ack, flags, payload=b""):
        tcp = struct.pack("!HHIIBBHHH", sport, dport, seq & 0xFFFFFFFF, ack & 0xFFFFFFFF,
                          5 << 4, flags, 65535, 0, 0) + payload
        pseudo = _ip(src) + _ip(dst) + struct.pack("!BBH", 0, 6, len(tcp))
        csum = _checksum(pseudo + tcp)
        tcp = tcp[:16] + struct.pack("!H", csum) + tcp[18:]
        ip = struct.pack("!BBHHHBBH4s4s", 0x45, 0, 20 + len(tcp), len(self.records) & 0xFFFF,
                         0x4000, 64, 6, 0, _ip(src), _ip(dst))
        ip = ip[:10] + struct.pack("!H", _checksum(ip)) + ip[12:]
        eth = b"\x02\x00\x00\x00\x00\x02" + b"\x02\x00\x00\x00\x00\x01" + b"\x08\x00"
        self.usec += 1000
        self.records.append((self.usec, eth + ip + tcp))
        return len(self.records)  # the frame number of this packet

    def write(self, path):
        with open(path, "wb") as f:
            f.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 262144, 1))
            for usec, data in self.records:
                f.write(struct.pack("<IIII", usec // 1_000_000, usec % 1_000_000, len(data),
                                    len(data)) + data)


SYN, ACK, PSH, FIN = 0x02, 0x10, 0x08, 0x01


class Stream:
    """One TCP connection in a Pcap: client (the edge) and server (the port)."""

    def __init__(self, pcap, client_port, server_port=7443, client="10.0.0.2", server="10.0.0.1"):
        self.pcap = pcap
        self.ends = {"c": (client, client_port), "s": (server, server_port)}
        self.seq = {"c": 1000, "s": 5000}
        c, s = self.ends["c"], self.ends["s"]
        pcap.packet(c[0], s[0], c[1], s[1], self.seq["c"], 0, SYN)
        self.seq["c"] += 1
        pcap.packet(s[0], c[0], s[1], c[1], self.seq["s"], self.seq["c"], SYN | ACK)
        self.seq["s"] += 1
        pcap.packet(c[0], s[0], c[1], s[1], self.seq["c"], self.seq["s"], ACK)

    def send(self, side, data: bytes) -> int:
        """One segment from `side` ("c" or "s"); returns its frame number."""
        other = "s" if side == "c" else "c"
        src, dst = self.ends[side], self.ends[other]
        num = self.pcap.packet(src[0], dst[0], src[1], dst[1], self.seq[side], self.seq[other],
                               PSH | ACK, data)
        self.seq[side] += len(data)
        return num

    def close(self):
        for side, other in (("c", "s"), ("s", "c")):
            src, dst = self.ends[side], self.ends[other]
            self.pcap.packet(src[0], dst[0], src[1], dst[1], self.seq[side], self.seq[other],
                             FIN | ACK)
            self.seq[side] += 1
        c, s = self.ends["c"], self.ends["s"]
        self.pcap.packet(c[0], s[0], c[1], s[1], self.seq["c"], self.seq["s"], ACK)
