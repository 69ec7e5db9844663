"""Attack suite against the real edgegrasp-server process (TLS 1.3, mutual auth, shipped models).

The client is tests/attack/edgegrasp_wire.py, written from protocol/SPEC.md only. Every test runs a
well-behaved robot (RAW frames of a small image over TLS) beside the attack and checks that it
keeps being answered, that the server process is alive and that /healthz answers 200. All traffic
is on 127.0.0.1; every loop is bounded in count and time.

EDGEGRASP_SERVER_BIN names the server binary (ctest sets it); EDGEGRASP_SERVER_BACKEND
(torch|opencv) the inference backend, else it is guessed from the binary's libraries.
"""

from __future__ import annotations

import http.client
import os
import random
import re
import resource
import select
import shutil
import signal
import socket
import ssl
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections import deque
from pathlib import Path
from typing import Callable, List, Optional, Tuple

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import edgegrasp_wire as w  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
HOST = "127.0.0.1"
HANDSHAKE_MS = 1000  # every server here runs with --handshake-timeout-ms 1000
IMG_H, IMG_W = 48, 64  # the good robot's RAW image
MAX_ANSWER_GAP_S = 15.0  # longest a streaming good robot may wait between two answers
LOG_TAIL_LINES = 60

# The flood tests hold several hundred sockets in this process.
_soft, _hard = resource.getrlimit(resource.RLIMIT_NOFILE)
if _soft != resource.RLIM_INFINITY and (_hard == resource.RLIM_INFINITY or _soft < _hard):
    resource.setrlimit(resource.RLIMIT_NOFILE, (min(_hard, 8192) if _hard != resource.RLIM_INFINITY
                                                 else 8192, _hard))


def _find_server_bin() -> Optional[str]:
    env = os.environ.get("EDGEGRASP_SERVER_BIN")
    if env:
        return env
    for sub in ("build/dev", "build/release"):
        base = REPO / sub
        if base.is_dir():
            for p in sorted(base.rglob("edgegrasp-server")):
                if p.is_file() and os.access(p, os.X_OK):
                    return str(p)
    return None


SERVER_BIN = _find_server_bin()
HAVE_SERVER = SERVER_BIN is not None and os.access(SERVER_BIN, os.X_OK)


def _backend() -> str:
    env = os.environ.get("EDGEGRASP_SERVER_BACKEND")
    if env:
        return env
    if not HAVE_SERVER:
        return "torch"
    try:
        out = subprocess.run(["ldd", SERVER_BIN], capture_output=True, text=True, timeout=30).stdout
    except (OSError, subprocess.TimeoutExpired):
        out = ""
    return "torch" if "libtorch" in out or "libc10" in out else "opencv"


BACKEND = _backend()
_HELP: Optional[str] = None


def server_help() -> str:
    global _HELP
    if _HELP is None:
        r = subprocess.run([SERVER_BIN, "--help"], capture_output=True, text=True, timeout=120)
        _HELP = r.stdout + r.stderr
    return _HELP


def has_flags(*flags: str) -> bool:
    text = server_help()
    return all(re.search(re.escape(f) + r"(?![\w-])", text) for f in flags)


def _egm_info(path: Path) -> Tuple[int, int, int]:
    """(model_id, latent_channels, downsample) from an edge model file header (models/FORMAT.md §4)."""
    head = path.read_bytes()[:48]
    assert head[:8] == b"EGMODEL\x00", path
    (model_id,) = struct.unpack_from("<Q", head, 24)
    (downsample,) = struct.unpack_from("<H", head, 38)
    (channels,) = struct.unpack_from("<H", head, 44)
    return model_id, channels, downsample


EGM = REPO / "models/codec/encoder_0.egm"
DECODER = REPO / ("models/codec/decoder_0" + (".pt" if BACKEND == "torch" else ".onnx"))
MODEL_ID, LATENT_CHANNELS, DOWNSAMPLE = _egm_info(EGM)


# --- PKI ---------------------------------------------------------------------------------------


class Pki:
    def __init__(self, root: Path):
        self.root = root
        self.ca = root / "ca.crt"

    def device(self, name: str, other_ca: bool = False) -> Tuple[Path, Path]:
        base = self.root / ("other-ca" if other_ca else "devices") / name
        return base.with_suffix(".crt"), base.with_suffix(".key")

    def context(self, device: Optional[str], other_ca: bool = False) -> ssl.SSLContext:
        ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
        ctx.minimum_version = ssl.TLSVersion.TLSv1_3
        ctx.maximum_version = ssl.TLSVersion.TLSv1_3
        ctx.load_verify_locations(cafile=str(self.ca))
        ctx.check_hostname = True
        if device is not None:
            crt, key = self.device(device, other_ca)
            ctx.load_cert_chain(str(crt), str(key))
        return ctx


@pytest.fixture(scope="session")
def workdir():
    d = Path(tempfile.mkdtemp(prefix="edgegrasp-attack-"))
    yield d
    if not os.environ.get("EDGEGRASP_KEEP_ATTACK_DIR"):
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def pki(workdir):
    if not HAVE_SERVER:
        pytest.skip(f"no edgegrasp-server binary (EDGEGRASP_SERVER_BIN={SERVER_BIN!r})")
    root = workdir / "pki"
    subprocess.run(["bash", str(REPO / "scripts/make-certs.sh"), str(root), "--other-ca",
                    "robot-1", "robot-2", "attacker-1"], check=True, capture_output=True,
                   timeout=120)
    return Pki(root)


# --- the server process ------------------------------------------------------------------------

LIVE_SERVERS: List["Server"] = []  # running now
ALL_SERVERS: List["Server"] = []  # ever started, for the failure logs


