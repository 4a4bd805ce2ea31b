#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for SECONDS (default 60) on
# its working corpus build-fuzz/corpus/<target>/ (seeded from fuzz/corpus/<target>/, kept between
# runs) with the dictionary fuzz/dict/<target>.dict. A crash, a leak, undefined behaviour, an
# exception other than io::InputError, an input slower than 10 s or a 2 GB memory peak is a
# finding: the reproducer goes to build-fuzz/findings/<target>/ and the exit status is non-zero.
# Reproduce a finding: build-fuzz/fuzz/fuzz_<target> build-fuzz/findings/<target>/crash-...
# Usage: bash scripts/fuzz.sh [SECONDS]   (FUZZ_BUILD_DIR=... to choose the build folder)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
bash scripts/install-deps.sh
BUILD_DIR=${FUZZ_BUILD_DIR:-build-fuzz}
CXX=clang++ CC=clang cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHANDKIN_FUZZ=ON -DHANDKIN_BUILD_TESTS=OFF -DHANDKIN_BUILD_BENCH=OFF
cmake --build "$BUILD_DIR" -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for target in imu_csv recording_yaml model_yaml; do
  corpus="$BUILD_DIR/corpus/$target"
  findings="$BUILD_DIR/findings/$target"
  log="$BUILD_DIR/fuzz_$target.log"
  mkdir -p "$corpus" "$findings"
  cp fuzz/corpus/"$target"/* "$corpus/"
  echo "fuzz: $target for ${seconds} s ($(ls "$corpus" | wc -l) inputs in the corpus)"
  if "$BUILD_DIR/fuzz/fuzz_$target" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -dict="fuzz/dict/$target.dict" \
      -artifact_prefix="$findings/" "$corpus" > "$log" 2>&1; then
    { grep -E "^#[0-9]+[[:space:]]+(INITED|DONE)" "$log" || true; } | sed "s/^/fuzz: $target /"
    { grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$log" || true; } |
      sed "s/^/fuzz: $target /"
    echo "fuzz: $target no finding"
  else
    status=1
    echo "fuzz: $target FOUND A PROBLEM (log $log, reproducer in $findings/):"
    tail -n 60 "$log"
  fi
done
exit $status
