#!/bin/sh
# The CI training test of dss_train orn (test_nets DssTrainTool.TinyORNRunFallsAndResumesExactly): a tiny CPU
# configuration (models/orn_tiny_rgbd.json: 8^3 grids, the 32 x 24 image branch; quarter-size synthetic scenes; the
# fallback proposals) trained 8 iterations straight and 4 + resume + 4: the loss falls, both runs end with
# byte-identical weights, the model folder is complete; then the same with an RPN's proposals (a 2-iteration
# rpn_tiny model) for 2 iterations, and eval-orn on 2 held-out scenes (with and without the ablations).
# usage: ci_train_orn_test.sh <dss_train> <source dir> <work dir>
set -e
tool=$1
src=$2
work=$3
rm -rf "$work"
mkdir -p "$work"
common="--synthetic 3 --seed 3 --image-scale 0.25 --spec $src/models/orn_tiny_rgbd.json --proposals 64 --stats-images 3
  --device cpu --threads 1 --net-threads 2 --lr 0.01 --lr-step 6 --quiet"
$tool orn $common --iterations 8 --checkpoint-every 4 --model-out "$work/straight"
$tool orn $common --iterations 4 --model-out "$work/half" --checkpoint "$work/half.ckpt"
$tool orn $common --iterations 8 --model-out "$work/resumed" --checkpoint "$work/resumed.ckpt" --resume "$work/half.ckpt" \
  --log "$work/half.log.jsonl"
for f in model.json spec.json weights.safetensors train_log.jsonl; do
  test -s "$work/resumed/$f" || { echo "missing $work/resumed/$f"; exit 1; }
done
cmp "$work/straight/weights.safetensors" "$work/resumed/weights.safetensors" || { echo "resume is not exact"; exit 1; }
test "$(wc -l < "$work/straight/train_log.jsonl")" -eq 8 || { echo "log of the straight run is not 8 lines"; exit 1; }
test "$(wc -l < "$work/resumed/train_log.jsonl")" -eq 8 || { echo "log of the resumed run is not 8 lines"; exit 1; }
grep -q '"commands"' "$work/resumed/model.json" || { echo "model.json records no commands"; exit 1; }
grep -q '"box_regression"' "$work/resumed/model.json" || { echo "model.json has no normalisation"; exit 1; }
losses=$(sed -n 's/.*"loss":\([-0-9.eE+]*\).*/\1/p' "$work/straight/train_log.jsonl")
echo "$losses" | awk 'NR<=2{a+=$1} NR>=7{b+=$1} END{printf "loss first %.4f last %.4f\n", a/2, b/2; exit !(b < a)}' ||
  { echo "the loss did not fall"; exit 1; }
# on an RPN's proposals
$tool rpn --synthetic 2 --seed 3 --image-scale 0.25 --voxel-size 0.2 --min-density 312.5 \
  --spec "$src/models/rpn_tiny.json" --device cpu --threads 1 --net-threads 2 --iterations 2 --quiet --model-out "$work/rpn"
$tool orn $common --iterations 2 --rpn "$work/rpn" --model-out "$work/on_rpn"
test -s "$work/on_rpn/weights.safetensors" || { echo "no model trained on the RPN's proposals"; exit 1; }
grep -q '"proposals": "rpn"' "$work/on_rpn/model.json" || { echo "model.json does not name the RPN's proposals"; exit 1; }
# the held-out evaluation (another seed's test split), and its ablation switches
$tool eval-orn --model "$work/on_rpn" --rpn "$work/rpn" --output "$work/eval.json" --synthetic 2 --seed 1000 \
  --image-scale 0.25 --threads 1 --quiet >/dev/null
grep -q '"sunrgbd19"' "$work/eval.json" && grep -q '"votenet10"' "$work/eval.json" && grep -q '"iou": 0.5' "$work/eval.json" ||
  { echo "eval-orn wrote no report"; exit 1; }
$tool eval-orn --model "$work/on_rpn" --rpn "$work/rpn" --output "$work/eval_ablation.json" --synthetic 2 --seed 1000 \
  --image-scale 0.25 --threads 1 --no-box-regression --no-size-pruning --quiet >/dev/null
grep -q '"box_regression": false' "$work/eval_ablation.json" || { echo "eval-orn ignored --no-box-regression"; exit 1; }
echo "ci_train_orn_test: ok"