class Server:
    _count = 0

    def __init__(self, pki: Pki, workdir: Path, extra: List[str], nofile: Optional[int] = None):
        Server._count += 1
        self.name = f"server-{Server._count}"
        self.port_file = workdir / f"{self.name}.ports"
        self.log_path = workdir / f"{self.name}.log"
        self.args = [SERVER_BIN, "--host", HOST, "--port", "0", "--metrics-host", HOST,
                     "--metrics-port", "0", "--port-file", str(self.port_file),
                     "--ca", str(pki.ca), "--cert", str(pki.root / "server.crt"),
                     "--key", str(pki.root / "server.key"),
                     "--allowlist", str(pki.root / "allowlist.txt"),
                     "--backend", BACKEND, "--detector-dir", str(REPO / "models/detector"),
                     "--codec", f"{EGM}={DECODER}",
                     "--threads", "2", "--max-delay-ms", "5",
                     "--handshake-timeout-ms", str(HANDSHAKE_MS)] + list(extra)
        self.exit_code: Optional[int] = None
        log = open(self.log_path, "wb")

        def limit():  # runs in the child between fork and exec
            if nofile is not None:
                resource.setrlimit(resource.RLIMIT_NOFILE, (nofile, nofile))

        self.proc = subprocess.Popen(self.args, stdin=subprocess.DEVNULL, stdout=log,
                                     stderr=subprocess.STDOUT, preexec_fn=limit, cwd=str(workdir))
        log.close()
        LIVE_SERVERS.append(self)
        ALL_SERVERS.append(self)
        t_spawn = time.monotonic()
        deadline = t_spawn + 180  # LibTorch + models under ASan on a busy machine
        while not self.port_file.exists():
            if self.proc.poll() is not None:
                self._forget()
                raise RuntimeError(f"{self.name} exited {self.proc.returncode} at start:\n"
                                   + self.tail())
            if time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"{self.name} start timed out:\n" + self.tail())
            time.sleep(0.05)
        ports = [int(x) for x in self.port_file.read_text().split()]
        self.port, self.metrics_port = ports[0], ports[1]  # a probe port may follow
        self.started_s = time.monotonic() - t_spawn
        self.mark = 0

    @property
    def pid(self) -> int:
        return self.proc.pid

    def alive(self) -> bool:
        return self.proc.poll() is None

    def fd_count(self) -> int:
        return len(os.listdir(f"/proc/{self.pid}/fd"))

    def rss_kb(self) -> int:
        with open(f"/proc/{self.pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def http_get(self, path: str, timeout: float = 3.0) -> Tuple[int, str]:
        c = http.client.HTTPConnection(HOST, self.metrics_port, timeout=timeout)
        try:
            c.request("GET", path)
            r = c.getresponse()
            return r.status, r.read().decode("utf-8", "replace")
        finally:
            c.close()

    def healthz(self, timeout: float = 3.0) -> int:
        try:
            return self.http_get("/healthz", timeout)[0]
        except (OSError, http.client.HTTPException):
            return -1

    def metric(self, name: str, device: str) -> Optional[float]:
        try:
            _, text = self.http_get("/metrics", 5.0)
        except (OSError, http.client.HTTPException):
            return None
        m = re.search(r"^" + re.escape(name) + r"\{[^}]*device=\"" + re.escape(device)
                      + r"\"[^}]*\}\s+(\S+)", text, re.M)
        return float(m.group(1)) if m else None

    def log_bytes(self) -> bytes:
        try:
            return self.log_path.read_bytes()
        except OSError:
            return b""

    def count_log_lines(self, word: str) -> int:
        n = 0
        needle = word.encode()
        with open(self.log_path, "rb") as f:
            for line in f:
                if needle in line:
                    n += 1
        return n

    def log_size(self) -> int:
        try:
            return self.log_path.stat().st_size
        except OSError:
            return 0

    def tail(self, since: int = 0, lines: int = LOG_TAIL_LINES) -> str:
        """The last `lines` lines logged after byte offset `since` (reads at most 256 KiB)."""
        try:
            with open(self.log_path, "rb") as f:
                size = f.seek(0, os.SEEK_END)
                f.seek(max(since, size - 256 * 1024))
                data = f.read()
        except OSError:
            return ""
        return "\n".join(data.decode("utf-8", "replace").splitlines()[-lines:])

    def assert_healthy(self, what: str = "") -> None:
        assert self.alive(), f"{self.name} died {what} (exit {self.proc.returncode}):\n{self.tail()}"
        code = self.healthz()
        assert code == 200, f"/healthz answered {code} {what}"

    def _forget(self) -> None:
        if self in LIVE_SERVERS:
            LIVE_SERVERS.remove(self)

    def stop(self) -> Optional[int]:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=30)
        self.exit_code = self.proc.returncode
        self._forget()
        return self.exit_code


@pytest.fixture(scope="module")
def main_server(pki, workdir):
    """The shared server of the cases that need no special limits."""
    s = Server(pki, workdir, [])
    print(f"{s.name} ready after {s.started_s:.1f} s")
    yield s
    code = s.stop()
    print(f"{s.name} exit code {code}")


@pytest.fixture
def start_server(pki, workdir):
    """Starts a dedicated server for one test; stops it after."""
    started: List[Server] = []

    def start(extra: List[str], nofile: Optional[int] = None) -> Server:
        s = Server(pki, workdir, extra, nofile)
        print(f"{s.name} ready after {s.started_s:.1f} s")
        started.append(s)
        return s

    yield start
    for s in started:
        s.stop()


@pytest.fixture(autouse=True)
def _server_log_on_failure():
    """Prints what each live server logged during the test; pytest shows it only on failure."""
    marks = {id(s): s.log_size() for s in LIVE_SERVERS}
    first_new = len(ALL_SERVERS)
    t0 = time.monotonic()
    yield
    print(f"test wall time {time.monotonic() - t0:.2f} s")
    for s in [s for s in ALL_SERVERS if id(s) in marks] + ALL_SERVERS[first_new:]:
        print(f"--- {s.name} (pid {s.pid}, exit {s.proc.returncode}) log tail ---")
        print(s.tail(marks.get(id(s), 0)))


# --- a blocking TLS (or plain) connection speaking the protocol --------------------------------


class Closed(Exception):
    pass


class Conn:
    def __init__(self, sock: socket.socket):
        self.sock = sock
        self.reader = w.Reader()
        self.seq = 0
        self.inbox: deque = deque()
        self.eof = False
        self.reset = False

    @classmethod
    def tls(cls, port: int, ctx: ssl.SSLContext, timeout: float = 10.0) -> "Conn":
        raw = socket.create_connection((HOST, port), timeout=timeout)
        raw.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            s = ctx.wrap_socket(raw, server_hostname="localhost")
        except BaseException:
            raw.close()
            raise
        return cls(s)

    def send_bytes(self, b: bytes) -> None:
        self.sock.sendall(b)

    def send(self, m: w.Message, **header) -> int:
        self.seq += 1
        self.sock.sendall(w.encode(self.seq, m, **header))
        return self.seq

    def recv(self, timeout: float) -> Optional[Tuple[int, w.Message]]:
        """The next message, or None at EOF; raises TimeoutError when nothing came in time."""
        deadline = time.monotonic() + timeout
        while not self.inbox:
            if self.eof:
                return None
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no message in time")
            self.sock.settimeout(left)
            try:
                data = self.sock.recv(65536)
            except (socket.timeout, TimeoutError):
                raise TimeoutError("no message in time") from None
            except (ConnectionResetError, BrokenPipeError):
                data = b""
                self.reset = True
            except ssl.SSLZeroReturnError:
                data = b""
            if not data:
                self.eof = True
                if self.reader.pending():
                    raise w.WireError(w.BAD_FIELD, f"EOF inside a frame ({self.reader.pending()} "
                                                   "bytes)")
                continue
            self.inbox.extend(self.reader.feed(data))
        return self.inbox.popleft()

    def recv_all_until_eof(self, timeout: float) -> Tuple[List[Tuple[int, w.Message]], bool]:
        """Every message until EOF or `timeout`; (messages, reached_eof)."""
        deadline = time.monotonic() + timeout
        out = []
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return out, False
            try:
                m = self.recv(left)
            except TimeoutError:
                return out, False
            if m is None:
                return out, True
            out.append(m)

    def hello(self, device: str, schemes: int, timeout: float = 10.0, **kw) -> w.HelloAck:
        self.send(w.Hello(device, schemes, **kw))
        m = self.recv(timeout)
        if m is None:
            raise Closed("EOF instead of HELLO_ACK")
        assert isinstance(m[1], w.HelloAck), f"HELLO answered with {m[1]!r}"
        return m[1]

    def close(self, rst: bool = False) -> None:
        try:
            if rst:
                self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            self.sock.close()
        except OSError:
            pass


