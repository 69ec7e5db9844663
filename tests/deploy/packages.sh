#!/usr/bin/env bash
# Checks the .deb files in DEB_DIR (scripts/package.sh makes them):
#   contents   dpkg-deb --contents: exact list of (mode, owner, path) = tests/deploy/expected/
#   info       Package, Architecture, Depends, conffiles
#   elf        every ELF file is for the package's architecture
#   lintian    no errors (deploy/PACKAGING.md, "lintian", explains the warnings left)
#   apt        apt-get --simulate install of the package with its Depends, per architecture
#   smoke      from dpkg -x: the server from its shipped config and models answers /readyz 200;
#              the arm64 edge under qemu-aarch64 sends frames over TLS that are answered
#   systemd    tests/deploy/systemd.sh on the units and binaries as packaged
#   tests/deploy/packages.sh DEB_DIR
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
source "$here/lib.sh"
debs=$(cd "${1:?usage: packages.sh DEB_DIR}" && pwd)
version=${EDGEGRASP_VERSION:-0.1.0}
work=$(mktemp -d /tmp/edgegrasp-pkgcheck.XXXXXX)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; rm -rf "$work"; }
trap cleanup EXIT

deb_of() { ls "$debs/$1_${version}_$2.deb" 2>/dev/null; }
contents() {  # mode owner path, sorted; directories end in /
  dpkg-deb --contents "$1" | awk '{ p = $6; for (i = 7; i <= NF; i++) p = p " " $i; print $1, $2, p }' | sort -k3
}
check_contents() {
  local deb=$1 exp=$2
  diff -u "$exp" <(contents "$deb")
}
field() { dpkg-deb --field "$1" "$2"; }
check_info() {  # deb pkg arch depends-regexps...
  local deb=$1 pkg=$2 arch=$3; shift 3
  dpkg-deb --info "$deb"
  [ "$(field "$deb" Package)" = "$pkg" ] || { echo "Package is not $pkg"; return 1; }
  [ "$(field "$deb" Architecture)" = "$arch" ] || { echo "Architecture is not $arch"; return 1; }
  [ "$(field "$deb" Version)" = "$version" ] || { echo "Version is not $version"; return 1; }
  if [ "$arch" = all ]; then  # else edgegrasp-edge:arm64 could not depend on it
    [ "$(field "$deb" Multi-Arch)" = foreign ] || { echo "Multi-Arch is not foreign"; return 1; }
  fi
  local dep; dep=$(field "$deb" Depends)
  for re in "$@"; do
    grep -Eq "$re" <<<"$dep" || { echo "Depends ($dep) lacks $re"; return 1; }
  done
  # conffiles: exactly deploy/debian/PKG/conffiles, or none
  local want=""; [ -f "$src/deploy/debian/$pkg/conffiles" ] && want=$(cat "$src/deploy/debian/$pkg/conffiles")
  local have; have=$(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles 2>/dev/null || true)
  [ "$have" = "$want" ] || { echo "conffiles: '$have' != '$want'"; return 1; }
}
check_elf() {  # deb arch
  local deb=$1 arch=$2 d="$work/elf-$(basename "$1")" n=0 want flags
  mkdir -p "$d"; dpkg-deb -x "$deb" "$d"
  case $arch in
    amd64) want="Advanced Micro Devices X86-64" ;;
    arm64) want="AArch64" ;;
    armhf) want="ARM" ;;
  esac
  while IFS= read -r -d '' f; do
    [ "$(head -c4 "$f" | od -An -c | tr -d ' ')" = "177ELF" ] || continue
    n=$((n + 1))
    local m; m=$(readelf -h "$f" | sed -n 's/^ *Machine: *//p')
    [ "$m" = "$want" ] || { echo "$f: $m, want $want"; return 1; }
    if [ "$arch" = armhf ]; then
      readelf -h "$f" | grep -q "hard-float ABI" || { echo "$f: not hard-float"; return 1; }
    fi
    readelf -S "$f" | grep -q '\.debug_info' && { echo "$f: not stripped"; return 1; }
    echo "ok $f: $m"
  done < <(find "$d" -type f -print0)
  if [ "$arch" = all ]; then [ $n -eq 0 ]; else [ $n -gt 0 ]; fi
}
check_lintian() {
  lintian --fail-on error --display-level '>=warning' --no-tag-display-limit "$1"
}
check_apt() {  # debs... : simulate installing them (local files) with their Depends
  apt-get -o Debug::NoLocking=1 --simulate --no-install-recommends install "$@"
}

