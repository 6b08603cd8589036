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
. "$(dirname "$0")/ci_train_common.sh"
train_and_resume "$tool" rpn "$work" $common
# the held-out evaluation of the trained model (another seed's test split)
$tool eval-rpn --model "$work/straight" --output "$work/eval.json" --synthetic 2 --seed 1000 --image-scale 0.25 \
  --threads 1 --top 2000 300 --quiet >/dev/null
grep -q '"recall_25"' "$work/eval.json" && grep -q '"top": 300' "$work/eval.json" || { echo "eval-rpn wrote no report"; exit 1; }
echo "ci_train_test: ok"
