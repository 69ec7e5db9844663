#!/usr/bin/env bash
# The README's main job (`make demo`): the robot loop. Installs what is missing, builds the
# release preset, then:
#   1. says where the gripper lives: a CANopen emulator on SocketCAN vcan0 where the kernel has
#      CAN (or vcan0 can be created), otherwise the in-memory bus with an in-process emulator;
#   2. makes a fresh PKI (a CA, the server's certificate, one device certificate);
#   3. starts edgegrasp-server with TLS 1.3 + mutual auth and the shipped models;
#   4. runs edgegrasp-edge on the synthetic camera for DEMO_FRAMES (40) scenes with known ground
#      truth under AUTO (latent point DEMO_POINT, JPEG, RAW): per frame the scheme, bytes, latency
#      and the grasp executed on the gripper in mm;
#   5. judges every frame against the scene's ground truth (edgegrasp-demo-report), draws the
#      frames into build/demo/out and prints a summary;
#   6. stops everything it started (the server with SIGTERM: it drains, says BYE, exits 0).
# DEMO_BACKEND torch|opencv picks the server's backend.
set -euo pipefail
cd "$(dirname "$0")/.."
# The gripper: real SocketCAN where the kernel has it (needs root to create vcan0).
gripper=sim
if ip link show vcan0 >/dev/null 2>&1 || { ip link add dev vcan0 type vcan 2>/dev/null && ip link set up vcan0; }; then
  gripper=can:vcan0
  echo "== gripper: CANopen emulator (edgegrasp-gripper-sim) on SocketCAN vcan0"
else
  echo "== gripper: this kernel has no CAN (no vcan0): the in-memory bus with an in-process CANopen emulator"
fi
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
scripts/bootstrap.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"${JOBS:-2}" --target edgegrasp-server edgegrasp-edge \
  edgegrasp-demo-report edgegrasp-gripper-sim

work=build/demo
rm -rf "$work/pki" "$work/out" "$work/ports" "$work/edge.jsonl"
mkdir -p "$work"

scripts/make-certs.sh "$work/pki" robot-1 >/dev/null
point=${DEMO_POINT:-1}
frames=${DEMO_FRAMES:-40}
seed=4242
objects=1-5
backend=${DEMO_BACKEND:-torch}
ext=pt; [[ $backend == opencv ]] && ext=onnx

server_pid=""
sim_pid=""
cleanup() {
  [[ -n $sim_pid ]] && kill "$sim_pid" 2>/dev/null && wait "$sim_pid" 2>/dev/null
  [[ -n $server_pid ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  true
}
trap cleanup EXIT
echo "== edgegrasp-server: TLS 1.3, mutual auth, backend $backend, codec point $point"
build/release/server/app/edgegrasp-server --port 0 --metrics-port 0 --port-file "$work/ports" \
  --ca "$work/pki/ca.crt" --cert "$work/pki/server.crt" --key "$work/pki/server.key" \
  --allowlist "$work/pki/allowlist.txt" --backend "$backend" \
  --codec "models/codec/encoder_$point.egm=models/codec/decoder_$point.$ext" \
  --detector-dir models/detector --threads 2 --log-level warn &
server_pid=$!
for _ in $(seq 1 600); do [[ -s $work/ports ]] && break; sleep 0.1; done
[[ -s $work/ports ]] || { echo "demo: the server did not start" >&2; exit 1; }
read -r port metrics_port <"$work/ports"

if [[ $gripper == can:* ]]; then
  build/release/hal/tools/edgegrasp-gripper-sim --iface vcan0 --node 10 --max-mm 85 &
  sim_pid=$!
fi
echo "== edgegrasp-edge: synthetic camera, $frames frames, AUTO (latent$point, jpeg75, raw), gripper $gripper"
build/release/edge_fw/app/edgegrasp-edge --port "$port" --ca "$work/pki/ca.crt" \
  --cert "$work/pki/devices/robot-1.crt" --key "$work/pki/devices/robot-1.key" --device robot-1 \
  --models models/codec --point "$point" --scheme auto \
  --accuracy-table models/codec/grasp_accuracy/results.json \
  --camera synthetic --seed "$seed" --objects "$objects" --gripper "$gripper" \
  --calibration edge_fw/app/config/sim_camera.json --frames "$frames" --log "$work/edge.jsonl"
echo "== per frame: scheme, bytes, capture-to-grasp latency, the grasp executed, judged against the scene"
build/release/demo/edgegrasp-demo-report --log "$work/edge.jsonl" --seed "$seed" \
  --objects "$objects" --out "$work/out"
echo "== server metrics (http://127.0.0.1:$metrics_port/metrics)"
curl -sf "http://127.0.0.1:$metrics_port/metrics" |
  grep -E '^edgegrasp_(frames_[a-z]+_total|total_latency_seconds_(sum|count))' || true
echo "== stopping the server (SIGTERM: drain, BYE, exit 0)"
kill -TERM "$server_pid"
status=0; wait "$server_pid" || status=$?
server_pid=""
[[ $status -eq 0 ]] || { echo "demo: the server exited with status $status" >&2; exit 1; }
echo "== done: annotated images in $work/out"
