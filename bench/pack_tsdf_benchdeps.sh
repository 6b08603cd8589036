#!/usr/bin/env bash
# Packs what the device kit (.device) lacks for the TSDF GPU run into build-tsdf-benchdeps/ (ignored by git, carried
# with the device call): google-benchmark 1.7.1 (Debian libbenchmark-dev, x86-64 shared library + CMake config) and
# CLI11 (header only, needed by the whole tree's configure when samples are on). Run here, once, before the call.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
D=$ROOT/build-tsdf-benchdeps
rm -rf "$D"
mkdir -p "$D/include" "$D/lib/x86_64-linux-gnu/cmake" "$D/share/cmake"
cp -r /usr/include/benchmark "$D/include/"
cp -a /usr/lib/x86_64-linux-gnu/libbenchmark.so* /usr/lib/x86_64-linux-gnu/libbenchmark_main.a \
  "$D/lib/x86_64-linux-gnu/"
cp -r /usr/lib/x86_64-linux-gnu/cmake/benchmark "$D/lib/x86_64-linux-gnu/cmake/"
cp -r /usr/include/CLI "$D/include/"
cp -r /usr/share/cmake/CLI11 "$D/share/cmake/"
du -sh "$D"
