#!/usr/bin/env bash
# Builds the GPU binaries a device call runs (dss_bench, the GPU tests) here, with PCL, OpenCV and oneDNN off as on
# the device, for sm_90 (H100 / H200), in <folder>.build, and copies the executables alone into <folder> (what a
# device call carries: a few MB):
#   bench/build_prebuilt.sh <folder> [<git revision>]
# With a revision, a worktree of it beside the checkout (kept for the next build) is built: a baseline for
# bench/ab_prebuilt.sh, or this tree's HEAD while the working tree is being edited.
# Extra targets: DSS_PREBUILT_TARGETS (default: dss_bench test_gpu test_features_cuda test_nets_cuda).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dir=${1:?build folder}
rev=${2:-}
src=$ROOT
if [ -n "$rev" ]; then # a kept worktree beside the checkout, moved to the revision: later builds are incremental
  rev=$(git -C "$ROOT" rev-parse --verify "$rev^{commit}") # HEAD and branch names as this checkout sees them
  src=$(dirname "$ROOT")/.$(basename "$ROOT")-prebuilt-src
  [ -e "$src/.git" ] || git -C "$ROOT" worktree add -q --detach "$src" "$rev"
  git -C "$src" checkout -q --detach "$rev"
fi
case $dir in /*) ;; *) dir=$ROOT/$dir ;; esac
launcher=()
l=$(command -v jobslot || command -v ccache || true) # jobslot: ccache behind a machine-wide compile limit, where set up
[ -n "$l" ] && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER="$l" -DCMAKE_CUDA_COMPILER_LAUNCHER="$l")
b=$dir.build
# a build folder configured from another source tree (a revision's worktree) cannot be reused
if [ -f "$b/CMakeCache.txt" ] && ! grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$src" "$b/CMakeCache.txt"; then rm -rf "$b"; fi
mkdir -p "$b"
cmake -S "$src" -B "$b" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF \
  -DDSS_WITH_ONEDNN=OFF -DCMAKE_CUDA_ARCHITECTURES=90 "${launcher[@]}" >"$b/configure.log"
targets=${DSS_PREBUILT_TARGETS:-dss_bench test_gpu test_features_cuda test_nets_cuda}
avail=$(cmake --build "$b" --target help | sed -n 's/^\([A-Za-z0-9_]*\): .*/\1/p')
build=()
for t in $targets; do grep -qx "$t" <<<"$avail" && build+=("$t"); done
cmake --build "$b" -j"$(nproc)" --target "${build[@]}"
rm -rf "$dir"
mkdir -p "$dir"
for t in "${build[@]}"; do find "$b" -type f -name "$t" -perm -u+x -exec cp {} "$dir/" \; ; done
git -C "$src" rev-parse HEAD >"$dir/REVISION"
du -sh "$dir"/*
