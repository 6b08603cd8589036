#!/usr/bin/env bash
# One device call, one card: this tree's GPU binaries against a baseline's, both built here (PCL, OpenCV and oneDNN
# off), then the GPU tests of this tree with compute-sanitizer. Build both with bench/build_prebuilt.sh:
#   here:   bench/build_prebuilt.sh build-gpu            # this tree
#           bench/build_prebuilt.sh build-gpu-base <rev>  # the baseline (a worktree of <rev>, same flags)
#           bench/pack_tsdf_benchdeps.sh                 # google-benchmark's shared library for the device
#   device: carry ["build-gpu", "build-gpu-base", "build-tsdf-benchdeps"], command: bash bench/ab_prebuilt.sh
# Environment: AB_FILTER (benchmark regex, default the RPN forward / train step and the TSDF scene / 2000 boxes),
# AB_ROUNDS (interleaved rounds, default 3), AB_TESTS=0 (skip the tests), AB_SANITIZE=0 (skip compute-sanitizer).
# Writes logs and bench_ab.txt under $OUT and prints the median table last.
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
OUT=${OUT:-/tmp/ab_prebuilt_out}
mkdir -p "$OUT"
NEW=$ROOT/build-gpu
BASE=$ROOT/build-gpu-base
LP=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64
for m in cudnn cublas cuda_runtime; do
  d=$(python3 -c "import nvidia.$m as x; print(list(x.__path__)[0])" 2>/dev/null) && [ -d "$d/lib" ] && LP=$LP:$d/lib
done
export LD_LIBRARY_PATH=$LP${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
export DSS_SOURCE_DIR=$ROOT # models/ and test data are looked up here, not where the binaries were configured
card=$(nvidia-smi --query-gpu=name --format=csv,noheader | head -1)
echo "=== $card, $(date -u +%FT%TZ), new $(cat "$NEW/REVISION" 2>/dev/null), base $(cat "$BASE/REVISION" 2>/dev/null)" | tee "$OUT/card.txt"
F=${AB_FILTER:-'BM_NetsCudaRpnForward/1/|BM_NetsCudaRpnTrainStep/1/|BM_TSDFCudaScene/0/0/0/3/|BM_TSDFCudaBoxes/2000/[01]/0/3/'}
ROUNDS=${AB_ROUNDS:-3}

if [ "${AB_TESTS:-1}" != 0 ]; then
  for t in test_gpu test_features_cuda test_nets_cuda; do
    b=$NEW/$t
    [ -x "$b" ] || { echo "missing $b"; continue; }
    n=$(basename "$t")
    timeout 300 "$b" >"$OUT/$n.log" 2>&1
    echo "$n rc=$? $(grep -E '^\[  (PASSED|FAILED) ' "$OUT/$n.log" | tr '\n' ' ')"
    grep -E '^\[  FAILED  \]' "$OUT/$n.log" | head -10
  done
  if [ "${AB_SANITIZE:-1}" != 0 ]; then
    for spec in "racecheck test_features_cuda *Context*:*Thread*:*Consumer*" \
                "racecheck test_nets_cuda *Context*:*Thread*" \
                "memcheck test_gpu -*Impossible*"; do
      set -- $spec
      b=$NEW/$2
      [ -x "$b" ] || continue
      log=$OUT/sanitize_$1_$(basename "$2").log
      timeout 240 compute-sanitizer --tool "$1" --error-exitcode 9 "$b" --gtest_filter="$3" >"$log" 2>&1
      echo "compute-sanitizer $1 $(basename "$2") ($3): rc=$? $(grep -E 'ERROR SUMMARY|RACECHECK SUMMARY' "$log" | tail -1)"
    done
  fi
fi

: >"$OUT/bench_ab.txt"
for r in $(seq 1 "$ROUNDS"); do
  for side in base new; do
    bin=$NEW/dss_bench
    [ $side = base ] && bin=$BASE/dss_bench
    [ -x "$bin" ] || continue
    timeout 200 "$bin" --benchmark_filter="$F" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
      2>>"$OUT/bench_stderr.log" | grep -E '_median' | sed "s/^/$side r$r /" | tee -a "$OUT/bench_ab.txt" >/dev/null
  done
done
echo "=== medians over rounds (ms), $card"
awk '{ key=$3; sub(/_median$/, "", key); v[$1" "key]=v[$1" "key]" "$4; keys[key]=1 }
     END { for (k in keys) { printf "%-60s base:%s | new:%s\n", k, v["base "k], v["new "k] } }' "$OUT/bench_ab.txt" | sort
