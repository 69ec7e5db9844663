"""Failover behind HAProxy: kill -9 one of two edgegrasp-server instances while
three robots stream through HAProxy, and check what the robots and the servers show.

Everything is real and on 127.0.0.1: deploy/haproxy/run-fleet.sh starts two servers (TLS 1.3,
mutual authentication, the shipped models) and HAProxy with the config generated from
deploy/haproxy/haproxy.cfg; three `edgegrasp-edge` processes (RAW frames from a file camera, the
in-process CANopen gripper emulator) connect through HAProxy. The server holding most robots gets
SIGKILL mid-stream. Then it is restarted on its ports, HAProxy's health check brings it back and a
fourth robot lands on it. The edges' JSON logs, the servers' /metrics and HAProxy's `show stat`
are the observations; every figure the assertions use is printed.

Times: the edge stamps its log lines with the steady clock (CLOCK_MONOTONIC, microseconds), the
same clock as time.clock_gettime_ns(CLOCK_MONOTONIC) here, so "kill -> first answered frame" is
measured on one clock. Lines without a time of their own (connected, disconnected) are stamped
when this test reads them (polled every 20 ms: an upper bound).
"""

import ctypes
import json
import os
import re
import shlex
import shutil
import signal
import socket
import subprocess
import time
import urllib.request
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2]
SERVER = os.environ.get("EDGEGRASP_SERVER_BIN", "")
EDGE = os.environ.get("EDGEGRASP_EDGE_BIN", "")
BACKEND = os.environ.get("EDGEGRASP_SERVER_BACKEND", "torch")
# ASan/UBSan builds (make test's host stage): inference and TLS are several times slower.
SANITIZED = os.environ.get("EDGEGRASP_SANITIZED", "0") == "1"
HAPROXY = shutil.which("haproxy") or ("/usr/sbin/haproxy" if os.path.exists("/usr/sbin/haproxy") else None)
FLEET = SRC / "deploy" / "haproxy" / "run-fleet.sh"

ROBOTS = 3
FPS = 5
# One frame in flight per robot: the frames lost at the kill are then exactly the in-flight one
# (with depth 2 the server's latest-frame-wins drops would mix with them), and a robot moved to a
# busy survivor waits behind at most one frame of each other robot.
DEPTH = 1
WIDTH, HEIGHT = 160, 120  # the servers warm up at this size too (--warmup-size)
RECOVERY_LIMIT_MS = 1000.0

pytestmark = [
    pytest.mark.skipif(HAPROXY is None, reason="haproxy is not installed (apt-get install haproxy)"),
    pytest.mark.skipif(not (os.access(SERVER, os.X_OK) and os.access(EDGE, os.X_OK)),
                       reason="EDGEGRASP_SERVER_BIN / EDGEGRASP_EDGE_BIN not set (run through ctest)"),
]

_libc = ctypes.CDLL("libc.so.6", use_errno=True)


def _die_with_parent(sig):
    # If this test is killed (ctest's TIMEOUT), its children get `sig` instead of living on.
    def set_pdeathsig():
        _libc.prctl(1, int(sig))  # PR_SET_PDEATHSIG

    return set_pdeathsig


def now_us():
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC) // 1000


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie (dead, not yet reaped by its parent) still answers kill 0.
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_until(pred, limit_s, step_s=0.02, what="condition"):
    deadline = time.monotonic() + limit_s
    while time.monotonic() < deadline:
        value = pred()
        if value:
            return value
        time.sleep(step_s)
    raise AssertionError(f"timed out after {limit_s} s waiting for {what}")


def scrape(metrics_port):
    """/metrics as {name: {device or '': value}} for the counters this test reads."""
    with urllib.request.urlopen(f"http://127.0.0.1:{metrics_port}/metrics", timeout=10) as r:
        text = r.read().decode()
    out = {}
    for line in text.splitlines():
        m = re.match(r'^(edgegrasp_[a-z_]+)(?:\{device="([^"]*)"\})? ([0-9.eE+-]+)$', line)
        if m:
            out.setdefault(m.group(1), {})[m.group(2) or ""] = float(m.group(3))
    return out


