"""A clean-room implementation of the edgegrasp wire protocol, version 1 (protocol/SPEC.md).

Written from protocol/SPEC.md alone: it imports nothing of the project. No I/O here: frame
encoding (with knobs to break every header rule on purpose), payload encoders and strict decoders
for every message type, and an incremental reader that applies the receiver's checks in the
order of SPEC §3.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from typing import List, Optional, Tuple, Union

# --- §1 CRC-32C (Castagnoli), table driven -----------------------------------------------------

_CRC_POLY = 0x82F63B78  # reflected


def _make_table() -> List[int]:
    table = []
    for n in range(256):
        c = n
        for _ in range(8):
            c = (c >> 1) ^ _CRC_POLY if c & 1 else c >> 1
        table.append(c)
    return table


_CRC_TABLE = _make_table()


def crc32c(data: bytes, crc: int = 0) -> int:
    """CRC-32C of `data`; `crc` continues a previous result (0 to start)."""
    c = crc ^ 0xFFFFFFFF
    t = _CRC_TABLE
    for b in data:
        c = t[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


CRC32C_CHECK = 0xE3069283  # crc32c(b"123456789")

# --- §3 header, §4 limits, §5 types, §6 codes --------------------------------------------------

MAGIC = b"EGRP"
FRAMING_VERSION = 1
HEADER_SIZE = 24
PROTOCOL_VERSION = 1

PAYLOAD_CEILING = 16 * 1024 * 1024
DEFAULT_PAYLOAD_LIMIT = 4 * 1024 * 1024
MAX_REASON = 256
MAX_ERROR_TEXT = 1024
MAX_GRASPS = 1024
MAX_DIM = 8192
DEVICE_ID_CHARS = frozenset(b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-")

HELLO, HELLO_ACK, FRAME, GRASPS, PING, PONG, ERROR, BYE = range(1, 9)
TYPE_NAMES = {1: "HELLO", 2: "HELLO_ACK", 3: "FRAME", 4: "GRASPS", 5: "PING", 6: "PONG",
              7: "ERROR", 8: "BYE"}

LATENT, JPEG, RAW = 1, 2, 3
SCHEMES = (LATENT, JPEG, RAW)


def f32(x: float) -> float:
    """`x` rounded to IEEE-754 binary32, as it travels."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


SCALE_1_255 = f32(1.0 / 255.0)  # FRAME.scale of JPEG and RAW


def scheme_bit(scheme: int) -> int:
    return 1 << scheme


OK = 0
BAD_MAGIC = 1
UNSUPPORTED_VERSION = 2
BAD_HEADER_CRC = 3
BAD_PAYLOAD_CRC = 4
TOO_LARGE = 5
BAD_TYPE = 6
BAD_FLAGS = 7
BAD_FIELD = 8
UNEXPECTED_MESSAGE = 9
UNKNOWN_MODEL = 10
UNAUTHORIZED = 11
UNSUPPORTED_SCHEME = 12
OVERLOADED = 13
TIMEOUT = 14
SHUTTING_DOWN = 15
INTERNAL = 16
CODE_NAMES = {0: "ok", 1: "bad_magic", 2: "unsupported_version", 3: "bad_header_crc",
              4: "bad_payload_crc", 5: "too_large", 6: "bad_type", 7: "bad_flags",
              8: "bad_field", 9: "unexpected_message", 10: "unknown_model", 11: "unauthorized",
              12: "unsupported_scheme", 13: "overloaded", 14: "timeout", 15: "shutting_down",
              16: "internal"}


def code_name(code: int) -> str:
    return CODE_NAMES.get(code, f"code_{code}")


class WireError(Exception):
    """A check of SPEC §3-§5 failed; `code` is the §6 error code the receiver reports."""

    def __init__(self, code: int, detail: str):
        super().__init__(f"{code_name(code)}: {detail}")
        self.code = code
        self.detail = detail


