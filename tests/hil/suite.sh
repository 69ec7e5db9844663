#!/bin/sh
# The HIL suite: the gripper emulator and the driver as separate processes on a real SocketCAN
# interface, candump recording the bus, checks on the recorded log. Runs inside the VM (busybox sh)
# or directly on a host that has vcan.
#   suite.sh <bin-dir> <data-dir> <out-dir> <iface> [<second-iface>]
# Prints one "HIL-CHECK PASS|FAIL <name>" line per check and ends with
#   "EDGEGRASP-HIL RESULT: PASS checks=N" or "EDGEGRASP-HIL RESULT: FAIL failed=K checks=N".
# Exit status 0 only when every check passed.
set -u
BIN=$1
DATA=$2
OUT=$3
IF=$4
IF2=${5:-}
mkdir -p "$OUT"
passed=0
failed=0

check() {  # check <name> <command...>
  name=$1
  shift
  if "$@"; then
    echo "HIL-CHECK PASS $name"
    passed=$((passed + 1))
  else
    echo "HIL-CHECK FAIL $name"
    failed=$((failed + 1))
  fi
}

between() { [ "$1" -ge "$2" ] && [ "$1" -le "$3" ]; }
frames() { awk '{print $3}' "$1"; }  # candump -L: "(sec.usec) vcan0 60A#4000100000000000"
has() { frames "$1" | grep -qx "$2"; }
count() { frames "$1" | grep -cx "$2"; }
# in_order <log> <frame...>: the frames occur in this order (other frames may come between); each
# is an anchored awk regex (frames are hex digits and '#', so a literal frame matches itself).
in_order() {
  log=$1
  shift
  frames "$log" | awk -v want="$*" 'BEGIN { n = split(want, w, " "); i = 1 }
    i <= n && $0 ~ ("^" w[i] "$") { i++ } END { exit !(i > n) }'
}
# gap_ms <log> <before-re> <after-frame>: ms from the last frame matching <before-re> that precedes
# the first <after-frame> to that frame.
gap_ms() {
  awk -v re="$2" -v target="$3" '{ t = substr($1, 2, length($1) - 2) + 0 }
    $3 == target { if (last != "") printf "%d\n", (t - last) * 1000 + 0.5; found = 1; exit }
    $3 ~ re { last = t } END { if (!found) print 99999 }' "$1"
}
bringup_golden() {
  grep -v '^#' "$DATA/bringup.frames" | awk '{print $1}' > "$OUT/golden.txt"
  # From the 0x1000 read that precedes the first NMT pre-operational (the tool reads identity
  # objects before the driver starts) to enable operation.
  frames "$1" | awk '/^(000|60A|58A|20A)#/ { f[++n] = $0 }
    END { for (i = 1; i <= n && f[i] != "000#800A"; i++) ; if (i > n) exit
          for (s = i; s > 1 && f[s] != "60A#4000100000000000"; s--) ;
          for (k = s; k <= n; k++) { print f[k]; if (f[k] == "20A#0F0010270000") exit } }' \
    > "$OUT/$2.bringup.txt"
  cmp -s "$OUT/golden.txt" "$OUT/$2.bringup.txt" || {
    echo "bring-up differs from golden ($2):"
    diff "$OUT/golden.txt" "$OUT/$2.bringup.txt" | head -20
    return 1
  }
}

# scenario <name> "<sim options>" <ctl steps...>: fresh emulator and candump per scenario.
scenario() {
  sc=$1
  simopts=$2
  shift 2
  log="$OUT/$sc.log"
  candump -L "$IF" > "$log" &
  cd_pid=$!
  sleep 0.3
  # shellcheck disable=SC2086
  "$BIN/edgegrasp-gripper-sim" --iface "$IF" --node 10 $simopts > "$OUT/$sc.sim.txt" 2>&1 &
  sim_pid=$!
  sleep 0.3
  if [ -n "${PRE_CTL:-}" ]; then $PRE_CTL; fi
  "$BIN/edgegrasp-gripper-ctl" --iface "$IF" --node 10 "$@" > "$OUT/$sc.ctl.txt" 2>&1
  ctl_rc=$?
  sleep 0.2
  kill "$sim_pid" 2> /dev/null
  wait "$sim_pid"
  kill "$cd_pid" 2> /dev/null
  wait "$cd_pid" 2> /dev/null
  if [ "$ctl_rc" -ne 0 ]; then
    echo "--- $sc: driver output"
    tail -15 "$OUT/$sc.ctl.txt"
    echo "--- $sc: emulator output"
    tail -5 "$OUT/$sc.sim.txt"
  fi
  check "$sc: driver steps" [ "$ctl_rc" -eq 0 ]
}

