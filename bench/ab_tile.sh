#!/usr/bin/env bash
# v3 (DSS_TSDF_TILE=0) / v5 (warp tiles) A/B from build-gpu-prebuilt on the device, then the TSDF GPU tests.
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
OUT=${OUT:-/tmp/ab_tile_out}; mkdir -p "$OUT"
P=$ROOT/build-gpu-prebuilt
[ -e /work/main ] || { mkdir -p /work && ln -s "$ROOT" /work/main; }
LP=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64
for m in cudnn cublas cuda_runtime; do
  d=$(python3 -c "import nvidia.$m as x; print(list(x.__path__)[0])" 2>/dev/null) && [ -d "$d/lib" ] && LP=$LP:$d/lib
done
export LD_LIBRARY_PATH=$LP${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
echo "=== $(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)"
cuobjdump -res-usage "$P/dss_bench" 2>/dev/null | grep -E "Function|REG" | paste - - | grep -i kernel | \
  sed -E 's/.*(tsdf[A-Za-z]*Kernel[^ ]*).*(REG:[0-9]+ STACK:[0-9]+ SHARED:[0-9]+ LOCAL:[0-9]+).*/\1 \2/' | cut -c1-120
F=${FILTER:-'TSDFCuda(Boxes/2000/([01]/50|0/35|0/25)/0|Scene/0/0/50/0)/'}
for round in 1 2; do
  for mode in DSS_TSDF_TILE=0 default ${MODES:-}; do
    ( [ $mode = default ] || for kv in ${mode//,/ }; do export "$kv"; done
      timeout 90 "$P/dss_bench" --benchmark_filter="$F" --benchmark_repetitions=3 \
        --benchmark_report_aggregates_only=true 2>&1 | grep -E '^BM_.*median|rror' | sed "s/^/$mode /" | \
        sed -E 's/iterations:[0-9]+\/manual_time_median//; s/ +[0-9.]+ ms +[0-9]+ / /' )
  done
done | tee "$OUT/ab.txt"
timeout 200 "$P/test_features_cuda" >"$OUT/test_cuda.log" 2>&1
echo "test_features_cuda (default search) rc=$?"
grep -E "^\[  (FAILED|PASSED|SKIPPED) |Failure|max abs|Expected|Which is" "$OUT/test_cuda.log" | head -30
timeout 100 "$P/test_features_core" >"$OUT/test_core.log" 2>&1
echo "test_features_core rc=$? $(grep -E '^\[  (PASSED|FAILED)' "$OUT/test_core.log" | head -3)"
if [ "${MEMCHECK:-1}" = 1 ] && command -v compute-sanitizer >/dev/null; then
  timeout 200 compute-sanitizer --tool memcheck "$P/test_features_cuda" --gtest_filter='*SceneAndBoxes*' \
    >"$OUT/memcheck.log" 2>&1
  echo "memcheck rc=$? $(grep 'ERROR SUMMARY' "$OUT/memcheck.log" | tail -1)"
fi