# --- messages ----------------------------------------------------------------------------------


@dataclass
class Hello:
    device_id: str
    schemes: int
    model_id: int = 0
    latent_channels: int = 0
    downsample: int = 0
    version_min: int = 1
    version_max: int = 1


@dataclass
class HelloAck:
    status: int
    version: int
    max_payload: int
    idle_timeout_ms: int
    reason: str = ""


@dataclass
class Frame:
    scheme: int
    channels: int
    height: int
    width: int
    image_height: int
    image_width: int
    data: bytes
    scale: float = SCALE_1_255
    zero_point: int = 0
    capture_us: int = 0
    reserved: int = 0


@dataclass
class Grasp:
    cx: float
    cy: float
    width: float
    height: float
    angle: float
    score: float
    box_x0: float
    box_y0: float
    box_x1: float
    box_y1: float
    object_id: int = 0


@dataclass
class Grasps:
    frame_seq: int
    queue_us: int = 0
    decode_us: int = 0
    detect_us: int = 0
    grasps: List[Grasp] = field(default_factory=list)


@dataclass
class Ping:
    sent_us: int


@dataclass
class Pong:
    echo_us: int
    server_us: int


@dataclass
class Error:
    code: int
    text: str = ""


@dataclass
class Bye:
    reason: int = 0


Message = Union[Hello, HelloAck, Frame, Grasps, Ping, Pong, Error, Bye]
_TYPE_OF = {Hello: HELLO, HelloAck: HELLO_ACK, Frame: FRAME, Grasps: GRASPS, Ping: PING,
            Pong: PONG, Error: ERROR, Bye: BYE}


def type_of(m: Message) -> int:
    return _TYPE_OF[type(m)]


# --- payload encoding --------------------------------------------------------------------------


def _str8(s: bytes) -> bytes:
    if len(s) > 0xFF:
        raise ValueError("str8 longer than 255 bytes")
    return struct.pack("<B", len(s)) + s


def _str16(s: bytes) -> bytes:
    if len(s) > 0xFFFF:
        raise ValueError("str16 longer than 65535 bytes")
    return struct.pack("<H", len(s)) + s


def _utf8(s: Union[str, bytes]) -> bytes:
    return s if isinstance(s, bytes) else s.encode("utf-8")


GRASP_STRUCT = struct.Struct("<10fHH")  # 44 bytes
FRAME_FIXED = struct.Struct("<QBBHHHHHfiI")  # 32 bytes, data follows
GRASPS_FIXED = struct.Struct("<IIIIHH")  # 20 bytes
assert GRASP_STRUCT.size == 44 and FRAME_FIXED.size == 32 and GRASPS_FIXED.size == 20


def encode_payload(m: Message) -> bytes:
    """The payload bytes of `m`. Values are packed as given (no rule is enforced), so a test can
    build any invalid message; only what cannot be represented raises."""
    if isinstance(m, Hello):
        return (struct.pack("<HH", m.version_min, m.version_max) + _str8(_utf8(m.device_id)) +
                struct.pack("<QIHH", m.model_id, m.schemes, m.latent_channels, m.downsample))
    if isinstance(m, HelloAck):
        return (struct.pack("<HHII", m.status, m.version, m.max_payload, m.idle_timeout_ms) +
                _str16(_utf8(m.reason)))
    if isinstance(m, Frame):
        return FRAME_FIXED.pack(m.capture_us, m.scheme, m.reserved, m.channels, m.height, m.width,
                                m.image_height, m.image_width, m.scale, m.zero_point,
                                len(m.data)) + bytes(m.data)
    if isinstance(m, Grasps):
        out = [GRASPS_FIXED.pack(m.frame_seq, m.queue_us, m.decode_us, m.detect_us,
                                 len(m.grasps), 0)]
        for g in m.grasps:
            out.append(GRASP_STRUCT.pack(g.cx, g.cy, g.width, g.height, g.angle, g.score,
                                         g.box_x0, g.box_y0, g.box_x1, g.box_y1, g.object_id, 0))
        return b"".join(out)
    if isinstance(m, Ping):
        return struct.pack("<Q", m.sent_us)
    if isinstance(m, Pong):
        return struct.pack("<QQ", m.echo_us, m.server_us)
    if isinstance(m, Error):
        return struct.pack("<H", m.code) + _str16(_utf8(m.text))
    if isinstance(m, Bye):
        return struct.pack("<H", m.reason)
    raise TypeError(f"not a message: {m!r}")


