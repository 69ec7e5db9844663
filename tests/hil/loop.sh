# The robot loop in the VM (sourced by suite.sh when $HIL_LOOP is set; arm64 VM only):
# edgegrasp-edge (synthetic camera, latent codec point 1) drives the gripper emulator, a separate
# process, over real SocketCAN on $IF; it talks TLS 1.3 to edgegrasp-server on the host through
# hil-relay (127.0.0.1:7700 here) and the virtio-serial port (tests/hil/vm_relay.c and
# loop_host.py describe the carriage). The host acts on "HIL-LOOP-CTL kill-server|start-server"
# lines on the console. Checks on the edge's JSON log and on candump's record of the bus:
#   1. N frames, each answered; every executed grasp's opening (the log's opening_mm + 2 x 5 mm
#      clearance) is the RPDO target on the bus, and the drive reports it reached (statusword
#      bit 10 with the actual position = the target);
#   2. the server killed (SIGKILL, host side, with a frame in flight): the edge loses the
#      connection, gives that frame up, executes nothing while the server is down, reconnects
#      (epoch 2) when it is back on the same port and acts only on frames of the new connection;
#   3. the emulator killed (SIGKILL) while the loop is polling: the driver's quick stop follows
#      the last heartbeat within 2 heartbeat periods (as suite.sh's heartbeat-loss), nothing is
#      commanded after it and the edge refuses to act from then on;
#   4. SIGTERM ends the edge with exit 0; its summary: every frame answered but the lost one.
# Uses check() and $BIN $OUT $IF of suite.sh. N frames before the server is killed, N_AFTER after
# the reconnect, 1-2 at the heartbeat loss: 11-12 frames in all.
#
# Timing. The guest is a 250 MIPS CPU (qemu -icount shift=2): the synthetic camera renders a scene
# in 0.2-1.4 s and the encoder takes ~0.9 s of guest time, and the edge's loop does not poll the
# gripper driver meanwhile. A set-point handshake left pending across that gap trips the driver's
# motion watchdog (1.5 x travel + 0.5 s) although the drive reached the target: a quick stop, and
# every later grasp refused (measured: a run at 0.5 fps lost its gripper after the 2nd grasp).
# Heartbeats are not at risk (the driver drains the queued heartbeats before it checks the
# consumer time). So each executed grasp must leave the loop polling until the move is done: one
# frame in flight (--depth 1), captures 1/fps = 6 s apart, and only answers younger than
# --max-age-ms 4000 acted on: at least 2 s of polling after every command, more than the longest
# move (75 mm at 50 mm/s = 1.5 s). Answers measured 1.3-3.2 s old on a loaded host. One exception
# is the edge's: its first capture does not start the fps period, so frame 2 is captured right
# after frame 1's answer; with the fixed scene seed that is deterministic (grasp 1 moves 36.6 mm:
# watchdog 1.6 s, frame 2's capture+encode 1.34 s), and the quick-stop check below would catch it.
LD=$HIL_LOOP
LO=$OUT/loop
mkdir -p "$LO"
J=$LO/edge.jsonl
CL=$LO/can.log
N=6
N_AFTER=3
FPS=0.1667        # captures 6 s apart (see Timing)
MAX_AGE_MS=4000   # answers older than this are refused, not executed
loop_t0=$(date +%s)

ms_now() { awk '{ printf "%d\n", $1 * 1000 }' /proc/uptime; }
# wait_until <seconds> <command...>: polls every 0.1 s; the command's status at the end.
wait_until() {
  wu_end=$(($(ms_now) + $1 * 1000))
  shift
  while [ "$(ms_now)" -lt "$wu_end" ]; do
    "$@" && return 0
    sleep 0.1
  done
  "$@"
}
ctl() { echo "HIL-LOOP-CTL $1"; }
# What the processes said, after a failed check.
loop_diag() {
  for f in edge.out relay.txt sim.txt; do
    echo "--- loop: $f"
    tail -8 "$LO/$f"
  done
  echo "--- loop: edge log"
  tail -5 "$J" | cut -c 1-300
}
# The edge's JSON lines: one "event" each; frame lines carry "seq" once answered.
field() { sed -n "s/.*\"$1\":\([^,}]*\).*/\1/p"; }
answered() { grep -c '"event":"frame".*"seq":' "$J" 2> /dev/null; }
answered_ge() { [ "$(answered)" -ge "$1" ]; }
has_event() { grep -qs "\"event\":\"$1\"" "$J"; }
# Frames answered after the line "connected" of an epoch >= 2.
answered_after_reconnect() {
  awk '/"event":"connected","epoch":([2-9]|[1-9][0-9])/ { on = 1 }
    on && /"event":"frame".*"seq":/ { n++ } END { print n + 0 }' "$J"
}
reconnected_with() { [ "$(answered_after_reconnect)" -ge "$1" ]; }
# The bus: candump -L lines "(t) vcan0 ID#DATA"; t in ms.
bus() { awk '{ t = substr($1, 2, length($1) - 2); id = $3; sub(/#.*/, "", id); d = $3; sub(/.*#/, "", d)
  printf "%.3f %s %s\n", t * 1000, id, d }' "$CL"; }
