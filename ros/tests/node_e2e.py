#!/usr/bin/python3
"""ros.node_e2e: the ROS 1 node end to end, all real processes on loopback.

roscore on a free port (ROS_MASTER_URI), the real edgegrasp-server (TLS 1.3 with mutual
authentication, a PKI from scripts/make-certs.sh, the shipped models), the node edgegrasp_edge
(latent scheme, the calibration of the synthetic camera), edgegrasp_camera playing synthetic
scenes on /camera/image_raw, and edgegrasp_ros_probe, which passes when a GraspArray (with
grasps and base-frame poses) and an annotated image arrive with the header stamp and frame_id of
a published image. Then everything is stopped; the logs are printed on failure.
"""
import argparse
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_port(port, proc, limit):
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=0.5):
                return True
        except OSError:
            time.sleep(0.1)
    return False


def main():
    ap = argparse.ArgumentParser()
    for a in ("repo", "server", "torch", "node", "camera", "probe", "roscore"):
        ap.add_argument("--" + a, required=True)
    ap.add_argument("--pythonpath", default="", help="the build's generated edgegrasp_msgs")
    ap.add_argument("--probe-timeout", type=float, default=150)
    args = ap.parse_args()
    torch = args.torch.lower() in ("1", "on", "true", "yes")
    t0 = time.monotonic()
    work = tempfile.mkdtemp(prefix="edgegrasp-ros-e2e-")
    procs = []  # (name, Popen, log path), stopped in reverse order
    ok = False

    def start(name, cmd, env):
        log = os.path.join(work, name + ".log")
        p = subprocess.Popen(cmd, stdout=open(log, "w"), stderr=subprocess.STDOUT, env=env,
                             start_new_session=True)
        procs.append((name, p, log))
        return p

    try:
        pki = os.path.join(work, "pki")
        subprocess.run([os.path.join(args.repo, "scripts/make-certs.sh"), pki, "robot-1"],
                       check=True, stdout=subprocess.DEVNULL)

        env = dict(os.environ)
        master_port = free_port()
        env["ROS_MASTER_URI"] = "http://127.0.0.1:%d" % master_port
        env["ROS_IP"] = "127.0.0.1"
        env["ROS_HOME"] = os.path.join(work, "ros_home")
        env["ROS_LOG_DIR"] = os.path.join(work, "ros_log")
        # The distribution's rospy (not a virtual environment's) and the build's edgegrasp_msgs.
        env["PYTHONPATH"] = args.pythonpath
        core = start("roscore", [args.roscore, "-p", str(master_port)], env)

        models = os.path.join(args.repo, "models")
        codec = os.path.join(models, "codec")
        port_file = os.path.join(work, "ports")
        server_cmd = [
            args.server, "--port", "0", "--metrics-port", "0", "--port-file", port_file,
            "--ca", pki + "/ca.crt", "--cert", pki + "/server.crt", "--key", pki + "/server.key",
            "--allowlist", pki + "/allowlist.txt", "--backend", "torch" if torch else "opencv",
            "--detector-dir", os.path.join(models, "detector"), "--threads", "2",
            "--handshake-timeout-ms", "3000", "--max-delay-ms", "5", "--max-queue-ms", "0",
            "--codec", "%s/encoder_1.egm=%s/decoder_1.%s" % (codec, codec,
                                                            "pt" if torch else "onnx")]
        server = start("server", server_cmd, env)

        if not wait_port(master_port, core, 60):
            raise RuntimeError("roscore did not come up on %d" % master_port)
        deadline = time.monotonic() + 180
        while not os.path.exists(port_file) or not open(port_file).read().split():
            if server.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("edgegrasp-server did not start")
            time.sleep(0.1)
        time.sleep(0.1)
        server_port = int(open(port_file).read().split()[0])
        print("ros.node_e2e: roscore :%d, server :%d up after %.1f s" %
              (master_port, server_port, time.monotonic() - t0), flush=True)

        calib = os.path.join(args.repo, "edge_fw/app/config/sim_camera.json")
        start("node", [
            args.node, "__name:=edgegrasp_edge", "image:=/camera/image_raw",
            "_host:=127.0.0.1", "_port:=%d" % server_port, "_ca:=" + pki + "/ca.crt",
            "_cert:=" + pki + "/devices/robot-1.crt", "_key:=" + pki + "/devices/robot-1.key",
            "_device:=robot-1", "_scheme:=latent", "_point:=1", "_models:=" + codec,
            "_calibration:=" + calib, "_base_frame:=base_link",
            # The sanitizer build's server takes seconds a frame on 2 busy cores: behaviour, not
            # speed, is tested here.
            "_max_age_ms:=600000", "_answer_timeout_ms:=120000", "_max_in_flight:=1"], env)
        start("camera", [
            args.camera, "__ns:=/camera", "__name:=edgegrasp_camera", "_source:=synthetic",
            "_rate:=2.0", "_frame_id:=camera_optical", "_objects:=1-3",
            "_wait_for_subscribers:=2"], env)
        # An independent subscriber: rostopic (rospy, the genpy classes) sees a GraspArray too.
        echo = None
        if args.pythonpath:
            echo = subprocess.Popen(
                ["rostopic", "echo", "-n", "1", "/edgegrasp_edge/grasps/header"], env=env,
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                start_new_session=True)
        probe = subprocess.run([
            args.probe, "image:=/camera/image_raw", "grasps:=/edgegrasp_edge/grasps",
            "annotated:=/edgegrasp_edge/annotated", "_timeout:=%f" % args.probe_timeout],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            timeout=args.probe_timeout + 30)
        print(probe.stdout, end="")
        ok = probe.returncode == 0
        if echo is not None:
            try:
                out, _ = echo.communicate(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(echo.pid, signal.SIGKILL)
                out, _ = echo.communicate()
            print("rostopic echo -n 1:\n" + out, end="")
            if 'frame_id: "camera_optical"' not in out:
                print("ros.node_e2e: rostopic echo saw no GraspArray header")
                ok = False
    except Exception as e:  # noqa: BLE001 - reported with the logs below
        print("ros.node_e2e: %s" % e)
    finally:
        for name, p, _ in reversed(procs):
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT if name != "server" else signal.SIGTERM)
                except ProcessLookupError:
                    pass
        for name, p, _ in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        if not ok:
            for name, _, log in procs:
                print("----- %s (%s)" % (name, log))
                with open(log, errors="replace") as f:
                    print(f.read()[-6000:])
        else:
            shutil.rmtree(work, ignore_errors=True)
    print("ros.node_e2e: %s in %.1f s" % ("PASS" if ok else "FAIL", time.monotonic() - t0))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