def raw_frame(seq_hint: int = 0, h: int = IMG_H, w_: int = IMG_W) -> w.Frame:
    """A RAW frame of a small synthetic picture: a dark rectangle on a light gradient."""
    px = bytearray(3 * h * w_)
    for y in range(h):
        for x in range(w_):
            i = 3 * (y * w_ + x)
            v = 220 - (160 * (x + y)) // (h + w_)
            if h // 4 <= y < 3 * h // 4 and w_ // 3 <= x < 2 * w_ // 3:
                v = 40
            px[i:i + 3] = bytes((v, v, (v + seq_hint) & 0xFF))
    return w.Frame(w.RAW, 3, h, w_, h, w_, bytes(px), capture_us=int(time.time() * 1e6))


RAW_FRAME = raw_frame()
ALL_SCHEMES = w.scheme_bit(w.LATENT) | w.scheme_bit(w.JPEG) | w.scheme_bit(w.RAW)


def latent_hello() -> dict:
    return dict(model_id=MODEL_ID, latent_channels=LATENT_CHANNELS, downsample=DOWNSAMPLE)


def connect_hello(server: Server, pki: Pki, device: str, schemes: Optional[int] = None,
                  timeout: float = 10.0) -> Tuple[Conn, w.HelloAck]:
    c = Conn.tls(server.port, pki.context(device), timeout)
    if schemes is None:
        schemes = ALL_SCHEMES
    kw = latent_hello() if schemes & w.scheme_bit(w.LATENT) else {}
    ack = c.hello(device, schemes, timeout, **kw)
    return c, ack


# --- the well-behaved robot --------------------------------------------------------------------


