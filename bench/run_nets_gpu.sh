#!/usr/bin/env bash
# nets-gpu: one device run of the CUDA backend of pcl_dss_nets -- configure (no PCL / OpenCV / oneDNN, sm_90),
# build test_nets_cuda and dss_bench, run the GPU-vs-CPU tests, then the RPN / conv benchmarks.
# Usage on the device machine, from the repository root (carry .device and .nets-gpu-dev):
#   source .device/setup.sh && bash bench/run_nets_gpu.sh [benchmark filter]
# .nets-gpu-dev/prefix holds google-benchmark and CLI11 copied from this project's Debian machine (the GPU image
# has neither). Logs go to $OUT (default ./out-nets-gpu); the last lines printed are a short summary.
set -uo pipefail
OUT=${OUT:-$PWD/out-nets-gpu}
mkdir -p "$OUT"
FILTER=${1:-'Rpn|Conv3d'}
BUILD=${BUILD:-$PWD/build-dev-nets-gpu}
export CMAKE_PREFIX_PATH="$PWD/.nets-gpu-dev/prefix${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export LD_LIBRARY_PATH="$PWD/.nets-gpu-dev/prefix/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
{
  nvidia-smi --query-gpu=name,memory.total,driver_version,clocks.max.sm --format=csv
  nvcc --version | tail -1
  python3 -c 'import nvidia.cudnn, os; p = list(nvidia.cudnn.__path__)[0]; print("cudnn wheel", p)' 2>&1
  grep -h "define CUDNN_M[AI][JN]OR\|define CUDNN_PATCHLEVEL" "${CUDNN_ROOT:-/usr/local/cuda}"/include/cudnn_version.h 2>&1
} 2>&1 | tee "$OUT/env.txt"
t0=$(date +%s)
{
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF \
    -DDSS_WITH_ONEDNN=OFF -DCMAKE_CUDA_ARCHITECTURES=90 -DDSS_BUILD_TESTS=ON -DDSS_BUILD_SAMPLES=ON \
    -DDSS_BUILD_BENCHMARKS=ON ${DSS_EXTRA_CMAKE:-} &&
    cmake --build "$BUILD" -j"$(nproc)" --target test_nets_cuda dss_bench
} >"$OUT/build.log" 2>&1
rc_build=$?
echo "build rc=$rc_build in $(($(date +%s) - t0)) s"; tail -5 "$OUT/build.log"
rc_test=-1; rc_bench=-1
if [ -x "$BUILD/test/nets/test_nets_cuda" ]; then
  t0=$(date +%s)
  timeout 240 "$BUILD/test/nets/test_nets_cuda" 2>&1 | tee "$OUT/test_nets_cuda.log" | grep -E "^\[  (FAILED|PASSED|SKIPPED) |Failure|error" | head -60
  rc_test=${PIPESTATUS[0]}
  echo "tests rc=$rc_test in $(($(date +%s) - t0)) s"
fi
if [ -x "$BUILD/samples/dss_bench/dss_bench" ]; then
  t0=$(date +%s)
  timeout 300 "$BUILD/samples/dss_bench/dss_bench" --benchmark_filter="$FILTER" --benchmark_out="$OUT/bench.json" \
    --benchmark_out_format=json --benchmark_counters_tabular=true 2>&1 | tee "$OUT/bench.log"
  rc_bench=${PIPESTATUS[0]}
  echo "bench rc=$rc_bench in $(($(date +%s) - t0)) s"
fi
echo "== summary: build $rc_build, tests $rc_test, bench $rc_bench"
grep -E "^\[(Rpn|conv|bbox)" "$OUT/bench.log" 2>/dev/null
grep -E "^\[  (PASSED|FAILED) " "$OUT/test_nets_cuda.log" 2>/dev/null
