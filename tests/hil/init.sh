#!/bin/sh
# /init of the HIL VM: mounts, loads the CAN (vivid, virtio-serial) modules, creates vcan0/vcan1,
# runs the suite, prints the result line and hands the verdict to qemu (isa-debug-exit on x86_64,
# semihosting on arm64), then powers off.
mount -t proc proc /proc
mount -t sysfs sysfs /sys
mount -t devtmpfs devtmpfs /dev
mkdir -p /dev/pts /tmp
mount -t devpts devpts /dev/pts
mount -t tmpfs tmpfs /tmp
exec < /dev/console > /dev/console 2>&1
echo  # firmware escape codes precede the first line
export PATH=/bin:/sbin:/hil/bin
ARCH=$(uname -m)
export LD_LIBRARY_PATH=/lib/$ARCH-linux-gnu:/lib
echo "hil-init: kernel $(uname -r) $ARCH, $(grep -c ^processor /proc/cpuinfo) cpu"

verdict() {
  rc=$1
  echo "hil-init: verdict rc=$rc"
  if [ "$ARCH" = x86_64 ]; then
    # isa-debug-exit at 0xf4: qemu exits with (rc << 1) | 1.
    printf "\\$(printf '%03o' "$rc")" | dd of=/dev/port bs=1 seek=244 count=1 2> /dev/null
  else
    /hil/exit-vm "$rc"
  fi
  poweroff -f
}

for m in $(cat /hil/modules.order); do
  insmod "/lib/modules/hil/$m" || echo "hil-init: insmod $m failed"
done
if ! ip link add dev vcan0 type vcan || ! ip link set vcan0 mtu 16 || ! ip link set up vcan0 ||
  ! ip link add dev vcan1 type vcan || ! ip link set up vcan1; then
  echo "EDGEGRASP-HIL RESULT: FAIL vcan could not be created"
  verdict 2
fi
if [ -f /hil/expect-vivid ]; then
  for d in /sys/class/video4linux/video*; do
    [ "$(cat "$d/name" 2> /dev/null)" = "vivid-000-vid-cap" ] && export HIL_V4L2_DEVICE=/dev/${d##*/}
  done
  export HIL_V4L2_DEVICE=${HIL_V4L2_DEVICE:-/dev/missing-vivid-capture}
fi
# The robot-loop test (tests/hil/loop.sh), when run.sh staged it (arm64).
[ -d /hil/loop ] && export HIL_LOOP=/hil/loop
sh /hil/suite.sh /hil/bin /hil/data /tmp/hil vcan0 vcan1
verdict $?
