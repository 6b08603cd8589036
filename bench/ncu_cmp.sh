#!/usr/bin/env bash
# registers / spills of every TSDF kernel, then an ncu summary of the voxel kernel per mode (env settings in MODES).
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
OUT=${OUT:-/tmp/ncu_out}; mkdir -p "$OUT"
P=$ROOT/build-gpu-prebuilt
[ -e /work/main ] || { mkdir -p /work && ln -s "$ROOT" /work/main; }
export LD_LIBRARY_PATH=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
cuobjdump -res-usage "$P/dss_bench" 2>&1 | grep -A1 -E "Function .*tsdf[A-Za-z]*Kernel" | grep -v "^--" | paste - - | \
  sed -E 's/.*(tsdf[A-Za-z]*Kernel[^ ]{0,14}).*(REG:[0-9]+ STACK:[0-9]+ SHARED:[0-9]+ LOCAL:[0-9]+).*/\1 \2/'
for mode in ${MODES:-DSS_TSDF_TILE=0 DSS_TSDF_COLUMNS=0}; do
  ( [ $mode = default ] || export "$mode"
    timeout 150 ncu --kernel-name regex:'tsdf(Tile|Compact|Column)?Kernel' --launch-skip 3 --launch-count 1 \
      --section SpeedOfLight --section WarpStateStats --section InstructionStats --section MemoryWorkloadAnalysis \
      --section SchedulerStats --section Occupancy --section ComputeWorkloadAnalysis \
      --metrics smsp__sass_inst_executed_op_local_ld.sum,smsp__sass_inst_executed_op_local_st.sum,smsp__sass_inst_executed_op_global_ld.sum,smsp__pcsamp_warps_issue_stalled_long_scoreboard,smsp__pcsamp_warps_issue_stalled_lg_throttle,smsp__pcsamp_warps_issue_stalled_wait,smsp__pcsamp_warps_issue_stalled_math_pipe_throttle,smsp__pcsamp_warps_issue_stalled_short_scoreboard,smsp__pcsamp_warps_issue_stalled_no_instructions,smsp__pcsamp_warps_issue_stalled_branch_resolving,smsp__pcsamp_warps_issue_stalled_selected,smsp__pcsamp_warps_issue_stalled_not_selected,smsp__average_warp_latency_issue_stalled_long_scoreboard \
      "$P/dss_bench" --benchmark_filter="${NCU_FILTER:-BM_TSDFCudaBoxes/2000/0/50/0/}" >"$OUT/ncu.log" 2>&1
    echo "== $mode rc=$?"
    grep -E "Duration|Executed Instructions  |Avg. Active Threads|Not Predicated|Issue Slots Busy|Achieved Occupancy|Theoretical Occupancy|Registers Per|L1/TEX Hit|local_|global_ld|pcsamp|latency|No Eligible|Eligible Warps" "$OUT/ncu.log" | sed -E 's/ +/ /g' )
done
