#!/usr/bin/env bash
# nets-gpu: one device run of the CUDA backend of pcl_dss_nets. Runs the GPU-vs-CPU tests (test_nets_cuda), then the
# CUDA benchmarks of dss_bench (BM_NetsCuda*: RPN forward, RPN train step, single convolutions) with the cuDNN
# heuristics' first engine and with autotuning, then the same RPN in PyTorch as a reference point.
#
# Usage on the device machine, from the repository root (carry .device and .nets-gpu-dev):
#   source .device/setup.sh && bash bench/run_nets_gpu.sh [quick|full|torch|tests]
# quick: tests + the default benchmarks; full: also the autotuned tests, the tap-folding variants and autotuned RPN
# benchmarks (add DSS_TORCH_REF=1 for the PyTorch reference too); torch: quick + the PyTorch reference; tests: the
# tests alone (default and autotuned plans).
# Binaries: .nets-gpu-dev/bin/{test_nets_cuda,dss_bench} when they were built on the Debian machine with the device
# configuration (cmake -DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF -DDSS_WITH_ONEDNN=OFF -DCMAKE_CUDA_ARCHITECTURES=90)
# and start here; otherwise they are built here, with .nets-gpu-dev/prefix providing google-benchmark and CLI11
# (copied from Debian's libbenchmark-dev and libcli11-dev; .device provides Eigen, nlohmann-json and GoogleTest).
# Logs go to $OUT (default ./out-nets-gpu); the last lines printed are a short summary.
set -uo pipefail
MODE=${1:-full}
ROOT=$PWD
OUT=${OUT:-$ROOT/out-nets-gpu}
mkdir -p "$OUT"
DEV=$ROOT/.nets-gpu-dev
export CMAKE_PREFIX_PATH="$DEV/prefix${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
export LD_LIBRARY_PATH="$DEV/prefix/lib/x86_64-linux-gnu:/usr/local/cuda/lib64${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
# prebuilt binaries find models/ through the source folder they were configured in (bench/pack_nets_gpu_dev.sh
# records it in .nets-gpu-dev/bin/source_dir; $DSS_BUILT_SOURCE_DIRS names others): where it does not exist here it
# becomes a link to this checkout
for d in $(cat "$DEV/bin/source_dir" 2>/dev/null) ${DSS_BUILT_SOURCE_DIRS:-}; do
  [ -e "$d" ] || { mkdir -p "$(dirname "$d")" && ln -s "$ROOT" "$d"; }
done
{
  date -u
  nvidia-smi --query-gpu=name,memory.total,driver_version,clocks.max.sm,clocks.sm --format=csv
  nvcc --version | tail -1
  echo "CUDNN_ROOT=${CUDNN_ROOT:-}"
  grep -h "define CUDNN_M[AI][JN]OR \|define CUDNN_PATCHLEVEL " "${CUDNN_ROOT:-/usr/local/cuda}"/include/cudnn_version.h
} >"$OUT/env.txt" 2>&1
cat "$OUT/env.txt"

T=$DEV/bin/test_nets_cuda
BEN=$DEV/bin/dss_bench
if [ -x "$T" ] && [ -x "$BEN" ] && ! ldd "$T" "$BEN" | grep -q "not found" && "$T" --gtest_list_tests >/dev/null 2>&1; then
  echo "binaries: prebuilt (.nets-gpu-dev/bin)" | tee -a "$OUT/env.txt"
else
  echo "binaries: building here" | tee -a "$OUT/env.txt"
  ldd "$T" 2>&1 | grep "not found" | tee -a "$OUT/env.txt"
  BUILD=$ROOT/build-dev-nets-gpu
  t0=$(date +%s)
  {
    cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF \
      -DDSS_WITH_ONEDNN=OFF -DCMAKE_CUDA_ARCHITECTURES=90 -DDSS_BUILD_TESTS=ON -DDSS_BUILD_SAMPLES=ON \
      -DDSS_BUILD_BENCHMARKS=ON &&
      cmake --build "$BUILD" -j"$(nproc)" --target test_nets_cuda dss_bench
  } >"$OUT/build.log" 2>&1
  echo "build rc=$? in $(($(date +%s) - t0)) s"
  tail -5 "$OUT/build.log"
  T=$BUILD/test/nets/test_nets_cuda
  BEN=$BUILD/samples/dss_bench/dss_bench
fi

rc_test=-1
if [ -x "$T" ]; then
  t0=$(date +%s)
  timeout 240 "$T" >"$OUT/test_nets_cuda.log" 2>&1
  rc_test=$?
  echo "tests rc=$rc_test in $(($(date +%s) - t0)) s"
  grep -E "^\[  FAILED  \]|Failure$|Expected|Which is|error" "$OUT/test_nets_cuda.log" | head -40
  if [ "$MODE" = full ] || [ "$MODE" = tests ]; then # the autotuned plans must compute the same
    DSS_CUDNN_AUTOTUNE=8 timeout 120 "$T" --gtest_filter='*Conv*:*Rpn*:*SmallNet*' >"$OUT/test_tuned.log" 2>&1
    echo "tests (autotuned) rc=$?"
    grep -E "^\[  FAILED  \]|Failure$" "$OUT/test_tuned.log" | head -20
  fi
fi

rc_bench=-1
if [ -x "$BEN" ] && [ "$MODE" != tests ]; then
  bench () { # bench <log name> <timeout s> <filter> [VAR=value ...]
    local name=$1 limit=$2 filter=$3
    shift 3
    local t0=$(date +%s)
    env DSS_CUDNN_VERBOSE=1 "$@" timeout "$limit" "$BEN" --benchmark_filter="$filter" \
      --benchmark_counters_tabular=true >"$OUT/$name.log" 2>&1
    local rc=$?
    echo "bench $name rc=$rc in $(($(date +%s) - t0)) s"
    return $rc
  }
  # default: channels last for fp16 / bf16, NCDHW for fp32, the heuristics' first engine
  bench bench_default 200 'NetsCuda'
  rc_bench=$?
  if [ "$MODE" = full ]; then
    bench bench_fold0 60 'NetsCudaRpnForward/[12]' DSS_CUDA_CONV_FOLD=0
    bench bench_fold1 60 'NetsCudaRpnForward/[12]' DSS_CUDA_CONV_FOLD=1
    bench bench_tuned 150 'NetsCudaRpn.*/[12]' DSS_CUDNN_AUTOTUNE=8
  fi
fi
if [ "$MODE" = torch ] || { [ "$MODE" = full ] && [ -n "${DSS_TORCH_REF:-}" ]; }; then
  t0=$(date +%s)
  PYTHONUNBUFFERED=1 timeout 90 python3 "$ROOT/bench/nets_gpu_torch_ref.py" >"$OUT/torch_ref.log" 2>&1
  echo "torch reference rc=$? in $(($(date +%s) - t0)) s"
fi

echo "== summary: tests $rc_test, bench $rc_bench"
grep -hE "^\[  (PASSED|FAILED) |tests ran" "$OUT"/test_*.log 2>/dev/null | head -20
grep -hE "^\[(RpnForward|RpnTrainStep|conv|bbox)" "$OUT"/bench_*.log 2>/dev/null |
  sed -E 's/; test-phase.*//; s/; train.*//' | cut -c1-200
grep -h "torch" "$OUT/torch_ref.log" 2>/dev/null | cut -c1-160