def encode_header(msg_type: int, seq: int, payload: bytes, *, magic: bytes = MAGIC,
                  version: int = FRAMING_VERSION, flags: int = 0,
                  payload_length: Optional[int] = None, payload_crc: Optional[int] = None,
                  header_crc: Optional[int] = None) -> bytes:
    """The 24-byte header. Every field can be overridden to make a malformed frame."""
    length = len(payload) if payload_length is None else payload_length
    pcrc = crc32c(payload) if payload_crc is None else payload_crc
    first = bytes(magic) + struct.pack("<BBHIII", version, msg_type, flags, seq, length, pcrc)
    assert len(first) == 20
    hcrc = crc32c(first) if header_crc is None else header_crc
    return first + struct.pack("<I", hcrc)


def encode_frame(msg_type: int, seq: int, payload: bytes, **header_overrides) -> bytes:
    return encode_header(msg_type, seq, payload, **header_overrides) + bytes(payload)


def encode(seq: int, m: Message, **header_overrides) -> bytes:
    """A whole frame (header + payload) carrying message `m` with sequence number `seq`."""
    return encode_frame(type_of(m), seq, encode_payload(m), **header_overrides)


# --- payload decoding (strict: SPEC §5 rules are bad_field) -------------------------------------


class _In:
    def __init__(self, data: bytes):
        self.data = memoryview(data)
        self.pos = 0

    def take(self, n: int) -> bytes:
        if self.pos + n > len(self.data):
            raise WireError(BAD_FIELD, f"payload short: wants {n} bytes at {self.pos}, "
                                       f"{len(self.data) - self.pos} left")
        b = bytes(self.data[self.pos:self.pos + n])
        self.pos += n
        return b

    def unpack(self, fmt: str):
        s = struct.Struct(fmt)
        return s.unpack(self.take(s.size))

    def str8(self) -> bytes:
        (n,) = self.unpack("<B")
        return self.take(n)

    def str16(self) -> bytes:
        (n,) = self.unpack("<H")
        return self.take(n)

    def left(self) -> int:
        return len(self.data) - self.pos

    def end(self) -> None:
        if self.left():
            raise WireError(BAD_FIELD, f"{self.left()} trailing bytes")


def _text(b: bytes, what: str) -> str:
    try:
        return b.decode("utf-8")
    except UnicodeDecodeError as e:
        raise WireError(BAD_FIELD, f"{what} is not UTF-8") from e


def _rule(ok: bool, what: str) -> None:
    if not ok:
        raise WireError(BAD_FIELD, what)


def _known_code(code: int) -> bool:
    return code in CODE_NAMES


