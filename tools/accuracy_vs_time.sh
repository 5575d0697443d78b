#!/usr/bin/env bash
# Regenerates docs/accuracy-vs-time.md and docs/accuracy-vs-time.svg: every tspace method and weighting,
# Assimp, and the npm peers (MikkTSpace, meshoptimizer, three.js) on 10K/100K/1M-triangle parametric meshes
# and the real meshes. --quick: the 10K meshes and spot only, one repetition (what CI runs; it asserts no
# speed) and the output goes to build-bench/quick/ instead of docs/.
#   tools/accuracy_vs_time.sh [--quick]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
quick=""; reps=5; docs="$root/docs"; gb=(--benchmark_repetitions=3)
if [ "${1:-}" = "--quick" ]; then quick="--quick"; reps=1; docs="$root/build-bench/quick"; gb=(--benchmark_min_time=0.01); fi
mkdir -p "$docs"
cmake -S "$root" -B "$root/build-bench" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTSPACE_BUILD_BENCH=ON -DTSPACE_BUILD_TESTS=OFF >/dev/null
cmake --build "$root/build-bench" --target tspace_accuracy_vs_time tspace_bench_encode
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$root/build-bench/bench/tspace_accuracy_vs_time" $quick --dump "$work"
node "$root/tools/oracle/peers.mjs" "$work" "$reps"
"$root/build-bench/bench/tspace_accuracy_vs_time" $quick --peers "$work" --results "$work/results.tsv" "${gb[@]}" \
  --benchmark_format=console --benchmark_color=false > "$work/benchmark.log"
enc_time=0.5; [ -n "$quick" ] && enc_time=0.01
"$root/build-bench/bench/tspace_bench_encode" --benchmark_min_time="$enc_time" --benchmark_format=json > "$work/encodings.json"
cp "$work/results.tsv" "$docs/accuracy-vs-time.tsv"
cp "$work/encodings.json" "$docs/accuracy-vs-time-encodings.json"
python3 "$root/tools/plot_accuracy.py" "$work/results.tsv" "$docs" "tools/accuracy_vs_time.sh $quick"