# awk helpers: hex digits to a number; 4 little-endian bytes (8 hex digits) to a signed number.
AWK_HEX='function hex(s, i, v) { v = 0; for (i = 1; i <= length(s); i++) v = v * 16 + index("0123456789ABCDEF", toupper(substr(s, i, 1))) - 1; return v }
  function le32(h, i, v) { v = 0; for (i = 7; i >= 1; i -= 2) v = v * 256 + hex(substr(h, i, 2)); return v >= 2147483648 ? v - 4294967296 : v }'

loop_main() {
# --- start: the relay, candump, the emulator, the edge -------------------------------------------
# The initramfs leaves lo down: then 127.0.0.1 is unreachable (and the edge's resolver, asked with
# AI_ADDRCONFIG, fails without a word in its log).
ip link set lo up
port_dev=""
for p in /sys/class/virtio-ports/*; do
  [ "$(cat "$p/name" 2> /dev/null)" = edgegrasp.link ] && port_dev=/dev/${p##*/}
done
check "loop: virtio-serial port edgegrasp.link present ($port_dev)" [ -c "${port_dev:-/none}" ]
"$LD/hil-relay" 7700 "$port_dev" > "$LO/relay.txt" 2>&1 &
relay_pid=$!
candump -L "$IF" > "$CL" &
cd_pid=$!
sleep 0.3
"$BIN/edgegrasp-gripper-sim" --iface "$IF" --node 10 > "$LO/sim.txt" 2>&1 &
sim_pid=$!
sleep 0.3
"$BIN/edgegrasp-edge" --host 127.0.0.1 --port 7700 --ca "$LD/pki/ca.crt" \
  --cert "$LD/pki/devices/robot-1.crt" --key "$LD/pki/devices/robot-1.key" --device robot-1 \
  --models "$LD/models" --point 1 --scheme latent --camera synthetic --objects 1-3 \
  --gripper can:"$IF" --node 10 --calibration "$LD/sim_camera.json" \
  --accuracy-table "$LD/results.json" --depth 1 --fps "$FPS" \
  --max-age-ms "$MAX_AGE_MS" --answer-timeout-ms 30000 --log "$J" > "$LO/edge.out" 2>&1 &
edge_pid=$!

# --- 1. N frames answered, grasps executed -----------------------------------------------------
wait_until 90 has_event connected
has_event connected || loop_diag
check "loop: the edge connected to the host's server (TLS 1.3 through the relay)" has_event connected
has_event connected || return 0  # the rest would only wait out its timeouts
wait_until $((30 + N * 10)) answered_ge "$N"
n_before=$(answered)
echo "loop: $n_before frames answered before the server is killed ($(($(date +%s) - loop_t0)) s)"
check "loop: $N frames answered" [ "$n_before" -ge "$N" ]
check "loop: every frame so far answered (none lost, dropped or timed out)" \
  sh -c "! grep '\"event\":\"frame\"' '$J' | grep -v '\"seq\":' | grep -q ."

# --- 2. the server killed (with a frame in flight) and restarted on the same port -------------
ctl kill-server
wait_until 30 has_event disconnected
check "loop: the edge saw the server go (disconnected)" has_event disconnected
# The host killed it right after handing it a frame: that frame is never answered, and given up.
check "loop: the frame in flight when the server died was given up (outcome lost)" \
  grep -q '"event":"frame".*"outcome":"lost"' "$J"
# Down for a while: the edge's reconnects are refused (the host has no server to connect to).
sleep 3
ctl start-server
wait_until 90 reconnected_with "$N_AFTER"
n_after=$(answered_after_reconnect)
[ "$n_after" -ge "$N_AFTER" ] || loop_diag
echo "loop: $n_after frames answered after the reconnect ($(($(date +%s) - loop_t0)) s)"
awk '/"event":"(connected|disconnected)"/' "$J"
check "loop: reconnected (epoch 2) and $N_AFTER frames answered after it" [ "$n_after" -ge "$N_AFTER" ]
# From the disconnect to the new connection nothing is executed.
check "loop: no grasp executed while the server was down" sh -c "awk '
  /\"event\":\"disconnected\"/ { down = 1 } /\"event\":\"connected\"/ { down = 0 }
  down && /\"outcome\":\"executed\"/ { bad = 1 } END { exit bad }' '$J'"
