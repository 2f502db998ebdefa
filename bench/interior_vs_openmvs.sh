#!/usr/bin/env bash
# video2mesh against OpenMVS on the lab's interior (issue 12's held-out
# sequence, rebuilt: `video2mesh synth --scene interior`, 100 frames 640×360
# of a handheld walk through a room with a glossy, weakly textured floor, a
# glass pane and plain walls; exact poses).
#
# Both tools get the same frames and the same exact poses (the dataset's
# COLMAP text model). video2mesh: `run --blur-ratio 0 --min-parallax 0` (every
# frame is a keyframe, as OpenMVS uses them all). OpenMVS: InterfaceCOLMAP →
# DensifyPointCloud → ReconstructMesh → TextureMesh, its defaults, 2 threads
# (the textured PLY converted to OBJ: TextureMesh 2.3's OBJ export crashes on
# a one-page atlas). Both models are then scored the same way:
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
# rerun (delete OUT/v2m.time or OUT/openmvs/<stage>.time to time them again).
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

# ---- OpenMVS (its tools write next to the scene file: each runs in the
# workspace; a stage whose output and time exist is not rerun)
w="$out/openmvs"
if [ ! -d "$w/sparse" ]; then
  mkdir -p "$w"
  ln -sfn "$ds/images" "$w/images"
  cp -r "$ds/sparse" "$w/sparse"
  # InterfaceCOLMAP reads PINHOLE cameras only: SIMPLE_PINHOLE f cx cy → PINHOLE f f cx cy.
  awk '$2 == "SIMPLE_PINHOLE" { $2 = "PINHOLE"; $5 = $5 " " $5 } { print }' "$ds/sparse/cameras.txt" >"$w/sparse/cameras.txt"
fi
mvs_stage() {  # name output tool args...
  local name=$1 output=$2 tool=$3 t0
  shift 3
  if [ ! -f "$w/$name.time" ] || [ ! -e "$w/$output" ]; then
    t0=$(now)
    # --process-priority 0: the normal priority video2mesh runs at (OpenMVS lowers its own by default)
    (cd "$w" && "$mvs/$tool" "$@" --process-priority 0 >"$name.log" 2>&1)
    elapsed "$t0" "$(now)" >"$w/$name.time"
  fi
}
mvs_stage interface scene.mvs InterfaceCOLMAP -i . -o scene.mvs --image-folder images
mvs_stage densify scene_dense.mvs DensifyPointCloud scene.mvs --max-threads 2
mvs_stage mesh scene_dense_mesh.ply ReconstructMesh scene_dense.mvs --max-threads 2
# TextureMesh 2.3 crashes writing OBJ when the atlas has one page (Mesh::SaveOBJ indexes the empty
# faceTexindices; SavePLY checks it): export the textured PLY and write the OBJ from it.
mvs_stage texture scene_dense_texture.ply TextureMesh scene_dense.mvs --mesh-file scene_dense_mesh.ply --max-threads 2
awk '{ s += $1 } END { printf "%.1f\n", s }' "$w"/{interface,densify,mesh,texture}.time >"$out/openmvs.time"  # one record per file: the .time files end without a newline
echo "OpenMVS: $(cat "$out/openmvs.time") s (interface $(cat "$w/interface.time"), densify $(cat "$w/densify.time")," \
  "mesh $(cat "$w/mesh.time"), texture $(cat "$w/texture.time"))"
/usr/bin/python3 - "$w/scene_dense_texture.ply" "$w/scene_dense_texture.obj" <<'EOF'
# OpenMVS's textured PLY (binary: float x y z [normals], faces of 3 uint32 indices and 6 float texcoords
# already normalised with v up, "comment TextureFile") → OBJ + MTL with the same texture pages.
import os, sys, numpy as np
src, dst = sys.argv[1], sys.argv[2]
data = open(src, "rb").read()
end = data.index(b"end_header\n") + len(b"end_header\n")
header = data[:end].decode().splitlines()
textures = [l.split(None, 2)[2] for l in header if l.startswith("comment TextureFile")]
nv = nf = 0; vprops = []; fprops = []; cur = None
for l in header:
    t = l.split()
    if t[:2] == ["element", "vertex"]: nv, cur = int(t[2]), vprops
    elif t[:2] == ["element", "face"]: nf, cur = int(t[2]), fprops
    elif t and t[0] == "property" and cur is not None: cur.append(t[1:])
assert all(p[0] in ("float", "float32") for p in vprops), vprops
fields = []
for p in fprops:
    if p[0] == "list" and p[3] == "vertex_indices": fields += [("nv", "u1"), ("v", "<u4", 3)]
    elif p[0] == "list" and p[3] == "texcoord": fields += [("nt", "u1"), ("t", "<f4", 6)]
    elif p[0] in ("int", "int32", "uint", "uint32"): fields += [(p[1], "<i4")]
    else: raise SystemExit(f"{src}: unexpected face property {p}")
V = np.frombuffer(data, "<f4", nv * len(vprops), end).reshape(nv, len(vprops))[:, :3]
F = np.frombuffer(data, np.dtype(fields), nf, end + 4 * nv * len(vprops))
assert (F["nv"] == 3).all() and (F["nt"] == 6).all()
pages = F["texnumber"] if "texnumber" in F.dtype.names else np.zeros(nf, int)
mtl = os.path.splitext(dst)[0] + ".mtl"
with open(mtl, "w") as m:
    for i, tex in enumerate(textures):
        m.write(f"newmtl material_{i}\nKa 1 1 1\nKd 1 1 1\nmap_Kd {tex}\n")
with open(dst, "w") as o:
    o.write(f"mtllib {os.path.basename(mtl)}\n")
    o.write("".join(f"v {x:.6f} {y:.6f} {z:.6f}\n" for x, y, z in V))
    o.write("".join(f"vt {u:.6f} {v:.6f}\n" for u, v in F["t"].reshape(-1, 2)))
    for page in range(len(textures)):
        o.write(f"usemtl material_{page}\n")
        for i in np.nonzero(pages == page)[0]:
            a, b, c = F["v"][i] + 1
            o.write(f"f {a}/{3 * i + 1} {b}/{3 * i + 2} {c}/{3 * i + 3}\n")
EOF
mvs_obj="$w/scene_dense_texture.obj"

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
