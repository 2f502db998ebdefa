#!/usr/bin/env bash
# The README's main command: installs what is needed, builds, renders the
# default synthetic urban flight (60 frames 640x480 with exact ground truth),
# runs the whole pipeline on it with `video2mesh run --gt` (keyframes, poses,
# dense depth, volume fusion into one clean surface, texturing, and the report that scores
# depth and model against the ground truth); then the same flight as a video
# with no poses (`run --video`: structure from motion first, scored after a
# similarity alignment to the true cameras); and — when ../shared/data is
# there — runs the pipeline on the Middlebury templeSparseRing too.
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
"$v2m" synth --out "$out/urban" --previews --video "$out/urban.avi"
render_ms=$(ms "$start")
u="$out/urban"

t=$(date +%s%N)
echo
echo "== frames + poses -> textured model + report (video2mesh run)"
"$v2m" run --images "$u/images" --poses "colmap:$u/sparse" --out "$out/work" --gt "$u"
run_ms=$(ms "$t")

t=$(date +%s%N)
echo
echo "== the flight as a video, no poses -> structure from motion -> textured model (video2mesh run --video)"
"$v2m" run --video "$out/urban.avi" --out "$out/video" --gt "$u"
video_ms=$(ms "$t")

temple=../shared/data/middlebury-mview/templeSparseRing
if [ -d "$temple" ]; then
  echo
  echo "== Middlebury templeSparseRing (video2mesh run; black background: min_contrast 4)"
  echo '{"depth": {"min_contrast": 4}}' > "$out/temple.json"
  "$v2m" run --images "$temple" --poses "par:$temple/templeSR_par.txt" --out "$out/temple" --config "$out/temple.json"
fi
total_ms=$(( ($(date +%s%N) - start) / 1000000 ))
headline() {
  python3 -c "
import json, sys
h = json.load(open(sys.argv[1]))['headline']
print('F-score %.4f at %.2g %% of the scene diagonal, %.2f %% of the depth within 1 %%'
      % (h['f_score'], 100 * h['f_score_tolerance_relative'], 100 * h['depth_within_1pct']))" \
    "$1" 2>/dev/null || echo "see $1"
}
echo
echo "demo: synthetic dataset in $u (images/, depth/, gt/, sparse/, dataset.json)"
echo "demo: workspace $out/work (manifest.json; depth/, tessellate/, model/, report/)"
echo "demo: textured model $out/work/model/model.glb (also model.obj, model.ply)"
echo "demo: report $out/work/report/report.html (open it in a browser; report.json has every figure)"
echo "demo: against the ground truth: $(headline "$out/work/report/report.json")"
echo "demo: the video run (no poses) $out/video: $(headline "$out/video/report/report.json")"
echo "demo: rendering ${render_ms} ms, video2mesh run ${run_ms} ms, run --video ${video_ms} ms, total ${total_ms} ms"
