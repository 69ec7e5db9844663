#!/usr/bin/env bash
# The whole test suite, as `make test` runs it (and CI through .ci/run):
#   1. host: Debug build with ASan+UBSan and warnings as errors, every unit/e2e test (ctest)
#   2. aarch64 cross build, tests under qemu-aarch64 (default CPU, then Cortex-A53: no dotprod)
#   3. armhf cross build, tests under qemu-arm (default CPU, then Cortex-A9)
#   4. libFuzzer targets, FUZZ_SECONDS each (default 60)
#   5. hardware-in-loop: real SocketCAN on vcan inside a qemu-system VM (x86_64 and arm64)
#   6. package: the .deb packages built and checked, units verified, manifests validated
#   0. format: every C++ file is clang-format clean (.clang-format)
# Every stage runs; the script fails when any stage failed. STAGES="host fuzz" picks stages.
set -uo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh || exit 1

JOBS=${JOBS:-2}
# ccache keys on relative paths below the checkout, so a fresh clone elsewhere (CI) reuses objects.
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
FUZZ_SECONDS=${FUZZ_SECONDS:-60}
STAGES=${STAGES:-"format host aarch64 armhf fuzz hil package"}
declare -a results=()
failed=0

stage() {  # stage NAME COMMAND...
  local name=$1
  shift
  local t0=$SECONDS
  echo
  echo "=== stage $name ==="
  if "$@"; then
    results+=("$name: ok ($((SECONDS - t0)) s)")
  else
    results+=("$name: FAILED ($((SECONDS - t0)) s)")
    failed=1
  fi
}

build_and_test() {  # build_and_test PRESET [QEMU_CPU...]
  local preset=$1
  shift
  cmake --preset "$preset" >/dev/null || return 1
  cmake --build --preset "$preset" -j"$JOBS" || return 1
  ctest --preset "$preset" -j"$JOBS" || return 1
  local cpu
  for cpu in "$@"; do
    echo "--- $preset tests again under QEMU_CPU=$cpu"
    QEMU_CPU=$cpu ctest --preset "$preset" -j"$JOBS" || return 1
  done
}

hil() {
  [ -x tests/hil/run.sh ] || { echo "hil: tests/hil/run.sh missing" >&2; return 1; }
  # The VM runs optimised binaries (an ASan build would need its runtime and memory in the guest):
  # x86_64 from an edge-only release build made here, arm64 from the aarch64 stage's build.
  cmake --preset release -B build/hil-x86_64 -DEDGEGRASP_BUILD_SERVER=OFF >/dev/null || return 1
  [ -d build/aarch64 ] || cmake --preset aarch64 >/dev/null || return 1
  tests/hil/run.sh x86_64 build/hil-x86_64 && tests/hil/run.sh arm64 build/aarch64
}

format_check() {
  git ls-files -z '*.cpp' '*.hpp' '*.h' '*.cc' | xargs -0 clang-format --dry-run --Werror
}

for s in $STAGES; do
  case $s in
    format) stage format format_check ;;
    host) stage host build_and_test dev ;;
    aarch64) stage aarch64 build_and_test aarch64 cortex-a53 ;;
    armhf) stage armhf build_and_test armhf cortex-a9 ;;
    fuzz) stage fuzz scripts/fuzz.sh "$FUZZ_SECONDS" ;;
    hil) stage hil hil ;;
    package) stage package scripts/package.sh ;;
    *) echo "unknown stage $s" >&2; exit 2 ;;
  esac
done

echo
echo "=== summary (${SECONDS} s) ==="
printf '%s\n' "${results[@]}"
exit $failed
