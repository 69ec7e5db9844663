#!/usr/bin/env bash
# Failover soak (not in ctest): K robots stream through HAProxy to N servers
# (deploy/haproxy/run-fleet.sh) for a few minutes while a server is killed (kill -9) and
# restarted on a schedule, the instances in turn. Prints availability, latency percentiles, the
# outage each robot saw at each kill, and every error.
#
#   bench/failover/soak.sh BUILD_DIR [--robots K] [--servers N] [--seconds S] [--kill-every S]
#                          [--down S] [--fps F] [--scheme raw|latent] [--size WxH] [--fault kill|hang]
#   defaults: 8 robots, 2 servers, 180 s, a kill every 30 s, restarted 5 s after the kill, 2 fps
#   each, latent (codec point 1), 320x240.
#   --fault hang: the instance is frozen (SIGSTOP: it keeps its connections and its port but
#   answers nothing, as a hung process or a stalled VM) instead of killed; --down s later it is
#   killed and restarted as a supervisor would.
# Use a Release build (build/release or build/failover-release): ASan inference is several-fold
# slower. Needs BUILD_DIR/server/app/edgegrasp-server and BUILD_DIR/edge_fw/app/edgegrasp-edge.
set -euo pipefail
build=${1:?usage: soak.sh BUILD_DIR [--robots K] [--servers N] [--seconds S] [--kill-every S] [--down S] [--fps F] [--scheme raw|latent] [--size WxH]}
shift
robots=8; servers=2; seconds=180; every=30; down=5; fps=2; scheme=latent; size=320x240; fault="kill"
while [[ $# -gt 0 ]]; do
  case $1 in
    --robots) robots=$2; shift 2 ;;
    --servers) servers=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --kill-every) every=$2; shift 2 ;;
    --down) down=$2; shift 2 ;;
    --fps) fps=$2; shift 2 ;;
    --scheme) scheme=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --fault) fault=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[[ $servers -ge 2 ]] || { echo "--servers must be at least 2 (one is always down for a while)" >&2; exit 2; }
