#!/usr/bin/env bash
# The TSDF engineer's GPU run (device tool): build the CUDA TSDF with PCL/OpenCV/oneDNN off, run its GPU tests and
# benchmarks, log everything to $OUT. Usage on the device: bash bench/run_tsdf_gpu.sh [--sanitize]
# carry: .device (GoogleTest, Eigen) and build-tsdf-benchdeps (google-benchmark 1.7.1 from Debian, see docs/tsdf.md).
set -u -o pipefail
OUT=${OUT:-/tmp/tsdf_out}
mkdir -p "$OUT"
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
source .device/setup.sh
DEPS=$ROOT/build-tsdf-benchdeps
export CMAKE_PREFIX_PATH="$DEPS:$CMAKE_PREFIX_PATH"
export LD_LIBRARY_PATH="$DEPS/lib/x86_64-linux-gnu:${LD_LIBRARY_PATH:-}"
J=$(nproc)
{
  date -u; nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv; nvcc --version | tail -2
  c++ --version | head -1; cmake --version | head -1
} 2>&1 | tee "$OUT/env.txt"

B=$ROOT/build-gpu-tsdf
targets="pcl_dss_features_core pcl_dss_features_cuda test_features_cuda test_features_core dss_bench"
ok=0
if cmake -S "$ROOT" -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDSS_WITH_CUDA=ON -DDSS_WITH_PCL=OFF \
     -DDSS_WITH_OPENCV=OFF -DDSS_WITH_ONEDNN=OFF -DDSS_BUILD_TESTS=ON -DDSS_BUILD_SAMPLES=ON \
     -DDSS_BUILD_BENCHMARKS=ON -DCMAKE_CUDA_ARCHITECTURES=90 >"$OUT/configure.log" 2>&1 &&
   cmake --build "$B" -j"$J" --target $targets >"$OUT/build.log" 2>&1; then
  ok=1; echo "build: whole tree (official configure)" | tee -a "$OUT/env.txt"
else
  echo "build: whole tree failed (see configure.log/build.log), falling back to bench/tsdf_gpu" | tee -a "$OUT/env.txt"
  tail -30 "$OUT/configure.log" "$OUT/build.log" 2>/dev/null | tail -40
  B=$ROOT/build-gpu-tsdf-min
  cmake -S "$ROOT/bench/tsdf_gpu" -B "$B" -G Ninja -DCMAKE_CUDA_ARCHITECTURES=90 >"$OUT/configure_min.log" 2>&1 &&
    cmake --build "$B" -j"$J" >"$OUT/build_min.log" 2>&1 && ok=1
  [ $ok = 1 ] || { tail -40 "$OUT/configure_min.log" "$OUT/build_min.log"; exit 1; }
fi
grep -E "warning" "$OUT"/build*.log | grep -E "features|tsdf" | head -20
T=$(find "$B" -name test_features_cuda -type f | head -1)
C=$(find "$B" -name test_features_core -type f | head -1)
BEN=$(find "$B" -name dss_bench -type f | head -1)
"$T" --gtest_output=xml:"$OUT/test_features_cuda.xml" 2>&1 | tee "$OUT/test_cuda.log" | tail -25
"$C" 2>&1 | tail -3 | tee "$OUT/test_core.log"
if [ "${1:-}" = "--sanitize" ]; then
  compute-sanitizer --tool memcheck "$T" --gtest_filter='*SceneAndBoxes*directional_float*:*InvalidInput*' 2>&1 |
    tail -15 | tee "$OUT/memcheck.log"
fi
"$BEN" --benchmark_filter='TSDFCuda' --benchmark_out="$OUT/bench_cuda.json" --benchmark_out_format=json 2>&1 |
  tee "$OUT/bench_cuda.txt"
