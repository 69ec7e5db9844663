#!/usr/bin/env bash
# Builds the libFuzzer targets (`fuzz` preset, clang + ASan/UBSan) and runs each for SECONDS,
# seeded from its data files. Prints one line per fuzzer with the executions reached.
# Usage: scripts/fuzz.sh [SECONDS] [FUZZER...]     (default 60 s, every fuzzer)
set -euo pipefail
cd "$(dirname "$0")/.."
export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=1
seconds=${1:-60}
shift || true
build=build/fuzz
# Convention: a fuzzer target is named after its source, tests/fuzz/<part>/fuzz_<name>.cpp.
mapfile -t targets < <(find tests/fuzz -name 'fuzz_*.cpp' -printf '%f\n' | sed 's/\.cpp$//' | sort)
if [ $# -gt 0 ]; then targets=("$@"); fi
cmake --preset fuzz >/dev/null
cmake --build "$build" -j2 --target "${targets[@]}" >"$build/build.log" 2>&1 ||
  { echo "fuzz: build failed" >&2; tail -30 "$build/build.log" >&2; exit 1; }

# Seed folders: tests/data/<fuzzer>/ by default; a few fuzzers read shared vectors.
declare -A SEEDS=(
  [fuzz_protocol_parser]=tests/data/protocol
)

status=0
for name in "${targets[@]}"; do
  bin=$(find "$build/tests/fuzz" -type f -name "$name" -perm -u+x | head -1)
  [ -n "$bin" ] || { echo "fuzz: $name was not built" >&2; exit 1; }
  corpus="$build/corpus/$name"
  mkdir -p "$corpus"
  src=${SEEDS[$name]:-tests/data/$name}
  if [ -d "$src" ]; then
    for f in "$src"/*; do
      [ -f "$f" ] || continue
      case "$f" in
        *.hex) # golden frames are hex text; a leading 0x00 byte picks "chunks of 1" in the fuzzer
          { printf '\x00'; xxd -r -p "$f"; } > "$corpus/seed-$(basename "$f" .hex)" ;;
        *) cp "$f" "$corpus/" ;;
      esac
    done
  fi
  log="$build/$name.log"
  if "$bin" "$corpus" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2048 \
       -timeout=10 -artifact_prefix="$build/$name-" >"$log" 2>&1; then
    execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
    echo "fuzz: $name passed: ${execs:-?} executions in ${seconds}s (corpus $(ls "$corpus" | wc -l) inputs)"
  else
    echo "fuzz: $name FAILED (see $log):" >&2
    tail -30 "$log" >&2
    status=1
  fi
done
exit $status
