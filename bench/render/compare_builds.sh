#!/usr/bin/env bash
# Renders the benchmark's frames with two builds of skelnav-render-bench at 12 poses (chest-CT
# airway and colon phantom, at the default pose and at 0.1, 0.3, 0.5, 0.7 and 0.9 of the
# centerline; 512 and 256 pixels; full, every-pixel and interactive quality) and compares them
# (compare_frames.py): what a change to the renderer does to its frames.
# usage: bench/render/compare_builds.sh BENCH_A BENCH_B OUT_DIR [CHEST_DICOM_DIR]
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
[[ $# -ge 3 ]] || { echo "usage: $0 BENCH_A BENCH_B OUT_DIR [CHEST_DICOM_DIR]" >&2; exit 2; }
A=$1 B=$2 OUT=$3
CHEST=${4:-$HERE/../../../shared/data/lidc-idri-0314-chest-ct/dicom}
for bench in "$A" "$B"; do [[ -x $bench ]] || { echo "$bench is not an executable" >&2; exit 2; }; done
[[ -d $CHEST ]] || { echo "no chest CT at $CHEST; give its DICOM folder" >&2; exit 2; }
[[ ! -e $OUT ]] || { echo "$OUT exists; give a new folder" >&2; exit 2; }
for side in A B; do
  bench=$A; [[ $side == B ]] && bench=$B
  for at in default 0.1 0.3 0.5 0.7 0.9; do
    pose=(); [[ $at != default ]] && pose=(--at "$at")
    mkdir -p "$OUT/$side/chest-$at" "$OUT/$side/colon-$at"
    "$bench" --scene chest --data "$CHEST" --out "$OUT/$side/chest-$at" --runs 1 --threads 2 --sizes 512,256 "${pose[@]}" >/dev/null
    "$bench" --scene colon --scale 1 --out "$OUT/$side/colon-$at" --runs 1 --threads 2 --sizes 512,256 "${pose[@]}" >/dev/null
  done
done
/usr/bin/python3 "$HERE/compare_frames.py" "$OUT/A" "$OUT/B"