class GoodRobot(threading.Thread):
    """RAW frames, one in flight, over TLS with a valid certificate; records every answer."""

    def __init__(self, server: Server, pki: Pki, device: str = "robot-1",
                 pause: float = 0.02, max_seconds: float = 240.0, max_frames: int = 20000):
        super().__init__(daemon=True, name=f"good-{device}")
        self.server, self.pki, self.device = server, pki, device
        self.pause, self.max_seconds, self.max_frames = pause, max_seconds, max_frames
        self.sent: List[int] = []
        self.answers: List[Tuple[float, int]] = []  # (monotonic time, frame_seq)
        self.error: Optional[str] = None
        self.stop_flag = threading.Event()
        self.ready = threading.Event()
        self.cv = threading.Condition()
        self.t_start = time.monotonic()

    def run(self) -> None:
        conn = None
        try:
            conn, ack = connect_hello(self.server, self.pki, self.device, w.scheme_bit(w.RAW),
                                      timeout=30)
            if ack.status != w.OK:
                self.error = f"HELLO refused: {w.code_name(ack.status)} {ack.reason}"
                return
            self.ready.set()
            deadline = self.t_start + self.max_seconds
            while not self.stop_flag.is_set() and time.monotonic() < deadline \
                    and len(self.sent) < self.max_frames:
                seq = conn.send(RAW_FRAME)
                self.sent.append(seq)
                while True:
                    m = conn.recv(60.0)
                    if m is None:
                        self.error = f"EOF while waiting for GRASPS of {seq}"
                        return
                    msg = m[1]
                    if isinstance(msg, w.Grasps):
                        with self.cv:
                            self.answers.append((time.monotonic(), msg.frame_seq))
                            self.cv.notify_all()
                        if msg.frame_seq == seq:
                            break
                        if msg.frame_seq not in self.sent:
                            self.error = f"GRASPS for frame {msg.frame_seq} never sent"
                            return
                        continue
                    self.error = f"unexpected {msg!r} while waiting for GRASPS of {seq}"
                    return
                self.stop_flag.wait(self.pause)
            try:
                conn.send(w.Bye(0))
            except OSError:
                pass
        except Exception as e:  # noqa: BLE001 - reported by finish()
            self.error = f"{type(e).__name__}: {e}"
        finally:
            self.ready.set()
            with self.cv:
                self.cv.notify_all()
            if conn is not None:
                conn.close()

    def count(self) -> int:
        with self.cv:
            return len(self.answers)

    def wait_answers(self, n: int, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        with self.cv:
            while len(self.answers) < n and self.error is None and self.is_alive():
                left = deadline - time.monotonic()
                if left <= 0:
                    return False
                self.cv.wait(left)
            return len(self.answers) >= n

    def start_streaming(self, warm_answers: int = 2, timeout: float = 120.0) -> "GoodRobot":
        self.start()
        assert self.wait_answers(warm_answers, timeout), \
            f"good robot not answered before the attack: {self.error}"
        return self

    def finish(self, min_count: int = 3, new_after_attack: int = 2,
               new_timeout: float = 30.0) -> None:
        """After the attack: `new_after_attack` more answers, then stop and check everything."""
        have = self.count()
        got_more = self.wait_answers(have + new_after_attack, new_timeout)
        self.stop_flag.set()
        self.join(timeout=70)
        assert self.error is None, f"good robot {self.device}: {self.error}"
        assert got_more, (f"good robot {self.device} got no {new_after_attack} answers in "
                          f"{new_timeout} s after the attack (had {have})")
        assert len(self.answers) >= min_count, f"only {len(self.answers)} answers"
        sent = set(self.sent)
        bad = [s for _, s in self.answers if s not in sent]
        assert not bad, f"answers for frames never sent: {bad[:10]}"
        seqs = [s for _, s in self.answers]
        assert seqs == sorted(set(seqs)), "answers repeated or out of order"
        times = [self.t_start] + [t for t, _ in self.answers]
        gap = max(b - a for a, b in zip(times, times[1:]))
        assert gap < MAX_ANSWER_GAP_S, f"good robot waited {gap:.1f} s for an answer"


@pytest.fixture
def robots():
    made: List[GoodRobot] = []

    def make(server: Server, pki: Pki, device: str = "robot-1", **kw) -> GoodRobot:
        r = GoodRobot(server, pki, device, **kw)
        made.append(r)
        return r.start_streaming()

    yield make
    for r in made:
        r.stop_flag.set()
    for r in made:
        r.join(timeout=70)


def connect_within(server: Server, pki: Pki, device: str, budget: float,
                   retry_every: float = 0.2) -> Tuple[Optional[Conn], float, List[str]]:
    """TLS + HELLO (accepted) within `budget` seconds, retrying a refused/closed attempt at most
    every `retry_every` s. Returns (conn or None, seconds taken, failures)."""
    t0 = time.monotonic()
    failures: List[str] = []
    attempts = 0
    while attempts < 100:
        attempts += 1
        started = time.monotonic()
        left = t0 + budget - started
        if left <= 0:
            break
        c = None
        try:
            c = Conn.tls(server.port, pki.context(device), timeout=left)
            ack = c.hello(device, w.scheme_bit(w.RAW), timeout=max(0.05, t0 + budget -
                                                                    time.monotonic()))
            if ack.status == w.OK:
                return c, time.monotonic() - t0, failures
            failures.append(f"HELLO_ACK {w.code_name(ack.status)}")
        except AssertionError as e:  # ERROR (e.g. overloaded) instead of HELLO_ACK
            failures.append(str(e)[:120])
        except (OSError, ssl.SSLError, TimeoutError, Closed, w.WireError) as e:
            failures.append(f"{type(e).__name__}: {e}"[:120])
        if c is not None:
            c.close()
        wait = started + retry_every - time.monotonic()
        if wait > 0:
            time.sleep(wait)
    return None, time.monotonic() - t0, failures


def answered_within(conn: Conn, budget: float) -> bool:
    """Sends one RAW frame; True when its GRASPS comes within `budget` seconds."""
    seq = conn.send(RAW_FRAME)
    deadline = time.monotonic() + budget
    while True:
        try:
            m = conn.recv(max(0.01, deadline - time.monotonic()))
        except TimeoutError:
            return False
        if m is None:
            return False
        if isinstance(m[1], w.Grasps) and m[1].frame_seq == seq:
            return True
        if not isinstance(m[1], w.Grasps):
            return False


# --- 0. the client itself ----------------------------------------------------------------------


def test_0_crc32c_and_wire_self_check():
    assert w.crc32c(b"123456789") == 0xE3069283 == w.CRC32C_CHECK
    assert w.crc32c(b"") == 0
    # incremental CRC equals one-shot
    assert w.crc32c(b"6789", w.crc32c(b"12345")) == w.CRC32C_CHECK
    # every message round-trips through the incremental reader fed one byte at a time
    msgs = [w.Hello("robot-1", ALL_SCHEMES, MODEL_ID, LATENT_CHANNELS, DOWNSAMPLE),
            w.HelloAck(0, 1, 4 << 20, 30000, "welcome"), RAW_FRAME,
            w.Grasps(3, 1, 2, 3, [w.Grasp(1, 2, 3, 4, 0.5, 0.75, 0, 0, 5, 5, 1)]),
            w.Ping(7), w.Pong(7, 8), w.Error(w.TIMEOUT, "idle"), w.Bye(0)]
    stream = b"".join(w.encode(i + 1, m) for i, m in enumerate(msgs))
    r = w.Reader()
    out = []
    for b in stream:
        out.extend(r.feed(bytes([b])))
    assert [m for _, m in out] == msgs
    assert [s for s, _ in out] == list(range(1, len(msgs) + 1))
    # any single corrupted byte of a valid frame is detected (SPEC §3)
    frame = w.encode(1, w.Ping(123))
    for i in range(len(frame)):
        bad = bytearray(frame)
        bad[i] ^= 0x40
        with pytest.raises(w.WireError):
            w.Reader().feed(bytes(bad))
    # golden frames of the independent implementation, where the tree has them
    golden = sorted((REPO / "tests/data/protocol").glob("*.hex"))
    for g in golden:
        data = bytes.fromhex(g.read_text())
        (seq, m), = w.Reader().feed(data)
        assert w.encode(seq, m) == data, g.name


# --- 1. malformed frames -----------------------------------------------------------------------

PING_PAYLOAD = w.encode_payload(w.Ping(1))


def _frame_payload(**overrides) -> bytes:
    f = w.Frame(w.RAW, 3, IMG_H, IMG_W, IMG_H, IMG_W, RAW_FRAME.data)
    for k, v in overrides.items():
        setattr(f, k, v)
    return w.encode_payload(f)


# (name, hello first?, builder(seq, max_payload) -> bytes, expected codes)
MALFORMED: List[Tuple[str, bool, Callable[[int, int], bytes], Tuple[int, ...]]] = [
    ("bad magic", True, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD, magic=b"EGRQ"),
     (w.BAD_MAGIC,)),
    ("bad magic (HTTP)", True, lambda s, lim: b"GET /metrics HTTP/1.1\r\nHost: x\r\n",
     (w.BAD_MAGIC,)),
    ("framing version 2", True, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD, version=2),
     (w.UNSUPPORTED_VERSION,)),
    ("framing version 0", True, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD, version=0),
     (w.UNSUPPORTED_VERSION,)),
    ("bad header crc", True,
     lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD,
                                   header_crc=w.crc32c(w.encode_header(w.PING, s, PING_PAYLOAD)[:20])
                                   ^ 1), (w.BAD_HEADER_CRC,)),
    ("bad payload crc", True,
     lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD,
                                   payload_crc=w.crc32c(PING_PAYLOAD) ^ 0x80000000),
     (w.BAD_PAYLOAD_CRC,)),
    ("payload length limit+1", True,
     lambda s, lim: w.encode_header(w.FRAME, s, b"", payload_length=lim + 1, payload_crc=0),
     (w.TOO_LARGE,)),
    ("payload length 4 GiB-1", True,
     lambda s, lim: w.encode_header(w.FRAME, s, b"", payload_length=0xFFFFFFFF, payload_crc=0),
     (w.TOO_LARGE,)),
    ("unknown type 9", True, lambda s, lim: w.encode_frame(9, s, b""), (w.BAD_TYPE,)),
    ("unknown type 0", True, lambda s, lim: w.encode_frame(0, s, b""), (w.BAD_TYPE,)),
    ("reserved flag bit 0", True, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD, flags=1),
     (w.BAD_FLAGS,)),
    ("reserved flag bit 15", True,
     lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD, flags=0x8000), (w.BAD_FLAGS,)),
    # check order of SPEC §3: the first failing check names the error
    ("order: version before header crc", True,
     lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD, version=3, header_crc=0),
     (w.UNSUPPORTED_VERSION,)),
    ("order: type before flags", True, lambda s, lim: w.encode_frame(12, s, b"", flags=4),
     (w.BAD_TYPE,)),
    ("order: flags before length", True,
     lambda s, lim: w.encode_header(w.FRAME, s, b"", flags=2, payload_length=lim + 1,
                                    payload_crc=0), (w.BAD_FLAGS,)),
    ("PING payload short", True, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD[:7]),
     (w.BAD_FIELD,)),
    ("PING trailing byte", True, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD + b"\0"),
     (w.BAD_FIELD,)),
    ("BYE empty payload", True, lambda s, lim: w.encode_frame(w.BYE, s, b""), (w.BAD_FIELD,)),
    ("FRAME data_length off by one", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload()[:-1]), (w.BAD_FIELD,)),
    ("FRAME reserved byte", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload(reserved=1)), (w.BAD_FIELD,)),
    ("FRAME zero_point 1", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload(zero_point=1)), (w.BAD_FIELD,)),
    ("FRAME scale NaN", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload(scale=float("nan"))),
     (w.BAD_FIELD,)),
    ("FRAME height 0", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload(height=0, image_height=0)),
     (w.BAD_FIELD,)),
    ("FRAME before HELLO", False, lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload()),
     (w.UNEXPECTED_MESSAGE,)),
    ("PING before HELLO", False, lambda s, lim: w.encode_frame(w.PING, s, PING_PAYLOAD),
     (w.UNEXPECTED_MESSAGE,)),
    ("seq not increasing", True, lambda s, lim: w.encode_frame(w.PING, s - 1, PING_PAYLOAD),
     (w.UNEXPECTED_MESSAGE,)),
    ("seq 0 first", False, lambda s, lim: w.encode(0, w.Hello("attacker-1", w.scheme_bit(w.RAW))),
     (w.UNEXPECTED_MESSAGE,)),
    ("second HELLO", True,
     lambda s, lim: w.encode(s, w.Hello("attacker-1", w.scheme_bit(w.RAW))),
     (w.UNEXPECTED_MESSAGE,)),
    ("GRASPS from the edge", True, lambda s, lim: w.encode(s, w.Grasps(1)),
     (w.UNEXPECTED_MESSAGE,)),
    ("HELLO_ACK from the edge", True, lambda s, lim: w.encode(s, w.HelloAck(0, 1, 1024, 0)),
     (w.UNEXPECTED_MESSAGE,)),
    # SPEC: scheme is "1 LATENT, 2 JPEG, 3 RAW" (§5.3, a field rule → bad_field) and
    # unsupported_scheme is "a FRAME scheme the receiver does not handle" (§6): either reads.
    ("FRAME unknown scheme 9", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload(scheme=9)),
     (w.BAD_FIELD, w.UNSUPPORTED_SCHEME)),
    ("FRAME unknown scheme 0", True,
     lambda s, lim: w.encode_frame(w.FRAME, s, _frame_payload(scheme=0)),
     (w.BAD_FIELD, w.UNSUPPORTED_SCHEME)),
    # HELLO offered RAW only; a well-formed JPEG frame is a scheme not agreed
    ("FRAME scheme not agreed in HELLO", True,
     lambda s, lim: w.encode(s, w.Frame(w.JPEG, 3, IMG_H, IMG_W, IMG_H, IMG_W,
                                        b"\xff\xd8\xff\xd9")), (w.UNSUPPORTED_SCHEME,)),
]


