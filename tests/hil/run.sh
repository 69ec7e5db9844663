#!/usr/bin/env bash
# Hardware-in-the-loop suite on real SocketCAN (vcan): the gripper emulator and the driver as
# separate processes, candump recording the bus, checks on the log (tests/hil/suite.sh).
#
#   tests/hil/run.sh <x86_64|arm64> <build-dir>
#
# <build-dir> is a configured build of this repository for that architecture (x86_64: e.g.
# `cmake --preset release -B build/hal-release`; arm64: `cmake --preset aarch64 -B build/hal-aarch64`);
# the needed targets are built first (HIL_NO_BUILD=1 skips that).
# On a host with vcan (x86_64 only) the suite runs directly; otherwise (this machine's kernel has
# no CAN) it boots Debian's kernel in qemu-system with a busybox initramfs. Kernel, packages and the
# base initramfs are cached in build/hil-cache/<arch>/. A VM that cannot start, a missing verdict or
# any failed check fails the run (exit 1) with the serial log's tail; nothing is skipped.
# Environment: HIL_MODE=auto|vm|direct, HIL_TIMEOUT (s, default 600), HIL_NO_BUILD=1,
# HIL_ICOUNT (qemu -icount option, default shift=2,sleep=on; "off" = host clock).
#
# The robot-loop test (arm64 VM; tests/hil/loop.sh, HIL_LOOP_TEST=auto|on|off, auto = arm64 only):
# the aarch64 edgegrasp-edge with the emulator on vcan0 in the VM, and edgegrasp-server (x86_64,
# TLS 1.3, the shipped models) on this host, reached through a virtio-serial port carrying the TCP
# connections (tests/hil/vm_relay.c in the VM, tests/hil/loop_host.py here, which also kills and
# restarts the server when the VM asks). The server: $HIL_SERVER, else build/release's, else
# build/dev's edgegrasp-server (built first unless HIL_NO_BUILD=1; build/dev is configured and
# built when neither exists).
set -euo pipefail

die() {
  echo "hil: FAIL: $*" >&2
  exit 1
}
[ $# -eq 2 ] || die "usage: tests/hil/run.sh <x86_64|arm64> <build-dir>"
ARCH=$1
[ -d "$2" ] || die "build directory $2 does not exist (configure it first)"
BUILD=$(cd "$2" && pwd)
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
HIL=$ROOT/tests/hil
CACHE=$ROOT/build/hil-cache/$ARCH
OUT=$BUILD/hil-$ARCH
MODE=${HIL_MODE:-auto}
TIMEOUT=${HIL_TIMEOUT:-600}
TARGETS=(edgegrasp-gripper-sim edgegrasp-gripper-ctl hal_socketcan_bus_test hal_v4l2_camera_test)
LOOP_TEST=${HIL_LOOP_TEST:-auto}
case $LOOP_TEST in
  auto) if [ "$ARCH" = arm64 ]; then LOOP_TEST=on; else LOOP_TEST=off; fi ;;
  on) [ "$ARCH" = arm64 ] || die "HIL_LOOP_TEST=on: the robot-loop test runs in the arm64 VM only" ;;
  off) ;;
  *) die "HIL_LOOP_TEST must be auto, on or off" ;;
esac
[ "$LOOP_TEST" = on ] && TARGETS+=(edgegrasp-edge)
case $ARCH in
  x86_64) TRIPLE=x86_64-linux-gnu DEBARCH=amd64 MACHINE="X86-64" SYSLIB=(/lib/x86_64-linux-gnu /usr/lib/x86_64-linux-gnu) ;;
  arm64) TRIPLE=aarch64-linux-gnu DEBARCH=arm64 MACHINE="AArch64"
    # The cross toolchain's libc first; OpenSSL (libssl-dev:arm64) lives in the multiarch dir.
    SYSLIB=(/usr/aarch64-linux-gnu/lib /usr/lib/aarch64-linux-gnu) ;;
  *) die "unknown architecture '$ARCH' (x86_64 or arm64)" ;;
