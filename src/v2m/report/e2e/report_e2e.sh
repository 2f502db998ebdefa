#!/usr/bin/env bash
# The report's end-to-end tests (ctest report_workspace_e2e, report_browser):
#
#   report_e2e.sh workspace VIDEO2MESH V2M_REPORT_WORKSPACE NODE_MODULES SCRATCH
#     renders a small synthetic flight (16 frames 200x150), runs the depth,
#     tessellate and texture commands and `video2mesh eval --json` on it,
#     builds a workspace with its report (v2m_report_workspace), and checks
#     that report.json's figures equal eval's (web/report-viewer/check_report.js).
#   report_e2e.sh browser ...same arguments...
#     opens SCRATCH/work/report/report.html in headless Chromium
#     (web/report-viewer/browser_test.js).
#
# Exit 77 (skip) without node, and for the browser test without
# /usr/bin/chromium or the build tree's playwright-core.
set -euo pipefail
phase=$1 v2m=$2 fixture=$3 node_modules=$4 scratch=$5
web="$(cd "$(dirname "$0")/../../../../web/report-viewer" && pwd)"
command -v node >/dev/null || { echo "skip: node is not installed"; exit 77; }

case "$phase" in
  workspace)
    rm -rf "$scratch"
    mkdir -p "$scratch"
    cd "$scratch"
    "$v2m" synth --out gt --frames 16 --size 200x150 --previews
    "$v2m" depth --images gt/images --poses colmap:gt/sparse --out dense --no-points
    "$v2m" tessellate --depth dense/depth --images gt/images --poses colmap:gt/sparse --out mesh --no-frame-meshes
    "$v2m" texture --mesh mesh/fused.ply --images gt/images --poses colmap:gt/sparse --depth dense/depth --out model
    "$v2m" eval --gt gt --depth dense/depth --mesh model/model.ply --json eval.json
    "$fixture" work gt dense mesh model
    node "$web/check_report.js" work/report/report.json eval.json
    ;;
  browser)
    [ -x /usr/bin/chromium ] || { echo "skip: /usr/bin/chromium is not installed"; exit 77; }
    [ -d "$node_modules/playwright-core" ] || { echo "skip: no playwright-core in $node_modules (built without npm)"; exit 77; }
    [ -f "$scratch/work/report/report.html" ] || { echo "skip: no report (the workspace test did not run)"; exit 77; }
    NODE_PATH="$node_modules" node "$web/browser_test.js" "$scratch/work/report/report.html" "$scratch/screenshot.png"
    ;;
  *) echo "report_e2e.sh: unknown phase '$phase'" >&2; exit 2 ;;
esac