def run_malformed(server: Server, pki: Pki, name: str, hello_first: bool,
                  build: Callable[[int, int], bytes], want: Tuple[int, ...]) -> Optional[str]:
    """One attack connection; returns a failure description or None."""
    c = Conn.tls(server.port, pki.context("attacker-1"))
    try:
        limit = w.DEFAULT_PAYLOAD_LIMIT
        if hello_first:
            ack = c.hello("attacker-1", w.scheme_bit(w.RAW))
            if ack.status != w.OK:
                return f"{name}: HELLO refused {w.code_name(ack.status)} {ack.reason}"
            limit = ack.max_payload
        c.send_bytes(build(c.seq + 1, limit))
        try:
            msgs, eof = c.recv_all_until_eof(5.0)
        except w.WireError as e:
            return f"{name}: server sent a malformed frame: {e}"
        got = [m for _, m in msgs]
        if not got or not isinstance(got[-1], w.Error):
            return f"{name}: wanted ERROR {[w.code_name(x) for x in want]}, got {got!r} eof={eof}"
        if len(got) != 1:
            return f"{name}: more than the ERROR came back: {got!r}"
        if got[-1].code not in want:
            return (f"{name}: ERROR {w.code_name(got[-1].code)} ({got[-1].text!r}), wanted "
                    f"{'/'.join(w.code_name(x) for x in want)}")
        if not eof:
            return f"{name}: no EOF within 5 s after ERROR"
        return None
    finally:
        c.close()


def test_1_malformed_frames(main_server, pki, robots):
    robot = robots(main_server, pki)
    failures = []
    for name, hello_first, build, want in MALFORMED:
        try:
            f = run_malformed(main_server, pki, name, hello_first, build, want)
        except (OSError, ssl.SSLError, TimeoutError, Closed, AssertionError) as e:
            f = f"{name}: {type(e).__name__}: {e}"
        if f:
            failures.append(f)
        if not main_server.alive():
            failures.append(f"server died after '{name}'")
            break
    print("\n".join(failures) if failures else "all malformed classes answered as SPEC says")
    main_server.assert_healthy("after the malformed frames")
    robot.finish()
    assert not failures, "\n".join(failures)


# --- 2. oversize shapes ------------------------------------------------------------------------


def _segment(marker: int, body: bytes) -> bytes:
    return struct.pack(">BBH", 0xFF, marker, len(body) + 2) + body


def jpeg_declaring(height: int, width: int) -> bytes:
    """A small baseline JPEG whose SOF0 declares height x width (a decompression bomb's header):
    SOI, DQT, SOF0 (3 components, 1x1), DHT (the standard DC/AC luminance tables), SOS, a few
    scan bytes, EOI."""
    dqt = _segment(0xDB, bytes([0x00]) + bytes([1] * 64))
    sof = _segment(0xC0, struct.pack(">BHHB", 8, height, width, 3)
                   + bytes([1, 0x11, 0, 2, 0x11, 0, 3, 0x11, 0]))
    dc_bits = [0, 1, 5, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0]
    dc_vals = list(range(12))
    ac_bits = [0, 2, 1, 3, 3, 2, 4, 3, 5, 5, 4, 4, 0, 0, 1, 0x7D]
    ac_vals = bytes.fromhex(
        "01020300041105122131410613516107227114328191a1082342b1c11552d1f02433627282090a161718191a"
        "25262728292a3435363738393a434445464748494a535455565758595a636465666768696a73747576777879"
        "7a838485868788898a92939495969798999aa2a3a4a5a6a7a8a9aab2b3b4b5b6b7b8b9bac2c3c4c5c6c7c8c9"
        "cad2d3d4d5d6d7d8d9dae1e2e3e4e5e6e7e8e9eaf1f2f3f4f5f6f7f8f9fa")
    assert len(ac_vals) == sum(ac_bits) == 162
    dht = _segment(0xC4, bytes([0x00] + dc_bits + dc_vals) + bytes([0x10] + ac_bits) + ac_vals)
    sos = _segment(0xDA, bytes([3, 1, 0x00, 2, 0x00, 3, 0x00, 0, 63, 0]))
    scan = bytes([0x00, 0x3F, 0x00, 0x3F] * 64)
    return b"\xff\xd8" + dqt + sof + dht + sos + scan + b"\xff\xd9"


def _rng_bytes(n: int, seed: int) -> bytes:
    return random.Random(seed).randbytes(n)


QH, QW = 240, 320
LH, LW = (QH + DOWNSAMPLE - 1) // DOWNSAMPLE, (QW + DOWNSAMPLE - 1) // DOWNSAMPLE

OVERSIZE: List[Tuple[str, w.Frame]] = [
    ("LATENT 64x8192x8192 for 240x320",
     w.Frame(w.LATENT, LATENT_CHANNELS, 8192, 8192, QH, QW, _rng_bytes(4096, 1), scale=1.59)),
    ("LATENT 64x2048x2048 for 240x320",
     w.Frame(w.LATENT, LATENT_CHANNELS, 2048, 2048, QH, QW, _rng_bytes(4096, 2), scale=1.59)),
    ("LATENT 64x8192x8192 for 8192x8192",
     w.Frame(w.LATENT, LATENT_CHANNELS, 8192, 8192, 8192, 8192, _rng_bytes(4096, 3), scale=1.59)),
    ("LATENT right shape, garbage bitstream",
     w.Frame(w.LATENT, LATENT_CHANNELS, LH, LW, QH, QW, _rng_bytes(4096, 4), scale=1.59)),
    ("LATENT channels 1024",
     w.Frame(w.LATENT, 1024, LH, LW, QH, QW, _rng_bytes(4096, 5), scale=1.59)),
    ("RAW 48x64 declared, 100 bytes sent",
     w.Frame(w.RAW, 3, IMG_H, IMG_W, IMG_H, IMG_W, _rng_bytes(100, 6))),
    ("RAW 8192x8192 declared, 3 KB sent",
     w.Frame(w.RAW, 3, 8192, 8192, 8192, 8192, _rng_bytes(3072, 7))),
    ("JPEG SOF 60000x60000 in a 240x320 FRAME",
     w.Frame(w.JPEG, 3, QH, QW, QH, QW, jpeg_declaring(60000, 60000))),
    ("JPEG SOF 8192x8192 in an 8192x8192 FRAME",
     w.Frame(w.JPEG, 3, 8192, 8192, 8192, 8192, jpeg_declaring(8192, 8192))),
]


