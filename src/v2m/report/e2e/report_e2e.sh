#!/usr/bin/env bash
# The report's end-to-end tests (ctest report_workspace_e2e, report_browser):
#
#   report_e2e.sh workspace VIDEO2MESH NODE_MODULES SCRATCH
#     renders a small synthetic flight (16 frames 200x150), runs the whole
#     pipeline with the report on it (`video2mesh run --preset fast --gt
#     --holdout 4`),
#     runs `video2mesh eval --json` on the workspace's depth maps and model
#     (and `eval --model` from its input and held-out cameras), and checks
#     that report.json's figures equal eval's
#     (web/report-viewer/check_report.js).
#   report_e2e.sh browser ...same arguments...
#     opens SCRATCH/work/report/report.html in headless Chromium
#     (web/report-viewer/browser_test.js): SCRATCH/screenshot.png is the
#     viewer's canvas, SCRATCH/page.png the whole page.
#
# Exit 77 (skip) without node, and for the browser test without
# /usr/bin/chromium or the build tree's playwright-core.
set -euo pipefail
phase=$1 v2m=$2 node_modules=$3 scratch=$4
command -v node >/dev/null || { echo "skip: node is not installed"; exit 77; }
web="$(cd "$(dirname "$0")/../../../../web/report-viewer" && pwd)"

case "$phase" in
  workspace)
    rm -rf "$scratch"
    mkdir -p "$scratch"
    cd "$scratch"
    "$v2m" synth --out gt --frames 16 --size 200x150
    # Every 4th keyframe held out: the report's rendering section scores them as novel views.
    "$v2m" run --images gt/images --poses colmap:gt/sparse --out work --preset fast --gt gt --holdout 4
    # The report scores the frames that have depth maps (preset fast: every
    # second one); eval scores every ground-truth frame, so it is given a view
    # of the dataset with only those frames' ground truth.
    mkdir -p gt-run/depth
    for entry in gt/*; do [ "$(basename "$entry")" = depth ] || ln -s "$PWD/$entry" gt-run/; done
    for estimate in work/depth/*.depth.bin; do ln -s "$PWD/gt/depth/$(basename "$estimate")" gt-run/depth/; done
    "$v2m" eval --gt gt-run --depth work/depth --mesh work/model/model.ply --json eval.json
    # The rendering section against `eval --model`, the input and the held-out cameras apart.
    "$v2m" eval --model work/model/model.obj --images work/frames --poses colmap:work/sparse --gt gt --json render.json
    "$v2m" eval --model work/model/model.obj --images work/frames/holdout --poses colmap:work/sparse/holdout --gt gt \
      --json render_holdout.json
    node "$web/check_report.js" work/report/report.json eval.json render.json render_holdout.json
    ;;
  browser)
    [ -x /usr/bin/chromium ] || { echo "skip: /usr/bin/chromium is not installed"; exit 77; }
    [ -d "$node_modules/playwright-core" ] || { echo "skip: no playwright-core in $node_modules (built without npm)"; exit 77; }
    [ -f "$scratch/work/report/report.html" ] || { echo "skip: no report (the workspace test did not run)"; exit 77; }
    NODE_PATH="$node_modules" node "$web/browser_test.js" "$scratch/work/report/report.html" "$scratch/screenshot.png" \
      "$scratch/page.png"
    ;;
  *) echo "report_e2e.sh: unknown phase '$phase'" >&2; exit 2 ;;
esac
