#!/usr/bin/env bash
# Builds pcl_dss (every module the machine's libraries allow) and runs the whole test suite.
#   scripts/build_and_test.sh [build-dir] [extra cmake args...]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
shift || true
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDSS_BUILD_TESTS=ON "$@"
cmake --build "$dir" -j"$jobs"
ctest --test-dir "$dir" -j"$jobs" --output-on-failure --timeout 900
