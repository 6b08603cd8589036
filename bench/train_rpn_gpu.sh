#!/usr/bin/env bash
# One resumable chunk of RPN training on the device machine from prebuilt binaries (bench/build_prebuilt.sh with
# DSS_PREBUILT_TARGETS including dss_train), then the held-out evaluation of the result:
#   here:   put the last chunk's checkpoint and log (what came back in $OUT) into train_state/ (ignored by git)
#   device: carry ["build-gpu", "build-tsdf-benchdeps", "train_state"],
#           command: bash bench/train_rpn_gpu.sh <name> <spec> <iterations> <minutes> [eval scenes] [extra dss_train args]
# The chunk resumes from train_state/<name>.checkpoint.safetensors when it is there; --iterations is the target of
# the whole run (the same in every chunk: the learning-rate step sits at 2/3 of it). Everything that has to come
# back lands flat in $OUT (at most 8 files): the model folder's files prefixed <name>., the checkpoint, the log and
# the evaluation report.
set -u -o pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
name=${1:?name} spec=${2:?spec} iters=${3:?iterations} minutes=${4:?minutes} evaln=${5:-0}
shift $(( $# < 5 ? $# : 5 ))
OUT=${OUT:-/tmp/train_rpn_out}
mkdir -p "$OUT"
B=$ROOT/build-gpu
LP=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64
for m in cudnn cublas cuda_runtime; do
  d=$(python3 -c "import nvidia.$m as x; print(list(x.__path__)[0])" 2>/dev/null) && [ -d "$d/lib" ] && LP=$LP:$d/lib
done
export LD_LIBRARY_PATH=$LP${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
echo "=== $(nvidia-smi --query-gpu=name --format=csv,noheader | head -1), $(date -u +%FT%TZ), $(cat "$B/REVISION" 2>/dev/null)"
work=/tmp/train_$name
mkdir -p "$work"
resume=()
if ls train_state/"$name".checkpoint.safetensors* >/dev/null 2>&1; then
  cp train_state/"$name".checkpoint.safetensors* "$work"/
  [ -f train_state/"$name".log.jsonl ] && cp train_state/"$name".log.jsonl "$work"/
  resume=(--resume "$work/$name.checkpoint.safetensors")
fi
threads=$(( $(nproc) - 1 ))
"$B/dss_train" rpn --synthetic 20000 --seed 1 --spec "$spec" --device cuda --threads "$threads" \
  --iterations "$iters" --checkpoint-every 500 --max-minutes "$minutes" --progress-seconds 30 \
  --model-out "$work/$name" --checkpoint "$work/$name.checkpoint.safetensors" --log "$work/$name.log.jsonl" \
  "${resume[@]}" "$@" 2>&1 | tee "$OUT/$name.train.txt"
rc=${PIPESTATUS[0]}
echo "dss_train rc=$rc"
for f in model.json spec.json weights.safetensors; do [ -f "$work/$name/$f" ] && cp "$work/$name/$f" "$OUT/$name.$f"; done
cp "$work/$name".checkpoint.safetensors* "$work/$name.log.jsonl" "$OUT"/ 2>/dev/null
if [ "$evaln" -gt 0 ] && [ -f "$work/$name/model.json" ]; then
  "$B/dss_train" eval-rpn --model "$work/$name" --output "$OUT/$name.eval.json" --synthetic "$evaln" --seed 1000 \
    --device cuda --threads "$threads" --top 2000 300 --quiet
fi
ls -la "$OUT"
