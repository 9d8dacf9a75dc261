#!/usr/bin/env bash
# BDPT throughput of rs_pbrt against radsense on the two Cornell rooms,
# 128 × 128, max depth 5, 2 threads, interleaved rounds (docs/performance.md,
# "rs_pbrt, BDPT at max depth 5"). Outside CI. Needs:
#   cargo install rs_pbrt --root DIR        (rs_pbrt 0.9.12; RS_PBRT=DIR/bin/rs_pbrt)
#   the venv of scripts/compare_mitsuba (PY=.../python) for the pbrt-v3 scenes
#   a release build of radsense (RADSENSE=target/release/radsense)
# Prints, per scene and round: samples/s (wall) and per CPU-second of each.
# rs_pbrt's time is its process's (parsing and image writing included);
# radsense's is its own time_s, its CPU time the process's.
set -euo pipefail
cd "$(dirname "$0")/.."
RS_PBRT=${RS_PBRT:-rs_pbrt}
RADSENSE=${RADSENSE:-target/release/radsense}
PY=${PY:-python3}
ROUNDS=${ROUNDS:-3}
PBRT_SPP=${PBRT_SPP:-16}
RADSENSE_SPP=${RADSENSE_SPP:-64}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
px=$((128 * 128))
for scene in cornell_closed cornell_box; do
  "$PY" scripts/compare_mitsuba/compare.py pbrt --scene "scenes/$scene.json" \
    --sensors "sensors/$scene.json" --resolution 128 --spp "$PBRT_SPP" --max-depth 5 \
    -o "$tmp/$scene.pbrt" >/dev/null
  "$PY" - "$scene" "$tmp/$scene.cam.json" <<'EOF'
import json, sys
s = json.load(open(f"sensors/{sys.argv[1]}.json"))
cam = dict(next(g for g in s["sensors"] if g["type"] == "thin_lens"))
cam["resolution"] = [128, 128]
json.dump({"sensors": [cam]}, open(sys.argv[2], "w"))
EOF
  for round in $(seq "$ROUNDS"); do
    (cd "$tmp" && /usr/bin/time -f "%e %U %S" -o "$tmp/t.pbrt" \
      "$RS_PBRT" -t 2 -p "$tmp/$scene.pbrt" >/dev/null 2>&1)
    read -r wall user sys <"$tmp/t.pbrt"
    samples=$((px * PBRT_SPP))
    echo "$scene round $round rs_pbrt: $(echo "$samples / $wall" | bc -l | xargs printf '%.3g') samples/s, $(echo "$samples / ($user + $sys)" | bc -l | xargs printf '%.3g') per CPU-s"
    /usr/bin/time -f "%e %U %S" -o "$tmp/t.rs" "$RADSENSE" run "scenes/$scene.json" \
      --sensors "$tmp/$scene.cam.json" --spp "$RADSENSE_SPP" --max-depth 5 --threads 2 \
      --format json -q -o "$tmp/out.json"
    read -r wall user sys <"$tmp/t.rs"
    t=$("$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))['time_s'])" "$tmp/out.json")
    samples=$((px * RADSENSE_SPP))
    echo "$scene round $round radsense bdpt: $(echo "$samples / $t" | bc -l | xargs printf '%.3g') samples/s, $(echo "$samples / ($user + $sys)" | bc -l | xargs printf '%.3g') per CPU-s"
  done
done
