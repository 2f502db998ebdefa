#!/usr/bin/env bash
# Peak memory of the pooled depth evaluation (eval::DepthAggregate, which the
# run's report stage and `video2mesh eval --depth` share) against the number of
# frames (issue 18: "report stage peak at 600 frames ≤ its peak at 60 frames
# + 10 %"). A synthetic dataset's ground-truth depth maps and a workspace's
# estimated ones are repeated under new names (symbolic links, no copies) to
# 60, 180 and 600 frames; `video2mesh eval --depth` runs on each, and the
# script prints the wall time and the peak resident memory.
#
#   bench/depth_eval_memory.sh DATASET DEPTH_DIR [video2mesh] [OUT]
#     DATASET    a `video2mesh synth` dataset (DATASET/depth, DATASET/gt/weak)
#     DEPTH_DIR  estimated depth maps <stem>.depth.bin for its frames (a run's W/depth)
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { sed -n 2,13p "$0" >&2; exit 2; }
dataset="$1"
estimates="$2"
bin="${3:-build/apps/video2mesh/video2mesh}"
out="${4:-$(mktemp -d "${TMPDIR:-/tmp}/v2m-depth-memory.XXXXXX")}"
[ -x "$bin" ] || { echo "depth_eval_memory: no executable at $bin" >&2; exit 2; }
mapfile -t stems < <(cd "$dataset/depth" && ls | sed -n 's/\.depth\.bin$//p' | sort)
[ ${#stems[@]} -gt 0 ] || { echo "depth_eval_memory: no <stem>.depth.bin in $dataset/depth" >&2; exit 2; }
for stem in "${stems[@]}"; do
  [ -f "$estimates/$stem.depth.bin" ] || { echo "depth_eval_memory: $estimates/$stem.depth.bin is missing" >&2; exit 2; }
done
abs() { (cd "$1" && pwd); }
dataset=$(abs "$dataset")
estimates=$(abs "$estimates")
printf "%-7s %-10s %-10s %s\n" frames wall "peak MB" "relative error median"
for n in 60 180 600; do
  d="$out/n$n"
  rm -rf "$d"
  mkdir -p "$d/gt/depth" "$d/gt/gt/weak" "$d/est"
  for ((i = 0; i < n; ++i)); do
    s="${stems[$((i % ${#stems[@]}))]}"
    name=$(printf "frame_%05d" "$i")
    ln -s "$dataset/depth/$s.depth.bin" "$d/gt/depth/$name.depth.bin"
    ln -s "$estimates/$s.depth.bin" "$d/est/$name.depth.bin"
    [ -f "$dataset/gt/weak/$s.png" ] && ln -s "$dataset/gt/weak/$s.png" "$d/gt/gt/weak/$name.png"
  done
  /usr/bin/time -f "%e %M" -o "$d/time.txt" "$bin" --progress none --log-level warn \
    eval --depth "$d/est" --gt "$d/gt" --json "$d/eval.json" > "$d/eval.log"
  read -r wall rss < "$d/time.txt"
  median=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['depth']['summary']['all']['relative_error']['median'])" "$d/eval.json" 2>/dev/null || echo "?")
  printf "%-7s %-10s %-10s %s\n" "$n" "$wall s" "$((rss / 1024))" "$median"
done
