#!/usr/bin/env bash
# Every test: the suite built with g++ (Release) and clang++ (warnings as errors both), the suite again under
# AddressSanitizer + UndefinedBehaviorSanitizer (Debug), and a short benchmark run so bench/ cannot rot
# (it asserts no speed).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
jobs="$(nproc)"
run_suite() {  # name, cmake args...
  local dir="$root/build-$1"; shift
  echo "== $(basename "$dir"): $*"
  cmake -S "$root" -B "$dir" -G Ninja "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
  (cd "$dir" && ctest --output-on-failure -j "$jobs")
}
run_suite gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=Release -DTSPACE_BUILD_BENCH=ON
run_suite clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  run_suite asan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DTSPACE_SANITIZE=ON
echo "== benchmark (short run, no assertion on speed)"
"$root/build-gcc/bench/tspace_bench" --benchmark_min_time=0.05 --benchmark_filter='memcpy|fast_area|flat'
