#!/usr/bin/env bash
# A/B on the device from prebuilt binaries (bench/run_gpu_prebuilt.sh's build-gpu-prebuilt): the baseline
# build-gpu-prebuilt/dss_bench_base (a copy of main's dss_bench, same benchmark arguments) against this build's
# dss_bench, interleaved twice on the same card; then test_features_cuda, test_features_core and, with MEMCHECK=1,
# compute-sanitizer memcheck on the scene, 2000-box and encodings tests and racecheck on the two-context tests.
# F: the benchmark filter.
#   here:   git stash; cmake --build build-gpu-prebuilt; cp build-gpu-prebuilt/dss_bench{,_base}; git stash pop;
#           cmake --build build-gpu-prebuilt
#   device: carry ["build-gpu-prebuilt", "build-tsdf-benchdeps"], command: MEMCHECK=1 bash bench/ab_gpu.sh
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
OUT=${OUT:-/tmp/ab_out}; mkdir -p "$OUT"
. "$ROOT/bench/prebuilt_env.sh"
echo "=== $(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)"
F=${F:-'TSDFCudaBoxes/2000/[01]/0/3/|TSDFCudaBoxes/200/0/0/3/|TSDFCudaScene/0/0/0/3/|TSDFCudaBoxes/2000/0/0/0/'}
for b in base new base new; do
  bin=$P/dss_bench; [ $b = base ] && bin=$P/dss_bench_base
  [ -x "$bin" ] || continue
  timeout 100 "$bin" --benchmark_filter="$F" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true 2>&1 |
    grep -E '^BM_.*median' | awk -v b=$b '{print b, $1, $2, $3}'
done | tee "$OUT/ab.txt"
timeout 120 "$P/test_features_cuda" >"$OUT/test_cuda.log" 2>&1
echo "test_features_cuda rc=$? $(grep -E '^\[  (PASSED|FAILED) ' "$OUT/test_cuda.log" | tr '\n' ' ')"
grep -iE "max" "$OUT/test_cuda.log" | head -5
timeout 120 "$P/test_features_core" >"$OUT/test_core.log" 2>&1
echo "test_features_core rc=$? $(grep -E '^\[  (PASSED|FAILED) ' "$OUT/test_core.log" | tr '\n' ' ')"
if [ -n "${MEMCHECK:-}" ]; then
  timeout 150 compute-sanitizer --tool memcheck "$P/test_features_cuda" \
    --gtest_filter='*TwoThousand*:*SceneAndBoxes*directional_float*:*FullSize*' >"$OUT/memcheck.log" 2>&1
  echo "memcheck rc=$?: $(grep -E 'ERROR SUMMARY' "$OUT/memcheck.log" | tail -1)"
  timeout 120 compute-sanitizer --tool racecheck "$P/test_features_cuda" \
    --gtest_filter='*TwoContextsOnTwoThreads*:*ConsumerOnTheSameStream*' >"$OUT/racecheck.log" 2>&1
  echo "racecheck rc=$?: $(grep -E 'RACECHECK SUMMARY|ERROR SUMMARY' "$OUT/racecheck.log" | tail -1)"
fi
