#!/usr/bin/env bash
# The TSDF GPU run (device tool): build the CUDA TSDF with PCL/OpenCV/oneDNN off, run its GPU tests and benchmarks,
# log everything to $OUT, print a short table last.
#   here, once:   bash bench/pack_tsdf_benchdeps.sh        (google-benchmark + CLI11, which the device kit lacks)
#   device call:  carry [".device", "build-tsdf-benchdeps"], command: bash bench/run_tsdf_gpu.sh [--sanitize] [--ncu] [--quick]
# --quick (for a short device budget): bench/tsdf_gpu only, on every core, and the benchmarks once each, not 3 times.
# --no-cpu-bench: skip the TSDFCpu benchmarks on the device host's cores.
# --prebuilt DIR: no kit, no build; run the binaries of a bench/tsdf_gpu build made on the development machine
#   (here: CMAKE_PREFIX_PATH=$PWD/build-tsdf-benchdeps cmake -S bench/tsdf_gpu -B build-gpu-prebuilt -G Ninja
#   -DCMAKE_CUDA_ARCHITECTURES=90 && cmake --build build-gpu-prebuilt; carry it and build-tsdf-benchdeps). Implies --quick.
# Two builds run side by side: the official tree (-DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF -DDSS_WITH_ONEDNN=OFF,
# targets test_features_cuda/test_features_core: proves the CUDA half builds there) and bench/tsdf_gpu (features +
# its tests + a dss_bench of the features benchmarks only, so that no other module's CUDA code is compiled).
set -u -o pipefail
OUT=${OUT:-/tmp/tsdf_out}
mkdir -p "$OUT"
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
t0=$(date +%s)
PRE= QUICK=0 SANITIZE=0 NCU=0 CPUBENCH=1
while [ $# -gt 0 ]; do
  case $1 in
  --prebuilt) PRE=${2:?--prebuilt needs a folder}; QUICK=1; shift ;;
  --quick) QUICK=1 ;;
  --sanitize) SANITIZE=1 ;;
  --ncu) NCU=1 ;;
  --no-cpu-bench) CPUBENCH=0 ;;
  *) echo "run_tsdf_gpu.sh: unknown argument $1" >&2; exit 2 ;;
  esac
  shift
done
if [ -z "$PRE" ]; then
  source .device/setup.sh
else
  export PATH="$PATH:/usr/local/cuda/bin"
fi
DEPS=$ROOT/build-tsdf-benchdeps
export CMAKE_PREFIX_PATH="$DEPS${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export LD_LIBRARY_PATH="$DEPS/lib/x86_64-linux-gnu:${LD_LIBRARY_PATH:-}"
J=$(($(nproc) / 2))
[ $QUICK = 1 ] && J=$(nproc)
{
  date -u
  nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.sm,clocks.max.sm,clocks.mem,temperature.gpu,power.draw \
    --format=csv
  nvcc --version | tail -2
  c++ --version | head -1
  cmake --version | head -1
  echo "setup: $(($(date +%s) - t0)) s"
} 2>&1 | tee "$OUT/env.txt"

FLAGS="-G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90"
A=$ROOT/build-gpu-tsdf     # official tree
B=$ROOT/build-gpu-tsdf-min # bench/tsdf_gpu
if [ -n "$PRE" ]; then
  B=$(cd "$PRE" && pwd)
  (echo "--prebuilt: nothing built on the device" >"$OUT/build_official.log"; false) &
elif [ $QUICK = 1 ]; then
  (echo "--quick: official tree not built" >"$OUT/build_official.log"; false) &
else
(cmake -S "$ROOT" -B "$A" $FLAGS -DDSS_WITH_CUDA=ON -DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF -DDSS_WITH_ONEDNN=OFF \
   -DDSS_BUILD_TESTS=ON -DDSS_BUILD_SAMPLES=OFF -DDSS_BUILD_BENCHMARKS=OFF >"$OUT/build_official.log" 2>&1 &&
   cmake --build "$A" -j"$J" --target test_features_cuda test_features_core >>"$OUT/build_official.log" 2>&1) &
fi
pa=$!
if [ -n "$PRE" ]; then
  ([ -x "$B/test_features_cuda" ] && [ -x "$B/dss_bench" ] && echo "--prebuilt $B" >"$OUT/build_min.log") &
else
(cmake -S "$ROOT/bench/tsdf_gpu" -B "$B" $FLAGS >"$OUT/build_min.log" 2>&1 &&
   cmake --build "$B" -j"$J" >>"$OUT/build_min.log" 2>&1) &
fi
pb=$!
wait $pa && oka=1 || oka=0
wait $pb && okb=1 || okb=0
echo "build: official tree ok=$oka, bench/tsdf_gpu ok=$okb, $(($(date +%s) - t0)) s" | tee -a "$OUT/env.txt"
[ $oka = 1 ] || tail -30 "$OUT/build_official.log"
[ $okb = 1 ] || tail -30 "$OUT/build_min.log"
grep -hE "warning" "$OUT"/build_*.log | grep -E "features|tsdf" | sort -u | head -20

