#!/usr/bin/env bash
# Builds the release preset and runs every Google Benchmark binary; each prints its ratios.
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