t_start=$(date +%s)

# 0. The SocketCAN backend's own tests on a second, otherwise idle interface (they flood it).
if [ -n "$IF2" ]; then
  EDGEGRASP_CAN_IFACE=$IF2 "$BIN/hal_socketcan_bus_test" --gtest_brief=1 > "$OUT/socketcan_test.txt" 2>&1
  rc=$?
  [ $rc -eq 0 ] || tail -30 "$OUT/socketcan_test.txt"
  check "socketcan backend tests on $IF2" [ $rc -eq 0 ]
  check "socketcan tests ran, not skipped" sh -c "! grep -q SKIPPED '$OUT/socketcan_test.txt'"
fi

# 1. A cansend/candump user, then bring-up, open, close on a 30 mm object, stale command, open.
user_sdo() {
  cansend "$IF" 60A#4000100000000000
  cansend "$IF" 60A#4018100100000000
  cansend "$IF" 60A#4000300000000000
  sleep 0.2
}
PRE_CTL=user_sdo scenario motion "--object-mm 30" \
  up open:0.060 wait:idle:5 expect-width:0.060 close:40 wait:holding:5 expect-width:0.030 \
  stale-open:0.050 open:0.050 wait:idle:5 expect-width:0.050
L="$OUT/motion.log"
check "motion: boot-up message" has "$L" 70A#00
check "motion: cansend SDO reads answered (device type, vendor id, abort no object)" \
  in_order "$L" 60A#4000100000000000 58A#4300100092010200 60A#4018100100000000 \
  58A#431810016A0E0000 60A#4000300000000000 58A#8000300000000206
check "motion: bring-up frames equal the golden sequence" bringup_golden "$L" motion
check "motion: heartbeats at 100 ms" sh -c "[ \$(awk '\$3 == \"70A#05\"' '$L' | wc -l) -ge 5 ]"
check "motion: open 60 mm with set-point handshake" in_order "$L" 20A#3F0060EA0000 20A#2F0060EA0000
check "motion: close sets 40 N (200 permille) then targets 0" \
  in_order "$L" 60A#2B726000C8000000 58A#6072600000000000 20A#3F0000000000 20A#2F0000000000
check "motion: object held at 30 mm (statusword bit 14, position 30000)" has "$L" 18A#374630750000
check "motion: stale grasp sent nothing (one open to 50 mm)" [ "$(count "$L" 20A#3F0050C30000)" -eq 1 ]
check "motion: no quick stop in the normal run" sh -c "! awk '{print \$3}' '$L' | grep -q '^20A#0200'"
unset PRE_CTL

# 2. Drive fault injected by a third node (SDO write to 0x2001): EMCY, quick stop, fault reset.
scenario drive-fault "" \
  up inject:60A#2B01200010230000 wait:fault:2 expect-fault:emergency reset wait:idle:3 \
  open:0.020 wait:idle:5 expect-width:0.020
L="$OUT/drive-fault.log"
check "drive-fault: EMCY 0x2310, quick stop, fault reset, EMCY reset, re-enable" \
  in_order "$L" 08A#1023010000000000 20A#020010270000 20A#800010270000 08A#0000000000000000 \
  20A#060010270000 20A#0F0010270000 20A#3F00204E0000

