#!/usr/bin/env bash
# deploy/container/Dockerfile without docker (none runs here): every COPY source exists in the
# build context (the repository root), every package an apt-get install names exists in the
# configured Debian 12 archive (apt-cache), the stages are Debian 12, and the image's command is
# the probe-only design of deploy/kubernetes.yaml.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd); src=$(cd "$here/../.." && pwd)
source "$here/lib.sh"
df=$src/deploy/container/Dockerfile
# Logical lines: join continuations.
lines() { sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$df" | grep -v '^\s*#'; }
copy_sources() {
  local bad=0 s
  while read -r s; do
    [ -e "$src/$s" ] && echo "ok $s" || { echo "missing COPY source: $s"; bad=1; }
  done < <(lines | grep -E '^COPY ' | grep -v -- '--from=' | sed -E 's/^COPY +//' | awk '{for (i = 1; i < NF; i++) print $i}')
  return $bad
}
apt_packages() {
  local want have p bad=0
  want=$(lines | grep -E 'apt-get install' | sed -E 's/.*apt-get install//; s/&&.*//' | tr ' ' '\n' |
         grep -E '^[a-z0-9][a-z0-9.+-]+$' | sort -u)
  # One apt-cache call for all (it is slow per call on a busy machine).
  have=$(apt-cache --no-all-versions show $want 2>/dev/null | sed -n 's/^Package: //p' | sort -u)
  for p in $want; do
    if grep -qx "$p" <<<"$have"; then echo "ok $p"; else echo "no such package: $p"; bad=1; fi
  done
  return $bad
}
bases() {
  grep -E '^ARG DEBIAN_RELEASE=bookworm$' "$df" && [ "$(grep -cE '^FROM debian:\$\{DEBIAN_RELEASE\}-slim AS ' "$df")" -eq 2 ]
}
entrypoint() {
  grep -F 'ENTRYPOINT ["/usr/bin/edgegrasp-server"]' "$df" &&
    grep -F '"--probe-host", "0.0.0.0", "--probe-port", "9465"' "$df" && grep -E '^USER [0-9]+:[0-9]+$' "$df"
}
check container-copy-sources copy_sources
check container-apt-packages apt_packages
check container-debian12-multistage bases
check container-entrypoint-probes entrypoint
summary