# ---- per package ---------------------------------------------------------------------------
declare -A depre=(
  [edgegrasp-server]='libc6 \(>=|libtorch|libssl3|libopencv-dnn|edgegrasp-models-server \(= '"$version"'\)|edgegrasp-models-edge \(= '"$version"'\)'
  [edgegrasp-edge]='libc6 \(>=|libssl3|libstdc\+\+6|edgegrasp-models-edge \(= '"$version"'\)'
  [edgegrasp-models-edge]=''
  [edgegrasp-models-server]=''
)
for spec in edgegrasp-models-edge:all edgegrasp-models-server:all edgegrasp-server:amd64 \
            edgegrasp-edge:amd64 edgegrasp-edge:arm64 edgegrasp-edge:armhf; do
  pkg=${spec%:*}; arch=${spec#*:}; deb=$(deb_of "$pkg" "$arch")
  if [ -z "$deb" ]; then check "present-${pkg}_$arch" false; continue; fi
  IFS='|' read -r -a res <<<"${depre[$pkg]}"
  check "contents-${pkg}_$arch" check_contents "$deb" "$here/expected/${pkg}_$arch.contents"
  check "info-${pkg}_$arch" check_info "$deb" "$pkg" "$arch" "${res[@]}"
  check "elf-${pkg}_$arch" check_elf "$deb" "$arch"
  check "lintian-${pkg}_$arch" check_lintian "$deb"
  set -- "$deb"
  case $pkg in
    edgegrasp-server) set -- "$deb" "$(deb_of edgegrasp-models-edge all)" "$(deb_of edgegrasp-models-server all)" ;;
    edgegrasp-edge) set -- "$deb" "$(deb_of edgegrasp-models-edge all)" ;;
  esac
  check "apt-simulate-${pkg}_$arch" check_apt "$@"
done

# ---- from dpkg -x: units, server smoke, arm64 edge under qemu ---------------------------------
root=$work/root
mkdir -p "$root"
for d in "$debs"/edgegrasp-{server,models-edge,models-server}_*_{amd64,all}.deb "$(deb_of edgegrasp-edge amd64)"; do
  [ -f "$d" ] && dpkg-deb -x "$d" "$root"
done
check systemd-packaged bash "$here/systemd.sh" "$root"

"$src/scripts/make-certs.sh" "$work/pki" robot-1 >"$work/make-certs.log" 2>&1
# The shipped configs, with their absolute paths moved into the dpkg -x root and the temporary PKI.
relocate() {
  sed -e "s|/usr/share/edgegrasp|$root/usr/share/edgegrasp|g" \
      -e "s|/etc/edgegrasp/pki/device|$work/pki/devices/robot-1|g" \
      -e "s|/etc/edgegrasp/pki/allowlist.txt|$work/pki/allowlist.txt|g" \
      -e "s|/etc/edgegrasp/allowlist.txt|$work/pki/allowlist.txt|g" \
      -e "s|/etc/edgegrasp/pki|$work/pki|g" "$1"
}
server_smoke() {
  relocate "$root/etc/edgegrasp/edgegrasp-server.conf" >"$work/server.conf"
  "$root/usr/bin/edgegrasp-server" --config "$work/server.conf" --host 127.0.0.1 --port 0 \
      --metrics-port 0 --port-file "$work/ports" >"$work/server.log" 2>&1 &
  pids+=($!); echo "server pid $!"
  local i code
  for i in $(seq 1 120); do [ -s "$work/ports" ] && break; sleep 0.5; done
  [ -s "$work/ports" ] || { echo "no port file"; cat "$work/server.log"; return 1; }
  read -r port mport <"$work/ports"; echo "robots $port, metrics $mport"
  code=$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$mport/readyz")
  echo "/readyz $code"; [ "$code" = 200 ]
}
edge_smoke() {  # edge ARCH QEMU TRIPLE
  local arch=$1 qemu=$2 triple=$3 r="$work/edge-$1" deb
  deb=$(deb_of edgegrasp-edge "$arch"); [ -n "$deb" ] || { echo "no $arch edge package"; return 1; }
  [ -s "$work/ports" ] || { echo "no server"; return 1; }
  mkdir -p "$r"; dpkg-deb -x "$deb" "$r"; dpkg-deb -x "$(deb_of edgegrasp-models-edge all)" "$r"
  relocate "$r/etc/edgegrasp/edge.conf" | sed "s|$root/usr/share|$r/usr/share|g" >"$work/edge-$arch.conf"
  read -r port _ <"$work/ports"
  # -L: the cross libc; LD_LIBRARY_PATH: the multiarch libraries (libssl3:ARCH) outside it.
  timeout 60 "$qemu" -L "/usr/$triple" -E "LD_LIBRARY_PATH=/usr/$triple/lib:/usr/lib/$triple" \
      "$r/usr/bin/edgegrasp-edge" --config "$work/edge-$arch.conf" --host 127.0.0.1 --port "$port" \
      --frames 4 --scheme latent >"$work/edge-$arch.log" 2>&1
  local rc=$?; tail -n 3 "$work/edge-$arch.log"; echo "exit $rc"
  local answered; answered=$(sed -n 's/.*"event":"summary".*"answered":\([0-9]*\).*/\1/p' "$work/edge-$arch.log")
  [ $rc -eq 0 ] && [ "${answered:-0}" -ge 3 ]
}
check smoke-server-readyz server_smoke
check smoke-edge-arm64-qemu edge_smoke arm64 qemu-aarch64 aarch64-linux-gnu
check smoke-edge-armhf-qemu edge_smoke armhf qemu-arm arm-linux-gnueabihf
summary
