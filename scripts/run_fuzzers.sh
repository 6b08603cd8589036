#!/usr/bin/env bash
# Runs every fuzz target of a fuzz build over its corpus (fuzz/corpus/<name>/), then fuzzes each for N seconds.
#   scripts/run_fuzzers.sh <fuzz-build-dir> [seconds-each=20]
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1
secs=${2:-20}
n=0
for f in "$dir"/fuzz/fuzz_*; do
  [ -x "$f" ] || continue
  name=$(basename "$f")
  corpus=fuzz/corpus/${name#fuzz_}
  work=$(mktemp -d)
  [ -d "$corpus" ] && cp -r "$corpus"/. "$work"/
  echo "fuzz: $name over $(ls "$work" | wc -l) corpus files, then ${secs}s"
  "$f" -max_total_time="$secs" -rss_limit_mb=4096 -timeout=10 -print_final_stats=0 "$work" >"$work.log" 2>&1 ||
    { tail -40 "$work.log"; echo "fuzz: $name FAILED"; exit 1; }
  rm -rf "$work" "$work.log"
  n=$((n + 1))
done
echo "fuzz: $n targets clean"