# 3. Heartbeat loss: the node goes silent; quick stop within 2 heartbeat periods (200 ms).
scenario heartbeat-loss "" \
  up sleep:0.5 inject:60A#2F02200001000000 wait:fault:2 expect-error:heartbeat-lost \
  expect-fault:communication-lost inject:60A#2F02200000000000 sleep:0.3 reset wait:idle:5
L="$OUT/heartbeat-loss.log"
ms=$(gap_ms "$L" '^70A#' 20A#020010270000)
echo "heartbeat-loss: quick stop ${ms} ms after the last heartbeat"
check "heartbeat-loss: quick stop within 200 ms of the last heartbeat (was ${ms} ms)" \
  between "$ms" 141 200
check "heartbeat-loss: full bring-up again after the reset" [ "$(count "$L" 000#800A)" -eq 2 ]

# 4. SDO abort injected in the emulator: bring-up stops at 0x6081 with the abort code.
scenario sdo-abort "--sdo-abort-index 0x6081" \
  start wait:fault:3 expect-error:sdo-abort expect-fault:configuration
L="$OUT/sdo-abort.log"
check "sdo-abort: abort 0x08000020 on 0x6081 and the node never started" \
  sh -c "awk '{print \$3}' '$L' | grep -qx 58A#8081600020000008 && ! awk '{print \$3}' '$L' | grep -qx 000#010A"

# 5. Command watchdog: the drive is slowed to 1 count/s behind the driver's back.
scenario watchdog "" \
  up inject:60A#2381600001000000 sleep:0.05 open:0.011 wait:fault:4 expect-fault:motion-timeout
L="$OUT/watchdog.log"
check "watchdog: move to 11 mm quick-stopped" in_order "$L" 20A#3F00F82A0000 '20A#0200.*'

# 6. Node reset by another master: node-state change, then full bring-up recovers.
scenario node-reset "" \
  up inject:000#810A wait:fault:2 expect-error:node-state-changed reset wait:idle:5 \
  open:0.030 wait:idle:5 expect-width:0.030
L="$OUT/node-reset.log"
check "node-reset: two boot-ups, two bring-ups" \
  sh -c "[ \$(awk '\$3 == \"70A#00\"' '$L' | wc -l) -eq 2 ] && [ \$(awk '\$3 == \"000#800A\"' '$L' | wc -l) -eq 2 ]"

# 7. Timed faults from the emulator's command line: drive fault 0x4210 after 1.5 s.
scenario timed-fault "--drive-fault-after 1.5 --drive-fault-code 0x4210" \
  up wait:fault:5 expect-fault:emergency
check "timed-fault: EMCY 0x4210 on the bus" has "$OUT/timed-fault.log" 08A#1042010000000000

# 8. V4L2 capture against vivid when a device is given.
if [ -n "${HIL_V4L2_DEVICE:-}" ]; then
  EDGEGRASP_V4L2_DEVICE=$HIL_V4L2_DEVICE "$BIN/hal_v4l2_camera_test" --gtest_brief=1 > "$OUT/v4l2_test.txt" 2>&1
  rc=$?
  [ $rc -eq 0 ] || tail -30 "$OUT/v4l2_test.txt"
  grep '^v4l2:' "$OUT/v4l2_test.txt"
  check "v4l2 capture from $HIL_V4L2_DEVICE" [ $rc -eq 0 ]
  check "v4l2 device test ran, not skipped" sh -c "! grep -q SKIPPED '$OUT/v4l2_test.txt'"
fi

# 9. The robot loop: edge, emulator and the host's server (loop.sh; staged for the arm64 VM only).
if [ -n "${HIL_LOOP:-}" ]; then
  . "$HIL_LOOP/loop.sh"
fi

t_end=$(date +%s)
total=$((passed + failed))
echo "suite time: $((t_end - t_start)) s"
if [ "$failed" -eq 0 ] && [ "$total" -gt 0 ]; then
  echo "EDGEGRASP-HIL RESULT: PASS checks=$total"
  exit 0
fi
echo "EDGEGRASP-HIL RESULT: FAIL failed=$failed checks=$total"
exit 1
