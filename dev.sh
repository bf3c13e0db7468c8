#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# kerf's one entry point for people and CI.
#   ./dev.sh example   install missing Debian packages, build, run the fabrication job on the bundled example
#   ./dev.sh test      install missing Debian packages, build, run every test (what CI runs)
#   ./dev.sh build     install missing Debian packages and build only
#   ./dev.sh bench     build and run the benchmarks (figures are ratios within one run)
set -euo pipefail
cd "$(dirname "$0")"

# Debian 12 packages the build needs (see README, "Dependencies").
PACKAGES=(cmake ninja-build g++ ccache pkg-config
          libpugixml-dev nlohmann-json3-dev libcli11-dev
          libgtest-dev libgmock-dev libbenchmark-dev
          libcgal-dev libgmp-dev libmpfr-dev libboost-dev)

ensure_packages() {
  local missing=() p
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "dev.sh: installing missing Debian packages: ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "dev.sh: need root or sudo to install ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" >/dev/null
  cmake --build build
}

case "${1:-example}" in
  example)
    ensure_packages
    build
    mkdir -p out
    ./build/kerf fab examples/fish.svg -o out --min-area 0.5
    ;;
  test)
    ensure_packages
    build
    ctest --test-dir build --output-on-failure -j "$(nproc)"
    ;;
  build)
    ensure_packages
    build
    ;;
  bench)
    ensure_packages
    build
    ./build/bench/flatten_bench
    ./build/bench/planar_map_bench
    ./build/bench/offset_bench
    ;;
  *)
    echo "usage: $0 [example|test|build|bench]" >&2
    exit 2
    ;;
esac
