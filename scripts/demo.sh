#!/usr/bin/env bash
# `make demo`: the whole pipeline on a generated, paper-scale colon phantom
# (512x512x361 at 0.7x0.7x1.0 mm, about 3M lumen voxels), so a new user sees every
# stage work with no data of their own. Outputs go to out/demo/ (rewritten each run).
set -euo pipefail
build_dir=${1:-build}
cli="$build_dir/bin/skelnav"
out=out/demo
mkdir -p "$out"
region=(--auto-lumen)
step() { printf '\n== %s\n' "$*"; }

step "1/7 phantom: a colon CT with its analytic centerline"
"$cli" phantom colon -o "$out/colon.nrrd" --truth "$out/colon_truth.json" --force

step "2/7 navigable region: air inside the body (--auto-lumen)"
"$cli" region "$out/colon.nrrd" "${region[@]}" -o "$out/region.nrrd" --force

step "3/7 skeleton: DFB, minimum-cost spanning tree, centerline, branches"
"$cli" skeleton "$out/colon.nrrd" "${region[@]}" --source-side lowest-slice -o "$out/colon.skel.json" \
  --vtk "$out/colon.vtk" --swc "$out/colon.swc" --markups "$out/colon.mrk.json" --csv "$out/colon.csv" \
  --preview "$out/preview.png" --save-dfb "$out/dfb.nrrd" --save-dfs "$out/dfs.nrrd" --force

step "4/7 camera: automatic fly-through poses"
"$cli" navigate "$out/colon.nrrd" "${region[@]}" --skeleton "$out/colon.skel.json" --auto -o "$out/poses.json" --force

step "5/7 volume rendering: endoluminal and biopsy frames, and the overview"
"$cli" render "$out/colon.nrrd" "${region[@]}" --skeleton "$out/colon.skel.json" --at-dfs 400 \
  -o "$out/frame_400mm.png" --overview "$out/overview.png" --force
"$cli" render "$out/colon.nrrd" "${region[@]}" --skeleton "$out/colon.skel.json" --at-dfs 400 --preset biopsy \
  -o "$out/frame_400mm_biopsy.png" --force

step "6/7 fly-through movie (fast and small, to keep the demo short)"
movie="$out/flythrough.mp4"
command -v ffmpeg >/dev/null || movie="$out/flythrough_frames"
"$cli" flythrough "$out/colon.nrrd" "${region[@]}" --skeleton "$out/colon.skel.json" --speed 100 --fps 10 \
  --size 256x256 -o "$movie" --force

step "7/7 surface coverage of the fly-through, one direction, both, and with the tour of the missed patches (coarse sampling, to keep the demo short)"
"$cli" coverage "$out/colon.nrrd" "${region[@]}" --skeleton "$out/colon.skel.json" --speed 100 --fps 2 \
  --depth-size 128 -o "$out/coverage.json" --tour-out "$out/tour.poses.json" --force

printf '\nDone. Outputs in %s/:\n' "$out"
ls -1 "$out"
cat <<EOT

Open them:
  preview.png, frame_400mm*.png, overview.png   any image viewer
  colon.vtk                                     ParaView (LPS mm; radius_mm and dfs_mm as point data)
  colon.mrk.json + colon.nrrd                   3D Slicer (curves overlay the scan)
  $(basename "$movie")                          the fly-through
  coverage.json, tour.poses.json                the wall seen, and the tour's cameras: a stop's frame N
                                                (coverage.json: with_tour.stops) rendered with
                                                build/bin/skelnav render $out/colon.nrrd --auto-lumen --skeleton $out/colon.skel.json --pose $out/tour.poses.json --frame N -o stop.png
  build/bin/skelnav-view $out/colon.nrrd --skeleton $out/colon.skel.json --auto-lumen   the navigator
EOT
