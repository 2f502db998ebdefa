#!/usr/bin/env bash
# video2mesh against OpenMVS on the lab's interior (issue 12's held-out
# sequence, rebuilt: `video2mesh synth --scene interior`, 100 frames 640×360
# of a handheld walk through a room with a glossy, weakly textured floor, a
# glass pane and plain walls; exact poses).
#
# Both tools get the same frames and the same exact poses (the dataset's
# COLMAP text model). video2mesh: `run --blur-ratio 0 --min-parallax 0` (every
# frame is a keyframe, as OpenMVS uses them all). OpenMVS: InterfaceCOLMAP →
# DensifyPointCloud → ReconstructMesh → TextureMesh (--export-type obj), its
# defaults, 2 threads. Both models are then scored the same way:
#   completeness  fraction of the dense ground-truth points (gt/points.ply:
#                 the opaque surface seen by a frame; the glass is not among
#                 them) within 1 / 2 / 5 cm of the model, and accuracy the
#                 other way (model samples within 1 / 2 / 5 cm of
#                 gt/mesh.ply): `video2mesh eval --gt DS --mesh M.ply --absolute`
#   rendering     the textured OBJ drawn from all 100 cameras against the
#                 photos: coverage, textured coverage, PSNR, SSIM
#                 (`video2mesh eval --model M.obj`, docs/evaluation.md §8)
# and one table (both tools, wall times, ratios) is printed; comparison
# pictures land in OUT/compare-{video2mesh,openmvs}/.
#
#   bench/interior_vs_openmvs.sh OPENMVS_BIN_DIR [OUT] [path/to/video2mesh]
#
# OPENMVS_BIN_DIR holds InterfaceCOLMAP etc. (OpenMVS 2.3 built for the CPU,
# e.g. by the project machine's /work/shared/peers/build-openmvs.sh into
# PREFIX/openMVS/make/bin). OUT (default /tmp/interior-bench) keeps the
# dataset, both workspaces and the JSON; stages whose output exists are not
# rerun (delete OUT/v2m or OUT/openmvs to time them again).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
mvs="${1:?usage: interior_vs_openmvs.sh OPENMVS_BIN_DIR [OUT] [video2mesh]}"
out="${2:-/tmp/interior-bench}"
bin="${3:-$here/build/apps/video2mesh/video2mesh}"
[ -x "$bin" ] || { echo "interior_vs_openmvs: no executable at $bin (build the video2mesh target)" >&2; exit 2; }
for t in InterfaceCOLMAP DensifyPointCloud ReconstructMesh TextureMesh; do
  [ -x "$mvs/$t" ] || { echo "interior_vs_openmvs: no $t in $mvs" >&2; exit 2; }
done
mkdir -p "$out"
out="$(cd "$out" && pwd)"
ds="$out/interior"
v2m() { "$bin" --progress none --log-level warn "$@"; }
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN{printf "%.1f", b - a}'; }

[ -f "$ds/dataset.json" ] || { echo "synth: the interior dataset in $ds"; v2m synth --scene interior --out "$ds"; }

# ---- video2mesh
if [ ! -f "$out/v2m.time" ]; then
  rm -rf "$out/v2m"
  t0=$(now)
  v2m run --images "$ds/images" --poses "colmap:$ds/sparse" --out "$out/v2m" --gt "$ds" \
    --blur-ratio 0 --min-parallax 0 >"$out/v2m.txt"
  elapsed "$t0" "$(now)" >"$out/v2m.time"
fi
echo "video2mesh: $(cat "$out/v2m.time") s"