class RssSampler(threading.Thread):
    def __init__(self, server: Server, every: float = 0.05):
        super().__init__(daemon=True)
        self.server, self.every = server, every
        self.peak = server.rss_kb()
        self.stop_flag = threading.Event()

    def run(self) -> None:
        while not self.stop_flag.is_set():
            try:
                self.peak = max(self.peak, self.server.rss_kb())
            except OSError:
                return
            self.stop_flag.wait(self.every)


def test_2_oversize_shapes(main_server, pki, robots):
    robot = robots(main_server, pki)
    robot.wait_answers(robot.count() + 3, 30)  # warm: the first inferences allocate the most
    base = main_server.rss_kb()
    sampler = RssSampler(main_server)
    sampler.start()
    failures = []
    try:
        for name, frame in OVERSIZE:
            c = Conn.tls(main_server.port, pki.context("attacker-1"))
            try:
                ack = c.hello("attacker-1", ALL_SCHEMES, **latent_hello())
                assert ack.status == w.OK, f"HELLO refused: {w.code_name(ack.status)} {ack.reason}"
                c.send(frame)
                msgs, eof = c.recv_all_until_eof(20.0)
                got = [m for _, m in msgs]
                if len(got) != 1 or not isinstance(got[0], w.Error):
                    failures.append(f"{name}: wanted one ERROR, got {got!r} eof={eof}")
                elif got[0].code not in (w.BAD_FIELD, w.TOO_LARGE):
                    failures.append(f"{name}: ERROR {w.code_name(got[0].code)} {got[0].text!r}")
                elif not eof:
                    failures.append(f"{name}: no EOF after ERROR")
                else:
                    print(f"{name}: ERROR {w.code_name(got[0].code)}: {got[0].text}")
            finally:
                c.close()
            if not main_server.alive():
                failures.append(f"server died after '{name}'")
                break
    finally:
        sampler.stop_flag.set()
        sampler.join()
    grown_mb = (sampler.peak - base) / 1024
    print(f"VmRSS {base / 1024:.1f} MB before, peak {sampler.peak / 1024:.1f} MB "
          f"(+{grown_mb:.1f} MB)")
    main_server.assert_healthy("after the oversize shapes")
    robot.finish()
    assert not failures, "\n".join(failures)
    assert grown_mb < 100, f"VmRSS grew {grown_mb:.1f} MB"


# --- 3. handshake abuse ------------------------------------------------------------------------

PENDING_FLAGS = ["--max-pending", "32", "--max-pending-per-source", "8"]


def open_plain_flood(n: int, port: int, budget: float = 10.0) -> Tuple[List[socket.socket], int]:
    """`n` plain TCP connections as fast as possible (connect errors counted, not raised)."""
    socks, errors = [], 0
    deadline = time.monotonic() + budget
    for _ in range(n):
        if time.monotonic() > deadline:
            break
        s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        s.settimeout(1.0)
        try:
            s.connect((HOST, port))
            socks.append(s)
        except OSError:
            errors += 1
            s.close()
    return socks, errors


def close_all(socks: List[socket.socket]) -> None:
    for s in socks:
        try:
            s.close()
        except OSError:
            pass


def test_3a_pending_flood_does_not_lock_out_robots(start_server, pki, robots, request):
    supported = has_flags("--max-pending", "--max-pending-per-source")
    if not supported:
        request.node.add_marker(pytest.mark.xfail(reason="needs the pending budget", strict=False))
    server = start_server(PENDING_FLAGS if supported else [])
    robot = robots(server, pki)
    socks, errors = open_plain_flood(300, server.port)
    try:
        conn, took, failures = connect_within(server, pki, "robot-2", 5.0)
        print(f"flood: {len(socks)} open, {errors} connect errors; robot-2 in after {took:.2f} s, "
              f"{len(failures)} failed tries: {failures[:5]}")
        assert conn is not None, (f"robot-2 could not complete TLS + HELLO within 5 s beside "
                                  f"{len(socks)} idle connections: {failures[-5:]}")
        try:
            assert answered_within(conn, 20.0), "robot-2 connected but not answered"
        finally:
            conn.close()
        server.assert_healthy("during the flood")
    finally:
        close_all(socks)
    server.assert_healthy("after the flood")
    robot.finish()


def client_hello_bytes(ctx: ssl.SSLContext) -> bytes:
    incoming, outgoing = ssl.MemoryBIO(), ssl.MemoryBIO()
    obj = ctx.wrap_bio(incoming, outgoing, server_hostname="localhost")
    try:
        obj.do_handshake()
    except ssl.SSLWantReadError:
        pass
    return outgoing.read()


def test_3b_tls_slowloris_closed_in_time(main_server, pki, robots):
    robot = robots(main_server, pki)
    hello = client_hello_bytes(pki.context("attacker-1"))
    assert len(hello) > 100
    s = socket.create_connection((HOST, main_server.port), timeout=5)
    t0 = time.monotonic()
    closed_at = None
    sent = 0
    limit = HANDSHAKE_MS / 1000 + 1.0
    try:
        while time.monotonic() - t0 < limit + 2.0 and sent < len(hello):
            try:
                s.send(hello[sent:sent + 1])
                sent += 1
            except OSError:
                closed_at = time.monotonic() - t0
                break
            r, _, _ = select.select([s], [], [], 0.1)
            if r:
                try:
                    data = s.recv(4096)
                except OSError:
                    data = b""
                if not data:
                    closed_at = time.monotonic() - t0
                    break
    finally:
        s.close()
    print(f"slowloris: {sent} of {len(hello)} ClientHello bytes sent, closed after {closed_at}")
    assert closed_at is not None, f"not closed within {limit + 2.0:.1f} s ({sent} bytes sent)"
    assert closed_at <= limit, f"closed after {closed_at:.2f} s, limit {limit:.2f} s"
    main_server.assert_healthy("after the slowloris")
    robot.finish()


def test_3c_tls_without_hello_times_out(main_server, pki, robots):
    robot = robots(main_server, pki)
    t0 = time.monotonic()
    c = Conn.tls(main_server.port, pki.context("attacker-1"))
    limit = HANDSHAKE_MS / 1000 + 1.0
    try:
        msgs, eof = c.recv_all_until_eof(limit + 2.0)
        took = time.monotonic() - t0
    finally:
        c.close()
    got = [m for _, m in msgs]
    print(f"no HELLO: got {got!r}, eof={eof} after {took:.2f} s")
    assert len(got) == 1 and isinstance(got[0], w.Error) and got[0].code == w.TIMEOUT, got
    assert eof, "no EOF after ERROR timeout"
    assert took <= limit, f"closed after {took:.2f} s, limit {limit:.2f} s"
    main_server.assert_healthy("after the silent TLS client")
    robot.finish()


