#!/usr/bin/env bash
# Every test: the suite built with g++ (Release, -O2) and clang++ (Release, -O3; warnings as errors both), with g++
# on the scalar code alone (TSPACE_NO_SIMD), the suite again under
# AddressSanitizer + UndefinedBehaviorSanitizer (Debug), and a short benchmark run so bench/ cannot rot
# (it asserts no speed; clang++ parses the benchmarks too). The width and MikkTSpace tests run once more built
# with -march=native. The encoders' rounding is checked once over every float. Each phase line says the time
# elapsed.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
jobs="$(nproc)"
phase() { echo "== [$((SECONDS / 60)) min $((SECONDS % 60)) s] $*"; }  # the elapsed time says where the run goes
run_suite() {  # name, cmake args...
  local dir="$root/build-$1"; shift
  phase "$(basename "$dir"): $*"
  cmake -S "$root" -B "$dir" -G Ninja "$@" >/dev/null
  cmake --build "$dir" -j "$jobs"
  (cd "$dir" && ctest --output-on-failure -j "$jobs")
}
# g++ at -O2 (the optimisation level issue 3 measures at, and where GCC's maybe-uninitialized analysis runs
# differently from -O3), clang++ at -O3.
run_suite gcc -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" -DTSPACE_BUILD_BENCH=ON
run_suite clang -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release
phase "clang++ -fsyntax-only: the benchmarks (the suites build them with g++ only)"
for bench in bench_tangents bench_encode bench_obj accuracy_vs_time; do
  clang++ -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Werror -I"$root/include" -I"$root/tests" \
    -DTSPACE_SOURCE_DIR="\"$root\"" "$root/bench/$bench.cpp"
done
# The portable scalar code (TSPACE_NO_SIMD: what a CPU without SSE2 runs), compiled nowhere else on x86-64.
run_suite scalar -DCMAKE_CXX_COMPILER=g++ -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O2 -DNDEBUG" \
  -DCMAKE_CXX_FLAGS=-DTSPACE_NO_SIMD -DTSPACE_BUILD_EXAMPLES=OFF
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  run_suite asan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DTSPACE_SANITIZE=ON
phase "ThreadSanitizer: mikktspace's parallel path (2 threads) and the threaded weld"
tsan="$root/build-tsan"; mkdir -p "$tsan"
clang++ -std=c++17 -O1 -g -fsanitize=thread -Wall -Wextra -Wpedantic -Werror -I"$root/include" -I"$root/tests" -I"$root/examples" \
  -DTSPACE_SOURCE_DIR="\"$root\"" -DTSPACE_TEST_DATA="\"$root/tests/data\"" \
  "$root/tests/main.cpp" "$root/tests/test_mikktspace.cpp" -ltinyobjloader -pthread -o "$tsan/mikktspace_tests"
TSAN_OPTIONS=halt_on_error=1 "$tsan/mikktspace_tests" -tc='*parallel path*,*weld:*,*thread counts*'
phase "-march=native (FMA where the CPU has it): the vector passes still give the scalar passes' bits"
# The suites above build for baseline x86-64, where no FMA can be formed. Engines often build with
# -march=x86-64-v3 or native, where compilers contract a * b + c unless told not to (TSPACE_EXACT_FP_BEGIN):
# the width comparisons and the MikkTSpace oracle tests must hold there too, with both compilers.
native="$root/build-native"; mkdir -p "$native"
for cxx in g++ clang++; do
  "$cxx" -std=gnu++17 -O2 -march=native -Wall -Wextra -Wpedantic -Werror -I"$root/include" -I"$root/tests" -I"$root/examples" \
    -DTSPACE_SOURCE_DIR="\"$root\"" -DTSPACE_TEST_DATA="\"$root/tests/data\"" \
    "$root/tests/main.cpp" "$root/tests/test_simd.cpp" "$root/tests/test_mikktspace.cpp" -ltinyobjloader -pthread -o "$native/tests-$cxx"
  "$native/tests-$cxx"
done
phase "exhaustive: the encoders' channel rounding over all 2^32 floats (about 15 s on two cores)"
g++ -std=c++17 -O2 -DNDEBUG -Wall -Wextra -Wpedantic -Werror -I"$root/include" -I"$root/tests" \
  "$root/tests/main.cpp" "$root/tests/exhaustive_rounding.cpp" -pthread -o "$native/exhaustive_rounding"
"$native/exhaustive_rounding"
phase "fuzzing: each libFuzzer target for ${TSPACE_FUZZ_SECONDS:-60} s under ASan + UBSan (any finding fails)"
cmake -S "$root" -B "$root/build-fuzz" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTSPACE_BUILD_FUZZ=ON -DTSPACE_BUILD_TESTS=OFF -DTSPACE_BUILD_CLI=OFF >/dev/null
cmake --build "$root/build-fuzz" -j "$jobs"
# The targets run side by side, one per core (each fuzzer is one thread); then each is judged.
declare -A fuzz_work fuzz_log
for target in generate obj_cli normalmap_cli; do
  fuzz_work[$target]="$(mktemp -d)"   # new inputs go here; the committed seed corpus is only read
  fuzz_log[$target]="$(mktemp)"
  # (The fuzzer's exit status is kept in a file, not left to set -e, so a finding is named before the run stops.)
  (cd "${fuzz_work[$target]}" && { "$root/build-fuzz/fuzz/fuzz_$target" -max_total_time="${TSPACE_FUZZ_SECONDS:-60}" \
     -print_final_stats=1 "${fuzz_work[$target]}" "$root/fuzz/corpus/$target" "$root/fuzz/regressions/$target" \
     > "${fuzz_log[$target]}" 2>&1 && echo 0 || echo $?; } > "${fuzz_work[$target]}.status") &
done
wait
for target in generate obj_cli normalmap_cli; do
  work="${fuzz_work[$target]}" log="${fuzz_log[$target]}"
  status="$(cat "$work.status")"
  echo "fuzz_$target:"
  tail -3 "$log"
  if [ "$status" -ne 0 ] || ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* >/dev/null 2>&1; then
    grep -m 1 -A 12 -E "^==[0-9]+==|ERROR|deadly signal" "$log" || true
    echo "fuzz_$target failed (status $status); the input to copy to fuzz/regressions/$target:"
    ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* 2>/dev/null || true
    exit 1
  fi
  rm -rf "$work" "$work.status" "$log"
done
phase "benchmarks (short runs so they cannot rot; no assertion on speed)"
"$root/build-gcc/bench/tspace_bench" --benchmark_min_time=0.05 --benchmark_filter='memcpy|fast_area|flat'
"$root/build-gcc/bench/tspace_bench_encode" --benchmark_min_time=0.01 --benchmark_filter='unorm8|oct16'
"$root/build-gcc/bench/tspace_bench_obj" --benchmark_min_time=0.01
bash "$root/tools/accuracy_vs_time.sh" --quick
phase "every test passed"
