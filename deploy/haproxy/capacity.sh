#!/usr/bin/env bash
# Capacity of 1 and 2 edgegrasp-server instances behind HAProxy on this machine, measured with
# the server benchmark's load generator (bench/server: edgegrasp-loadgen, the edge encoder's real
# latent of operating point 0, 320x240, TLS 1.3 mutual auth). deploy/README.md has the results.
#
#   deploy/haproxy/capacity.sh BUILD_DIR [--seconds S]       (S per run, default 20)
#
# For each fleet size N (run-fleet.sh N, the instances' threads split so that N x threads = the
# cores): K robots closed loop (throughput), 8 robots x 2 fps with phases spread (latency); with
# N = 1 the same runs straight to the instance too, without HAProxy (what HAProxy costs).
# Server settings as bench/server/run_load.sh: --workers 1 --max-batch 8 --max-delay-ms 10.
# Needs BUILD_DIR/{server/app/edgegrasp-server,bench/server/edgegrasp-loadgen,edge_fw/edgegrasp-encode}
# from a Release build; the load generator runs on the same cores.
set -euo pipefail
build=${1:?usage: capacity.sh BUILD_DIR [--seconds S]}
shift
seconds=20
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
src=$(cd "$(dirname "$0")/../.." && pwd)
server=$build/server/app/edgegrasp-server
loadgen=$build/bench/server/edgegrasp-loadgen
encode=$build/edge_fw/edgegrasp-encode
for b in "$server" "$loadgen" "$encode"; do [[ -x $b ]] || { echo "missing $b" >&2; exit 2; }; done
cores=$(nproc)
work=$(mktemp -d /tmp/edgegrasp-capacity.XXXXXX)
fleet_pid=""
cleanup() { if [[ -n $fleet_pid ]]; then kill -TERM "$fleet_pid" 2>/dev/null || true; wait "$fleet_pid" 2>/dev/null || true; fi; }
trap cleanup EXIT
trap 'exit 130' INT TERM

egm=$src/models/codec/encoder_0.egm
"$encode" "$egm" "$src/models/golden/qvga_240x320.rgb" "$work/photo.rans" --raw 240 320 2>/dev/null
ids=(); for i in $(seq 1 64); do ids+=("robot-$i"); done
"$src/scripts/make-certs.sh" "$work/pki" "${ids[@]}" >/dev/null
all=$(IFS=,; echo "${ids[*]}")

results=$work/results.txt
: >"$results"
run() { # label port loadgen-args...
  local label=$1 port=$2; shift 2
  "$loadgen" --port "$port" --ca "$work/pki/ca.crt" --cert-dir "$work/pki/devices" --devices "$all" \
    --egm "$egm" --latent "$work/photo.rans" --height 240 --width 320 "$@" --label "$label" \
    | tee -a "$results"
}
for n in 1 2; do
  threads=$(( cores / n )); [[ $threads -ge 1 ]] || threads=1
  "$src/deploy/haproxy/run-fleet.sh" "$n" --server "$server" --work "$work/fleet$n" --pki "$work/pki" \
    --point 0 --threads "$threads" -- --workers 1 --max-batch 8 --max-delay-ms 10 --log-level warn \
    >"$work/fleet$n.out" 2>&1 &
  fleet_pid=$!
  for _ in $(seq 1 600); do [[ -f $work/fleet$n/fleet.env ]] && break; sleep 0.1; done
  [[ -f $work/fleet$n/fleet.env ]] || { cat "$work/fleet$n.out" >&2; exit 1; }
  # shellcheck disable=SC1090
  source "$work/fleet$n/fleet.env"
  echo "== $n instance(s) x --threads $threads behind HAProxy $FLEET_HAPROXY =="
  run "warmup-$n" "$FLEET_HAPROXY_PORT" --robots 8 --closed-loop --seconds 3 >/dev/null
  run "haproxy-${n}x-closed-8" "$FLEET_HAPROXY_PORT" --robots 8 --closed-loop --seconds "$seconds"
  run "haproxy-${n}x-closed-16" "$FLEET_HAPROXY_PORT" --robots 16 --closed-loop --seconds "$seconds"
  run "haproxy-${n}x-8x2fps" "$FLEET_HAPROXY_PORT" --robots 8 --fps 2 --seconds "$seconds"
  if [[ $n -eq 1 ]]; then
    run "direct-1x-closed-8" "$FLEET_S1_PORT" --robots 8 --closed-loop --seconds "$seconds"
    run "direct-1x-8x2fps" "$FLEET_S1_PORT" --robots 8 --fps 2 --seconds "$seconds"
  fi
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
    if x.get("pxname") == "edgegrasp" and x["svname"] not in ("FRONTEND", "BACKEND"):
        print(f"haproxy {x['svname']}: sessions total {x['stot']}, bytes in {x['bin']}, out {x['bout']}")
EOF
  kill -TERM "$fleet_pid"; wait "$fleet_pid" || { echo "fleet of $n exited non-zero" >&2; cat "$work/fleet$n.out" >&2; }
  fleet_pid=""
done

echo
echo "| run | robots x rate | throughput | p50 / p95 / p99 latency | dropped | errors |"
echo "|---|---|---|---|---|---|"
awk '
  /: robots / { split($1, a, ":"); l = a[1]; robots[l] = $3; fps[l] = $5; closed[l] = $6 }
  /: sent / { sent[$1] = $3; answered[$1] = $5; dropped[$1] = $7; errors[$1] = $9 }
  /: throughput / { tp[$1] = $3 }
  /: latency_ms / { lat[$1] = $4 " / " $6 " / " $8 " ms"; order[++n] = $1 }
  END {
    for (i = 1; i <= n; i++) {
      l = order[i]; k = l; sub(/:$/, "", k)
      if (k ~ /^warmup/) continue
      rate = (closed[k] == "closed-loop") ? "closed loop" : fps[k] " fps"
      printf "| %s | %s x %s | %s frames/s | %s | %s | %s |\n", k, robots[k], rate, tp[l], lat[l], dropped[l], errors[l]
    }
  }' "$results"
echo "raw loadgen output: $results"