esac
T0=$(date +%s.%N)
elapsed() { awk -v a="$T0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
mkdir -p "$CACHE" "$OUT"

# --- the project's binaries ----------------------------------------------------------------------
if [ "${HIL_NO_BUILD:-0}" != 1 ]; then
  cmake --build "$BUILD" --target "${TARGETS[@]}" -j2 > "$OUT/build.log" 2>&1 ||
    { tail -30 "$OUT/build.log"; die "building ${TARGETS[*]} in $BUILD failed"; }
fi
declare -A BINS
for t in "${TARGETS[@]}"; do
  f=$(find "$BUILD" -type f -name "$t" -perm -u+x -not -path '*/CMakeFiles/*' -not -path "$OUT/*" | head -1)
  [ -n "$f" ] || die "$t not found in $BUILD"
  readelf -h "$f" | grep -q "Machine:.*$MACHINE" || die "$f is not an $ARCH binary (wrong build dir?)"
  BINS[$t]=$f
done
echo "hil: $ARCH binaries ready after $(elapsed) s"

# --- the robot-loop test's server (x86_64, this host) ---------------------------------------------
if [ "$LOOP_TEST" = on ]; then
  SERVER=${HIL_SERVER:-}
  if [ -z "$SERVER" ]; then
    SBUILD=""
    for d in release dev; do
      [ -x "$ROOT/build/$d/server/app/edgegrasp-server" ] && SBUILD=$ROOT/build/$d && break
    done
    if [ -z "$SBUILD" ]; then
      SBUILD=$ROOT/build/dev
      [ -f "$SBUILD/CMakeCache.txt" ] || (cd "$ROOT" && cmake --preset dev > "$OUT/server-configure.log" 2>&1) ||
        { tail -20 "$OUT/server-configure.log"; die "configuring build/dev for edgegrasp-server failed"; }
    fi
    if [ "${HIL_NO_BUILD:-0}" != 1 ]; then
      cmake --build "$SBUILD" --target edgegrasp-server -j2 > "$OUT/server-build.log" 2>&1 ||
        { tail -30 "$OUT/server-build.log"; die "building edgegrasp-server in $SBUILD failed"; }
    fi
    SERVER=$SBUILD/server/app/edgegrasp-server
  fi
  [ -x "$SERVER" ] || die "edgegrasp-server $SERVER not found"
  # A private copy: the build directory's binary may be relinked meanwhile (the test restarts it).
  LOOP_OUT=$OUT/loop
  rm -rf "$LOOP_OUT" && mkdir -p "$LOOP_OUT"
  cp "$SERVER" "$LOOP_OUT/edgegrasp-server"
  if ! readelf -h "$LOOP_OUT/edgegrasp-server" 2> /dev/null | grep -q "Machine:.*X86-64" ||
    [ ! -x "$LOOP_OUT/edgegrasp-server" ]; then
    die "$SERVER is not an x86_64 executable (being relinked?)"
  fi
  # The backend its build has: LibTorch (TorchScript decoders) when linked, else OpenCV DNN.
  case $(readelf -d "$SERVER") in *"Shared library: [libtorch"*) BACKEND=torch ;; *) BACKEND=opencv ;; esac
  echo "hil: robot-loop test with $SERVER (backend $BACKEND) after $(elapsed) s"
else
  echo "hil: robot-loop test not run on $ARCH (it runs in the arm64 VM: HIL_LOOP_TEST)"
fi

# --- direct mode: a host with vcan ---------------------------------------------------------------
host_vcan() {
  [ "$ARCH" = "$(uname -m)" ] || return 1
  for i in vcan0 vcan1; do
    ip link show "$i" > /dev/null 2>&1 ||
      { ip link add dev "$i" type vcan 2> /dev/null && ip link set up "$i"; } || return 1
  done
}
if [ "$MODE" = direct ] || { [ "$MODE" = auto ] && host_vcan; }; then
  host_vcan || die "HIL_MODE=direct but vcan0/vcan1 cannot be used on this host"
  echo "hil: host has vcan: running the suite directly on vcan0/vcan1"
  mkdir -p "$OUT/bin"
  for t in "${TARGETS[@]}"; do ln -sf "${BINS[$t]}" "$OUT/bin/$t"; done
  set +e
  sh "$HIL/suite.sh" "$OUT/bin" "$ROOT/tests/data/hal_hil" "$OUT/direct" vcan0 vcan1 | tee "$OUT/direct.log"
  rc=${PIPESTATUS[0]}
  set -e
  echo "hil: $ARCH direct run: $(elapsed) s"
  [ "$rc" -eq 0 ] && grep -q "EDGEGRASP-HIL RESULT: PASS" "$OUT/direct.log" || die "suite failed (log $OUT/direct.log)"
  exit 0
