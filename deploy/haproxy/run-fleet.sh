#!/usr/bin/env bash
# N edgegrasp-server instances behind HAProxy on loopback (TLS passed through, leastconn,
# /readyz health checks), with a config generated from deploy/haproxy/haproxy.cfg.
#
#   deploy/haproxy/run-fleet.sh N [options] [-- extra edgegrasp-server options]
#
#   --server BIN        edgegrasp-server (default: build/release's, else build/dev's)
#   --haproxy BIN       HAProxy (default: /usr/sbin/haproxy)
#   --work DIR          logs, generated config, port files, fleet.env (default: a new mktemp -d)
#   --pki DIR           CA, server and device certificates as scripts/make-certs.sh makes them
#                       (default: a fresh PKI in WORK/pki with devices robot-1 .. robot-D)
#   --devices D         devices of the fresh PKI (default 8)
#   --port P            HAProxy's robots' port (default: a free one)
#   --server-ports LIST robots:metrics port pairs, comma-separated, one per instance
#                       (default: each instance picks free ones)
#   --backend B         torch or opencv (default torch)
#   --point K           the one codec operating point the instances load (default 1)
#   --threads T         intra-op threads per instance (default 1: N instances share the cores)
#   --start-timeout S   seconds to wait for the instances and for HAProxy to see them up (180)
#
# Prints the addresses and writes them to WORK/fleet.env (KEY=VALUE, shell-quoted). For each
# instance i it writes WORK/si.start, which restarts that instance on the same ports (exec: the
# script's pid becomes the server's; it records it in WORK/si.pid, so a restarted instance is
# stopped with the fleet too). HAProxy's runtime API is on WORK/haproxy.sock ("show stat").
# SIGTERM or SIGINT stops everything: the servers first (they drain and say BYE), then HAProxy;
# the exit status is 0 when every process still running at the stop exited 0.
set -euo pipefail

src=$(cd "$(dirname "$0")/../.." && pwd)
template=$src/deploy/haproxy/haproxy.cfg
usage() { sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

[[ $# -ge 1 && $1 =~ ^[1-9][0-9]*$ ]] || usage
n=$1; shift
server_bin=""; haproxy_bin=/usr/sbin/haproxy; work=""; pki=""; devices=8; fport=0
server_ports=""; backend=torch; point=1; threads=1; start_timeout=180; extra=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --server) server_bin=$2; shift 2 ;;
    --haproxy) haproxy_bin=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --pki) pki=$2; shift 2 ;;
    --devices) devices=$2; shift 2 ;;
    --port) fport=$2; shift 2 ;;
    --server-ports) server_ports=$2; shift 2 ;;
    --backend) backend=$2; shift 2 ;;
    --point) point=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --start-timeout) start_timeout=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "run-fleet: unknown option $1" >&2; usage ;;
  esac
done
if [[ -z $server_bin ]]; then
  for b in "$src/build/release/server/app/edgegrasp-server" "$src/build/dev/server/app/edgegrasp-server"; do
    [[ -x $b ]] && { server_bin=$b; break; }
  done
