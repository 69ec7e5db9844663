#!/usr/bin/python3
"""The host's end of the HIL robot-loop test (tests/hil/loop.sh runs in the arm64 VM).

    loop_host.py --unix SOCK --serial-log LOG --work DIR --server BIN --pki DIR --root SRC
                 [--backend torch|opencv]

Two jobs, one process, no threads:

1. The carriage's host end. qemu connects its virtio-serial port (chardev socket, client) to the
   UNIX socket SOCK, listened on here before qemu starts. Records from the VM's relay
   (tests/hil/vm_relay.c, which describes the format) open, feed, half-close or reset TCP
   connections: every connection number gets its own fresh TCP connection to the server on
   127.0.0.1, so a reconnect of the edge is a reconnect to the server, and records naming a
   number that is not open (an old connection's late bytes) are dropped, never delivered.
   Every socket is non-blocking and buffered here, so the VM's blocking writes always drain.

2. The server and its control. edgegrasp-server (x86_64, TLS 1.3, mutual authentication, the
   shipped models; as tests/e2e/server_process.hpp starts it) runs at nice 10 so it does not
   starve the VM. The VM asks for actions on its console, which qemu writes to LOG:
       HIL-LOOP-CTL kill-server    SIGKILL the server as soon as the next frame (a record of
                                   512 bytes or more from the VM) has been handed to it, so one
                                   frame is in flight and never answered (after 30 s regardless)
       HIL-LOOP-CTL start-server   start it again on the same port
   Events go to DIR/loop-host.log with host times. SIGTERM, qemu closing the port or the parent
   going away stop the server (SIGTERM) and end this program; the server dies with it anyway
   (PR_SET_PDEATHSIG).
"""
import argparse
import ctypes
import os
import re
import selectors
import signal
import socket
import struct
import subprocess
import sys
import time

HDR = struct.Struct(">cBII")  # b'G', type, connection, length
MAX_RECORD = 1 << 20
FRAME_BYTES = 512  # a FRAME (latent, ~2 KB); PINGs and ACK-sized records are far smaller
LIBC = ctypes.CDLL(None, use_errno=True)
PR_SET_PDEATHSIG = 1


def server_child_setup():
    """In the server's child: die with this process, and give the VM the CPU first."""
    LIBC.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    os.nice(10)


T0 = time.monotonic()
LOG = None


def log(msg):
    line = "%8.3f %s" % (time.monotonic() - T0, msg)
    LOG.write(line + "\n")
    LOG.flush()


class Conn:
    def __init__(self, cid, sock):
        self.cid, self.sock = cid, sock
        self.out = bytearray()  # bytes from the VM still to be written to the server
        self.rd_eof = False  # the server's side reached EOF, 'C' sent
        self.peer_eof = False  # 'C' from the VM: half-close once out is empty
        self.wr_shut = False


