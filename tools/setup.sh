#!/usr/bin/env bash
# Installs everything tspace needs on a fresh Debian 12 machine (as root): compilers, CMake, the Debian
# packages of the libraries, and the npm packages of the test oracles (tools/oracle).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
packages=(cmake ninja-build g++ clang libclang-rt-14-dev
          libglm-dev doctest-dev libtinyobjloader-dev libtinygltf-dev libstb-dev zlib1g-dev pkg-config libbenchmark-dev
          libassimp-dev gnuplot-nox python3 locales
          libepoxy-dev libegl-dev libegl-mesa0 libgl1-mesa-dri libglfw3-dev xvfb xauth)
missing=()
for p in "${packages[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
(cd "$root/tools/oracle" && npm ci --silent --no-audit --no-fund)
