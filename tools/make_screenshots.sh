#!/usr/bin/env bash
# The example's screenshots in docs/images: the lab's plane at t = 12 s from the GL renderer (Mesa llvmpipe
# through EGL surfaceless) and from the CPU reference, and the normal-mapped cow from GL at t = 0.
# tests/test_gl_frames.cpp checks that these files still match what the code renders.
# Usage: bash tools/make_screenshots.sh [BUILD_DIR]   (default build-gcc, as tools/test.sh makes it)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
exe="${1:-$root/build-gcc}/examples/normal_map_plane"
out="$root/docs/images"
mkdir -p "$out"
common=(--headless --time 12 --size 480x360)
"$exe" "${common[@]}" --scene "$root/examples/scenes/lab_plane.txt" --screenshot "$out/normal_map_plane_gl.png"
"$exe" "${common[@]}" --scene "$root/examples/scenes/lab_plane.txt" --renderer cpu --screenshot "$out/normal_map_plane_cpu.png"
"$exe" --headless --time 0 --size 480x360 --scene "$root/examples/scenes/spot_brick.txt" --screenshot "$out/spot_brick_gl.png"
ls -l "$out"