class Host:
    def __init__(self, a):
        self.a = a
        self.sel = selectors.DefaultSelector()
        self.serial = None
        self.serial_out = bytearray()
        self.serial_in = bytearray()
        self.conns = {}
        self.stale = 0
        self.server = None
        self.server_runs = 0
        self.port = 0
        self.port_file = None
        self.log_pos = 0
        self.log_tail = b""
        self.stop = False
        self.kill_deadline = None  # kill-server asked: SIGKILL after the next frame, or then
        self.parent = os.getppid()
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        if os.path.exists(a.unix):
            os.unlink(a.unix)
        self.listener.bind(a.unix)
        self.listener.listen(1)
        self.listener.setblocking(False)
        self.sel.register(self.listener, selectors.EVENT_READ, "listen")

    # --- the server ------------------------------------------------------------------------
    def start_server(self):
        self.server_runs += 1
        n = self.server_runs
        a = self.a
        self.port_file = os.path.join(a.work, "ports-%d" % n)
        if os.path.exists(self.port_file):
            os.unlink(self.port_file)
        ext = ".pt" if a.backend == "torch" else ".onnx"
        codec = a.root + "/models/codec/"
        args = [a.server, "--port", str(self.port), "--metrics-port", "0",
                "--port-file", self.port_file, "--ca", a.pki + "/ca.crt",
                "--cert", a.pki + "/server.crt", "--key", a.pki + "/server.key",
                "--allowlist", a.pki + "/allowlist.txt", "--backend", a.backend,
                "--detector-dir", a.root + "/models/detector", "--threads", "2",
                # The TLS handshake of the emulated CPU is slow; HELLO follows it.
                "--handshake-timeout-ms", "20000", "--max-delay-ms", "5",
                # As the e2e tests: the ASan server on a loaded machine is slow; one frame at a
                # time is never queued for long anyway.
                "--max-queue-ms", "0",
                "--codec", codec + "encoder_1.egm=" + codec + "decoder_1" + ext]
        out = open(os.path.join(a.work, "server-%d.log" % n), "wb")
        try:
            self.server = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT,
                                           stdin=subprocess.DEVNULL, preexec_fn=server_child_setup)
        except OSError as e:  # the VM's checks then fail on a missing server, with this in the log
            log("server %d could not start: %s" % (n, e))
            return
        finally:
            out.close()
        log("server %d started (pid %d, port %s)" % (n, self.server.pid, self.port or "any"))

    def poll_server(self):
        if self.server is None:
            return
        if self.server.poll() is not None:
            log("server %d exited with %d" % (self.server_runs, self.server.returncode))
            self.server = None
            return
        if self.port_file and os.path.exists(self.port_file):
            with open(self.port_file) as f:
                fields = f.read().split()
            if fields:
                self.port = int(fields[0])
                log("server %d ready on port %d" % (self.server_runs, self.port))
                self.port_file = None

    def kill_server(self, sig):
        if self.server is None:
            log("no server to signal")
            return
        self.server.send_signal(sig)
        try:
            rc = self.server.wait(20)
        except subprocess.TimeoutExpired:
            self.server.kill()
            rc = self.server.wait()
        log("server %d signalled %d, exit %d" % (self.server_runs, sig, rc))
        self.server = None

    def follow_console(self):
        """Acts on the VM's HIL-LOOP-CTL lines in qemu's serial log."""
        try:
            with open(self.a.serial_log, "rb") as f:
                f.seek(self.log_pos)
                data = f.read()
        except FileNotFoundError:
            return
        self.log_pos += len(data)
        lines = (self.log_tail + data).split(b"\n")
        self.log_tail = lines.pop()
        for raw in lines:
            m = re.search(rb"HIL-LOOP-CTL (\S+)", raw)
            if not m:
                continue
            cmd = m.group(1).decode()
            log("console asks: " + cmd)
            if cmd == "kill-server":
                self.kill_deadline = time.monotonic() + 30
            elif cmd == "start-server":
                if self.server is None:
                    self.start_server()
            else:
                log("unknown request " + cmd)

    # --- the carriage -----------------------------------------------------------------------
    def record(self, kind, cid, data=b""):
        self.serial_out += HDR.pack(b"G", ord(kind), cid, len(data)) + data
        self.flush_serial()

    def flush_serial(self):
        if self.serial is None:
            return
        while self.serial_out:
            try:
                n = self.serial.send(self.serial_out)
            except BlockingIOError:
                break
            del self.serial_out[:n]
        self.watch(self.serial, "serial", bool(self.serial_out))

    def watch(self, sock, tag, want_write, want_read=True):
        ev = (selectors.EVENT_READ if want_read else 0) | (selectors.EVENT_WRITE if want_write else 0)
        if ev == 0:
            try:
                self.sel.unregister(sock)
            except KeyError:
                pass
            return
        try:
            self.sel.modify(sock, ev, tag)
        except KeyError:
            self.sel.register(sock, ev, tag)

    def update(self, c):
        self.watch(c.sock, c, bool(c.out), not c.rd_eof)

    def forget(self, c, reset):
        if reset:  # the VM's edge sees a failed connection, as it would on a real network
            c.sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        try:
            self.sel.unregister(c.sock)
        except KeyError:
            pass
        c.sock.close()
        del self.conns[c.cid]

    def open_conn(self, cid):
        if self.port == 0 or self.server is None:
            log("connection %d: no server, reset" % cid)
            self.record("R", cid)
            return
        try:
            sock = socket.create_connection(("127.0.0.1", self.port), timeout=2)
        except OSError as e:
            log("connection %d: connect: %s, reset" % (cid, e))
            self.record("R", cid)
            return
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        c = Conn(cid, sock)
        self.conns[cid] = c
        self.update(c)
        log("connection %d: open to port %d" % (cid, self.port))

    def on_record(self, kind, cid, data):
        if kind == "O":
            self.open_conn(cid)
            return
        c = self.conns.get(cid)
        if c is None:
            self.stale += 1  # an old connection's bytes: dropped
            return
        if kind == "D":
            if not c.peer_eof:
                c.out += data
                self.pump_down(c)
                if self.kill_deadline is not None and len(data) >= FRAME_BYTES and cid in self.conns:
                    log("connection %d: a frame (%d bytes) handed to the server" % (cid, len(data)))
                    self.kill_deadline = None
                    self.kill_server(signal.SIGKILL)
        elif kind == "C":
            log("connection %d: EOF from the edge" % cid)
            c.peer_eof = True
            self.pump_down(c)
        elif kind == "R":
            log("connection %d: reset by the VM" % cid)
            self.forget(c, True)

    def pump_down(self, c):
        """VM -> server: buffered bytes, then the half-close."""
        while c.out:
            try:
                n = c.sock.send(c.out)
            except BlockingIOError:
                break
            except OSError as e:
                log("connection %d: write: %s, reset" % (c.cid, e))
                self.record("R", c.cid)
                self.forget(c, True)
                return
            del c.out[:n]
        if not c.out and c.peer_eof and not c.wr_shut:
            try:
                c.sock.shutdown(socket.SHUT_WR)
            except OSError:
                pass
            c.wr_shut = True
            if c.rd_eof:
                self.forget(c, False)
                return
        self.update(c)

    def pump_up(self, c):
        """server -> VM."""
        try:
            data = c.sock.recv(16384)
        except BlockingIOError:
            return
        except OSError as e:
            log("connection %d: %s, reset" % (c.cid, e))
            self.record("R", c.cid)
            self.forget(c, True)
            return
        if data:
            self.record("D", c.cid, data)
            return
        log("connection %d: EOF from the server" % c.cid)
        c.rd_eof = True
        self.record("C", c.cid)
        if c.wr_shut:
            self.forget(c, False)
        else:
            self.update(c)

    def read_serial(self):
        try:
            data = self.serial.recv(65536)
        except BlockingIOError:
            return
        if not data:
            log("qemu closed the serial port")
            self.sel.unregister(self.serial)
            self.serial.close()
            self.serial = None
            self.stop = True  # the VM is gone: nothing more to carry or control
            return
        self.serial_in += data
        while len(self.serial_in) >= HDR.size:
            magic, kind, cid, n = HDR.unpack_from(self.serial_in)
            if magic != b"G" or chr(kind) not in "ODCR" or n > MAX_RECORD:
                log("corrupt record stream from the VM: %r" % bytes(self.serial_in[:16]))
                raise SystemExit(3)
            if len(self.serial_in) < HDR.size + n:
                break
            payload = bytes(self.serial_in[HDR.size:HDR.size + n])
            del self.serial_in[:HDR.size + n]
            self.on_record(chr(kind), cid, payload)

    def run(self):
        self.start_server()
        while not self.stop:
            for key, ev in self.sel.select(0.05):
                tag = key.data
                if tag == "listen":
                    s, _ = self.listener.accept()
                    s.setblocking(False)
                    self.serial = s
                    self.watch(s, "serial", bool(self.serial_out))
                    log("qemu connected the serial port")
                elif tag == "serial":
                    if ev & selectors.EVENT_WRITE:
                        self.flush_serial()
                    if ev & selectors.EVENT_READ and self.serial is not None:
                        self.read_serial()
                else:
                    c = tag
                    if c.cid not in self.conns:
                        continue
                    if ev & selectors.EVENT_WRITE:
                        self.pump_down(c)
                    if c.cid in self.conns and ev & selectors.EVENT_READ and not c.rd_eof:
                        self.pump_up(c)
            self.poll_server()
            self.follow_console()
            if self.kill_deadline is not None and time.monotonic() > self.kill_deadline:
                log("no frame within 30 s of kill-server: killing now")
                self.kill_deadline = None
                self.kill_server(signal.SIGKILL)
            if os.getppid() != self.parent:
                log("parent gone")
                self.stop = True
        log("stopping: %d stale records dropped" % self.stale)
        if self.server is not None:
            self.kill_server(signal.SIGTERM)


def main():
    global LOG
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for opt in ("--unix", "--serial-log", "--work", "--server", "--pki", "--root"):
        p.add_argument(opt, required=True)
    p.add_argument("--backend", default="torch")
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    LOG = open(os.path.join(a.work, "loop-host.log"), "w")
    host = Host(a)

    def on_term(_sig, _frame):
        host.stop = True

    signal.signal(signal.SIGTERM, on_term)
    signal.signal(signal.SIGINT, on_term)
    signal.signal(signal.SIGPIPE, signal.SIG_IGN)
    host.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