def _refused(server: Server, ctx: ssl.SSLContext) -> str:
    """Tries TLS, HELLO and a read; returns how it failed, or raises if a HELLO_ACK came back."""
    try:
        c = Conn.tls(server.port, ctx, timeout=10)
    except (ssl.SSLError, OSError) as e:
        return f"handshake: {type(e).__name__}: {e}"
    try:
        try:
            c.send(w.Hello("attacker-1", w.scheme_bit(w.RAW)))
        except (ssl.SSLError, OSError) as e:
            return f"write: {type(e).__name__}: {e}"
        try:
            m = c.recv(10.0)
        except (ssl.SSLError, OSError) as e:
            return f"read: {type(e).__name__}: {e}"
        except TimeoutError:
            raise AssertionError("no failure and no answer within 10 s") from None
        assert m is None, f"the server answered: {m!r}"
        return "read: EOF"
    finally:
        c.close()


def test_3d_foreign_or_missing_client_certificate(main_server, pki, robots):
    robot = robots(main_server, pki)
    other = _refused(main_server, pki.context("attacker-1", other_ca=True))
    none = _refused(main_server, pki.context(None))
    print(f"other CA: {other}\nno certificate: {none}")
    main_server.assert_healthy("after the certificate attacks")
    robot.finish()


# --- 4. descriptor flood -----------------------------------------------------------------------


def _descriptor_flood(server: Server, pki: Pki, robots, nofile: int, health_during: bool,
                      note: str) -> None:
    limits = Path(f"/proc/{server.pid}/limits").read_text()
    m = re.search(r"^Max open files\s+(\d+)\s+(\d+)", limits, re.M)
    assert m and int(m.group(1)) == nofile, f"the server's descriptor limit is not {nofile}"
    robot = robots(server, pki)
    accept_before = server.count_log_lines("accept")
    fd_base = server.fd_count()
    fd_peak = fd_base
    died_at: List[float] = []
    health: List[Tuple[float, int]] = []
    stop = threading.Event()

    def watch_fds():
        nonlocal fd_peak
        while not stop.is_set():
            try:
                fd_peak = max(fd_peak, server.fd_count())
            except OSError:
                pass
            if not server.alive():
                died_at.append(time.monotonic())
                return
            stop.wait(0.02)

    def watch_health():
        while not stop.is_set():
            health.append((time.monotonic(), server.healthz(2.0)))
            stop.wait(0.25)

    watchers = [threading.Thread(target=f, daemon=True) for f in (watch_fds, watch_health)]
    for t in watchers:
        t.start()
    t0 = time.monotonic()
    socks: List[socket.socket] = []
    errors = 0
    try:
        socks, errors = open_plain_flood(400, server.port, budget=15.0)
        time.sleep(2.5)  # held: the handshake timeouts run out meanwhile
    finally:
        close_all(socks)
    t_closed = time.monotonic()
    time.sleep(0.5)
    t_robot = time.monotonic()
    conn, took, failures = connect_within(server, pki, "robot-2", 5.0)
    answered = False
    if conn is not None:
        try:
            answered = answered_within(conn, max(0.05, t_robot + 5.0 - time.monotonic()))
        except (OSError, ssl.SSLError, TimeoutError, w.WireError):
            answered = False
        finally:
            conn.close()
    answered_s = time.monotonic() - t_robot
    time.sleep(0.5)  # /healthz polls after the flood too
    stop.set()
    for t in watchers:
        t.join()
    t_after = t_robot + 0.5  # polls from here on are "after the flood"
    bad_during = [(round(t - t0, 2), code) for t, code in health if code != 200 and t < t_after]
    bad_after = [(round(t - t0, 2), code) for t, code in health if code != 200 and t >= t_after]
    accept_lines = server.count_log_lines("accept") - accept_before
    print(f"{note}: {len(socks)} connected, {errors} errors in {t_closed - t0:.1f} s; fds base "
          f"{fd_base}, peak {fd_peak}; /healthz polls {len(health)}, failed during "
          f"{bad_during[:8]}, after {bad_after[:8]}; robot-2 in after {took:.2f} s, answered "
          f"{answered} after {answered_s:.2f} s; log lines with 'accept': {accept_lines}")
    assert not died_at and server.alive(), (
        f"server died {died_at[0] - t0 if died_at else 0:.2f} s into the flood (exit "
        f"{server.proc.returncode}):\n{server.tail()}")
    assert fd_peak <= nofile, f"{fd_peak} descriptors open"
    if health_during:
        assert not bad_during, f"/healthz failed during the flood (s, code): {bad_during[:10]}"
    assert not bad_after, f"/healthz failed after the flood (s, code): {bad_after[:10]}"
    assert conn is not None, f"robot-2 not in within 5 s after the flood: {failures[-5:]}"
    assert answered, "robot-2 not answered within 5 s after the flood"
    assert accept_lines < 200, f"{accept_lines} log lines mention accept"
    server.assert_healthy("after the descriptor flood")
    robot.finish()


def test_4_descriptor_flood(start_server, pki, robots, request):
    nofile = 128
    extra = ["--max-connections", "16"]
    if has_flags("--max-pending"):
        extra += ["--max-pending", "32"]
    else:  # run it all the same: the descriptor limit is the attack
        request.node.add_marker(pytest.mark.xfail(reason="needs --max-pending", strict=False))
    server = start_server(extra, nofile=nofile)
    _descriptor_flood(server, pki, robots, nofile, health_during=True, note="flood")


def test_4b_descriptor_exhaustion_survived(start_server, pki, robots):
    """Limits that the descriptor limit cannot hold (a deployment's LimitNOFILE lower than
    planned): accept fails with EMFILE during the flood. /healthz may fail while no descriptor
    is free; the process must live, log a bounded number of lines and recover."""
    nofile = 128
    extra = ["--max-connections", "16"]
    if has_flags("--max-pending", "--max-pending-per-source"):
        extra += ["--max-pending", "1000", "--max-pending-per-source", "1000"]
    server = start_server(extra, nofile=nofile)
    _descriptor_flood(server, pki, robots, nofile, health_during=False, note="exhaustion")


# --- 5. per-device session cap -----------------------------------------------------------------


def probe_open(c: Conn) -> Tuple[bool, List[w.Message]]:
    """(still open?, what the server had sent). Open = it answers a PING with PONG."""
    try:
        msgs, eof = c.recv_all_until_eof(0.3)
    except (ssl.SSLError, OSError, w.WireError):
        return False, []
    got = [m for _, m in msgs]
    if eof or any(isinstance(m, (w.Error, w.Bye)) for m in got):
        return False, got
    try:
        c.send(w.Ping(int(time.time() * 1e6)))
        m = c.recv(5.0)
    except (ssl.SSLError, OSError, TimeoutError, w.WireError):
        return False, got
    if m is None:
        return False, got
    got.append(m[1])
    return isinstance(m[1], w.Pong), got


