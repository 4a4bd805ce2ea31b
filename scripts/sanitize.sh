#!/usr/bin/env bash
# Builds every handkin library, the handkin program and the whole test suite with
# AddressSanitizer + UndefinedBehaviorSanitizer (gcc, -O1 -g1, assertions on: Eigen's index and
# size checks are live) in build-asan/ and runs the whole test suite there with ctest.
# Any sanitizer report (memory error, leak, undefined behaviour) fails its test.
# Usage: bash scripts/sanitize.sh   (ASAN_BUILD_DIR=... to choose the build folder)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${ASAN_BUILD_DIR:-build-asan}
# -O1: fast enough to build on 2 cores and to run; -g1: file:line in the reports. No -DNDEBUG.
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Asan -DCMAKE_CXX_FLAGS_ASAN="-O1 -g1" \
  -DHANDKIN_SANITIZE=ON -DHANDKIN_BUILD_TESTS=ON -DHANDKIN_BUILD_BENCH=OFF
start=$(date +%s)
cmake --build "$BUILD_DIR" -j "$(nproc)"
echo "sanitize: build $(( $(date +%s) - start )) s"
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:abort_on_error=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
start=$(date +%s)
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
echo "sanitize: tests $(( $(date +%s) - start )) s"
