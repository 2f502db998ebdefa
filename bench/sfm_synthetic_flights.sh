#!/usr/bin/env bash
# Structure from motion on the lab's urban flights with sensor effects on
# (issue 13's first target, docs/sfm.md): three seeds, noise σ 2, motion blur
# 1 px, exposure jitter 0.03, the focal length unknown (the default guess,
# 1.2 × the image width, 39 % off). For each seed: frames registered, the
# focal length against the truth, rotation and centre errors after the 7-DoF
# alignment to the exact cameras, mean reprojection error, wall and CPU (user)
# time and peak memory; then one JSON line per seed.
#
#   bench/sfm_synthetic_flights.sh [path/to/video2mesh] [OUT] [seeds...]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build/apps/video2mesh/video2mesh}"
out="${2:-$(mktemp -d "${TMPDIR:-/tmp}/v2m-sfm-bench.XXXXXX")}"
shift $(( $# > 2 ? 2 : $# )) || true
seeds=("${@:-1 2 3}")
[ -x "$bin" ] || { echo "sfm_synthetic_flights: no executable at $bin (build the video2mesh target first)" >&2; exit 2; }
mkdir -p "$out"
v2m() { "$bin" --progress none --log-level warn "$@"; }
printf "%-5s %-11s %-22s %-12s %-14s %-10s %-8s %-8s %s\n" seed registered "f (true)" "rot median" "centre median" reproj wall user "peak MB"
for seed in ${seeds[*]}; do
  d="$out/flight-$seed"
  [ -f "$d/dataset.json" ] || v2m synth --seed "$seed" --noise-sigma 2 --motion-blur 1 --exposure-jitter 0.03 --out "$d"
  rm -rf "$d-sfm"
  /usr/bin/time -f "%e %M %U" -o "$d-time.txt" "$bin" --progress none --log-level warn \
    sfm --images "$d/images" --out "$d-sfm" --reference "colmap:$d/sparse" > "$d-sfm.log"
  python3 - "$d" "$seed" <<'PY'
import json, sys
d, seed = sys.argv[1], int(sys.argv[2])
s = json.load(open(d + "-sfm/sfm.json"))
cam = [l.split() for l in open(d + "/sparse/cameras.txt") if not l.startswith("#")][0]
f_true = float(cam[4])
wall, rss, user = open(d + "-time.txt").read().split()[-3:]
r = s["reference"]
row = {"bench": "sfm_synthetic_flights", "seed": seed, "frames": s["frames"], "registered": s["registered"],
       "focal": s["intrinsics"]["f"], "focal_true": f_true, "focal_error": s["intrinsics"]["f"] / f_true - 1,
       "rotation_deg_median": r["rotation_deg"]["median"], "centre_percent_median": r["centre_percent"]["median"],
       "reprojection_px_mean": s["reprojection_error"]["mean_px"], "wall_s": float(wall), "user_s": float(user), "peak_mb": int(rss) / 1024,
       "seconds": s["seconds"]}
print("%-5d %-11s %-22s %-12s %-14s %-10s %-8s %-8s %.0f" % (seed, "%d/%d" % (row["registered"], row["frames"]),
      "%.2f (%.2f) %+.2f%%" % (row["focal"], f_true, 100 * row["focal_error"]), "%.4f°" % row["rotation_deg_median"],
      "%.4f %%" % row["centre_percent_median"], "%.3f px" % row["reprojection_px_mean"], "%.1f s" % row["wall_s"],
      "%.1f s" % row["user_s"], row["peak_mb"]))
open(d + "-row.json", "w").write(json.dumps(row) + "\n")
PY
done
cat "$out"/flight-*-row.json
