#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# kerf's one entry point for people and CI.
#   ./dev.sh example   install missing Debian packages, build, run the fabrication job on the bundled example
#   ./dev.sh test      install missing Debian packages, build, run every test (what CI runs):
#                      the suite, then again under AddressSanitizer + UBSan, then each fuzzer for
#                      a short bounded run (30 s, fixed seed) under the sanitizers
#   ./dev.sh build     install missing Debian packages and build only
#   ./dev.sh bench     build and run the benchmarks (figures are ratios within one run)
#   ./dev.sh peers     build and write docs/benchmarks.md: the planar-map peers report (installs
#                      libgeos-dev too, for the GEOS peer)
set -euo pipefail
cd "$(dirname "$0")"

# Debian 12 packages the build needs (see README, "Dependencies").
PACKAGES=(cmake ninja-build g++ ccache pkg-config
          libpugixml-dev nlohmann-json3-dev libcli11-dev
          libgtest-dev libgmock-dev libbenchmark-dev
          libcgal-dev libgmp-dev libmpfr-dev libboost-dev
          clang libclang-rt-14-dev
          librsvg2-bin libpng-dev)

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

# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (clang), benchmarks off.
sanitized_tests() {
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKERF_BUILD_BENCHMARKS=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" "${launcher[@]}" >/dev/null
  cmake --build build-asan
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    # CgalReference: CGAL 5.5's arrangement iterators trip UBSan's downcast check in CGAL's own
    # headers; those tests run in the regular build above. Render: its work is librsvg's (the
    # corpus is read under the sanitizers by Corpus.*).
    ctest --test-dir build-asan --output-on-failure -j "$(nproc)" -E 'install.consumer|CgalReference|Render'
}

# Each fuzz target under libFuzzer + sanitizers for a bounded time, from the seed corpora, with a
# fixed seed so that CI runs are reproducible. New inputs go to a scratch folder, never the repo.
fuzz_runs() {
  local launcher=() seconds="${KERF_FUZZ_SECONDS:-30}"
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKERF_LIBFUZZER=ON \
    -DKERF_BUILD_TESTS=OFF -DKERF_BUILD_BENCHMARKS=OFF -DKERF_BUILD_APPS=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined" "${launcher[@]}" >/dev/null
  cmake --build build-fuzz
  local scratch t
  scratch=$(mktemp -d)
  local targets
  mapfile -t targets < build-fuzz/fuzz/targets.txt  # written by fuzz/CMakeLists.txt
  for t in "${targets[@]}"; do
    mkdir -p "$scratch/$t"
    local seeds=(fuzz/seeds tests/data)
    [ "$t" = offset_checks ] && seeds=(fuzz/seeds tests/data/regressions)
    [ "$t" = svg ] && [ -d ../shared/corpus/parser-resvg ] && seeds+=(../shared/corpus/parser-resvg)
    echo "dev.sh: fuzzing $t for ${seconds}s"
    (cd "$scratch" && "$OLDPWD/build-fuzz/fuzz/${t}_fuzz" -seed=1 -max_total_time="$seconds" -timeout=20 -report_slow_units=20 -rss_limit_mb=2048 \
      -artifact_prefix="$scratch/$t-" "$scratch/$t" "${seeds[@]/#/$OLDPWD/}" 2>&1 | tail -n 3)
    if ls "$scratch/$t-"* >/dev/null 2>&1; then
      echo "dev.sh: fuzzer $t found a failing input: $(ls "$scratch/$t-"*)" >&2
      return 1
    fi
  done
  rm -rf "$scratch"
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
    if command -v clang++ >/dev/null; then
      sanitized_tests
      fuzz_runs
    else
      echo "dev.sh: clang not found: sanitizer and fuzzer runs skipped" >&2
    fi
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
  peers)
    PACKAGES+=(libgeos-dev)  # the GEOS peer: optional for every other command
    ensure_packages
    build
    cmake -DBENCH=build/bench/planar_map_bench -DBEZIER=build/bench/bezier_peer_bench -DOUT=docs/benchmarks.md -P bench/peers.cmake
    ;;
  *)
    echo "usage: $0 [example|test|build|bench|peers]" >&2
    exit 2
    ;;
esac
