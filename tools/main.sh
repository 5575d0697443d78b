#!/usr/bin/env bash
# The main job on the bundled default mesh: build the tspace CLI, compute tangents for data/spot.obj and
# print its inspect report.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cmake -S "$root" -B "$root/build-main" -G Ninja -DCMAKE_BUILD_TYPE=Release -DTSPACE_BUILD_TESTS=OFF >/dev/null
cmake --build "$root/build-main" --target tspace_cli
"$root/build-main/tspace" tangents "$root/data/spot.obj" -o "$root/build-main/spot.tangents.txt" --time
echo "tangents: $root/build-main/spot.tangents.txt ($(wc -l < "$root/build-main/spot.tangents.txt") corners)"
"$root/build-main/tspace" inspect "$root/data/spot.obj"
