#!/usr/bin/env bash
# Whole-system load benchmark of edgegrasp-server on loopback:
#   baseline  1 robot, closed loop (one frame in flight, batch 1): the unbatched fps
#   batched   8 robots, closed loop: throughput with dynamic batching; ratio vs baseline
#   latency   8 robots x 2 fps, open loop, phases spread over the period: p50/p95/p99 (target
#             p99 <= 150 ms); latency-sync: the same with all robots sending at the same instants
#   soak      64 robots x 1 fps for 60 s: zero protocol errors; server peak RSS
# Usage: bench/server/run_load.sh BUILD_DIR [--quick] [--backend torch|opencv]
# Needs BUILD_DIR/server/app/edgegrasp-server, BUILD_DIR/bench/server/edgegrasp-loadgen and
# BUILD_DIR/edge_fw/edgegrasp-encode (use a Release build: ASan slows inference several-fold).
set -euo pipefail
build=${1:?usage: run_load.sh BUILD_DIR [--quick] [--backend torch|opencv]}
shift
quick=0; backend=torch
while [[ $# -gt 0 ]]; do
  case $1 in
    --quick) quick=1; shift ;;
    --backend) backend=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
src=$(cd "$(dirname "$0")/../.." && pwd)
server=$build/server/app/edgegrasp-server
loadgen=$build/bench/server/edgegrasp-loadgen
encode=$build/edge_fw/edgegrasp-encode
for b in "$server" "$loadgen" "$encode"; do [[ -x $b ]] || { echo "missing $b" >&2; exit 2; }; done
work=$(mktemp -d /tmp/edgegrasp-load.XXXXXX)
server_pid=""
cleanup() { [[ -n $server_pid ]] && kill "$server_pid" 2>/dev/null; wait 2>/dev/null; rm -rf "$work"; }
trap cleanup EXIT

devices=$(printf 'robot-%d ' $(seq 1 64))
"$src/scripts/make-certs.sh" "$work/pki" $devices >/dev/null
egm=$src/models/codec/encoder_0.egm
ext=pt; [[ $backend == opencv ]] && ext=onnx
"$encode" "$egm" "$src/models/golden/qvga_240x320.rgb" "$work/photo.rans" --raw 240 320 2>/dev/null

"$server" --port 0 --metrics-port 0 --port-file "$work/ports" --ca "$work/pki/ca.crt" \
  --cert "$work/pki/server.crt" --key "$work/pki/server.key" --allowlist "$work/pki/allowlist.txt" \
  --backend "$backend" --codec "$egm=$src/models/codec/decoder_0.$ext" \
  --detector-dir "$src/models/detector" --threads 2 --workers 1 --max-batch 8 --max-delay-ms 10 \
  --log-level warn >"$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 600); do [[ -f $work/ports ]] && break; sleep 0.1; done
read -r port metrics_port <"$work/ports"
common=(--port "$port" --ca "$work/pki/ca.crt" --cert-dir "$work/pki/devices" --egm "$egm"
        --latent "$work/photo.rans" --height 240 --width 320 --server-pid "$server_pid")
all=$(seq -s, -f 'robot-%g' 1 64)
s=30; soak=60; [[ $quick -eq 1 ]] && { s=8; soak=10; }

"$loadgen" "${common[@]}" --devices robot-1 --robots 1 --closed-loop --seconds 3 --label warmup >/dev/null
"$loadgen" "${common[@]}" --devices robot-1 --robots 1 --closed-loop --seconds "$s" --label baseline | tee "$work/baseline.txt"
"$loadgen" "${common[@]}" --devices "$all" --robots 8 --closed-loop --seconds "$s" --label batched | tee "$work/batched.txt"
"$loadgen" "${common[@]}" --devices "$all" --robots 8 --fps 2 --seconds "$s" --label latency
"$loadgen" "${common[@]}" --devices "$all" --robots 8 --fps 2 --sync --seconds "$s" --label latency-sync
"$loadgen" "${common[@]}" --devices "$all" --robots 64 --fps 1 --seconds "$soak" --label soak

base=$(awk '/throughput/ {print $3}' "$work/baseline.txt")
batched=$(awk '/throughput/ {print $3}' "$work/batched.txt")
echo "ratio batched/baseline throughput: $(awk -v a="$batched" -v b="$base" 'BEGIN {printf "%.2f", a / b}') (baseline = 1 robot, closed loop, same server, same run)"
echo "ratio batched/paper 13.62 fps (RTX 2080 Ti): $(awk -v a="$batched" 'BEGIN {printf "%.2f", a / 13.62}')"
curl -s "http://127.0.0.1:$metrics_port/metrics" | grep -E '^edgegrasp_batch_size_(sum|count)|^edgegrasp_protocol_errors_total' || true
kill -TERM "$server_pid"; wait "$server_pid"; echo "server exit status $?"; server_pid=""