def answered_by_device(metrics_port):
    return {d: int(v) for d, v in scrape(metrics_port).get("edgegrasp_frames_answered_total", {}).items()}


def haproxy_stat(sock_path):
    """HAProxy's `show stat` for the edgegrasp backend's servers: {svname: row dict}."""
    s = socket.socket(socket.AF_UNIX)
    s.settimeout(5)
    s.connect(sock_path)
    s.sendall(b"show stat\n")
    data = b""
    while True:
        chunk = s.recv(65536)
        if not chunk:
            break
        data += chunk
    s.close()
    lines = data.decode().splitlines()
    header = lines[0].lstrip("# ").split(",")
    rows = {}
    for line in lines[1:]:
        if not line:
            continue
        row = dict(zip(header, line.split(",")))
        if row["pxname"] == "edgegrasp" and row["svname"] not in ("FRONTEND", "BACKEND"):
            rows[row["svname"]] = row
    return rows


class Edge:
    """One edgegrasp-edge process through HAProxy; its JSON log followed line by line."""

    def __init__(self, work, pki, port, device, camera_args):
        self.device = device
        self.log_path = work / f"{device}.jsonl"
        self.err_path = work / f"{device}.err"
        args = [EDGE, "--host", "127.0.0.1", "--port", str(port),
                "--ca", f"{pki}/ca.crt", "--cert", f"{pki}/devices/{device}.crt",
                "--key", f"{pki}/devices/{device}.key", "--device", device,
                "--models", str(SRC / "models" / "codec"), "--point", "1", "--scheme", "raw",
                *camera_args, "--width", str(WIDTH), "--height", str(HEIGHT),
                "--gripper", "sim", "--calibration", str(SRC / "edge_fw/app/config/sim_camera.json"),
                "--fps", str(FPS), "--depth", str(DEPTH),
                # The sanitizer build's server takes a few hundred ms a frame on 2 busy cores:
                # grasps are judged on behaviour here, not on age, and nothing times out.
                "--max-age-ms", "5000", "--answer-timeout-ms", "20000",
                "--log", str(self.log_path)]
        self.err = open(self.err_path, "w")
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=self.err,
                                     preexec_fn=_die_with_parent(signal.SIGKILL))
        self.lines = []  # (arrival_us, parsed line)
        self._offset = 0
        self._partial = b""

    def update(self):
        try:
            with open(self.log_path, "rb") as f:
                f.seek(self._offset)
                data = f.read()
        except FileNotFoundError:
            return
        self._offset += len(data)
        data = self._partial + data
        *complete, self._partial = data.split(b"\n")
        stamp = now_us()
        for raw in complete:
            if raw.strip():
                self.lines.append((stamp, json.loads(raw)))

    def events(self, kind):
        return [(t, e) for t, e in self.lines if e["event"] == kind]

    def answered(self):
        return [e for _, e in self.lines if e["event"] == "frame" and "seq" in e]

    def stderr_text(self):
        self.err.flush()
        return self.err_path.read_text()


def make_frames(folder):
    """The demo's six 320x240 sample scenes at WIDTH x HEIGHT as PPM, for --camera file:
    (capturing from the synthetic scene generator takes hundreds of ms a frame in the sanitizer
    build on a loaded machine, which would count as outage). None when PIL is missing."""
    try:
        from PIL import Image
    except ImportError:
        return None
    folder.mkdir()
    for png in sorted((SRC / "demo" / "scenes").glob("pcd*r.png")):
        Image.open(png).convert("RGB").resize((WIDTH, HEIGHT), Image.BILINEAR).save(
            folder / (png.stem + ".ppm"))
    return folder


def segments(edge):
    """The edge log cut at its connection events: [(epoch, [lines])]; epoch 0 before the first."""
    out = [(0, [])]
    for _, e in edge.lines:
        if e["event"] == "connected":
            out.append((e["epoch"], []))
        elif e["event"] == "disconnected":
            out[-1][1].append(e)
            out.append((None, []))  # between a disconnect and the next connect
        else:
            out[-1][1].append(e)
    return out


