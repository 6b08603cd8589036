#!/usr/bin/env bash
# ncu (full set) of the TSDF voxel kernel on 2000 boxes for each DSS_TSDF_TILE value given (default: 0 and auto).
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
OUT=${OUT:-/tmp/ncu_out}; mkdir -p "$OUT"
P=$ROOT/build-gpu-prebuilt
[ -e /work/main ] || { mkdir -p /work && ln -s "$ROOT" /work/main; }
LP=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64
export LD_LIBRARY_PATH=$LP${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
for mode in ${MODES:-0 auto}; do
  if [ $mode = auto ]; then unset DSS_TSDF_TILE; else export DSS_TSDF_TILE=$mode; fi
  timeout 200 ncu --kernel-name regex:'tsdf(Tile)?Kernel' --launch-skip 3 --launch-count 1 --set full \
    "$P/dss_bench" --benchmark_filter="${NCU_FILTER:-BM_TSDFCudaBoxes/2000/0/50/0/}" >"$OUT/ncu_$mode.txt" 2>&1
  echo "ncu $mode rc=$?"
  grep -E "Duration|Executed Ipc A|Issue Slots Busy|Avg. Active Threads Per Warp|Avg. Not Predicated|Achieved Occupancy|Registers Per|L1/TEX Hit|L2 Hit|Mem Busy|Max Bandwidth|Memory Throughput|Executed Instructions  |Warp Cycles Per Issued|Compute \(SM\) Th" "$OUT/ncu_$mode.txt" | sed "s/^/$mode: /"
done
