#!/usr/bin/env bash
# The README's main job (`make demo`). Installs what is missing, builds the release preset, then:
#   1. makes a fresh PKI (a CA, the server's certificate, one device certificate);
#   2. starts edgegrasp-server with TLS 1.3 + mutual auth and the shipped models (every codec
#      operating point, the detector);
#   3. runs the robot side (edgegrasp-demo-client) once per operating point: the edge firmware's
#      int8 encoder turns each shipped sample scene (demo/scenes) into a latent bitstream, the
#      server decodes it and detects grasps; each frame's bytes, latency and grasps are printed and
#      drawn into build/demo/out (red = gripper opening, blue = plates);
#   4. stops the server with SIGTERM (it drains, says BYE and exits 0) and checks its exit status.
# DEMO_POINTS (default "0 1 2 3") picks the operating points; DEMO_BACKEND torch|opencv.
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
scripts/bootstrap.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"${JOBS:-2}" --target edgegrasp-server edgegrasp-demo-client

work=build/demo
rm -rf "$work/pki" "$work/out" "$work/ports"
mkdir -p "$work"
scripts/make-certs.sh "$work/pki" robot-1 >/dev/null
points=${DEMO_POINTS:-0 1 2 3}
backend=${DEMO_BACKEND:-torch}
ext=pt; [[ $backend == opencv ]] && ext=onnx
codecs=()
for k in $points; do codecs+=(--codec "models/codec/encoder_$k.egm=models/codec/decoder_$k.$ext"); done

server_pid=""
cleanup() { [[ -n $server_pid ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null; true; }
trap cleanup EXIT
echo "== edgegrasp-server: TLS 1.3, mutual auth, backend $backend, codec points: $points"
build/release/server/app/edgegrasp-server --port 0 --metrics-port 0 --port-file "$work/ports" \
  --ca "$work/pki/ca.crt" --cert "$work/pki/server.crt" --key "$work/pki/server.key" \
  --allowlist "$work/pki/allowlist.txt" --backend "$backend" "${codecs[@]}" \
  --detector-dir models/detector --threads 2 --log-level warn &
server_pid=$!
for _ in $(seq 1 600); do [[ -s $work/ports ]] && break; sleep 0.1; done
[[ -s $work/ports ]] || { echo "demo: the server did not start" >&2; exit 1; }
read -r port metrics_port <"$work/ports"

for k in $points; do
  echo "== robot-1, operating point $k (models/codec/encoder_$k.egm)"
  build/release/demo/edgegrasp-demo-client --port "$port" --ca "$work/pki/ca.crt" \
    --cert "$work/pki/devices/robot-1.crt" --key "$work/pki/devices/robot-1.key" \
    --device robot-1 --egm "models/codec/encoder_$k.egm" --scenes demo/scenes \
    --out "$work/out" --label "point$k"
done

echo "== server metrics (http://127.0.0.1:$metrics_port/metrics)"
curl -sf "http://127.0.0.1:$metrics_port/metrics" |
  grep -E '^edgegrasp_(frames_[a-z]+_total|total_latency_seconds_(sum|count))' || true
echo "== stopping the server (SIGTERM: drain, BYE, exit 0)"
kill -TERM "$server_pid"
status=0; wait "$server_pid" || status=$?
server_pid=""
[[ $status -eq 0 ]] || { echo "demo: the server exited with status $status" >&2; exit 1; }
echo "== done: annotated images in $work/out"