LIB=$(find "$B" -name tsdf_kernels.cu.o | head -1)
[ -n "$LIB" ] && cuobjdump --dump-resource-usage "$LIB" 2>&1 | grep -A1 -E "tsdfKernel|depthKeyKernel|offsetsKernel|gatherKernel" |
  grep -oE "(Function [^:]*|REG:[0-9]+|STACK:[0-9]+|SHARED:[0-9]+|LOCAL:[0-9]+)" | paste -sd' ' |
  sed 's/Function /\n/g' | tee -a "$OUT/env.txt"
echo
if [ $oka = 1 ]; then T=$A/test/features/test_features_cuda C=$A/test/features/test_features_core
else T=$B/test_features_cuda C=$B/test_features_core; fi
[ -x "$T" ] || { echo "no test binary"; exit 1; }
timeout 180 "$T" --gtest_output=xml:"$OUT/test_features_cuda.xml" >"$OUT/test_cuda.log" 2>&1
echo "test_features_cuda rc=$? ($T)" | tee -a "$OUT/env.txt"
grep -E "^\[  (FAILED|PASSED|SKIPPED) |Failure|max abs|error" "$OUT/test_cuda.log" | head -30
grep -oE 'name="[^"]*" .*max_abs_diff[^/]*' "$OUT/test_features_cuda.xml" | sed -E 's/ (status|result|time|timestamp|classname)="[^"]*"//g' |
  head -20
timeout 120 "$C" >"$OUT/test_core.log" 2>&1
echo "test_features_core rc=$? ($C): $(grep -E '^\[  (PASSED|FAILED)' "$OUT/test_core.log" | paste -sd' ')" |
  tee -a "$OUT/env.txt"
rm -f "$OUT/test_core.log"

BEN=$B/dss_bench
if [ -x "$BEN" ]; then
  REPS=3
  [ $QUICK = 1 ] && REPS=1
  "$BEN" --benchmark_filter='TSDFCuda' --benchmark_repetitions=$REPS --benchmark_report_aggregates_only=true \
    --benchmark_out="$OUT/bench_cuda.json" --benchmark_out_format=json >"$OUT/bench_cuda.txt" 2>&1
  echo "bench rc=$?"
  [ $CPUBENCH = 1 ] && OMP_NUM_THREADS=$(nproc) "$BEN" --benchmark_filter='TSDFCpu' >"$OUT/bench_cpu_device.txt" 2>&1
fi
if [ $SANITIZE = 1 ]; then
  timeout 75 compute-sanitizer --tool memcheck "$T" \
    --gtest_filter='*SceneAndBoxes*directional_float*:*InvalidInput*:*TwoThousand*:*TwoContexts*:*Consumer*' \
    >"$OUT/memcheck.log" 2>&1
  echo "memcheck rc=$?: $(grep -E 'ERROR SUMMARY' "$OUT/memcheck.log" | tail -1)" | tee -a "$OUT/env.txt"
  { echo "=== compute-sanitizer memcheck"; cat "$OUT/memcheck.log"; } >>"$OUT/test_cuda.log" && rm -f "$OUT/memcheck.log"
  # two TSDF contexts on two streams from two threads, and a consumer reading the result in stream order
  timeout 120 compute-sanitizer --tool racecheck "$T" \
    --gtest_filter='*TwoContextsOnTwoThreads*:*ConsumerOnTheSameStream*' >"$OUT/racecheck.log" 2>&1
  echo "racecheck rc=$?: $(grep -E 'RACECHECK SUMMARY|ERROR SUMMARY' "$OUT/racecheck.log" | tail -1)" |
    tee -a "$OUT/env.txt"
  { echo "=== compute-sanitizer racecheck"; cat "$OUT/racecheck.log"; } >>"$OUT/test_cuda.log" && rm -f "$OUT/racecheck.log"
fi
if [ $NCU = 1 ]; then
  timeout 150 ncu --kernel-name regex:tsdfKernel --launch-skip 2 --launch-count 1 --section SpeedOfLight \
    --section MemoryWorkloadAnalysis --section Occupancy --section LaunchStats --section WarpStateStats \
    --section SchedulerStats --section ComputeWorkloadAnalysis "$BEN" --benchmark_filter='BM_TSDFCudaBoxes/2000/0/0/3/' \
    >"$OUT/ncu.txt" 2>&1
  echo "ncu rc=$?"
fi
cat "$OUT"/build_official.log "$OUT"/build_min.log >"$OUT/builds.log" 2>/dev/null && rm -f "$OUT"/build_official.log "$OUT"/build_min.log
echo "total: $(($(date +%s) - t0)) s" | tee -a "$OUT/env.txt"
echo "=== GPU: $(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)"
grep -E "^BM_" "$OUT/bench_cuda.txt" | { [ $QUICK = 1 ] && cat || grep median; } | awk '{printf "%-40s %10s %s   %s\n", $1, $2, $3, $NF}'
grep -E "^BM_" "$OUT/bench_cpu_device.txt" 2>/dev/null | awk '{printf "device CPU: %-30s %10s %s\n", $1, $2, $3}'
