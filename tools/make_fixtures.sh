#!/usr/bin/env bash
# Regenerates the oracle fixtures: the generated meshes (tools/make_fixtures.cpp) and, for every mesh in
# tests/data and data/, the reference MikkTSpace tangents NAME.mikk.txt from the npm package (node).
#   tools/make_fixtures.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build}"
(cd "$root/tools/oracle" && npm ci --silent --no-audit --no-fund)
cmake --build "$build" --target tspace_make_fixtures
"$build/tests/tspace_make_fixtures" "$root/tests/data"
for obj in "$root"/tests/data/*.obj "$root"/data/*.obj; do
  case "$(basename "$obj")" in spot_quadrangulated.obj) continue ;; esac  # quads: the oracle takes triangles
  ref="${obj%.obj}.mikk.txt"
  node "$root/tools/oracle/mikk_ref.mjs" "$obj" "$ref"
  echo "$ref"
done