fi

# --- VM mode: kernel and packages (cached) ------------------------------------------------------
command -v "qemu-system-$([ "$ARCH" = arm64 ] && echo aarch64 || echo x86_64)" > /dev/null ||
  die "qemu-system for $ARCH is not installed (scripts/bootstrap.sh installs qemu-system-x86/-arm)"
APT_OPTS=()
if [ "$ARCH" = arm64 ]; then
  # A private apt state: the system's dpkg architectures stay untouched (see recipes/hil-vm.md).
  mkdir -p "$CACHE/apt/lists/partial" "$CACHE/apt/cache/archives/partial"
  APT_OPTS=(-o APT::Architecture=arm64 -o APT::Architectures::=arm64 -o "Dir::State::Lists=$CACHE/apt/lists"
    -o "Dir::Cache=$CACHE/apt/cache" -o Dir::State::status=/dev/null -o Debug::NoLocking=1)
fi
fetch() {  # fetch <package>: the .deb in $CACHE/debs
  mkdir -p "$CACHE/debs"
  ls "$CACHE/debs/$1"_*.deb > /dev/null 2>&1 && return 0
  (cd "$CACHE/debs" && apt-get -qq "${APT_OPTS[@]}" download "$1" 2>&1 | grep -v '^W: Download is performed unsandboxed' || true)
  ls "$CACHE/debs/$1"_*.deb > /dev/null 2>&1 || die "apt-get download $1 failed (no network or apt index?)"
}
# arm64 also needs virtio-mmio and virtio-serial for the robot-loop test's carriage.
KEXTRA=()
[ "$ARCH" = arm64 ] && KEXTRA=('./lib/modules/*/kernel/drivers/virtio/virtio_mmio.ko'
  './lib/modules/*/kernel/drivers/char/virtio_console.ko')
if [ ! -f "$CACHE/kernel/vmlinuz" ] ||
  { [ "$ARCH" = arm64 ] && [ -z "$(find "$CACHE/kernel" -name virtio_console.ko 2> /dev/null)" ]; }; then
  echo "hil: fetching Debian's $DEBARCH kernel into $CACHE (first run, or modules missing)"
  if [ "$ARCH" = arm64 ] && ! ls "$CACHE/apt/lists/"*_Packages* > /dev/null 2>&1; then
    apt-get -qq "${APT_OPTS[@]}" update || die "apt-get update (arm64 private state) failed"
  fi
  KPKG=$(apt-cache "${APT_OPTS[@]}" depends "linux-image-$DEBARCH" | awk '/Depends: linux-image-/ { print $2; exit }')
  [ -n "$KPKG" ] || die "cannot resolve linux-image-$DEBARCH to a kernel package"
  fetch "$KPKG"
  rm -rf "$CACHE/kernel.tmp" && mkdir -p "$CACHE/kernel.tmp"
  dpkg-deb --fsys-tarfile "$CACHE/debs/${KPKG}"_*.deb | tar -x -C "$CACHE/kernel.tmp" --wildcards \
    './boot/vmlinuz-*' './lib/modules/*/kernel/net/can/*' './lib/modules/*/kernel/drivers/net/can/*' \
    './lib/modules/*/kernel/drivers/media/*' "${KEXTRA[@]}" || die "extracting $KPKG failed"
  mv "$CACHE/kernel.tmp/boot/"vmlinuz-* "$CACHE/kernel.tmp/vmlinuz"
  rm -rf "$CACHE/kernel" && mv "$CACHE/kernel.tmp" "$CACHE/kernel"
fi
MODDIR=$(ls -d "$CACHE/kernel/lib/modules/"*)

