#!/bin/sh
# The CI training test of dss_train rpn (ctest dss_train.rpn_tiny_cpu): a tiny CPU configuration (models/rpn_tiny.json
# on a 0.2 m grid, quarter-size synthetic scenes). Trains 8 iterations straight and 4 + resume + 4, checks that the
# loss falls, that both runs end with byte-identical weights, that the model folder is complete, and that
# eval-rpn reports on it.
# usage: ci_train_test.sh <dss_train> <source dir> <work dir>
set -e
tool=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
common="--synthetic 3 --seed 3 --image-scale 0.25 --voxel-size 0.2 --min-density 312.5 --spec $src/models/rpn_tiny.json
  --device cpu --threads 1 --net-threads 2 --lr 0.01 --lr-step 6 --quiet"
$tool rpn $common --iterations 8 --checkpoint-every 4 --model-out "$work/straight"
$tool rpn $common --iterations 4 --model-out "$work/half" --checkpoint "$work/half.ckpt"
$tool rpn $common --iterations 8 --model-out "$work/resumed" --checkpoint "$work/resumed.ckpt" --resume "$work/half.ckpt" \
  --log "$work/half.log.jsonl"
for f in model.json spec.json weights.safetensors train_log.jsonl; do
  test -s "$work/resumed/$f" || { echo "missing $work/resumed/$f"; exit 1; }
done
cmp "$work/straight/weights.safetensors" "$work/resumed/weights.safetensors" || { echo "resume is not exact"; exit 1; }
test "$(wc -l < "$work/straight/train_log.jsonl")" -eq 8 || { echo "log of the straight run is not 8 lines"; exit 1; }
test "$(wc -l < "$work/resumed/train_log.jsonl")" -eq 8 || { echo "log of the resumed run is not 8 lines"; exit 1; }
grep -q '"commands"' "$work/resumed/model.json" || { echo "model.json records no commands"; exit 1; }
# mean loss of the first and of the last two iterations
losses=$(sed -n 's/.*"loss":\([-0-9.eE+]*\).*/\1/p' "$work/straight/train_log.jsonl")
echo "$losses" | awk 'NR<=2{a+=$1} NR>=7{b+=$1} END{printf "loss first %.4f last %.4f\n", a/2, b/2; exit !(b < a)}' ||
  { echo "the loss did not fall"; exit 1; }
# the held-out evaluation of the trained model (another seed's test split)
$tool eval-rpn --model "$work/straight" --output "$work/eval.json" --synthetic 2 --seed 1000 --image-scale 0.25 \
  --threads 1 --top 2000 300 --quiet >/dev/null
grep -q '"recall_25"' "$work/eval.json" && grep -q '"top": 300' "$work/eval.json" || { echo "eval-rpn wrote no report"; exit 1; }
echo "ci_train_test: ok"
