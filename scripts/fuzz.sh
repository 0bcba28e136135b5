#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer for SECONDS each (default 30): builds build-fuzz with
# clang 14 (-DVOXMATCH_FUZZ=ON: library and targets under ASan + UBSan), then runs each
# fuzz/corpus/READER seed corpus through its target. A finding (crash, sanitizer report, an
# exception other than the readers' DataError/OptionError, a timeout or runaway memory) stops
# that target with its reproducer in build-fuzz/findings/READER/; the script then exits 1.
# Usage: scripts/fuzz.sh [SECONDS] [READER ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
build=build-fuzz
if ! command -v clang++-14 > /dev/null; then
  sudo=$(command -v sudo || true)
  $sudo apt-get install -y --no-install-recommends clang-14 libclang-rt-14-dev
fi
cmake -S . -B "$build" -DVOXMATCH_FUZZ=ON -DVOXMATCH_BUILD_TESTS=OFF \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 > /dev/null
cmake --build "$build" -j"$(nproc)" --target voxmatch_fuzzers
readers=("$@")
if [ ${#readers[@]} -eq 0 ]; then
  readers=($(ls fuzz/corpus | grep -v README))
fi
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=0
for reader in "${readers[@]}"; do
  corpus="$build/corpus/$reader"
  findings="$build/findings/$reader"
  mkdir -p "$corpus" "$findings"
  # The grown corpus stays in build-fuzz/corpus (the seeds in fuzz/corpus are not touched).
  if "$build/fuzz/fuzz_$reader" "$corpus" "fuzz/corpus/$reader" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$findings/" \
      -print_final_stats=1 > "$build/findings/$reader.log" 2>&1; then
    echo "$reader: $(grep -m1 -o 'stat::number_of_executed_units: [0-9]*' "$build/findings/$reader.log" | cut -d' ' -f2) inputs, no finding"
  else
    echo "$reader: FINDING, see $build/findings/$reader.log and $findings/"
    failed=1
  fi
done
exit $failed
