#!/usr/bin/env bash
# Snapshot for device runs that must not see other people's half-finished edits in a shared checkout: .devtree/
# (ignored through .git/info/exclude) = git HEAD + the working-tree versions of the files named as arguments.
# Then: run (carry [".device", "build-tsdf-benchdeps", ".devtree"]) with
#   ln -sfn ../.device .devtree/.device && ln -sfn ../build-tsdf-benchdeps .devtree/build-tsdf-benchdeps &&
#   cd .devtree && bash bench/run_tsdf_gpu.sh --sanitize
#   bash bench/mk_devtree.sh features/src/tsdf_kernel.h features/src/cuda/tsdf_kernels.cu ...
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
grep -qx '/.devtree/' .git/info/exclude 2>/dev/null || echo '/.devtree/' >>.git/info/exclude
rm -rf .devtree
mkdir .devtree
git archive HEAD | tar -x -C .devtree
for f in "$@"; do
  mkdir -p ".devtree/$(dirname "$f")"
  cp "$f" ".devtree/$f"
done
du -sh .devtree
