#!/usr/bin/env bash
# The README's main command: installs what is needed, builds, renders the
# default synthetic urban flight (60 frames 640x480 with exact ground truth),
# runs the whole pipeline on it with `video2mesh run` (keyframes, poses, dense
# depth, RTDQT + LIFT fusion, texturing, report), scores the model against the
# ground truth, and — when ../shared/data is there — runs the pipeline on the
# Middlebury templeSparseRing too.
#
#   scripts/demo.sh [OUT_DIR]     (default: a new temporary folder)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
v2m="$PWD/build/apps/video2mesh/video2mesh"
out="${1:-$(mktemp -d -t video2mesh-demo-XXXXXX)}"
mkdir -p "$out"
ms() { echo $(( ($(date +%s%N) - $1) / 1000000 )); }

start=$(date +%s%N)
echo "== synthetic urban flight (video2mesh synth)"
"$v2m" synth --out "$out/urban" --previews
render_ms=$(ms "$start")
u="$out/urban"

t=$(date +%s%N)
echo
echo "== frames + poses -> textured model (video2mesh run)"
"$v2m" run --images "$u/images" --poses "colmap:$u/sparse" --out "$out/work"
run_ms=$(ms "$t")
echo
echo "== scores against the ground truth (video2mesh eval)"
"$v2m" eval --gt "$u" --depth "$out/work/depth" --json "$out/eval_depth.json"
"$v2m" eval --gt "$u" --mesh "$out/work/model/model.ply" --json "$out/eval_mesh.json"

temple=../shared/data/middlebury-mview/templeSparseRing
if [ -d "$temple" ]; then
  echo
  echo "== Middlebury templeSparseRing (video2mesh run; black background: min_contrast 4)"
  echo '{"depth": {"min_contrast": 4}}' > "$out/temple.json"
  "$v2m" run --images "$temple" --poses "par:$temple/templeSR_par.txt" --out "$out/temple" --config "$out/temple.json"
fi
total_ms=$(( ($(date +%s%N) - start) / 1000000 ))
f_score=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['surface']['scores']; print(' '.join('F=%.3f at tau=%.3g' % (x['f_score'], x['tolerance']) for x in s))" "$out/eval_mesh.json" 2>/dev/null || echo "see $out/eval_mesh.json")
echo
echo "demo: synthetic dataset in $u (images/, depth/, gt/, sparse/, dataset.json)"
echo "demo: workspace $out/work (manifest.json; depth/, tessellate/, model/)"
echo "demo: textured model $out/work/model/model.glb (also model.obj, model.ply)"
echo "demo: model vs ground truth: $f_score"
echo "demo: rendering ${render_ms} ms, video2mesh run ${run_ms} ms, total ${total_ms} ms"
