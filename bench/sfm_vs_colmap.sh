#!/usr/bin/env bash
# Our structure from motion against COLMAP 3.8 (Debian, CPU) in the same run,
# on the same frames (issue 13, docs/sfm.md "Against COLMAP and on image
# sets"). For each dataset: COLMAP's feature_extractor (SIFT on the CPU, one
# SIMPLE_RADIAL camera), sequential_matcher for a video or exhaustive_matcher
# for an image set, mapper and model_converter, each step timed (wall and
# CPU); then `video2mesh sfm --reference GT`. Both models are scored by the
# same code path, `video2mesh eval --poses colmap:MODEL --reference-poses GT`:
# registered frames, rotation and centre error medians after the robust 7-DoF
# similarity of the centres, focal length against the truth, mean
# reprojection error. When COLMAP's mapper makes several models the largest
# is scored (the table says how many there were). Prints a table with the
# ratios (time COLMAP / ours, registered, rotation error) and one JSON line
# per dataset (also in OUT/<dataset>/row.json).
#
#   bench/sfm_vs_colmap.sh [path/to/video2mesh] [OUT] [datasets...]
#
# datasets: urban (the lab's flight with sensor effects, seed 1, generated
# into OUT), interior (/tmp/interior/ds100), temple (Middlebury
# templeSparseRing, exhaustive matching), or a folder in synth's layout
# (images/ and sparse/, matched sequentially). Default: urban interior temple.
# Environment: V2M_SFM_ARGS adds arguments to `video2mesh sfm`.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="$(realpath "${1:-build/apps/video2mesh/video2mesh}")"
out="${2:-$(mktemp -d "${TMPDIR:-/tmp}/v2m-sfm-colmap.XXXXXX")}"
shift $(( $# > 2 ? 2 : $# )) || true
datasets=("${@:-urban interior temple}")
[ -x "$bin" ] || { echo "sfm_vs_colmap: no executable at $bin (build the video2mesh target first)" >&2; exit 2; }
command -v colmap >/dev/null || { echo "sfm_vs_colmap: colmap is not installed (apt-get install colmap)" >&2; exit 2; }
mkdir -p "$out"
out="$(realpath "$out")"
temple=/work/shared/data/middlebury-mview/templeSparseRing
v2m() { "$bin" --progress none --log-level warn "$@"; }
timed() { local file="$1"; shift; /usr/bin/time -f "%e %U %S %M" -o "$file" "$@"; }

# Sets images, reference, matcher for dataset $1 (generating the flight).
resolve() {
  case "$1" in
    urban)
      local d="$out/urban-flight"
      [ -f "$d/dataset.json" ] || v2m synth --seed 1 --noise-sigma 2 --motion-blur 1 --exposure-jitter 0.03 --out "$d"
      images="$d/images"; reference="colmap:$d/sparse"; matcher=sequential ;;
    interior) images=/tmp/interior/ds100/images; reference=colmap:/tmp/interior/ds100/sparse; matcher=sequential ;;
    temple) images="$temple"; reference="par:$temple/templeSR_par.txt"; matcher=exhaustive ;;
    *) [ -d "$1/images" ] && [ -d "$1/sparse" ] || { echo "sfm_vs_colmap: unknown dataset $1" >&2; exit 2; }
       images="$(realpath "$1")/images"; reference="colmap:$(realpath "$1")/sparse"; matcher=sequential ;;
  esac
}

run_colmap() {  # $1 = work folder: the images (links), database, models, step times
  local w="$1" c="$1/colmap"
  rm -rf "$c"; mkdir -p "$c/sparse" "$c/images"
  for f in "$images"/*; do case "${f,,}" in *.png|*.jpg|*.jpeg) ln -s "$f" "$c/images/";; esac; done
  timed "$c/features.time" colmap feature_extractor --database_path "$c/db.db" --image_path "$c/images" \
    --SiftExtraction.use_gpu 0 --ImageReader.single_camera 1 --ImageReader.camera_model SIMPLE_RADIAL > "$c/features.log" 2>&1 || true
  timed "$c/matching.time" colmap "${matcher}_matcher" --database_path "$c/db.db" --SiftMatching.use_gpu 0 \
    > "$c/matching.log" 2>&1 || true
  timed "$c/mapper.time" colmap mapper --database_path "$c/db.db" --image_path "$c/images" --output_path "$c/sparse" \
    > "$c/mapper.log" 2>&1 || true  # a failed step leaves no model: the table says so
  local best="" best_n=-1 models=0
  for m in "$c"/sparse/*/; do
    [ -f "$m/cameras.bin" ] || continue
    models=$((models + 1))
    local t="$c/text/$(basename "$m")"; mkdir -p "$t"
    colmap model_converter --input_path "$m" --output_path "$t" --output_type TXT > /dev/null 2>&1
    local n; n=$(grep -vc '^#' "$t/images.txt" || true); n=$((n / 2))
    if [ "$n" -gt "$best_n" ]; then best="$t"; best_n=$n; fi
  done
  echo "$models" > "$c/models.txt"
  echo "$best" > "$c/best.txt"
}

