#!/usr/bin/env bash
# The Middlebury temple's model, judged by rendering it (issue 12's target:
# textured coverage ≥ 98 % of the object's pixels, no floating fragments).
# Runs `video2mesh run` on templeSparseRing (16 views on a ring, par: poses,
# config {"depth": {"min_contrast": 4}} for the black background), then
# renders W/model/model.obj from the 16 cameras against the photos over the
# object's pixels (`eval --model --scene-masks`, docs/evaluation.md §8).
#
# Object pixels (written by this script as OUT/masks/<stem>.png):
#   grey level > 15 after a 5 × 5 Gaussian blur (the background is black
#   cloth), and inside the projection of the object's visual hull: the
#   voxels (160³) of the data set's tight bounding box (README.txt) whose
#   projection falls on such a pixel (dilated 4 px) in all 16 views, splatted
#   into each view and closed by 7 × 7 — this drops the grey folds of the
#   cloth that hang behind the object in some views.
# Prints the rendering table, the clean-up's component counts and one JSON line
#   {"bench":"temple_model","views":16,"run_wall_s":...,"coverage":...,
#    "textured_coverage":...,"psnr_db":...,"components_before":...,
#    "components_after":...,"area_removed_share":...}
#
#   bench/temple_model.sh [path/to/video2mesh] [OUT] [CONFIG.json]
# OUT (default: a temporary folder, removed at the end) keeps the workspace
# (OUT/run), the masks, the eval JSON and the comparison pictures. CONFIG
# replaces the default config (it must set min_contrast itself).
# Needs /usr/bin/python3 with OpenCV and numpy for the masks.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/apps/video2mesh/video2mesh}"
keep="${2:-}"
config="${3:-}"
data="${TEMPLE:-}"
if [ -z "$data" ]; then  # the shared data folder beside the checkout (a worktree sits one level deeper)
  for d in ../shared/data ../../shared/data; do
    [ -d "$d/middlebury-mview/templeSparseRing" ] && { data="$d/middlebury-mview/templeSparseRing"; break; }
  done
fi
[ -x "$bin" ] || { echo "temple_model: no executable at $bin (build the video2mesh target first)" >&2; exit 2; }
[ -f "$data/templeSR_par.txt" ] || { echo "temple_model: no templeSR_par.txt in $data (set TEMPLE=DIR)" >&2; exit 2; }
py=/usr/bin/python3
"$py" -c "import cv2, numpy" 2>/dev/null || { echo "temple_model: $py lacks OpenCV or numpy (for the masks)" >&2; exit 2; }
if [ -n "$keep" ]; then
  out="$keep"
  mkdir -p "$out"
else
  out="$(mktemp -d "${TMPDIR:-/tmp}/v2m-temple.XXXXXX")"
  trap 'rm -rf "$out"' EXIT
fi
if [ -z "$config" ]; then
  config="$out/config.json"
  echo '{"depth": {"min_contrast": 4}}' >"$config"
fi
v2m() { "$bin" --progress none --log-level warn "$@"; }

"$py" - "$data" "$out/masks" <<'EOF_PY'
import cv2, numpy as np, os, sys
src, out = sys.argv[1], sys.argv[2]
lo = np.array([-0.073568, 0.021728, -0.012445]); hi = np.array([0.028855, 0.181892, 0.062736])  # README.txt
os.makedirs(out, exist_ok=True)
views = []
for line in open(os.path.join(src, 'templeSR_par.txt')).read().split('\n')[1:]:
    p = line.split()
    if len(p) != 22: continue
    K = np.array(p[1:10], float).reshape(3, 3); R = np.array(p[10:19], float).reshape(3, 3); t = np.array(p[19:22], float)
    grey = cv2.cvtColor(cv2.imread(os.path.join(src, p[0])), cv2.COLOR_BGR2GRAY)
    views.append((p[0], K @ np.hstack([R, t[:, None]]), cv2.GaussianBlur(grey, (5, 5), 0) > 15))
n = 160
X = np.stack(np.meshgrid(*[np.linspace(lo[i], hi[i], n) for i in range(3)], indexing='ij'), -1).reshape(-1, 3)
X = np.hstack([X, np.ones((len(X), 1))])
def project(P, X, shape):
    x = X @ P.T; u = np.round(x[:, 0] / x[:, 2]).astype(int); v = np.round(x[:, 1] / x[:, 2]).astype(int)
    inside = (x[:, 2] > 0) & (u >= 0) & (u < shape[1]) & (v >= 0) & (v < shape[0])
    return u, v, inside
hull = np.ones(len(X), bool)
for name, P, bright in views:
    wide = cv2.dilate(bright.astype(np.uint8), np.ones((9, 9), np.uint8)) > 0
    u, v, inside = project(P, X, wide.shape)
    seen = np.zeros(len(X), bool); seen[inside] = wide[v[inside], u[inside]]
    hull &= seen
H = X[hull]
share = []
for name, P, bright in views:
    u, v, inside = project(P, H, bright.shape)
    splat = np.zeros(bright.shape, np.uint8); splat[v[inside], u[inside]] = 255
    splat = cv2.morphologyEx(splat, cv2.MORPH_CLOSE, np.ones((7, 7), np.uint8))
    mask = (bright & (splat > 0)).astype(np.uint8) * 255
    cv2.imwrite(os.path.join(out, os.path.splitext(name)[0] + '.png'), mask)
    share.append((mask > 0).mean())
print(f"object masks: {len(views)} views, visual hull {hull.sum()} of {len(X)} voxels, "
      f"object pixels {100 * np.mean(share):.1f} % of the image on average")
EOF_PY

start=$(date +%s.%N)
v2m run --images "$data" --poses "par:$data/templeSR_par.txt" --config "$config" --out "$out/run" >"$out/run.txt"
end=$(date +%s.%N)
v2m eval --model "$out/run/model/model.obj" --images "$data" --poses "par:$data/templeSR_par.txt" \
  --scene-masks "$out/masks" --comparisons "$out/compare" --json "$out/render.json"

wall=$(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.2f", b - a}')
"$py" - "$out/render.json" "$out/run/tessellate/summary.json" "$wall" <<'EOF_PY'
import json, sys
r = json.load(open(sys.argv[1]))["render"]["overall"]
c = json.load(open(sys.argv[2])).get("cleanup", {})
print(f"clean-up: {c.get('components_in')} components before, {c.get('components_out')} after; "
      f"{c.get('area_removed', 0) / max(c.get('area_in', 1), 1e-30) * 100:.1f} % of the area removed")
line = {"bench": "temple_model", "views": r["frames"], "run_wall_s": float(sys.argv[3]),
        "coverage": round(r["coverage"], 4), "textured_coverage": round(r["textured_coverage"], 4),
        "psnr_db": round(r["psnr_db"], 2), "components_before": c.get("components_in"),
        "components_after": c.get("components_out"),
        "area_removed_share": round(c.get("area_removed", 0) / max(c.get("area_in", 1), 1e-30), 4)}
print(json.dumps(line))
EOF_PY
