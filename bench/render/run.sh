#!/bin/sh
# bench/render/run.sh BUILD_DIR: frames per second of skelnav's endoluminal ray caster against
# VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper, Debian python3-vtk9) on the same
# volume, camera, image size, sample distance and transfer function, in the same run, with the
# camera inside the colon phantom and inside the airway of the real chest CT. Prints a markdown
# section on stdout (bench/run.sh appends it to docs/benchmarks.md). Medians of several runs.
# Environment: RENDER_BENCH_RUNS (default 9 ours / 5 VTK), RENDER_BENCH_SCALE (colon phantom
# scale, default 1 = 512x512x361), SKELNAV_DATA_DIR (default ../shared/data from the source tree).
set -eu
BUILD_DIR=${1:?usage: bench/render/run.sh BUILD_DIR}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BENCH="$BUILD_DIR/bin/skelnav-render-bench"
if [ ! -x "$BENCH" ]; then
  cmake --build "$BUILD_DIR" --target skelnav-render-bench >&2
fi
DATA=${SKELNAV_DATA_DIR:-$ROOT/../shared/data}
CHEST="$DATA/lidc-idri-0314-chest-ct/dicom"
RUNS=${RENDER_BENCH_RUNS:-9}
VTK_RUNS=${RENDER_BENCH_VTK_RUNS:-5}
SCALE=${RENDER_BENCH_SCALE:-1}
THREADS=2
WORK=$(mktemp -d "${TMPDIR:-/tmp}/skelnav-render-bench.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

VTK_OK=1
/usr/bin/python3 -c "import vtk" 2>/dev/null || VTK_OK=0
run_vtk() {
  if [ "$VTK_OK" = 1 ]; then
    if command -v xvfb-run >/dev/null 2>&1; then
      xvfb-run -a /usr/bin/python3 "$HERE/vtk_raycast.py" "$1" --runs "$VTK_RUNS" --threads $THREADS 2>>"$WORK/vtk.log" || true
    else
      /usr/bin/python3 "$HERE/vtk_raycast.py" "$1" --runs "$VTK_RUNS" --threads $THREADS 2>>"$WORK/vtk.log" || true
    fi
  fi
}

: > "$WORK/results.txt"
"$BENCH" --scene colon --scale "$SCALE" --out "$WORK" --runs "$RUNS" --threads $THREADS >> "$WORK/results.txt"
run_vtk "$WORK/colon.json" >> "$WORK/results.txt"
HAVE_CHEST=0
if [ -d "$CHEST" ]; then
  HAVE_CHEST=1
  "$BENCH" --scene chest --data "$CHEST" --out "$WORK" --runs "$RUNS" --threads $THREADS >> "$WORK/results.txt"
  run_vtk "$WORK/chest.json" >> "$WORK/results.txt"
fi

CPU=$(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')
echo "## Endoluminal volume rendering (bench/render)"
echo
echo "Camera inside the lumen, 90 degree field of view, endoluminal transfer function, Phong headlight,"
echo "DFB leaping and transparent-cell skipping from an EmptySpaceMap built once per scene (not timed; its build"
echo "time is in SCENE.json), \"full\" = the default full quality (adaptive refinement), \"a ray per pixel\" = the"
echo "same with adaptive_refinement off (what VTK computes),"
echo "sample step = half the smallest voxel spacing, $THREADS threads, medians of $RUNS runs (VTK: $VTK_RUNS) after a"
echo "warm-up. VTK = vtkFixedPointVolumeRayCastMapper (python3-vtk9, off-screen) on the same cropped volume,"
echo "camera, size, sample distance and transfer function. CPU: $CPU ($(nproc) cores visible;"
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)). \"CPU\" fps = $THREADS x 1000 / (median CPU ms of all"
echo "threads per frame): what the frame would cost on $THREADS dedicated cores, robust to a shared machine."
echo "Command: \`bench/render/run.sh BUILD_DIR\`."
echo
for scene in colon chest; do
  [ -f "$WORK/$scene.json" ] || continue
  DESC=$(/usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('%s, volume %dx%dx%d, %d region voxels, camera at DFS %.0f mm; empty-space map %.0f ms, %.1f MB' % (d['description'], *d['dims'], d['region_voxels'], d['camera']['dfs_mm'], d['empty_space_map']['build_ms'], d['empty_space_map']['bytes'] / 1e6))" "$WORK/$scene.json")
  echo "**$scene**: $DESC"
  echo
  echo "| size | ours full (adaptive) fps, wall / CPU-based | ours, a ray per pixel | ours interactive | VTK fps (wall / CPU) | ours full / VTK (wall, CPU) | a ray per pixel / VTK (wall, CPU) |"
  echo "|---|---|---|---|---|---|---|"
  for size in 512 256; do
    col() { awk -v w="$1" -v s=$scene -v z=$size -v q="$2" -v c="$3" '$1==w && $2==s && $3==z && $4==q {print $c}' "$WORK/results.txt"; }
    OF=$(col ours full 6); OFC=$(col ours full 8)
    OE=$(col ours every_pixel 6); OEC=$(col ours every_pixel 8)
    OI=$(col ours interactive 6); OIC=$(col ours interactive 8)
    VF=$(col vtk full 6); VFC=$(col vtk full 8)
    if [ -n "$VF" ] && [ -n "$OF" ]; then
      RATIO=$(awk -v a="$OF" -v b="$VF" -v ac="$OFC" -v bc="$VFC" 'BEGIN { printf "%.1fx, %.1fx", a / b, ac / bc }')
      RATIO_E=$(awk -v a="$OE" -v b="$VF" -v ac="$OEC" -v bc="$VFC" 'BEGIN { printf "%.1fx, %.1fx", a / b, ac / bc }')
      VCOL="$VF / $VFC"
    else
      VCOL="n/a"; RATIO="n/a"; RATIO_E="n/a"
    fi
    echo "| ${size}x${size} | ${OF:-n/a} / ${OFC:-n/a} | ${OE:-n/a} / ${OEC:-n/a} | ${OI:-n/a} / ${OIC:-n/a} | $VCOL | $RATIO | $RATIO_E |"
  done
  echo
  /usr/bin/python3 -c "
import json, sys
d = json.load(open(sys.argv[1]))
for size, e in sorted(d.get('adaptive_vs_every_pixel', {}).items(), key=lambda kv: -int(kv[0])):
    rays = [t for t in d['ours'] if t['size'] == int(size) and t['quality'] == 'full'][0]['rays']
    print('Adaptive refinement at %sx%s: %.0f%% of the rays traced; against a ray per pixel the frame differs by %.2f levels on average (worst channel), %d pixels by more than 16 levels, at most %d.' % (size, size, 100.0 * rays / e['pixels'], e['mean_levels'], e['pixels_over_16_levels'], e['max_levels']))
    z = e.get('depth')
    if z and z.get('pixels_compared'):
        print('Its depth buffer differs by %.2f%% at the median pixel, %.2f%% at the 99th percentile, at most %.1f%%; %d pixels hit where the other misses.' % (100 * z['median_relative'], 100 * z['p99_relative'], 100 * z['max_relative'], z['pixels_hit_mismatch']))
    print()
    x = d.get('skipping_vs_none', {}).get(size)
    if x:
        print('Leaping and skipping at %sx%s (a ray per pixel): %d pixels differ from a frame rendered without any skipping, at most %d levels.' % (size, size, x['pixels_differing'], x['max_levels']))
        print()
" "$WORK/$scene.json"
  echo
done
[ "$HAVE_CHEST" = 1 ] || echo "(chest CT not found under $DATA: airway scene skipped)"
[ "$VTK_OK" = 1 ] || echo "(python3-vtk9 not importable by /usr/bin/python3: VTK columns skipped)"
echo "Targets (issue 6): >= 30 fps full quality at 512x512 on 2 cores, >= 7x VTK. Reported, never asserted."