printf "%-9s %-8s %-10s %-10s %-11s %-12s %-16s %-9s %-26s\n" dataset program registered "rot med" "centre med" \
  "focal err" "reproj mean" "wall s" "CPU s (features/match/map)"
for name in ${datasets[*]}; do
  resolve "$name"
  w="$out/$(basename "$name")"; mkdir -p "$w"
  run_colmap "$w"
  best="$(cat "$w/colmap/best.txt")"
  if [ -n "$best" ]; then
    v2m eval --poses "colmap:$best" --reference-poses "$reference" --images "$images" --json "$w/colmap-eval.json" \
      > "$w/colmap-eval.log" 2>&1 || true
  fi
  rm -rf "$w/ours"
  timed "$w/ours.time" "$bin" --progress none --log-level warn sfm --images "$images" --out "$w/ours" \
    --reference "$reference" ${V2M_SFM_ARGS:-} > "$w/ours.log" 2>&1 || true
  [ -f "$w/ours/images.txt" ] && v2m eval --poses "colmap:$w/ours" --reference-poses "$reference" --images "$images" \
    --json "$w/ours-eval.json" > "$w/ours-eval.log" 2>&1 || true
  python3 - "$w" "$name" "$matcher" <<'PY'
import json, os, sys
w, name, matcher = sys.argv[1:4]
def times(path):
    if not os.path.exists(path): return None
    e, u, s, m = open(path).read().split()[-4:]
    return {"wall_s": float(e), "cpu_s": float(u) + float(s), "peak_mb": int(m) / 1024}
def score(path):
    return json.load(open(path))["poses"] if os.path.exists(path) else None
c = w + "/colmap/"
steps = {k: times(c + k + ".time") for k in ("features", "matching", "mapper")}
colmap = {"steps": steps, "models": int(open(c + "models.txt").read()), "score": score(w + "/colmap-eval.json"),
          "wall_s": sum(v["wall_s"] for v in steps.values() if v), "cpu_s": sum(v["cpu_s"] for v in steps.values() if v)}
ours = {"score": score(w + "/ours-eval.json"), **(times(w + "/ours.time") or {})}
if os.path.exists(w + "/ours/sfm.json"):
    s = json.load(open(w + "/ours/sfm.json"))
    ours["seconds"] = s["seconds"]
    ours["front_end"] = {k: v for k, v in (s.get("front_end") or {}).items() if k not in ("per_pair", "order")}
def row(prog, r, extra):
    sc = r["score"]
    if sc is None:
        print("%-9s %-8s %s" % (name, prog, "no model (see the logs in " + w + ")")); return
    print("%-9s %-8s %-10s %-10s %-11s %-12s %-16s %-9s %-26s" % (name, prog,
          "%d/%d" % (sc["registered"], sc["reference_frames"]), "%.4f°" % sc["rotation_deg"]["median"],
          "%.4f %%" % sc["centre_percent"]["median"], "%+.3f %%" % (100 * sc["focal_error"]),
          "%.3f px" % sc["reprojection_error_mean_px"] if sc["reprojection_error_mean_px"] is not None else "-",
          "%.1f" % r.get("wall_s", float("nan")), extra))
st = lambda k: "%.0f" % steps[k]["cpu_s"] if steps[k] else "-"
row("colmap", colmap, "%.1f (%s/%s/%s)%s" % (colmap["cpu_s"], st("features"), st("matching"), st("mapper"),
    "" if colmap["models"] <= 1 else ", largest of %d models" % colmap["models"]))
row("ours", ours, "%.1f" % ours.get("cpu_s", float("nan")))
ratios = {}
if colmap["score"] and ours["score"] and ours.get("wall_s"):
    ratios = {"time_wall": colmap["wall_s"] / ours["wall_s"], "time_cpu": colmap["cpu_s"] / ours["cpu_s"],
              "registered": colmap["score"]["registered"] / max(1, ours["score"]["registered"]),
              "rotation": colmap["score"]["rotation_deg"]["median"] / max(1e-12, ours["score"]["rotation_deg"]["median"])}
    print("%-9s %-8s time %.1fx (CPU %.1fx), registered %.2fx, rotation error %.1fx (COLMAP / ours)" % (name, "ratio",
          ratios["time_wall"], ratios["time_cpu"], ratios["registered"], ratios["rotation"]))
strip = lambda sc: None if sc is None else {k: sc[k] for k in ("registered", "reference_frames", "focal", "focal_reference",
    "focal_error", "reprojection_error_mean_px", "points")} | {"rotation_deg_median": sc["rotation_deg"]["median"],
    "centre_percent_median": sc["centre_percent"]["median"]}
line = {"bench": "sfm_vs_colmap", "dataset": name, "colmap_matcher": matcher,
        "colmap": {k: v for k, v in colmap.items() if k != "score"} | {"score": strip(colmap["score"])},
        "ours": {k: v for k, v in ours.items() if k != "score"} | {"score": strip(ours["score"])}, "ratios": ratios}
open(w + "/row.json", "w").write(json.dumps(line) + "\n")
PY
done
for name in ${datasets[*]}; do cat "$out/$(basename "$name")/row.json"; done
