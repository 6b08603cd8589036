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
. "$(dirname "$0")/ci_train_common.sh"
train_and_resume "$tool" orn "$work" $common
grep -q '"box_regression"' "$work/resumed/model.json" || { echo "model.json has no normalisation"; exit 1; }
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
