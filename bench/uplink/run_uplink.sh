#!/usr/bin/env bash
# The shaped-uplink experiment: the source design's Fig. 11 (overall delay against bandwidth, one
# line a scheme, batches of 1, 4 and 10 frames) over our protocol and TCP instead of files.
#
#   sudo bench/uplink/run_uplink.sh <release-build-dir> [out-dir]
#
# Two network namespaces made here (eg-edge, eg-srv) joined by a veth pair, 10.200.0.1/30 (edge)
# and 10.200.0.2/30 (server); traffic never leaves them. The edge's egress (the uplink) is shaped
# with tc tbf at each RATES value; the server's side is not shaped (downlink answers are small).
# The edge runs as slowly as a Cortex-A72 by the encoder's MAC count (the weak board, below: a
# CFS quota is measured and found not to slow millisecond jobs, so compute is stretched). Per rate x scheme x burst the
# edge streams a fixed scene sequence (FRAMES frames, the same for every run) and logs every frame
# (JSON lines); bench/uplink/report.py turns the logs into results.csv, the latency-vs-bandwidth
# plot, the accuracy-vs-latency scatter and the AUTO checks, and a last AUTO run changes the rate
# while streaming to measure how fast AUTO follows.
#
# Environment: RATES (Mbit/s, default "1 2 5 10 20 50 100"), SCHEMES (default "raw jpeg:90
# jpeg:50 latent:0 latent:1 latent:2 latent:3 local auto"; local = the detector on the edge),
# BURSTS ("1 4 10"), FRAMES (50 a run), WARMUP (10: a run's first frames, left out of every
# scheme's percentiles alike; AUTO starts each run from its priors), A72_GMACS (12, MAC/s of one
# Cortex-A72 core in G), AUTO_POINT (codec point AUTO may use, 1).
set -euo pipefail
[ "$(id -u)" -eq 0 ] || { echo "run_uplink: needs root (ip netns, tc, cgroups)" >&2; exit 1; }
[ $# -ge 1 ] || { echo "usage: $0 <release-build-dir> [out-dir]" >&2; exit 1; }
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=$(cd "$1" && pwd)
OUT=$(mkdir -p "${2:-$ROOT/build/uplink}" && cd "${2:-$ROOT/build/uplink}" && pwd)
RATES=${RATES:-"1 2 5 10 20 50 100"}
SCHEMES=${SCHEMES:-"raw jpeg:90 jpeg:50 latent:0 latent:1 latent:2 latent:3 local auto"}
BURSTS=${BURSTS:-"1 4 10"}
FRAMES=${FRAMES:-50}
WARMUP=${WARMUP:-10}
A72_GMACS=${A72_GMACS:-12}
AUTO_POINT=${AUTO_POINT:-1}
EDGE=$BUILD/edge_fw/app/edgegrasp-edge
SERVER=$BUILD/server/app/edgegrasp-server
SCENES_BIN=$BUILD/sim/edgegrasp-scenes
for b in "$EDGE" "$SERVER" "$SCENES_BIN"; do [ -x "$b" ] || { echo "missing $b (build the release preset)" >&2; exit 1; }; done
PY=/usr/bin/python3
CG=/sys/fs/cgroup/cpu/edgegrasp-uplink-edge
server_pid=""

cleanup() {
  pkill -TERM -f -- "--log $OUT/" 2> /dev/null || true  # an edge of this run still going
  [ -n "$server_pid" ] && kill "$server_pid" 2> /dev/null && wait "$server_pid" 2> /dev/null
  ip netns del eg-edge 2> /dev/null || true
  ip netns del eg-srv 2> /dev/null || true
  [ -d "$CG" ] && rmdir "$CG" 2> /dev/null || true
}
trap cleanup EXIT
cleanup

# --- the fixed scene sequence: Cornell folder (ground truth) + the same images as PPM (camera) --
SCENES=$OUT/scenes
if [ ! -f "$SCENES/.complete" ]; then
  rm -rf "$SCENES" && mkdir -p "$SCENES/ppm"
  "$SCENES_BIN" --out "$SCENES/cornell" --count "$FRAMES" --seed 7301 --objects 1-6 > /dev/null
  "$PY" - "$SCENES/cornell" "$SCENES/ppm" << 'EOF'
import pathlib, sys, cv2
src, dst = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
for p in sorted(src.glob("pcd*r.png")):
    cv2.imwrite(str(dst / (p.stem + ".ppm")), cv2.imread(str(p)))
EOF
  touch "$SCENES/.complete"
fi

# --- PKI, namespaces, server -------------------------------------------------------------------
"$ROOT/scripts/make-certs.sh" "$OUT/pki" robot-1 > /dev/null
ip netns add eg-edge
ip netns add eg-srv
ip link add eg-e type veth peer name eg-s
ip link set eg-e netns eg-edge
ip link set eg-s netns eg-srv
ip -n eg-edge addr add 10.200.0.1/30 dev eg-e
ip -n eg-srv addr add 10.200.0.2/30 dev eg-s
for ns in eg-edge eg-srv; do ip -n "$ns" link set lo up; done
ip -n eg-edge link set eg-e up
ip -n eg-srv link set eg-s up
codecs=()
for k in 0 1 2 3; do codecs+=(--codec "$ROOT/models/codec/encoder_$k.egm=$ROOT/models/codec/decoder_$k.pt"); done
rm -f "$OUT/ports"
ip netns exec eg-srv "$SERVER" --host 10.200.0.2 --port 7700 --metrics-port 0 \
  --port-file "$OUT/ports" --ca "$OUT/pki/ca.crt" --cert "$OUT/pki/server.crt" \
  --key "$OUT/pki/server.key" --allowlist "$OUT/pki/allowlist.txt" "${codecs[@]}" \
  --detector-dir "$ROOT/models/detector" --threads 2 --log-level warn > "$OUT/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 1 600); do [ -s "$OUT/ports" ] && break; sleep 0.1; done
[ -s "$OUT/ports" ] || { echo "the server did not start" >&2; cat "$OUT/server.log"; exit 1; }

edge() {  # edge <log> <args...>: the edge in its namespace and cgroup
  local log=$1
  shift
  # Join the cgroup before entering the namespace: `ip netns exec` mounts a sysfs of its own, in
  # which the cgroup tree is not visible; children inherit the membership.
  sh -c 'echo $$ > "$0/tasks" && exec ip netns exec eg-edge "$@"' \
    "$CG" "$EDGE" --host 10.200.0.2 --port 7700 --server-name localhost --ca "$OUT/pki/ca.crt" \
    --cert "$OUT/pki/devices/robot-1.crt" --key "$OUT/pki/devices/robot-1.key" --device robot-1 \
    --models "$ROOT/models/codec" --camera "file:$SCENES/ppm" --gripper sim \
    --calibration "$ROOT/edge_fw/app/config/sim_camera.json" \
    --accuracy-table "$ROOT/models/codec/grasp_accuracy/results.json" --log "$log" "$@"
}
shape() {  # shape <Mbit/s>: tbf on the edge's egress; burst = 10 ms of the rate (>= 2 MTU)
  local r=$1 burst
  burst=$(awk -v r="$r" 'BEGIN { b = r * 1e6 / 8 * 0.01; if (b < 3028) b = 3028; printf "%d", b }')
  ip netns exec eg-edge tc qdisc replace dev eg-e root tbf rate "${r}mbit" burst "$burst" latency 400ms
}

# --- the weak board -----------------------------------------------------------------------------
# First a CFS quota, as asked: 1000 us of CPU per period, the period stretched by the ratio of the
# A72 estimate to this machine's encode time. It does not slow a job of a few milliseconds: CFS
# hands runtime out in slices of sched_cfs_bandwidth_slice_us (5 ms here), so the 1.7 ms encode runs
# at full speed inside one slice (measured below and written to quota.txt). So the experiment emulates the board by
# stretching instead: the edge waits (scale - 1) x each encode's and LOCAL detection's own time
# (--compute-scale), scale = A72 estimate / measured encode time. One factor for every edge job
# (int8 encoder, libjpeg-turbo, the float detector): this machine's core against an A72 core.
mkdir -p "$CG"
echo -1 > "$CG/cpu.cfs_quota_us"
shape 1000
edge "$OUT/calibrate.jsonl" --scheme latent --point 1 --frames "$FRAMES" --depth 1 > /dev/null
PERIOD=$("$PY" "$ROOT/bench/uplink/report.py" quota "$OUT/calibrate.jsonl" --macs 321.9e6 \
  --gmacs "$A72_GMACS" --quota-us 1000)
echo "$PERIOD" > "$CG/cpu.cfs_period_us"
echo 1000 > "$CG/cpu.cfs_quota_us"
edge "$OUT/calibrate_quota.jsonl" --scheme latent --point 1 --frames "$FRAMES" --depth 1 > /dev/null
"$PY" "$ROOT/bench/uplink/report.py" quota-check "$OUT/calibrate.jsonl" "$OUT/calibrate_quota.jsonl" \
  --macs 321.9e6 --gmacs "$A72_GMACS" --period-us "$PERIOD" | tee "$OUT/quota.txt"
echo -1 > "$CG/cpu.cfs_quota_us"  # the stretch below is the weak board; no quota on top of it
SCALE=$("$PY" "$ROOT/bench/uplink/report.py" scale "$OUT/calibrate.jsonl" --macs 321.9e6 \
  --gmacs "$A72_GMACS")
edge "$OUT/calibrate_scaled.jsonl" --scheme latent --point 1 --frames "$FRAMES" --depth 1 \
  --compute-scale "$SCALE" > /dev/null
"$PY" "$ROOT/bench/uplink/report.py" scale-check "$OUT/calibrate.jsonl" "$OUT/calibrate_scaled.jsonl" \
  --macs 321.9e6 --gmacs "$A72_GMACS" --scale "$SCALE" | tee -a "$OUT/quota.txt"

# --- the grid ----------------------------------------------------------------------------------
mkdir -p "$OUT/runs"
for r in $RATES; do
  shape "$r"
  for s in $SCHEMES; do
    for b in $BURSTS; do
      case $s in
        raw) args=(--scheme raw) ;;
        jpeg:*) args=(--scheme jpeg --jpeg-quality "${s#jpeg:}") ;;
        latent:*) args=(--scheme latent --point "${s#latent:}") ;;
        local) args=(--scheme local --detector-dir "$ROOT/models/detector") ;;
        auto) args=(--scheme auto --point "$AUTO_POINT" --jpeg-quality 90 --jpeg-quality 50
                    --detector-dir "$ROOT/models/detector") ;;
      esac
      log=$OUT/runs/r${r}_${s/:/}_b${b}.jsonl
      echo "uplink: ${r} Mbit/s, $s, burst $b"
      edge "$log" "${args[@]}" --burst "$b" --frames "$FRAMES" --compute-scale "$SCALE" \
        --max-age-ms 60000 --answer-timeout-ms 120000 > /dev/null ||
        echo "uplink: run $log failed" >&2
    done
  done
done

# --- AUTO under a rate change while streaming --------------------------------------------------
shape 50
edge "$OUT/runs/change.jsonl" --scheme auto --point "$AUTO_POINT" --jpeg-quality 90 \
  --jpeg-quality 50 --detector-dir "$ROOT/models/detector" --compute-scale "$SCALE" --fps 10 --frames 0 --max-age-ms 60000 --answer-timeout-ms 120000 --camera-loop > /dev/null &
edge_pid=$!
sleep 8
"$PY" -c 'import time; print(time.monotonic_ns() // 1000)' > "$OUT/change_at_us.txt"
shape 2
sleep 10
# $edge_pid is the background subshell; the edge is its descendant (sh -> ip netns exec -> edge):
# signal the edge itself, by its log path, and wait until it has written its summary and exited.
pkill -TERM -f -- "--log $OUT/runs/change.jsonl" || true
for _ in $(seq 1 100); do pgrep -f -- "--log $OUT/runs/change.jsonl" > /dev/null || break; sleep 0.1; done
wait "$edge_pid" || true

"$PY" "$ROOT/bench/uplink/report.py" report "$OUT" --scenes "$SCENES/cornell" --warmup "$WARMUP"
