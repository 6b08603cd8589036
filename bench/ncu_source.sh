#!/usr/bin/env bash
# ncu source view (build-gpu-prebuilt configured with -DCMAKE_CUDA_FLAGS=-lineinfo): per CUDA source line of the
# voxel kernel on 2000 boxes, instructions executed and warp stall samples, for each mode in MODES (env settings).
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
OUT=${OUT:-/tmp/ncu_out}; mkdir -p "$OUT"
P=$ROOT/build-gpu-prebuilt
[ -e /work/main ] || { mkdir -p /work && ln -s "$ROOT" /work/main; }
export LD_LIBRARY_PATH=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
for mode in ${MODES:-DSS_TSDF_TILE=0 default}; do
  ( [ $mode = default ] || export "$mode"
    timeout 200 ncu --kernel-name regex:'tsdf(Tile|Compact)?Kernel' --launch-skip 3 --launch-count 1 \
      --section SourceCounters --section WarpStateStats --section SpeedOfLight --section LaunchStats \
      --import-source yes -o "$OUT/rep_$mode" -f \
      "$P/dss_bench" --benchmark_filter="${NCU_FILTER:-BM_TSDFCudaBoxes/2000/0/25/0/}" >"$OUT/ncu_$mode.log" 2>&1
    echo "ncu $mode rc=$?"
    ncu -i "$OUT/rep_$mode.ncu-rep" --page source --csv --print-source cuda >"$OUT/src_$mode.csv" 2>&1
    echo "source csv rc=$? $(wc -l <"$OUT/src_$mode.csv") lines"
    ncu -i "$OUT/rep_$mode.ncu-rep" --page details | grep -E "Duration|Threads Per Warp|Executed Instructions  " )
done
