#!/usr/bin/env bash
# The README's main job. Installs what is missing, builds the release preset and runs the demo.
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
scripts/bootstrap.sh
cmake --preset release >/dev/null
cmake --build --preset release -j"${JOBS:-2}" --target edgegrasp-proto
echo "== protocol round trip (every message type, random chunking)"
build/release/protocol/edgegrasp-proto "${SEED:-1}"
