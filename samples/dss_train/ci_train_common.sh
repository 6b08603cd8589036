# What the CI training tests (ci_train_test.sh, ci_train_orn_test.sh) share, sourced by them.
# train_and_resume <tool> <command> <work dir> <training options...>: trains 8 iterations straight (checkpoints every
# 4) and 4 + resume + 4 into <work dir>/straight and <work dir>/resumed; fails unless the resumed model folder is
# complete, both runs end with byte-identical weights and 8-line logs, model.json records the commands, and the mean
# loss of the last two iterations is below that of the first two.
train_and_resume() {
  tool=$1
  cmd=$2
  work=$3
  shift 3
  $tool "$cmd" "$@" --iterations 8 --checkpoint-every 4 --model-out "$work/straight"
  $tool "$cmd" "$@" --iterations 4 --model-out "$work/half" --checkpoint "$work/half.ckpt"
  $tool "$cmd" "$@" --iterations 8 --model-out "$work/resumed" --checkpoint "$work/resumed.ckpt" \
    --resume "$work/half.ckpt" --log "$work/half.log.jsonl"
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
}