[[ $down -lt $every ]] || { echo "--down must be shorter than --kill-every" >&2; exit 2; }
[[ $fault == kill || $fault == hang ]] || { echo "--fault kill|hang" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
server=$build/server/app/edgegrasp-server
edge=$build/edge_fw/app/edgegrasp-edge
for b in "$server" "$edge"; do [[ -x $b ]] || { echo "missing $b" >&2; exit 2; }; done
width=${size%x*}; height=${size#*x}
work=$(mktemp -d /tmp/edgegrasp-soak.XXXXXX)
fleet_pid=""; edge_pids=(); restarted=()
cleanup() {
  local p
  for p in "${edge_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${edge_pids[@]}"; do wait "$p" 2>/dev/null || true; done
  for p in "${restarted[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${restarted[@]}"; do wait "$p" 2>/dev/null || true; done
  if [[ -n $fleet_pid ]]; then kill -TERM "$fleet_pid" 2>/dev/null || true; wait "$fleet_pid" 2>/dev/null || true; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ids=(); for i in $(seq 1 "$robots"); do ids+=("robot-$i"); done
"$src/scripts/make-certs.sh" "$work/pki" "${ids[@]}" >/dev/null
"$src/deploy/haproxy/run-fleet.sh" "$servers" --server "$server" --work "$work/fleet" --pki "$work/pki" \
  --point 1 --threads 1 -- --warmup-size "$size" >"$work/fleet.out" 2>&1 &
fleet_pid=$!
for _ in $(seq 1 1200); do
  [[ -f $work/fleet/fleet.env ]] && break
  kill -0 "$fleet_pid" 2>/dev/null || { cat "$work/fleet.out" >&2; exit 1; }
  sleep 0.1
done
[[ -f $work/fleet/fleet.env ]] || { echo "fleet did not start" >&2; cat "$work/fleet.out" >&2; exit 1; }
# shellcheck disable=SC1091
source "$work/fleet/fleet.env"
echo "soak: $robots robots x $fps fps ($scheme, $size) through HAProxy $FLEET_HAPROXY to $servers servers," \
  "$seconds s, a $fault every $every s, restart after $down s; work $work"

for i in $(seq 1 "$robots"); do
  "$edge" --host 127.0.0.1 --port "$FLEET_HAPROXY_PORT" --ca "$work/pki/ca.crt" \
    --cert "$work/pki/devices/robot-$i.crt" --key "$work/pki/devices/robot-$i.key" --device "robot-$i" \
    --models "$src/models/codec" --point 1 --scheme "$scheme" --camera synthetic --seed $((1000 * i)) \
    --width "$width" --height "$height" --gripper sim --calibration "$src/edge_fw/app/config/sim_camera.json" \
    --fps "$fps" --log "$work/robot-$i.jsonl" >/dev/null 2>"$work/robot-$i.err" &
  edge_pids+=($!)
  sleep 0.1
done

# The schedule: at every multiple of --kill-every (not at 0) one instance, in turn, gets SIGKILL;
# --down s later it is restarted on its ports (run-fleet's si.start) and rejoins through HAProxy's
# health check. Times are CLOCK_MONOTONIC microseconds, the edges' log clock.
mono_us() { /usr/bin/python3 -c 'import time; print(time.clock_gettime_ns(time.CLOCK_MONOTONIC) // 1000)'; }
t0=$SECONDS
t_start_us=$(mono_us)
: >"$work/kills"
k=0
while [[ $((SECONDS - t0)) -lt $seconds ]]; do
  next=$(( (k + 1) * every ))
  if [[ $next -ge $seconds ]]; then sleep $((seconds - (SECONDS - t0))); break; fi
  sleep $((next - (SECONDS - t0)))
  s=$(( k % servers + 1 ))
  pid=$(cat "$work/fleet/s$s.pid")
  echo "$(mono_us) s$s" >>"$work/kills"
  if [[ $fault == kill ]]; then
    kill -KILL "$pid" 2>/dev/null || true
    echo "soak: t=$((SECONDS - t0)) s kill -9 s$s (pid $pid)"
    sleep "$down"
  else
    kill -STOP "$pid" 2>/dev/null || true
    echo "soak: t=$((SECONDS - t0)) s SIGSTOP s$s (pid $pid)"
    sleep "$down"
    kill -KILL "$pid" 2>/dev/null || true
  fi
  start_var=FLEET_S${s}_START
  "${!start_var}" &
  restarted+=($!)
  echo "soak: t=$((SECONDS - t0)) s restarted s$s (pid $!)"
  k=$((k + 1))
done
t_end_us=$(mono_us)

# Stop the robots (their summaries), then read everything.
for p in "${edge_pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
codes=()
for p in "${edge_pids[@]}"; do st=0; wait "$p" || st=$?; codes+=("$st"); done
edge_pids=()
/usr/bin/python3 - "$work" "$robots" "$t_start_us" "$t_end_us" "$fps" "${codes[@]}" <<'EOF'
import json, sys, glob, os, socket, statistics
work, robots, t0, t1, fps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
codes = sys.argv[6:]
kills = [(int(l.split()[0]), l.split()[1]) for l in open(f"{work}/kills")]
lat, outages, totals, errors = [], [], {}, []
for i in range(1, robots + 1):
    lines = [json.loads(l) for l in open(f"{work}/robot-{i}.jsonl") if l.strip()]
    frames = [l for l in lines if l["event"] == "frame"]
    ans = [l for l in frames if "seq" in l]
    for k in ("sent", "answered", "lost", "dropped", "timed_out", "executed"):
        totals[k] = totals.get(k, 0)
    totals["sent"] += len(frames)
    totals["answered"] += len(ans)
    for f in frames:
        if f["outcome"] in ("lost", "dropped", "timed_out"):
            totals[f["outcome"]] += 1
        if f["outcome"] == "executed":
            totals["executed"] += 1
    lat += [f["total_ms"] for f in ans]
    totals["reconnects"] = totals.get("reconnects", 0) + sum(1 for l in lines if l["event"] == "connected") - 1
    for l in lines:
        if l["event"] in ("server_error", "encode_error"):
            errors.append(f"robot-{i}: {l}")
    summ = [l for l in lines if l["event"] == "summary"]
    if not summ:
        errors.append(f"robot-{i}: no summary")
    elif summ[-1]["stale_answers"]:
        errors.append(f"robot-{i}: {summ[-1]['stale_answers']} stale answers dropped by the link")
    # The outage this robot saw at a kill: from the kill to its next answer, if its connection
    # died (a disconnect logged after the kill, before its next answer).
    for tk, s in kills:
        idx = [j for j, l in enumerate(lines) if l["event"] == "frame" and "seq" in l and l["t_log_us"] > tk]
        if not idx:
            continue
        first = lines[idx[0]]
        # a disconnect between the last answer before the kill and this answer => it was moved
        before = [j for j, l in enumerate(lines) if l["event"] == "frame" and "seq" in l and l["t_log_us"] <= tk]
        lo = before[-1] if before else 0
        if any(l["event"] == "disconnected" for l in lines[lo:idx[0]]):
            outages.append((first["t_log_us"] - tk) / 1000)
    err = open(f"{work}/robot-{i}.err").read().strip()
    if err:
        errors.append(f"robot-{i} stderr: {err[:300]}")
def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(round(p / 100 * (len(v) - 1))))] if v else float("nan")
dur = (t1 - t0) / 1e6
print(f"soak: {dur:.0f} s, {len(kills)} faults ({', '.join(s for _, s in kills)})")
print(f"frames: sent {totals['sent']}, answered {totals['answered']}, lost with a connection {totals['lost']}, "
      f"dropped {totals['dropped']}, timed out {totals['timed_out']}; executed grasps {totals['executed']}; "
      f"reconnects {totals['reconnects']}")
print(f"availability (answered / sent): {100 * totals['answered'] / max(1, totals['sent']):.3f} %")
print(f"latency capture -> answer: p50 {pct(lat, 50):.1f} ms, p95 {pct(lat, 95):.1f} ms, "
      f"p99 {pct(lat, 99):.1f} ms, max {max(lat) if lat else float('nan'):.1f} ms ({len(lat)} frames)")
if outages:
    print(f"outage seen by a moved robot (fault -> its next answer): {len(outages)} robot-failovers, "
          f"p50 {pct(outages, 50):.0f} ms, p99 {pct(outages, 99):.0f} ms, max {max(outages):.0f} ms")
print("edge exit statuses: " + " ".join(codes))
for e in errors:
    print("error: " + e)
if any(c != "0" for c in codes):
    print("error: an edge exited non-zero")
EOF
for i in $(seq 1 "$servers"); do
  mp_var=FLEET_S${i}_METRICS_PORT
  curl -s "http://127.0.0.1:${!mp_var}/metrics" | awk -v s="s$i" '/^edgegrasp_(protocol_errors|frames_failed|frames_expired|connections_refused)_total/ {n = $1; sub(/\{.*/, "", n); sum[n] += $2} END {for (k in sum) printf "%s (since its last start) %s %s\n", s, k, sum[k]}' || true
done
/usr/bin/python3 - "$FLEET_STATS_SOCKET" <<'EOF'
import socket, sys
s = socket.socket(socket.AF_UNIX); s.connect(sys.argv[1]); s.sendall(b"show stat\n")
d = b""
while (c := s.recv(65536)):
    d += c
rows = d.decode().splitlines()
h = rows[0].lstrip("# ").split(",")
for r in rows[1:]:
    x = dict(zip(h, r.split(",")))
    if x.get("pxname") == "edgegrasp" and x["svname"] != "FRONTEND":
        print(f"haproxy {x['svname']}: status {x['status']}, sessions now {x['scur']}, total {x['stot']}, "
              f"connect errors {x['econ']}, redispatched {x['wredis']}, down transitions {x['chkdown']}")
EOF
for p in "${restarted[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
for p in "${restarted[@]}"; do st=0; wait "$p" || st=$?; echo "restarted server (pid $p) exit status $st"; done
restarted=()
kill -TERM "$fleet_pid"; st=0; wait "$fleet_pid" || st=$?; fleet_pid=""
grep -E 'exited with status' "$work/fleet.out" | sed 's/^/soak: /'
echo "soak: run-fleet.sh exit status $st; logs in $work"
