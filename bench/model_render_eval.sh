#!/usr/bin/env bash
# The textured model a user gets, judged by rendering it (issue 12,
# docs/evaluation.md §8): renders a synthetic flight (`video2mesh synth`,
# the demo's urban orbit unless told otherwise), reconstructs it with every
# K-th keyframe held out (`run --holdout K --gt`), then scores the model
# against the photos from every camera (`eval --model --holdout K`): the
# table of all / input / held-out views, and one JSON line
#   {"bench":"model_render_eval","frames":60,"holdout":5,"run_wall_s":...,
#    "all":{"coverage":...,"textured_coverage":...,"psnr_db":...,
#           "psnr_all_db":...,"ssim":...},"input":{...},"held_out":{...}}
# The workspace, the eval JSON and the comparison pictures stay in OUT when
# it is given (else a temporary folder, removed at the end).
#
#   bench/model_render_eval.sh [path/to/video2mesh] [K] [OUT] [extra synth options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/apps/video2mesh/video2mesh}"
holdout="${2:-5}"
keep="${3:-}"
shift $(( $# > 3 ? 3 : $# )) || true
[ -x "$bin" ] || { echo "model_render_eval: no executable at $bin (build the video2mesh target first)" >&2; exit 2; }
if [ -n "$keep" ]; then
  out="$keep"
  mkdir -p "$out"
else
  out="$(mktemp -d "${TMPDIR:-/tmp}/v2m-model-eval.XXXXXX")"
  trap 'rm -rf "$out"' EXIT
fi
v2m() { "$bin" --progress none --log-level warn "$@"; }

[ -f "$out/urban/dataset.json" ] || v2m synth --out "$out/urban" "$@"
start=$(date +%s.%N)
v2m run --images "$out/urban/images" --poses "colmap:$out/urban/sparse" --gt "$out/urban" \
  --holdout "$holdout" --out "$out/run" >"$out/run.txt"
end=$(date +%s.%N)
grep -E "^(held out|ground truth)" "$out/run.txt" || true
v2m eval --model "$out/run/model/model.obj" --images "$out/urban/images" --poses "colmap:$out/urban/sparse" \
  --gt "$out/urban" --holdout "$holdout" --comparisons "$out/compare" --json "$out/render.json"

wall=$(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.2f", b - a}')
if command -v python3 >/dev/null 2>&1; then
  python3 - "$out/render.json" "$holdout" "$wall" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))["render"]
keys = ["coverage", "textured_coverage", "psnr_db", "psnr_all_db", "ssim"]
pick = lambda part: {k: (round(r[part][k], 4) if r[part][k] is not None else None) for k in keys}
line = {"bench": "model_render_eval", "frames": r["overall"]["frames"], "holdout": int(sys.argv[2]),
        "run_wall_s": float(sys.argv[3]), "all": pick("overall")}
if "input_views" in r:
    line["input"] = pick("input_views")
    line["held_out"] = pick("held_out_views")
print(json.dumps(line))
EOF
else
  echo "model_render_eval: no python3 for the JSON line; the figures are in $out/render.json" >&2
fi
