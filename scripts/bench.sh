#!/usr/bin/env bash
# Builds the release preset and runs every Google Benchmark binary; each prints its ratios.
# UPLINK=1 also runs the shaped-uplink experiment (bench/uplink/run_uplink.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
scripts/bootstrap.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"${JOBS:-2}"
mapfile -t benches < <(find build/release/bench -type f -name 'bench_*' -perm -u+x | sort)
for b in "${benches[@]}"; do
  echo "== $b"
  "$b" ${BENCH_ARGS:-}
done
# The shaped-uplink experiment (root: network namespaces, tc, cgroups; ~40 min for the full grid):
# UPLINK=1 make bench, or bench/uplink/run_uplink.sh build/release directly.
if [ "${UPLINK:-0}" = 1 ]; then
  bench/uplink/run_uplink.sh build/release
fi