# ---- OpenMVS (its tools write next to the scene file: run them in the workspace)
w="$out/openmvs"
if [ ! -f "$out/openmvs.time" ]; then
  rm -rf "$w"
  mkdir -p "$w"
  ln -s "$ds/images" "$w/images"
  cp -r "$ds/sparse" "$w/sparse"
  # InterfaceCOLMAP reads PINHOLE cameras only: SIMPLE_PINHOLE f cx cy → PINHOLE f f cx cy.
  awk '$2 == "SIMPLE_PINHOLE" { $2 = "PINHOLE"; $5 = $5 " " $5 } { print }' "$ds/sparse/cameras.txt" >"$w/sparse/cameras.txt"
  (
    cd "$w"
    t0=$(now)
    "$mvs/InterfaceCOLMAP" -i . -o scene.mvs --image-folder images >interface.log 2>&1
    t1=$(now)
    "$mvs/DensifyPointCloud" scene.mvs --max-threads 2 >densify.log 2>&1
    t2=$(now)
    "$mvs/ReconstructMesh" scene_dense.mvs --max-threads 2 >mesh.log 2>&1
    t3=$(now)
    "$mvs/TextureMesh" scene_dense.mvs --mesh-file scene_dense_mesh.ply --export-type obj --max-threads 2 \
      >texture.log 2>&1
    t4=$(now)
    echo "interface $(elapsed "$t0" "$t1") densify $(elapsed "$t1" "$t2") mesh $(elapsed "$t2" "$t3") texture $(elapsed "$t3" "$t4")" \
      >stages.time
    elapsed "$t0" "$t4" >"$out/openmvs.time"
  )
fi
echo "OpenMVS: $(cat "$out/openmvs.time") s ($(cat "$w/stages.time"))"
mvs_obj="$(ls "$w"/scene_dense_texture.obj 2>/dev/null || ls "$w"/*texture*.obj | head -1)"

# ---- Scores, the same commands for both
score() {  # name mesh.ply model.obj
  v2m eval --gt "$ds" --mesh "$2" --absolute --tolerances 0.01 0.02 0.05 --json "$out/$1.surface.json" >/dev/null
  v2m eval --model "$3" --images "$ds/images" --poses "colmap:$ds/sparse" --gt "$ds" \
    --comparisons "$out/compare-$1" --json "$out/$1.render.json" >/dev/null
}
score video2mesh "$out/v2m/model/model.ply" "$out/v2m/model/model.obj"
score openmvs "$w/scene_dense_mesh.ply" "$mvs_obj"

/usr/bin/python3 - "$out" <<'EOF'
import json, sys
out = sys.argv[1]
def figures(name):
    s = json.load(open(f"{out}/{name}.surface.json"))
    r = json.load(open(f"{out}/{name}.render.json"))["render"]["overall"]
    scores = {round(x["tolerance"], 3): x for x in s["surface"]["scores"]}
    f = {}
    for tol in (0.01, 0.02, 0.05):
        f[f"completeness {int(tol * 100)} cm"] = scores[tol]["recall"]
    for tol in (0.01, 0.02, 0.05):
        f[f"accuracy {int(tol * 100)} cm"] = scores[tol]["precision"]
    f["coverage"] = r["coverage"]
    f["textured coverage"] = r["textured_coverage"]
    f["PSNR dB"] = r["psnr_db"]
    f["PSNR all dB"] = r["psnr_all_db"]
    f["SSIM"] = r["ssim"]
    f["wall time s"] = float(open(f"{out}/{'v2m' if name == 'video2mesh' else 'openmvs'}.time").read())
    return f
a, b = figures("video2mesh"), figures("openmvs")
target = {"completeness 1 cm": 0.75, "completeness 2 cm": 0.95, "completeness 5 cm": 0.98,
          "textured coverage": 0.90, "PSNR dB": 20.0, "wall time s": 180.0}
print(f"{'figure':<22}{'video2mesh':>12}{'OpenMVS':>12}{'ratio':>9}{'target':>9}")
for k in a:
    va, vb = a[k], b[k]
    fmt = (lambda v: f"{v:12.4f}") if abs(va or 0) < 2 and k != "wall time s" else (lambda v: f"{v:12.2f}")
    ratio = f"{va / vb:9.3f}" if va is not None and vb not in (None, 0) else f"{'-':>9}"
    t = f"{target[k]:9.2f}" if k in target else ""
    print(f"{k:<22}{fmt(va) if va is not None else 'null':>12}{fmt(vb) if vb is not None else 'null':>12}{ratio}{t}")
print(json.dumps({"bench": "interior_vs_openmvs", "video2mesh": a, "openmvs": b}))
EOF