# Module load order from each module's "depends=" (the .deb has no modules.dep).
ORDER=()
resolve() {
  local m=$1 f deps d
  for d in "${ORDER[@]:-}"; do [ "$d" = "$m" ] && return 0; done
  f=$(find "$MODDIR" \( -name "$m.ko" -o -name "$m.ko.xz" -o -name "${m//_/-}.ko" -o -name "${m//-/_}.ko" \) | head -1)
  [ -n "$f" ] || die "module $m is not in the kernel package"
  deps=$(grep -a -o 'depends=[^[:cntrl:]]*' "$f" | head -1 | cut -d= -f2 | tr , ' ')
  for d in $deps; do resolve "$d"; done
  ORDER+=("$m")
  MODFILES+=("$f")
}
MODFILES=()
MODULES=(can-dev vcan can can-raw vivid)
[ "$ARCH" = arm64 ] && MODULES+=(virtio_mmio virtio_console)
for m in "${MODULES[@]}"; do resolve "$m"; done

# Shared libraries of an ELF, walked through NEEDED from the target's library dirs.
copy_libs() {  # copy_libs <staging> <elf...>
  local stage=$1 f lib p interp
  shift
  local queue=("$@")
  while [ ${#queue[@]} -gt 0 ]; do
    f=${queue[0]}
    queue=("${queue[@]:1}")
    interp=$(readelf -l "$f" 2> /dev/null | sed -n 's/.*Requesting program interpreter: \(.*\)]/\1/p')
    if [ -n "$interp" ] && [ ! -e "$stage$interp" ]; then
      p=$(for d in "${SYSLIB[@]}"; do [ -e "$d/$(basename "$interp")" ] && echo "$d/$(basename "$interp")" && break; done)
      [ -n "$p" ] || die "loader $interp for $f not found"
      mkdir -p "$stage$(dirname "$interp")"
      cp -L "$p" "$stage$interp"
    fi
    for lib in $(readelf -d "$f" 2> /dev/null | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p'); do
      [ -e "$stage/lib/$TRIPLE/$lib" ] && continue
      p=$(for d in "${SYSLIB[@]}"; do [ -e "$d/$lib" ] && echo "$d/$lib" && break; done)
      [ -n "$p" ] || die "library $lib (needed by $f) not found in ${SYSLIB[*]}"
      mkdir -p "$stage/lib/$TRIPLE"
      cp -L "$p" "$stage/lib/$TRIPLE/$lib"
      queue+=("$p")
    done
  done
}

# --- base initramfs (cached): busybox, can-utils, kernel modules ---------------------------------
BASE=$CACHE/base.cpio.gz
if [ ! -f "$BASE" ] || [ "$HIL/run.sh" -nt "$BASE" ]; then
  echo "hil: building the base initramfs"
  S=$CACHE/base.staging
  rm -rf "$S" && mkdir -p "$S"/{bin,sbin,proc,sys,dev,tmp,lib/modules/hil,hil}
  if [ "$ARCH" = x86_64 ]; then
    BUSYBOX=/bin/busybox CANDUMP=$(command -v candump) CANSEND=$(command -v cansend)
  else
    for p in busybox-static can-utils; do fetch "$p"; done
    rm -rf "$CACHE/pkgs" && mkdir -p "$CACHE/pkgs"
    for p in busybox-static can-utils; do dpkg -x "$CACHE/debs/$p"_*.deb "$CACHE/pkgs"; done
    BUSYBOX=$CACHE/pkgs/bin/busybox CANDUMP=$CACHE/pkgs/usr/bin/candump CANSEND=$CACHE/pkgs/usr/bin/cansend
  fi
  [ -x "$BUSYBOX" ] && [ -x "$CANDUMP" ] && [ -x "$CANSEND" ] ||
    die "busybox-static and can-utils are needed (scripts/bootstrap.sh)"
  cp "$BUSYBOX" "$S/bin/busybox"
  # The applet list of the host's busybox (the same Debian version as the arm64 one).
  for a in $(/bin/busybox --list); do [ "$a" = busybox ] || ln -s busybox "$S/bin/$a"; done
  cp "$CANDUMP" "$CANSEND" "$S/bin/"
  copy_libs "$S" "$S/bin/candump" "$S/bin/cansend"
  : > "$S/hil/modules.order"
  for f in "${MODFILES[@]}"; do
    cp "$f" "$S/lib/modules/hil/"
    basename "$f" >> "$S/hil/modules.order"
  done
  touch "$S/hil/expect-vivid"
  (cd "$S" && find . | LC_ALL=C sort | /bin/busybox cpio -o -H newc -R 0:0 2> /dev/null | gzip -1 > "$BASE.tmp") ||
    die "cpio of the base initramfs failed"
  mv "$BASE.tmp" "$BASE"
fi
echo "hil: kernel and base initramfs ready after $(elapsed) s"

# --- the project's part of the initramfs (rebuilt every run) ------------------------------------
S=$OUT/staging
rm -rf "$S" && mkdir -p "$S/hil/bin" "$S/hil/data"
for t in "${TARGETS[@]}"; do cp "${BINS[$t]}" "$S/hil/bin/"; done
copy_libs "$S" "$S"/hil/bin/*
cp "$HIL/suite.sh" "$S/hil/suite.sh"
cp "$ROOT/tests/data/hal_hil/"* "$S/hil/data/"
cp "$HIL/init.sh" "$S/init"
chmod +x "$S/init"
if [ "$ARCH" = arm64 ]; then
  EXIT_BIN=$CACHE/exit-vm
  if [ ! -x "$EXIT_BIN" ] || [ "$HIL/semihost_exit.c" -nt "$EXIT_BIN" ]; then
    aarch64-linux-gnu-gcc -static -nostdlib -ffreestanding -fno-stack-protector -O2 \
      -o "$EXIT_BIN" "$HIL/semihost_exit.c" || die "building the semihosting exit helper failed"
  fi
  cp "$EXIT_BIN" "$S/hil/exit-vm"
fi
if [ "$LOOP_TEST" = on ]; then
  RELAY_BIN=$CACHE/hil-relay
  if [ ! -x "$RELAY_BIN" ] || [ "$HIL/vm_relay.c" -nt "$RELAY_BIN" ]; then
    aarch64-linux-gnu-gcc -static -O2 -Wall -Wextra -o "$RELAY_BIN" "$HIL/vm_relay.c" ||
      die "building the VM's relay (tests/hil/vm_relay.c) failed"
  fi
  # A fresh PKI (made before the VM boots: the guest's clock starts from the host's).
  "$ROOT/scripts/make-certs.sh" "$LOOP_OUT/pki" robot-1 > "$LOOP_OUT/make-certs.log" 2>&1 ||
    { cat "$LOOP_OUT/make-certs.log"; die "scripts/make-certs.sh failed"; }
  L=$S/hil/loop
  mkdir -p "$L/models" "$L/pki/devices"
  cp "$HIL/loop.sh" "$RELAY_BIN" "$L/"
  cp "$ROOT/models/codec/encoder_1.egm" "$L/models/"
  cp "$ROOT/edge_fw/app/config/sim_camera.json" "$ROOT/models/codec/grasp_accuracy/results.json" "$L/"
  cp "$LOOP_OUT/pki/ca.crt" "$L/pki/"
  cp "$LOOP_OUT/pki/devices/robot-1.crt" "$LOOP_OUT/pki/devices/robot-1.key" "$L/pki/devices/"
fi
(cd "$S" && find . | LC_ALL=C sort | /bin/busybox cpio -o -H newc -R 0:0 2> /dev/null | gzip -1 > "$OUT/tests.cpio.gz")
cat "$BASE" "$OUT/tests.cpio.gz" > "$OUT/initrd.gz"
echo "hil: initramfs $(du -k "$OUT/initrd.gz" | cut -f1) KiB after $(elapsed) s; booting $ARCH VM"

# --- boot --------------------------------------------------------------------------------------
LOG=$OUT/serial.log
if [ "$ARCH" = x86_64 ]; then
  QEMU=(qemu-system-x86_64 -accel tcg -cpu max -smp 1 -m 512 -nographic -no-reboot -nic none
    -device isa-debug-exit,iobase=0xf4,iosize=0x04 -kernel "$CACHE/kernel/vmlinuz"
    -initrd "$OUT/initrd.gz" -append "console=ttyS0 quiet panic=-1")
  PASS_RC=1  # (0 << 1) | 1
else
  QEMU=(qemu-system-aarch64 -M virt -accel tcg -cpu cortex-a57 -smp 1 -m 512 -nographic -no-reboot
    -nic none -semihosting-config enable=on,target=native,userspace=on
    -kernel "$CACHE/kernel/vmlinuz" -initrd "$OUT/initrd.gz" -append "console=ttyAMA0 quiet panic=-1")
  PASS_RC=0
fi
# Instruction counting: guest time advances with executed instructions (2^2 ns each, a 250 MIPS
# guest) instead of the host clock, so a loaded host slows the VM down without the guest seeing
# 100 ms gaps in its heartbeats. HIL_ICOUNT=off restores host-clock timing.
if [ "${HIL_ICOUNT:-shift=2,sleep=on}" != off ]; then QEMU+=(-icount "${HIL_ICOUNT:-shift=2,sleep=on}"); fi
HOST_PID=""
SOCK_DIR=""
stop_host() {
  if [ -n "$HOST_PID" ]; then
    kill -TERM "$HOST_PID" 2> /dev/null || true
    wait "$HOST_PID" 2> /dev/null || true
    HOST_PID=""
  fi
  [ -z "$SOCK_DIR" ] || rm -rf "$SOCK_DIR"
}
: > "$LOG"  # loop_host.py follows it from the start: no request of an earlier run
if [ "$LOOP_TEST" = on ]; then
  [ -x /usr/bin/python3 ] || die "the robot-loop test needs /usr/bin/python3 (HIL_LOOP_TEST=off skips it)"
  trap stop_host EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  # The UNIX socket's path must stay short (108 bytes): not under the build directory.
  SOCK_DIR=$(mktemp -d /tmp/edgegrasp-hil.XXXXXX)
  /usr/bin/python3 "$HIL/loop_host.py" --unix "$SOCK_DIR/link.sock" --serial-log "$LOG" \
    --work "$LOOP_OUT" --server "$LOOP_OUT/edgegrasp-server" --pki "$LOOP_OUT/pki" \
    --root "$ROOT" --backend "$BACKEND" > "$LOOP_OUT/loop-host.out" 2>&1 &
  HOST_PID=$!
  for _ in $(seq 100); do [ -S "$SOCK_DIR/link.sock" ] && break; sleep 0.1; done
  [ -S "$SOCK_DIR/link.sock" ] || { cat "$LOOP_OUT/loop-host.out"; die "tests/hil/loop_host.py did not start"; }
  # qemu connects as the client: the host end exists before the guest can write a byte.
  QEMU+=(-chardev "socket,id=link,path=$SOCK_DIR/link.sock" -device virtio-serial-device
    -device virtserialport,chardev=link,name=edgegrasp.link)
fi
TB=$(date +%s.%N)
set +e
timeout --foreground -k 5 "$TIMEOUT" "${QEMU[@]}" < /dev/null > "$LOG" 2>&1
qrc=$?
set -e
if [ "$LOOP_TEST" = on ]; then
  stop_host
  # The host's events, less the per-connection ones (in $LOOP_OUT/loop-host.log).
  sed 's/^/hil: host: /' "$LOOP_OUT/loop-host.log" 2> /dev/null |
    grep -v -E ' connection [0-9]+: (open|EOF|no server|connect:|reset|write:)' || true
fi
VM_S=$(awk -v a="$TB" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
tr -d '\r' < "$LOG" > "$LOG.txt"
grep -a -E '^(HIL-CHECK|heartbeat-loss|v4l2:|suite time|loop|grasp [0-9]|hil-relay: exit|hil-init:|EDGEGRASP-HIL)' "$LOG.txt" || true
echo "hil: $ARCH VM ran ${VM_S} s (qemu exit $qrc), total $(elapsed) s; serial log $LOG.txt"
if [ "$qrc" -eq 124 ] || [ "$qrc" -eq 137 ]; then
  tail -40 "$LOG.txt"
  die "the $ARCH VM did not finish within ${TIMEOUT} s"
fi
if ! grep -a -q "^EDGEGRASP-HIL RESULT: PASS" "$LOG.txt" || [ "$qrc" -ne "$PASS_RC" ]; then
  grep -a -q "hil-init:" "$LOG.txt" || { tail -40 "$LOG.txt"; die "the $ARCH VM did not start (no init output)"; }
  tail -60 "$LOG.txt"
  if [ "$LOOP_TEST" = on ]; then
    for f in "$LOOP_OUT"/server-*.log; do [ -f "$f" ] && { echo "--- $f"; tail -5 "$f"; }; done
  fi
  die "HIL suite on $ARCH failed (qemu exit $qrc, expected $PASS_RC)"
fi
echo "hil: $ARCH PASS"
