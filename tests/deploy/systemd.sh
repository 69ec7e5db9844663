#!/usr/bin/env bash
# systemd-analyze verify (any output fails) and security (exposure budget) on deploy/systemd/.
# Runs against a scratch root (--root) holding the host's stock units, our units and stand-ins
# for the binaries, or against ROOT (a dpkg -x of the packages) when given.
#   tests/deploy/systemd.sh [ROOT]
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
source "$here/lib.sh"
# Exposure budget (systemd-analyze security, 0 = locked down .. 10 = unsandboxed), per unit:
# server 1.3, edge 1.7 (AF_CAN/INET, video devices), gripper-sim 1.1 when written. 2.0 each.
BUDGET=${SYSTEMD_EXPOSURE_BUDGET:-2.0}

root=$(mktemp -d /tmp/edgegrasp-units.XXXXXX)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root/usr/lib/systemd" "$root/etc/systemd/system" "$root/usr/bin"
cp -a /usr/lib/systemd/system "$root/usr/lib/systemd/"
ln -s usr/lib "$root/lib"
if [ -n "${1:-}" ]; then
  cp "$1"/lib/systemd/system/edgegrasp-*.service "$root/etc/systemd/system/"
  cp "$1"/usr/bin/edgegrasp-* "$root/usr/bin/"
else
  cp "$src"/deploy/systemd/*.service "$root/etc/systemd/system/"
  for b in edgegrasp-server edgegrasp-edge edgegrasp-gripper-sim; do
    printf '#!/bin/sh\n' >"$root/usr/bin/$b"; chmod 755 "$root/usr/bin/$b"
  done
fi

verify() {  # any output is a failure, not only a non-zero status
  local out; out=$(systemd-analyze verify --root="$root" "$1" 2>&1); local rc=$?
  printf '%s\n' "$out"; [ $rc -eq 0 ] && [ -z "$out" ]
}
security() {
  local out level
  out=$(systemd-analyze security --offline=yes --root="$root" --no-pager "$1" 2>&1)
  level=$(printf '%s\n' "$out" | sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p')
  printf '%s\n' "$out" | tail -n 3; echo "exposure $level, budget $BUDGET"
  [ -n "$level" ] && awk -v l="$level" -v b="$BUDGET" 'BEGIN { exit !(l <= b) }'
}
broken_rejected() {  # a unit with a typo'd key and a missing binary must make verify speak up
  sed 's/^ProtectSystem=strict/ProtectSytem=strict/' "$root/etc/systemd/system/edgegrasp-server.service" \
    >"$root/etc/systemd/system/edgegrasp-broken.service"
  expect_fail verify edgegrasp-broken.service
  local rc=$?; rm -f "$root/etc/systemd/system/edgegrasp-broken.service"; return $rc
}
for u in edgegrasp-server.service edgegrasp-edge.service edgegrasp-gripper-sim@vcan0.service; do
  n=${u%.service}; n=${n/@/-at-}
  check "systemd-verify-$n" verify "$u"
  check "systemd-security-$n" security "$u"
done
check systemd-verify-rejects-broken broken_rejected
summary