def decode_payload(msg_type: int, payload: bytes) -> Message:
    """Decodes and validates one payload; raises WireError(bad_field) on any §5 rule broken."""
    r = _In(payload)
    if msg_type == HELLO:
        vmin, vmax = r.unpack("<HH")
        dev = r.str8()
        model_id, schemes, lc, ds = r.unpack("<QIHH")
        r.end()
        _rule(1 <= vmin <= vmax, "version_min must be >= 1 and <= version_max")
        _rule(1 <= len(dev) <= 64 and all(c in DEVICE_ID_CHARS for c in dev), "bad device_id")
        allowed = scheme_bit(LATENT) | scheme_bit(JPEG) | scheme_bit(RAW)
        _rule(schemes != 0 and schemes & ~allowed == 0, "bad schemes")
        if schemes & scheme_bit(LATENT):
            _rule(model_id != 0, "model_id 0 with LATENT")
            _rule(1 <= lc <= 1024 and 1 <= ds <= 64, "latent_channels/downsample out of range")
        else:
            _rule(lc == 0 and ds == 0, "latent_channels/downsample without LATENT")
        return Hello(dev.decode("ascii"), schemes, model_id, lc, ds, vmin, vmax)
    if msg_type == HELLO_ACK:
        status, version, max_payload, idle = r.unpack("<HHII")
        reason = r.str16()
        r.end()
        _rule(_known_code(status), f"unknown status {status}")
        _rule(len(reason) <= MAX_REASON, "reason longer than 256 bytes")
        if status == OK:
            _rule(version != 0 and max_payload != 0, "accepted with version or max_payload 0")
        _rule(max_payload <= PAYLOAD_CEILING, "max_payload above 16 MiB")
        return HelloAck(status, version, max_payload, idle, _text(reason, "reason"))
    if msg_type == FRAME:
        (capture_us, scheme, reserved, ch, h, w, ih, iw, scale, zp,
         data_length) = r.unpack(FRAME_FIXED.format)
        _rule(reserved == 0, "FRAME reserved byte not 0")
        _rule(scheme in SCHEMES, f"unknown scheme {scheme}")
        for name, v in (("channels", ch), ("height", h), ("width", w), ("image_height", ih),
                        ("image_width", iw)):
            _rule(1 <= v <= MAX_DIM, f"{name} {v} out of 1..8192")
        _rule(math.isfinite(scale) and scale > 0, "scale not finite and > 0")
        _rule(zp == 0, "zero_point not 0")
        _rule(data_length == r.left(), "data_length != the bytes that remain")
        data = r.take(data_length)
        if scheme == LATENT:
            _rule(len(data) >= 4 and len(data) % 2 == 0, "LATENT data not even and >= 4 bytes")
        elif scheme == RAW:
            _rule(ch == 3 and h == ih and w == iw and len(data) == 3 * h * w, "bad RAW shape")
        else:
            _rule(ch == 3 and data[:2] == b"\xff\xd8", "bad JPEG frame")
        return Frame(scheme, ch, h, w, ih, iw, data, scale, zp, capture_us, reserved)
    if msg_type == GRASPS:
        frame_seq, queue_us, decode_us, detect_us, count, reserved = r.unpack(GRASPS_FIXED.format)
        _rule(reserved == 0, "GRASPS reserved not 0")
        _rule(count <= MAX_GRASPS, "count above 1024")
        _rule(r.left() == 44 * count, f"{r.left()} bytes for {count} grasps")
        out = []
        for _ in range(count):
            *f, object_id, res = r.unpack(GRASP_STRUCT.format)
            g = Grasp(*f, object_id=object_id)
            _rule(res == 0, "grasp reserved not 0")
            _rule(all(math.isfinite(x) for x in f), "grasp value not finite")
            _rule(g.width >= 0 and g.height >= 0, "grasp width/height negative")
            _rule(-math.pi / 2 <= g.angle < math.pi / 2, f"angle {g.angle} outside [-pi/2, pi/2)")
            _rule(0.0 <= g.score <= 1.0, f"score {g.score} outside [0, 1]")
            _rule(g.box_x0 <= g.box_x1 and g.box_y0 <= g.box_y1, "box corners out of order")
            out.append(g)
        r.end()
        return Grasps(frame_seq, queue_us, decode_us, detect_us, out)
    if msg_type == PING:
        (sent,) = r.unpack("<Q")
        r.end()
        return Ping(sent)
    if msg_type == PONG:
        echo, server_us = r.unpack("<QQ")
        r.end()
        return Pong(echo, server_us)
    if msg_type == ERROR:
        (code,) = r.unpack("<H")
        text = r.str16()
        r.end()
        _rule(code != 0 and _known_code(code), f"ERROR code {code}")
        _rule(len(text) <= MAX_ERROR_TEXT, "ERROR text longer than 1024 bytes")
        return Error(code, _text(text, "ERROR text"))
    if msg_type == BYE:
        (reason,) = r.unpack("<H")
        r.end()
        _rule(_known_code(reason), f"BYE reason {reason}")
        return Bye(reason)
    raise WireError(BAD_TYPE, f"type {msg_type}")