# Every answer after the reconnect is to a frame sent on the new connection: the answer's epoch
# (the frame line's "epoch") is the new one, the frame's id is above every id before it, no frame
# is logged twice (lost and then answered), and it was captured after every frame line before the
# reconnect was written (the old connection's frames are all logged, answered or lost, by its
# disconnect).
check "loop: after the reconnect only frames of the new connection are answered" sh -c "awk '
  /\"event\":\"frame\"/ { match(\$0, /\"frame\":[0-9]+/); id = substr(\$0, RSTART + 8, RLENGTH - 8) + 0
    if (seen[id]++) bad = 1
    match(\$0, /\"t_capture_us\":[0-9]+/); cap = substr(\$0, RSTART + 15, RLENGTH - 15) + 0
    match(\$0, /\"t_log_us\":[0-9]+/); lg = substr(\$0, RSTART + 11, RLENGTH - 11) + 0
    ep = 0; if (match(\$0, /\"epoch\":[0-9]+/)) ep = substr(\$0, RSTART + 8, RLENGTH - 8) + 0
    if (after && /\"seq\":/ && (ep < 2 || id <= maxid || cap <= last_log)) bad = 1
    if (!after && id > maxid) maxid = id
    if (!after && lg > last_log) last_log = lg }
  /\"event\":\"connected\",\"epoch\":([2-9]|[1-9][0-9])/ { after = 1 }
  END { exit bad }' '$J'"

# --- 3. heartbeat loss: the emulator dies --------------------------------------------------------
# Kill it while the gripper is at rest and the loop waits for its next capture (within 1 s of an
# answer: the next capture is >= 2 s away), so the quick stop does not wait for an encode.
idle_now() {
  last_sp=$(bus | awk '$2 == "20A" && substr($3, 1, 4) == "3F00" { n = NR } END { print n + 0 }')
  reached=$(bus | awk -v from="$last_sp" "$AWK_HEX"'
    NR > from && $2 == "18A" { if (int(hex(substr($3, 3, 2) substr($3, 1, 2)) / 1024) % 2) r = 1 }
    END { print r + 0 }')
  [ "$reached" -eq 1 ]
}
a_seen=$(answered)
a_ms=0
kill_ready() {
  a_n=$(answered)
  if [ "$a_n" -gt "$a_seen" ]; then
    a_seen=$a_n
    a_ms=$(ms_now)
  fi
  [ "$a_ms" -gt 0 ] && [ $(($(ms_now) - a_ms)) -lt 1000 ] && idle_now
}
wait_until 60 kill_ready
hb_line=$(wc -l < "$J")
cl_kill=$(wc -l < "$CL")
check "loop: no quick stop before the emulator is killed (no false watchdog or heartbeat loss)" \
  sh -c "! head -n $cl_kill '$CL' | awk '{ print \$3 }' | grep -q '^20A#0200'"
kill -9 "$sim_pid"
wait "$sim_pid" 2> /dev/null
sim_pid=""
# An answer after the loss that the selector accepted reaches the driver, which refuses it.
refused_after_loss() { tail -n +$((hb_line + 1)) "$J" | grep -q '"outcome":"gripper_not_ready"'; }
wait_until 40 refused_after_loss
qs=$(bus | awk '$2 == "70A" && $3 == "05" { hb = $1 } $2 == "20A" && substr($3, 1, 4) == "0200" && hb != "" {
  printf "%d\n", $1 - hb + 0.5; exit }')
qs=${qs:-99999}
# The loop polls the driver every 5 ms except while it captures and encodes a frame.
enc=$(grep '"event":"frame"' "$J" | awk '{ match($0, /"capture_ms":[0-9.]+/); c = substr($0, RSTART + 13, RLENGTH - 13)
  match($0, /"encode_ms":[0-9.]+/); e = substr($0, RSTART + 12, RLENGTH - 12); if (c + e > m) m = c + e }
  END { printf "%d\n", m + 0.5 }')
echo "heartbeat-loss (loop): quick stop ${qs} ms after the last heartbeat (longest capture+encode ${enc} ms)"
check "loop: emulator killed: quick stop within 141..200 ms of the last heartbeat (was ${qs} ms)" \
  between "$qs" 141 200
if ! between "$qs" 141 200; then
  echo "--- loop: the bus around the quick stop"
  bus | awk '{ l[NR] = $0 } $2 == "20A" && substr($3, 1, 4) == "0200" && !q { q = NR }
    END { for (i = q - 12; i <= q + 3; i++) if (i in l) print l[i] }'
  echo "--- loop: kill at line $hb_line of the edge log"
  tail -n +$((hb_line - 1)) "$J" | cut -c 1-250
fi
no_setpoint_after_qs() {
  bus | awk '$2 == "20A" && substr($3, 1, 4) == "0200" { q = 1 } q && $2 == "20A" && substr($3, 1, 4) == "3F00" { bad = 1 }
    END { exit bad }'
}
check "loop: nothing commanded after the quick stop (bus)" no_setpoint_after_qs
check "loop: answers after the heartbeat loss are refused (gripper_not_ready), none executed" \
  sh -c "tail -n +$((hb_line + 1)) '$J' | grep -q '\"outcome\":\"gripper_not_ready\"' &&
    ! tail -n +$((hb_line + 1)) '$J' | grep -q '\"outcome\":\"executed\"'"

# --- every executed grasp reached ---------------------------------------------------------------
# Executed openings in order (mm) against the RPDO set-points (20A#3F00<target>) in bus order;
# each set-point must be followed, before the next one, by a TPDO (18A#<sw><pos>) with bit 10
# (target reached) and pos = target. Only the last set-point may be cut short, and only by the
# heartbeat-loss quick stop.
grep '"outcome":"executed"' "$J" | field opening_mm > "$LO/openings.txt"
bus | awk '$2 == "20A" && substr($3, 1, 4) == "3F00" { print "S", substr($3, 5, 8) }
  $2 == "18A" { print "T", $3 } $2 == "20A" && substr($3, 1, 4) == "0200" { print "Q" }' > "$LO/motion.txt"
reach_report() {
  awk -v openings="$LO/openings.txt" "$AWK_HEX"'
  BEGIN { while ((getline mm < openings) > 0) want[++nw] = int((mm + 10) * 1000 + 0.5) }
  $1 == "S" { tgt[++ns] = le32($2); cut = 0 }
  $1 == "T" && ns > 0 { sw = hex(substr($2, 3, 2) substr($2, 1, 2)); pos = le32(substr($2, 5, 8))
    if (int(sw / 1024) % 2 && pos == tgt[ns]) done[ns] = 1 }
  $1 == "Q" && ns > 0 && !done[ns] { cut = ns }
  END {
    bad = 0
    if (ns != nw) { printf "executed %d grasps but %d set-points on the bus\n", nw, ns; bad = 1 }
    for (i = 1; i <= nw && i <= ns; i++) {
      d = tgt[i] - want[i]; if (d < 0) d = -d
      ok = d <= 6 && (done[i] || (i == ns && cut == ns))
      printf "grasp %d: opening %.3f mm -> target %d counts, %s\n", i, (want[i] - 10000) / 1000, tgt[i],
        done[i] ? "reached" : (i == ns && cut == ns ? "cut short by the heartbeat-loss quick stop" : "NOT reached")
      if (!ok) bad = 1
    }
    exit bad }' "$LO/motion.txt"
}
reach_report > "$LO/reach.txt"
reach_rc=$?
cat "$LO/reach.txt"
n_exec=$(wc -l < "$LO/openings.txt")
check "loop: grasps executed ($n_exec, at least 4)" [ "$n_exec" -ge 4 ]
check "loop: every executed grasp's opening is the set-point on the bus and the drive reached it" \
  [ "$reach_rc" -eq 0 ]

# --- 4. SIGTERM: the edge ends with exit 0 ----------------------------------------------------
kill -TERM "$edge_pid"
wait "$edge_pid"
edge_rc=$?
[ "$edge_rc" -eq 0 ] || tail -20 "$LO/edge.out"
grep '"event":"summary"' "$J"
sum=$(grep '"event":"summary"' "$J")
connects=$(echo "$sum" | field connects)
check "loop: edge exit 0 on SIGTERM with its summary (connects ${connects:-none} >= 2)" \
  sh -c "[ $edge_rc -eq 0 ] && [ ${connects:-0} -ge 2 ]"
ans=$(echo "$sum" | field answered) drp=$(echo "$sum" | field dropped) tmo=$(echo "$sum" | field timed_out)
check "loop: $((N + N_AFTER + 1))+ frames answered in all (${ans:-?}), only the in-flight one lost (dropped ${drp:-?}), none timed out (${tmo:-?})" \
  sh -c "[ ${ans:-0} -ge $((N + N_AFTER + 1)) ] && [ '${drp:-}' = 1 ] && [ '${tmo:-}' = 0 ]"
edge_pid=""
}

relay_pid="" cd_pid="" sim_pid="" edge_pid=""
loop_main
for p in $edge_pid $sim_pid $relay_pid $cd_pid; do kill "$p" 2> /dev/null; done
wait $edge_pid $sim_pid $relay_pid $cd_pid 2> /dev/null
grep 'exit:' "$LO/relay.txt"
echo "loop time: $(($(date +%s) - loop_t0)) s"