fi
[[ -n $server_bin && -x $server_bin ]] || { echo "run-fleet: no edgegrasp-server (--server)" >&2; exit 2; }
[[ -x $haproxy_bin ]] || { echo "run-fleet: no HAProxy at $haproxy_bin (apt-get install haproxy)" >&2; exit 2; }
case $backend in torch) ext=pt ;; opencv) ext=onnx ;; *) echo "run-fleet: --backend torch|opencv" >&2; exit 2 ;; esac
egm=$src/models/codec/encoder_$point.egm
decoder=$src/models/codec/decoder_$point.$ext
[[ -f $egm && -f $decoder ]] || { echo "run-fleet: no codec point $point ($egm, $decoder)" >&2; exit 2; }
ports=()
if [[ -n $server_ports ]]; then
  IFS=, read -r -a ports <<<"$server_ports"
  [[ ${#ports[@]} -eq $n ]] || { echo "run-fleet: --server-ports needs $n ROBOTS:METRICS pairs" >&2; exit 2; }
fi
[[ -n $work ]] || work=$(mktemp -d /tmp/edgegrasp-fleet.XXXXXX)
mkdir -p "$work"
work=$(cd "$work" && pwd)
sock=$work/haproxy.sock
rm -f "$work"/fleet.env "$work"/s*.ports "$work"/s*.pid "$sock"

say() { echo "fleet: $*"; }
py() { /usr/bin/python3 "$@"; }
# One command to HAProxy's runtime API; its answer on stdout.
hap() {
  py - "$sock" "$1" <<'EOF'
import socket, sys
s = socket.socket(socket.AF_UNIX)
s.settimeout(2)
s.connect(sys.argv[1])
s.sendall(sys.argv[2].encode() + b"\n")
out = b""
while True:
    chunk = s.recv(65536)
    if not chunk:
        break
    out += chunk
sys.stdout.write(out.decode())
EOF
}
# "s1 UP\ns2 DOWN ..." for the edgegrasp backend.
hap_status() {
  hap "show stat" 2>/dev/null | awk -F, '$1 == "edgegrasp" && $2 ~ /^s[0-9]+$/ { print $2, $18 }'
}

pids=()          # server pids (the current process of each instance)
statuses=()      # exit status once known ("" while running)
haproxy_pid=""
stopping=0

alive() { [[ -n $1 ]] && kill -0 "$1" 2>/dev/null; }
# Exit status of a pid we started (blocks until it exits), "?" for one we did not.
reap() { local st=0; wait "$1" 2>/dev/null || st=$?; [[ $st -eq 127 ]] && st="?"; echo "$st"; }

stop_all() {
  local rc=0 i deadline
  trap - TERM INT
  for i in "${!pids[@]}"; do
    # (SIGCONT: a frozen instance, e.g. the soak's SIGSTOP, acts on the SIGTERM only once resumed.)
    alive "${pids[$i]}" && { kill -TERM "${pids[$i]}"; kill -CONT "${pids[$i]}"; } 2>/dev/null || true
  done
  deadline=$((SECONDS + 60))
  for i in "${!pids[@]}"; do
    [[ -n ${statuses[$i]} ]] && continue
    while alive "${pids[$i]}" && [[ $SECONDS -lt $deadline ]]; do sleep 0.1; done
    if alive "${pids[$i]}"; then
      say "s$((i + 1)) (pid ${pids[$i]}) did not stop in time: SIGKILL"
      kill -KILL "${pids[$i]}" 2>/dev/null || true
    fi
    statuses[$i]=$(reap "${pids[$i]}")
    say "s$((i + 1)) (pid ${pids[$i]}) exited with status ${statuses[$i]}"
    [[ ${statuses[$i]} == 0 || ${statuses[$i]} == "?" ]] || rc=1
  done
  if [[ -n $haproxy_pid ]]; then
    # Soft stop (SIGUSR1): close the listener, exit once the last connection is gone; the
    # servers have closed theirs by now. SIGTERM (a hard stop: status 143) only if it lingers.
    alive "$haproxy_pid" && kill -USR1 "$haproxy_pid" 2>/dev/null || true
    deadline=$((SECONDS + 10))
    while alive "$haproxy_pid" && [[ $SECONDS -lt $deadline ]]; do sleep 0.1; done
    if alive "$haproxy_pid"; then kill -TERM "$haproxy_pid" 2>/dev/null || true; sleep 1; fi
    if alive "$haproxy_pid"; then kill -KILL "$haproxy_pid" 2>/dev/null || true; fi
    local st; st=$(reap "$haproxy_pid")
    say "haproxy (pid $haproxy_pid) exited with status $st"
    [[ $st == 0 ]] || rc=1
  fi
  return $rc
}
on_exit() {
  local rc=$?
  if [[ $stopping -eq 0 ]]; then stopping=1; stop_all >&2 || true; fi
  exit $rc
}
trap on_exit EXIT
trap 'stopping=2' TERM INT

# ---- PKI ----
if [[ -z $pki ]]; then
  pki=$work/pki
  ids=(); for i in $(seq 1 "$devices"); do ids+=("robot-$i"); done
  "$src/scripts/make-certs.sh" "$pki" "${ids[@]}" >/dev/null
fi
for f in ca.crt server.crt server.key allowlist.txt; do
  [[ -f $pki/$f ]] || { echo "run-fleet: $pki/$f missing" >&2; exit 2; }
done

# ---- servers, all started at once (LibTorch start-up takes seconds each) ----
server_argv() { # i robots_port metrics_port -> SERVER_ARGV
  SERVER_ARGV=("$server_bin" --host 127.0.0.1 --port "$2" --metrics-host 127.0.0.1
    --metrics-port "$3" --port-file "$work/s$1.ports" --ca "$pki/ca.crt" --cert "$pki/server.crt"
    --key "$pki/server.key" --allowlist "$pki/allowlist.txt" --backend "$backend"
    --codec "$egm=$decoder" --detector-dir "$src/models/detector" --threads "$threads"
    "${extra[@]}")
}
for i in $(seq 1 "$n"); do
  rp=0; mp=0
  if [[ ${#ports[@]} -gt 0 ]]; then IFS=: read -r rp mp <<<"${ports[$((i - 1))]}"; fi
  server_argv "$i" "$rp" "$mp"
  # A session of its own (setsid execs it: same pid): a Ctrl-C or a signal to this script's
  # process group reaches only this script, which stops the fleet in order.
  setsid "${SERVER_ARGV[@]}" >"$work/s$i.log" 2>&1 &
  pids+=($!); statuses+=("")
done
say "starting $n servers ($server_bin, backend $backend, codec point $point)"
deadline=$((SECONDS + start_timeout))
for i in $(seq 1 "$n"); do
  while [[ ! -f $work/s$i.ports ]]; do
    if ! alive "${pids[$((i - 1))]}"; then
      statuses[$((i - 1))]=$(reap "${pids[$((i - 1))]}")
      echo "run-fleet: s$i exited at start (status ${statuses[$((i - 1))]}):" >&2
      tail -20 "$work/s$i.log" >&2
      exit 1
    fi
    [[ $SECONDS -lt $deadline ]] || { echo "run-fleet: s$i not up in ${start_timeout}s" >&2; tail -5 "$work/s$i.log" >&2; exit 1; }
    [[ $stopping -eq 2 ]] && exit 0
    sleep 0.1
  done
done
rports=(); mports=()
for i in $(seq 1 "$n"); do
  read -r rp mp _ <"$work/s$i.ports"
  rports+=("$rp"); mports+=("$mp")
  echo "${pids[$((i - 1))]}" >"$work/s$i.pid"
  # The restart script: same options, same ports.
  server_argv "$i" "$rp" "$mp"
  {
    echo "#!/usr/bin/env bash"
    echo "# Restarts instance s$i of the fleet in $work on its ports (written by run-fleet.sh)."
    echo "rm -f $(printf '%q' "$work/s$i.ports")"
    echo "echo \$\$ >$(printf '%q' "$work/s$i.pid")"
    printf 'exec'; printf ' %q' "${SERVER_ARGV[@]}"; printf ' >>%q 2>&1\n' "$work/s$i.log"
  } >"$work/s$i.start"
  chmod +x "$work/s$i.start"
done

# ---- HAProxy: the template with this fleet's bind, servers, log and stats socket ----
free_port() {
  py -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
: >"$work/servers.cfg"
for i in $(seq 1 "$n"); do
  # On loopback the metrics port serves /readyz (the template uses the probe port: see there).
  echo "    server s$i 127.0.0.1:${rports[$((i - 1))]} check port ${mports[$((i - 1))]}" >>"$work/servers.cfg"
done
for attempt in 1 2 3; do
  port=$fport; [[ $port -eq 0 ]] && port=$(free_port)
  awk -v bind="127.0.0.1:$port" -v sock="$sock" -v servers="$work/servers.cfg" '
    /^[ \t]*bind[ \t]/ { sub(/bind[ \t].*/, "bind " bind); print; next }
    /^[ \t]*stats socket[ \t]/ { sub(/stats socket.*/, "stats socket " sock " mode 600 level admin"); print; next }
    /^[ \t]*log[ \t]+\/dev\/log/ { sub(/log[ \t].*/, "log stdout format raw local0"); print; next }
    /^[ \t]*server[ \t]/ { if (!done) { while ((getline l < servers) > 0) print l; done = 1 } next }
    { print }' "$template" >"$work/haproxy.cfg"
  "$haproxy_bin" -c -q -f "$work/haproxy.cfg" || { echo "run-fleet: generated config invalid" >&2; exit 1; }
  setsid "$haproxy_bin" -db -f "$work/haproxy.cfg" >>"$work/haproxy.log" 2>&1 &
  haproxy_pid=$!
  for _ in $(seq 1 50); do [[ -S $sock ]] && break; alive "$haproxy_pid" || break; sleep 0.1; done
  alive "$haproxy_pid" && [[ -S $sock ]] && break
  st=$(reap "$haproxy_pid"); haproxy_pid=""
  [[ $fport -ne 0 || $attempt -eq 3 ]] && { echo "run-fleet: haproxy failed (status $st):" >&2; tail -5 "$work/haproxy.log" >&2; exit 1; }
done
# Ready when HAProxy's own health checks pass for every instance.
while [[ $(hap_status | grep -c ' UP') -lt $n ]]; do
  [[ $SECONDS -lt $deadline ]] || { echo "run-fleet: HAProxy does not see all servers up:" >&2; hap_status >&2; exit 1; }
  alive "$haproxy_pid" || { echo "run-fleet: haproxy exited:" >&2; tail -5 "$work/haproxy.log" >&2; exit 1; }
  [[ $stopping -eq 2 ]] && exit 0
  sleep 0.1
done

{
  printf 'FLEET_WORK=%q\nFLEET_PKI=%q\nFLEET_N=%s\n' "$work" "$pki" "$n"
  printf 'FLEET_HAPROXY=127.0.0.1:%s\nFLEET_HAPROXY_PORT=%s\nFLEET_HAPROXY_PID=%s\n' "$port" "$port" "$haproxy_pid"
  printf 'FLEET_STATS_SOCKET=%q\nFLEET_HAPROXY_CONFIG=%q\n' "$sock" "$work/haproxy.cfg"
  for i in $(seq 1 "$n"); do
    printf 'FLEET_S%s_PID=%s\nFLEET_S%s_PORT=%s\nFLEET_S%s_METRICS_PORT=%s\n' \
      "$i" "${pids[$((i - 1))]}" "$i" "${rports[$((i - 1))]}" "$i" "${mports[$((i - 1))]}"
    printf 'FLEET_S%s_LOG=%q\nFLEET_S%s_START=%q\n' "$i" "$work/s$i.log" "$i" "$work/s$i.start"
  done
} >"$work/fleet.env.tmp"
mv "$work/fleet.env.tmp" "$work/fleet.env"
say "haproxy 127.0.0.1:$port (pid $haproxy_pid), stats socket $sock, config $work/haproxy.cfg"
for i in $(seq 1 "$n"); do
  say "s$i pid ${pids[$((i - 1))]} robots 127.0.0.1:${rports[$((i - 1))]} metrics http://127.0.0.1:${mports[$((i - 1))]}/metrics log $work/s$i.log restart $work/s$i.start"
done
say "pki $pki; addresses in $work/fleet.env"
say "ready: $n servers UP behind HAProxy; SIGTERM or SIGINT stops everything"

# ---- watch until SIGTERM/SIGINT: report instances that exit or are restarted ----
while [[ $stopping -eq 0 ]]; do
  if ! alive "$haproxy_pid"; then
    say "haproxy (pid $haproxy_pid) exited with status $(reap "$haproxy_pid")"
    haproxy_pid=""
    exit 1
  fi
  for i in "${!pids[@]}"; do
    recorded=$(cat "$work/s$((i + 1)).pid" 2>/dev/null || true)
    if [[ -n $recorded && $recorded != "${pids[$i]}" ]] && alive "$recorded"; then
      # Restarted through si.start: stopped with the fleet from now on (not our child: its exit
      # status is its parent's to see).
      [[ -n ${statuses[$i]} ]] || { statuses[$i]=$(reap "${pids[$i]}"); say "s$((i + 1)) (pid ${pids[$i]}) exited with status ${statuses[$i]}"; }
      pids[$i]=$recorded; statuses[$i]=""
      say "s$((i + 1)) restarted: pid $recorded"
    elif [[ -z ${statuses[$i]} ]] && ! alive "${pids[$i]}"; then
      statuses[$i]=$(reap "${pids[$i]}")
      say "s$((i + 1)) (pid ${pids[$i]}) exited with status ${statuses[$i]}; HAProxy sends its robots to the others"
    fi
  done
  sleep 0.5 &
  wait $! 2>/dev/null || true
done
stopping=1
say "stopping"
rc=0
stop_all || rc=$?
trap - EXIT
exit $rc