def test_5a_per_device_cap_replace_oldest(start_server, pki, robots, request):
    supported = has_flags("--max-sessions-per-device")
    if not supported:
        request.node.add_marker(pytest.mark.xfail(reason="needs --max-sessions-per-device",
                                                  strict=False))
    server = start_server(["--max-sessions-per-device", "2"] if supported else [])
    robot = robots(server, pki)
    conns: List[Conn] = []
    try:
        for i in range(5):
            c, ack = connect_hello(server, pki, "robot-2", w.scheme_bit(w.RAW))
            conns.append(c)
            assert ack.status == w.OK, f"session {i + 1} refused: {w.code_name(ack.status)}"
        time.sleep(0.3)
        states = [probe_open(c) for c in conns]
        summary = [(i + 1, is_open, [type(m).__name__ + (f"({w.code_name(m.code)})"
                                                          if isinstance(m, w.Error) else "")
                                     for m in got]) for i, (is_open, got) in enumerate(states)]
        print(f"robot-2 sessions (index, open, received): {summary}")
        open_count = sum(1 for o, _ in states if o)
        assert open_count <= 2, f"{open_count} sessions of robot-2 still open: {summary}"
        assert states[-1][0], f"the newest session was closed: {summary}"
        for i, (is_open, got) in enumerate(states):
            if not is_open:
                assert any(isinstance(m, (w.Error, w.Bye)) for m in got), \
                    f"session {i + 1} closed without ERROR or BYE: {summary}"
        assert answered_within(conns[-1], 20.0), "newest session not answered"
    finally:
        for c in conns:
            c.close()
    server.assert_healthy("after the per-device sessions")
    robot.finish()


def test_5b_per_device_cap_refuse_new(start_server, pki, robots, request):
    supported = has_flags("--max-sessions-per-device", "--device-session-policy")
    if not supported:
        request.node.add_marker(pytest.mark.xfail(reason="needs --device-session-policy",
                                                  strict=False))
    server = start_server(["--max-sessions-per-device", "2", "--device-session-policy",
                           "refuse-new"] if supported else [])
    robot = robots(server, pki)
    conns: List[Conn] = []
    try:
        for i in range(2):
            c, ack = connect_hello(server, pki, "robot-2", w.scheme_bit(w.RAW))
            conns.append(c)
            assert ack.status == w.OK, f"session {i + 1} refused: {w.code_name(ack.status)}"
        c3 = Conn.tls(server.port, pki.context("robot-2"))
        try:
            ack3 = c3.hello("robot-2", w.scheme_bit(w.RAW))
            rest, eof = c3.recv_all_until_eof(5.0)
        finally:
            c3.close()
        print(f"third HELLO: {ack3!r}, then {rest!r} eof={eof}")
        assert ack3.status == w.OVERLOADED, f"third HELLO answered {w.code_name(ack3.status)}"
        assert eof and not rest, "the refused session was not closed after HELLO_ACK"
        for i, c in enumerate(conns):
            assert answered_within(c, 20.0), f"session {i + 1} not answered after the refusal"
    finally:
        for c in conns:
            c.close()
    server.assert_healthy("after the refused session")
    robot.finish()


# --- 6. slow reader and idle timeout -----------------------------------------------------------


def test_6_slow_reader_gets_answers_before_idle(start_server, pki, robots):
    idle_ms = 1000
    server = start_server(["--idle-timeout-ms", str(idle_ms)])
    robot = robots(server, pki)
    c, ack = connect_hello(server, pki, "robot-2", w.scheme_bit(w.RAW))
    assert ack.status == w.OK and ack.idle_timeout_ms == idle_ms, ack
    n = 20
    try:
        burst = b"".join(w.encode(c.seq + 1 + i, raw_frame(i)) for i in range(n))
        c.seq += n
        sent = list(range(c.seq - n + 1, c.seq + 1))
        t0 = time.monotonic()
        c.send_bytes(burst)
        answered: List[int] = []
        events: List[str] = []
        ended = None
        deadline = t0 + 30.0
        while time.monotonic() < deadline and len(events) < 200:
            time.sleep(0.15)
            try:
                m = c.recv(max(0.01, deadline - time.monotonic()))
            except TimeoutError:
                break
            if m is None:
                ended = "EOF"
                break
            msg = m[1]
            events.append(f"{time.monotonic() - t0:.2f}s {type(msg).__name__}")
            if isinstance(msg, w.Grasps):
                answered.append(msg.frame_seq)
                if msg.frame_seq == sent[-1]:
                    break
                continue
            ended = f"{msg!r}"
            break
        last_answer_at = time.monotonic()
        print(f"slow reader: answered {answered} of {sent}, ended by {ended}; {events}")
        assert all(s in sent for s in answered), f"answers for frames never sent: {answered}"
        assert answered == sorted(set(answered)), f"answers repeated or out of order: {answered}"
        assert answered and answered[-1] == sent[-1], (
            f"the newest frame {sent[-1]} was not answered before {ended}; answered {answered}")
        # Frames not answered were dropped by latest-frame-wins (SPEC §7.4): the server's own
        # count must say so.
        done = dropped = None
        for _ in range(20):
            done = server.metric("edgegrasp_frames_answered_total", "robot-2")
            dropped = server.metric("edgegrasp_frames_dropped_total", "robot-2") or 0.0
            if done is not None and done + dropped >= n:
                break
            time.sleep(0.1)
        print(f"metrics: answered {done}, dropped {dropped}")
        if done is not None:
            assert done == len(answered), f"metrics say {done} answered, robot got {len(answered)}"
            assert done + dropped == n, f"{n} sent, {done} answered + {dropped} dropped"
        # ...and the idle timeout still works once the robot is really silent.
        msgs, eof = c.recv_all_until_eof(idle_ms / 1000 + 3.0)
        idle_took = time.monotonic() - last_answer_at
        got = [m for _, m in msgs]
        print(f"after the answers: {got!r} eof={eof} after {idle_took:.2f} s")
        assert got and isinstance(got[-1], w.Error) and got[-1].code == w.TIMEOUT, got
        assert eof
    finally:
        c.close()
    server.assert_healthy("after the slow reader")
    robot.finish()


# --- 7. connection churn -----------------------------------------------------------------------


def test_7_connection_churn(main_server, pki, robots):
    robot = robots(main_server, pki)
    time.sleep(0.3)
    base = main_server.fd_count()
    ctx = pki.context("attacker-1")
    hello = w.encode(1, w.Hello("attacker-1", w.scheme_bit(w.RAW)))
    t0 = time.monotonic()
    errors: List[str] = []
    done = 0
    for i in range(200):
        if time.monotonic() - t0 > 60:
            break
        c = None
        try:
            c = Conn.tls(main_server.port, ctx, timeout=10)
            c.send_bytes(hello)
            if i % 3 == 1:
                c.recv(10.0)  # HELLO_ACK, then close
            c.close(rst=(i % 3 == 2))
            done += 1
        except (OSError, ssl.SSLError, TimeoutError, w.WireError) as e:
            errors.append(f"{i}: {type(e).__name__}: {e}")
            if c is not None:
                c.close()
    churn_s = time.monotonic() - t0
    settle = time.monotonic() + 3.0
    fds = main_server.fd_count()
    while abs(fds - base) > 8 and time.monotonic() < settle:
        time.sleep(0.1)
        fds = main_server.fd_count()
    print(f"churn: {done} connections in {churn_s:.1f} s, {len(errors)} errors {errors[:3]}; "
          f"fds {base} before, {fds} after")
    assert done >= 190, f"only {done} of 200 churn connections completed: {errors[:5]}"
    assert abs(fds - base) <= 8, f"descriptors {base} before the churn, {fds} 3 s after"
    main_server.assert_healthy("after the churn")
    robot.finish()