# --- header decoding and the incremental reader ------------------------------------------------


@dataclass
class Header:
    magic: bytes
    version: int
    type: int
    flags: int
    seq: int
    payload_length: int
    payload_crc: int
    header_crc: int


def decode_header(b: bytes, limit: int = DEFAULT_PAYLOAD_LIMIT) -> Header:
    """Checks a 24-byte header in SPEC §3 order; raises WireError with the first failing code."""
    assert len(b) == HEADER_SIZE
    h = Header(b[0:4], b[4], b[5], *struct.unpack("<HIIII", b[6:24]))
    if h.magic != MAGIC:
        raise WireError(BAD_MAGIC, f"magic {h.magic.hex()}")
    if h.version != FRAMING_VERSION:
        raise WireError(UNSUPPORTED_VERSION, f"framing version {h.version}")
    if crc32c(b[:20]) != h.header_crc:
        raise WireError(BAD_HEADER_CRC, "header CRC mismatch")
    if not 1 <= h.type <= 8:
        raise WireError(BAD_TYPE, f"type {h.type}")
    if h.flags != 0:
        raise WireError(BAD_FLAGS, f"flags {h.flags:#06x}")
    if h.payload_length > limit:
        raise WireError(TOO_LARGE, f"payload_length {h.payload_length} > {limit}")
    return h


class Reader:
    """Incremental parser: feed() bytes as they arrive, get (seq, message) pairs. The first
    failed check raises WireError and the reader stays failed (no resynchronisation, §2). With
    `check_seq` it also enforces §7.3 (strictly increasing seq)."""

    def __init__(self, limit: int = PAYLOAD_CEILING, check_seq: bool = True):
        self.limit = min(limit, PAYLOAD_CEILING)
        self.check_seq = check_seq
        self.last_seq = 0
        self._buf = bytearray()
        self._header: Optional[Header] = None
        self.failed: Optional[WireError] = None

    def feed(self, data: bytes) -> List[Tuple[int, Message]]:
        if self.failed:
            raise self.failed
        self._buf += data
        out: List[Tuple[int, Message]] = []
        try:
            while True:
                if self._header is None:
                    if len(self._buf) < HEADER_SIZE:
                        break
                    self._header = decode_header(bytes(self._buf[:HEADER_SIZE]), self.limit)
                    del self._buf[:HEADER_SIZE]
                h = self._header
                if len(self._buf) < h.payload_length:
                    break
                payload = bytes(self._buf[:h.payload_length])
                del self._buf[:h.payload_length]
                self._header = None
                if crc32c(payload) != h.payload_crc:
                    raise WireError(BAD_PAYLOAD_CRC, "payload CRC mismatch")
                m = decode_payload(h.type, payload)
                if self.check_seq:
                    if h.seq <= self.last_seq:
                        raise WireError(UNEXPECTED_MESSAGE,
                                        f"seq {h.seq} not above {self.last_seq}")
                    self.last_seq = h.seq
                out.append((h.seq, m))
        except WireError as e:
            self.failed = e
            if out:  # deliver what came before the bad frame; the error is raised next time
                return out
            raise
        return out

    def pending(self) -> int:
        """Bytes held that do not make a whole frame yet."""
        return len(self._buf) + (HEADER_SIZE if self._header else 0)