def stop(proc, sig=signal.SIGTERM, limit_s=30):
    """Signal, wait; the exit status (negative: killed by that signal) or None if it hung."""
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        return proc.wait(limit_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(10)
        return None


def test_haproxy_kill9_failover(tmp_path):
    t_test = time.monotonic()
    work = tmp_path / "fleet"
    pki = tmp_path / "pki"
    subprocess.run([str(SRC / "scripts/make-certs.sh"), str(pki)] +
                   [f"robot-{i}" for i in range(1, ROBOTS + 2)], check=True,
                   stdout=subprocess.DEVNULL)
    frames = make_frames(tmp_path / "frames")
    edges = []
    restarted = None
    fleet_out = open(tmp_path / "fleet.out", "w")
    fleet = subprocess.Popen(
        ["bash", str(FLEET), "2", "--server", SERVER, "--work", str(work), "--pki", str(pki),
         "--backend", BACKEND, "--point", "1", "--threads", "1", "--start-timeout", "200",
         "--", "--max-queue-ms", "0", "--warmup-size", f"{WIDTH}x{HEIGHT}"],
        stdout=fleet_out, stderr=subprocess.STDOUT,
        preexec_fn=_die_with_parent(signal.SIGTERM))
    env = {}

    def fleet_text():
        fleet_out.flush()
        return (tmp_path / "fleet.out").read_text()

    def server_log(i):
        p = work / f"s{i}.log"
        return p.read_text()[-4000:] if p.exists() else "(no log)"

    def update_all():
        for e in edges:
            e.update()

    try:
        # ---- the fleet: two servers started together (10-40 s each under ASan) + HAProxy ----
        def fleet_ready():
            assert fleet.poll() is None, "run-fleet.sh exited:\n" + fleet_text()
            return (work / "fleet.env").exists()

        wait_until(fleet_ready, 240, 0.1, "the fleet (run-fleet.sh) to be ready")
        for line in (work / "fleet.env").read_text().splitlines():
            k, v = line.split("=", 1)
            env[k] = shlex.split(v)[0] if v else ""
        t_ready = time.monotonic()
        port = int(env["FLEET_HAPROXY_PORT"])
        sock = env["FLEET_STATS_SOCKET"]
        spid = {i: int(env[f"FLEET_S{i}_PID"]) for i in (1, 2)}
        mport = {i: int(env[f"FLEET_S{i}_METRICS_PORT"]) for i in (1, 2)}
        haproxy_pid = int(env["FLEET_HAPROXY_PID"])
        print(f"\nfleet ready in {t_ready - t_test:.1f} s: haproxy 127.0.0.1:{port}, "
              f"s1 pid {spid[1]}, s2 pid {spid[2]} (binaries: {SERVER}, {EDGE}; "
              f"sanitized={SANITIZED})")

        camera = (["--camera", f"file:{frames}", "--camera-loop"] if frames
                  else ["--camera", "synthetic", "--objects", "1-3"])
        for i in range(1, ROBOTS + 1):
            edges.append(Edge(tmp_path, pki, port, f"robot-{i}",
                              camera + ([] if frames else ["--seed", str(1000 * i)])))
            time.sleep(0.2)  # one at a time through leastconn: 2 robots on one server, 1 on the other

        def streaming():
            update_all()
            for e in edges:
                assert e.proc.poll() is None, f"{e.device} exited:\n{e.stderr_text()}"
            return all(len(e.answered()) >= 3 for e in edges)

        wait_until(streaming, 90, what="every robot to have 3 answered frames")

        # Who is where: each robot's frames are answered by exactly one server so far.
        before = {i: answered_by_device(mport[i]) for i in (1, 2)}
        where = {}
        for e in edges:
            on = [i for i in (1, 2) if before[i].get(e.device, 0) > 0]
            assert len(on) == 1, f"{e.device} answered by servers {on}: {before}"
            where[e.device] = on[0]
            assert len(e.events("connected")) == 1, f"{e.device} reconnected before the kill"
        victim = max((1, 2), key=lambda i: sum(1 for d in where.values() if d == i))
        survivor = 3 - victim
        affected = [e for e in edges if where[e.device] == victim]
        others = [e for e in edges if where[e.device] == survivor]
        print("placement (leastconn): " + ", ".join(f"{d} -> s{i}" for d, i in sorted(where.items())))

        # ---- kill -9 the server holding most robots, mid-stream ----
        t_kill = now_us()
        os.kill(spid[victim], signal.SIGKILL)
        marked_down_ms = None
        closed_ms = None
        t_kill_s = time.monotonic()
        victim_port = int(env[f"FLEET_S{victim}_PORT"])

        def recovered():
            nonlocal marked_down_ms, closed_ms
            update_all()
            if closed_ms is None:
                # The kernel closes a killed process's sockets only after tearing its memory down
                # (an ASan process's is large): its port refuses connections from then on.
                try:
                    socket.create_connection(("127.0.0.1", victim_port), timeout=0.05).close()
                except ConnectionRefusedError:
                    closed_ms = (now_us() - t_kill) / 1000
                except OSError:
                    pass
            if marked_down_ms is None:
                st = haproxy_stat(sock).get(f"s{victim}", {}).get("status", "")
                if st.startswith("DOWN"):
                    marked_down_ms = (now_us() - t_kill) / 1000
            for e in edges:
                assert e.proc.poll() is None, f"{e.device} exited:\n{e.stderr_text()}"
            # Each moved robot answered 3 times on its new connection; 3 s of load in all.
            moved = all(sum(1 for x in segments(e)[-1][1] if x["event"] == "frame" and "seq" in x) >= 3
                        and segments(e)[-1][0] is not None and segments(e)[-1][0] >= 2
                        for e in affected)
            return (moved and marked_down_ms is not None and closed_ms is not None
                    and time.monotonic() - t_kill_s > 3)

        wait_until(recovered, 40, what="the moved robots to be served again and s%d marked down" % victim)
        after = {survivor: answered_by_device(mport[survivor])}

        # ---- what the robots saw ----
        print(f"kill -9 s{victim} (pid {spid[victim]}): its sockets closed after {closed_ms:.0f} ms, "
              f"HAProxy marked it DOWN after {marked_down_ms:.0f} ms (both polled)")
        header = ("robot", "disconnect seen", "reconnected", "sending again", "first answer",
                  "its latency", "lost at kill")
        print("%-8s %16s %12s %14s %13s %12s %13s" % header)
        failures = []
        for e in affected:
            segs = segments(e)
            epochs = [s[0] for s in segs if s[0]]
            assert epochs == [1, 2], f"{e.device}: connections {epochs} (one reconnect expected)"
            old = next(lines for ep, lines in segs if ep == 1)
            new = next(lines for ep, lines in segs if ep == 2)
            t_disc = next(t for t, x in e.lines if x["event"] == "disconnected")
            t_conn = next(t for t, x in e.events("connected") if x["epoch"] == 2)
            first_new = next(x for x in new if x["event"] == "frame")
            first_answer = next(x for x in new if x["event"] == "frame" and "seq" in x)
            lost = [x for x in old if x["event"] == "frame" and "seq" not in x]
            # The frames lost at the disconnect are logged just before it, with the exact time.
            t_disc = min([x["t_log_us"] for x in lost] + [t_disc])
            served_ms = (first_answer["t_log_us"] - t_kill) / 1000
            resumed_ms = (first_new["t_capture_us"] - t_kill) / 1000
            reconnect_ms = (t_conn - t_kill) / 1000
            print("%-8s %13.0f ms %9.0f ms %11.0f ms %10.0f ms %9.0f ms %13d" % (
                e.device, (t_disc - t_kill) / 1000, reconnect_ms, resumed_ms, served_ms,
                first_answer["total_ms"], len(lost)))
            # Served again within 1 s. The failover's part (the link noticing, backoff, HAProxy,
            # TLS + HELLO on the survivor) ends when the robot sends again; the first answer adds
            # that frame's own capture-to-answer time, which under ASan on 2 cores is itself a few
            # hundred ms (printed), so there the limit applies to the failover's part.
            if reconnect_ms > RECOVERY_LIMIT_MS:
                failures.append(f"{e.device} reconnected {reconnect_ms:.0f} ms after the kill")
            if resumed_ms > RECOVERY_LIMIT_MS:
                failures.append(f"{e.device} sent again {resumed_ms:.0f} ms after the kill")
            if not SANITIZED and served_ms > RECOVERY_LIMIT_MS:
                failures.append(f"{e.device} first answer {served_ms:.0f} ms after the kill")
            # Frames lost: only those in flight at the kill, i.e. sent on the dead connection and
            # unanswered; they are given up at the disconnect (outcome lost/dropped), at most DEPTH.
            for x in lost:
                if x["outcome"] not in ("lost", "dropped") or x["t_capture_us"] > t_disc:
                    failures.append(f"{e.device}: frame {x['frame']} {x['outcome']} is not one in flight at the kill")
            if len(lost) > DEPTH:
                failures.append(f"{e.device}: {len(lost)} frames lost, more than the {DEPTH} in flight")
            unanswered_new = [x for x in new if x["event"] == "frame" and "seq" not in x]
            if unanswered_new:
                failures.append(f"{e.device}: frames lost after the reconnect: {[x['frame'] for x in unanswered_new]}")
        for e in others:
            if len(e.events("connected")) != 1 or any(x["event"] == "frame" and "seq" not in x for _, x in e.lines):
                failures.append(f"{e.device} (on the survivor) lost frames or reconnected")

        # No answer from before a reconnect is acted on. The frame lines carry no epoch; a frame's
        # connection follows from the log's order: frame ids grow over the link's life, and every
        # frame of a connection is finished (answered, or lost at its disconnect) before the next
        # connection's `connected` line. So a grasp executed after `connected` epoch k must be of
        # a frame newer than every frame finished before it, and (for the killed connection)
        # captured after the kill: the dead server's frames were all captured before it.
        executed_total = 0
        for e in edges:
            finished_max = 0
            for ep, lines in segments(e):
                seg_frames = [x for x in lines if x["event"] == "frame"]
                for x in seg_frames:
                    if x["outcome"] == "executed":
                        executed_total += 1
                        if ep is None or x["frame"] <= finished_max:
                            failures.append(f"{e.device}: frame {x['frame']} executed on epoch {ep} "
                                            f"but sent on an older connection")
                        if "epoch" in x and x["epoch"] != ep:  # if the edge logs it one day
                            failures.append(f"{e.device}: frame {x['frame']} of epoch {x['epoch']} executed on {ep}")
                        if e in affected and ep == 2 and x["t_capture_us"] < t_kill:
                            failures.append(f"{e.device}: frame {x['frame']} captured before the kill executed after the reconnect")
                finished_max = max([finished_max] + [x["frame"] for x in seg_frames])
        print(f"grasps executed in all: {executed_total}; none of a frame from an older connection")

        # The survivor's metrics show the moved load.
        print("survivor s%d edgegrasp_frames_answered_total: " % survivor +
              ", ".join(f"{d} {before[survivor].get(d, 0)} -> {after[survivor].get(d, 0)}"
                        for d in sorted(where)))
        for e in affected:
            moved = after[survivor].get(e.device, 0) - before[survivor].get(e.device, 0)
            if moved < 3:
                failures.append(f"survivor answered {moved} frames of {e.device} (>= 3 expected)")
        for e in others:
            if after[survivor].get(e.device, 0) <= before[survivor].get(e.device, 0):
                failures.append(f"survivor stopped answering {e.device}")

        # The survivor stayed in rotation: no health check of a busy instance failed 3 times.
        chkdown = int(haproxy_stat(sock)[f"s{survivor}"]["chkdown"])
        if chkdown:
            failures.append(f"HAProxy marked the survivor s{survivor} down {chkdown} times")

        # Nothing crashed: every process but the killed one is alive.
        dead = [e.device for e in edges if e.proc.poll() is not None]
        dead += [f"s{survivor}"] if not alive(spid[survivor]) else []
        dead += ["haproxy"] if not alive(haproxy_pid) else []
        dead += ["run-fleet.sh"] if fleet.poll() is not None else []
        if dead:
            failures.append(f"processes died: {dead}")
        assert not failures, "\n".join(failures)

        # ---- restart the killed instance on its ports; HAProxy brings it back ----
        (work / f"s{victim}.ports").unlink()  # the script removes it too, but not before Popen returns
        t_restart = time.monotonic()
        restarted = subprocess.Popen([env[f"FLEET_S{victim}_START"]],
                                     preexec_fn=_die_with_parent(signal.SIGKILL))

        def restarted_ready():
            assert restarted.poll() is None, f"restarted s{victim} exited:\n{server_log(victim)}"
            return (work / f"s{victim}.ports").exists()

        wait_until(restarted_ready, 180, 0.05, f"the restarted s{victim} to be ready")
        t_listening = time.monotonic()
        wait_until(lambda: haproxy_stat(sock)[f"s{victim}"]["status"].startswith("UP"), 15, 0.05,
                   f"HAProxy to see s{victim} UP")
        t_up = time.monotonic()
        print(f"restarted s{victim} (pid {restarted.pid}): ready after {t_listening - t_restart:.1f} s, "
              f"HAProxy health check UP {1000 * (t_up - t_listening):.0f} ms later")
        newcomer = Edge(tmp_path, pki, port, f"robot-{ROBOTS + 1}",
                        camera + ([] if frames else ["--seed", "9999"]))
        edges.append(newcomer)

        def newcomer_served():
            newcomer.update()
            assert newcomer.proc.poll() is None, newcomer.stderr_text()
            return len(newcomer.answered()) >= 3

        wait_until(newcomer_served, 60, what=f"{newcomer.device} to be served")
        back = answered_by_device(mport[victim])
        surv = answered_by_device(mport[survivor])
        stat = haproxy_stat(sock)
        print(f"{newcomer.device} (a new connection, leastconn): s{victim} answered "
              f"{back.get(newcomer.device, 0)}, s{survivor} {surv.get(newcomer.device, 0)}; "
              f"HAProxy sessions now s1 {stat['s1']['scur']}, s2 {stat['s2']['scur']}")
        assert back.get(newcomer.device, 0) >= 3, f"the new robot did not land on s{victim}: {back}"
        assert surv.get(newcomer.device, 0) == 0
        assert int(stat[f"s{victim}"]["scur"]) >= 1

        # ---- orderly stop; every exit status ----
        codes = {}
        for e in edges:
            assert e.proc.poll() is None, f"{e.device} exited:\n{e.stderr_text()}"
        for e in edges:
            e.proc.send_signal(signal.SIGTERM)
        for e in edges:
            codes[e.device] = stop(e.proc)
            e.update()
            summary = e.events("summary")
            assert summary and summary[-1][1]["signal"], f"{e.device}: no summary\n{e.stderr_text()}"
            assert summary[-1][1]["stale_answers"] == 0
        codes[f"s{victim} (restarted)"] = stop(restarted, limit_s=60)
        codes["run-fleet.sh (s%d, haproxy)" % survivor] = stop(fleet, limit_s=90)
        text = fleet_text()
        print("exit statuses: " + ", ".join(f"{k} {v}" for k, v in codes.items()) +
              f"; s{victim} (killed) {'137' if f's{victim} (pid {spid[victim]}) exited with status 137' in text else '?'}")
        print("run-fleet.sh: " + " | ".join(l[7:] for l in text.splitlines() if "exited with status" in l))
        bad = {k: v for k, v in codes.items() if v != 0}
        assert not bad, f"non-zero exits: {bad}\n{text}\n{server_log(victim)}\n{server_log(survivor)}"
        wall = time.monotonic() - t_test
        print(f"failover test wall time {wall:.1f} s (fleet start {t_ready - t_test:.1f} s)")
    finally:
        for e in edges:
            if e.proc.poll() is None:
                stop(e.proc, limit_s=10)
            e.err.close()
        if restarted is not None and restarted.poll() is None:
            stop(restarted, limit_s=30)
        if fleet.poll() is None:
            stop(fleet, limit_s=90)
        # Whatever run-fleet.sh could not stop (it was killed): our servers and HAProxy, by pid.
        for k, v in env.items():
            if re.fullmatch(r"FLEET_(S\d+|HAPROXY)_PID", k) and alive(int(v)):
                os.kill(int(v), signal.SIGKILL)
        fleet_out.close()
