#!/usr/bin/env bash
# make bench (= bash bench/run.sh BUILD_DIR): speed of skelnav against peers, in one run.
#   1. the paper-scale colon phantom: every stage (read .. write), peak memory   (2 threads)
#      1b. its tree with today's default against the default when issue 25 was filed (a build of
#          that commit, kept in BUILD_DIR/filed-<commit>; the first run builds it, ~5 min)
#   2. the same DFB on 1 thread (for the single-threaded peers)
#   3. peers on the very same mask: scipy distance_transform_edt, skimage skeletonize_3d
#   4. scaling series: a tube of about 0.3M, 1M, 3M, 10M voxels in the same scan; whole commands
#      on real masks; issue 30's whole commands on the phantom (bench/streaming_targets.py)
#   5. Google Benchmark micro-benchmarks of the DFB
#   6. bench/accuracy/run.sh and bench/render/run.sh, when present (their own engineers' scripts;
#      render's markdown goes into docs/benchmarks.md, accuracy's tables stay in docs/accuracy.md)
# then bench/report.py writes docs/benchmarks.md (tables + the command behind each).
# Needs: the build (the Makefile builds first), Debian's /usr/bin/python3 with numpy,
# scipy, scikit-image (scripts/install-deps.sh). About 5-10 minutes on 2 cores.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BUILD=${1:-build}
[[ "$BUILD" = /* ]] || BUILD="$PWD/$BUILD"
PY=/usr/bin/python3
THREADS=${SKELNAV_BENCH_THREADS:-$(nproc)}

log() { echo "[bench $(date +%H:%M:%S)] $*" >&2; }

if [[ ! -d "$BUILD" ]]; then
  echo "bench/run.sh: build folder $BUILD not found; run 'make bench' (it builds first) or pass the build folder" >&2
  exit 2
fi
if ! "$PY" -c 'import numpy, scipy, skimage' 2>/dev/null; then
  echo "bench/run.sh: $PY lacks numpy/scipy/scikit-image; run 'bash scripts/install-deps.sh'" >&2
  exit 2
fi
log "building the benchmark targets in $BUILD"
cmake --build "$BUILD" --target skelnav-bench-stages -j "$(nproc)" >/dev/null
cmake --build "$BUILD" --target skelnav-micro-bench -j "$(nproc)" >/dev/null 2>&1 || true
STAGES="$BUILD/bin/skelnav-bench-stages"
MICRO="$BUILD/bin/skelnav-micro-bench"

WORK=$(mktemp -d "${TMPDIR:-/tmp}/skelnav-bench.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
CMDS="$WORK/commands.tsv"
: >"$CMDS"
# run KEY CMD...: records the command (as a user would type it, from the project root) and runs it.
run() {
  local key=$1
  shift
  local shown="$*"
  shown=${shown//$BUILD/BUILD_DIR}
  shown=${shown//$WORK/WORK}
  shown=${shown//$ROOT\//}
  printf '%s\t%s\n' "$key" "$shown" >>"$CMDS"
  "$@"
}

load() { cut -d' ' -f1-3 /proc/loadavg; }
LOAD_START=$(load)

log "1/6 paper-scale colon phantom, $THREADS threads (phantom generation + NRRD write first)"
run colon "$STAGES" --case colon --repeats 5 --threads "$THREADS" --work-dir "$WORK" \
  --mask-npy "$WORK/colon_mask.npy" --dfb-npy "$WORK/colon_dfb.npy" --json "$WORK/colon.json" \
  || log "colon case failed"

log "1b/6 the colon's tree: today's default against the default of the day issue 25 was filed"
run filed_tree "$PY" "$ROOT/bench/filed_default_tree.py" "$BUILD" "$WORK" --threads "$THREADS" \
  >"$WORK/filed_tree.json" || log "the filed default's tree failed"

log "2/6 the colon DFB on 1 thread"
run colon_t1 "$STAGES" --case colon --repeats 3 --threads 1 --no-skeleton --work-dir "$WORK" \
  --json "$WORK/colon_t1.json" || log "1-thread colon case failed"
rm -f "$WORK/colon.nrrd"

if [[ -f "$WORK/colon_mask.npy" && -f "$WORK/colon.json" ]]; then
  log "3/6 peers on the same mask (scipy EDT on the whole scan takes a while)"
  SP=$("$PY" -c 'import json,sys; print(",".join(map(str, json.load(open(sys.argv[1]))["spacing_mm"])))' "$WORK/colon.json")
  run peers "$PY" "$ROOT/bench/peers.py" --mask "$WORK/colon_mask.npy" --spacing "$SP" --dfb "$WORK/colon_dfb.npy" \
    --repeats 3 --scan-repeats 1 >"$WORK/peers.json" || log "peers failed"
  rm -f "$WORK/colon_mask.npy" "$WORK/colon_dfb.npy"
fi

log "4/6 scaling series"
printf '%s\t%s\n' series "BUILD_DIR/bin/skelnav-bench-stages --case tube --target-voxels N --repeats 3 --threads $THREADS --work-dir WORK --json WORK/series_N.json, N = 300000, 1000000, 3000000, 10000000" >>"$CMDS"
for n in 300000 1000000 3000000 10000000; do
  "$STAGES" --case tube --target-voxels "$n" --repeats 3 --threads "$THREADS" --work-dir "$WORK" \
    --json "$WORK/series_$n.json" || log "series $n failed"
done

# Whole commands on real masks, file read included: time and peak memory (issue 30).
DATA=${SKELNAV_DATA_DIR:-$ROOT/../shared/data}
if [[ -d "$DATA" ]]; then
  log "4b/6 whole commands on real masks (skeleton MASK --mask)"
  cmake --build "$BUILD" --target skelnav -j "$(nproc)" >/dev/null
  for m in totalsegmentator-example/masks/colon.nii.gz med-rad-trees/airway_resp1.nii.gz \
           med-rad-trees/brain_vessels_1.nii.gz; do
    [[ -f "$DATA/$m" ]] || continue
    name=$(basename "$m" .nii.gz)
    run "cli_$name" "$PY" "$ROOT/bench/cli_runs.py" --repeats 3 --json "$WORK/cli_$name.json" -- \
      "$BUILD/bin/skelnav" skeleton "$DATA/$m" --mask -o "$WORK/cli.skel.json" --force -q >/dev/null \
      || log "whole command on $m failed"
  done
fi
# Issue 30's whole commands (phantom, auto-lumen from gzip and raw int16, a .nii.gz mask against
# its own skeleton stages). The 2048x2048x1536 uint8 mask of a 17M-voxel tube (6.4 GB, written a
# slice at a time) only with SKELNAV_BENCH_BIG=1, as it needs the disk space and a few minutes.
log "4c/6 issue 30's whole commands"
BIG_ARGS=()
if [[ "${SKELNAV_BENCH_BIG:-0}" = 1 ]]; then
  "$PY" "$ROOT/bench/big_tube_mask.py" "$WORK/big_tube.nrrd" >/dev/null
  BIG_ARGS=(--big "$WORK/big_tube.nrrd")
fi
run streaming "$PY" "$ROOT/bench/streaming_targets.py" "$BUILD" "$WORK" --repeats 3 "${BIG_ARGS[@]}" \
  >"$WORK/streaming.json" || log "issue 30's whole commands failed"
rm -f "$WORK/big_tube.nrrd" "$WORK/colon.nrrd" "$WORK/colon.nii" "$WORK/lumen.nii.gz"
# Issue 29's item 6: the chest CT as JPEG 2000, decoded over both cores, against the reader of the
# day the issue was filed on one core (that commit's skelnav is built once under BUILD_DIR).
log "4d/6 a JPEG 2000 DICOM series decoded over both cores"
run dicom_decode "$PY" "$ROOT/bench/dicom_decode.py" "$BUILD" "$WORK" --rounds 5 >"$WORK/dicom_decode.json" \
  || log "the DICOM decode benchmark failed"

if [[ -x "$MICRO" ]]; then
  log "5/6 micro-benchmarks"
  run micro "$MICRO" --benchmark_min_time=0.5 --benchmark_format=console --benchmark_out_format=json \
    --benchmark_out="$WORK/micro.json" >&2 || log "micro-benchmarks failed"
fi

log "6/6 accuracy and render benchmarks (when present)"
# ACCURACY: "docs" when the script rewrote docs/accuracy.md, "build" when it only wrote its
# own output (BUILD_DIR/accuracy/accuracy.md), "false" when absent or failed.
ACCURACY=false
if [[ -f "$ROOT/bench/accuracy/run.sh" ]]; then
  BEFORE=$(stat -c %Y "$ROOT/docs/accuracy.md" 2>/dev/null || echo 0)
  if run accuracy bash "$ROOT/bench/accuracy/run.sh" "$BUILD" >"$WORK/accuracy.md"; then
    AFTER=$(stat -c %Y "$ROOT/docs/accuracy.md" 2>/dev/null || echo 0)
    if [[ "$AFTER" != "$BEFORE" ]]; then ACCURACY=docs; else ACCURACY=build; fi
  else
    log "accuracy failed"
  fi
fi
if [[ -f "$ROOT/bench/render/run.sh" ]]; then
  run render bash "$ROOT/bench/render/run.sh" "$BUILD" >"$WORK/render.md" || { log "render benchmark failed"; : >"$WORK/render.md"; }
fi

# The Python layer (issue 27): skeletonize_labels against skimage label by label, batch 1 vs 2 workers.
run python "$PY" "$ROOT/bench/python/labels_bench.py" --build "$BUILD" --markdown "$BUILD/python/bench.md" >&2 || log "python benchmark failed"
run python-stages "$PY" "$ROOT/bench/python/labels_stages.py" --build "$BUILD" >&2 || log "python stage timings failed"

"$PY" - "$WORK/meta.json" "$ROOT" "$LOAD_START" "$(load)" "$ACCURACY" <<'EOF'
import json, subprocess, sys, datetime, os
out, root, l0, l1, acc = sys.argv[1:]
cpu = "?"
for line in open("/proc/cpuinfo"):
    if line.startswith("model name"):
        cpu = line.split(":", 1)[1].strip(); break
mem_kb = int(next(l for l in open("/proc/meminfo") if l.startswith("MemTotal")).split()[1])
try:
    commit = subprocess.run(["git", "-C", root, "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    if subprocess.run(["git", "-C", root, "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True).stdout.strip():
        commit += " (with local changes)"
except OSError:
    commit = "?"
import numpy, scipy, skimage
json.dump({"date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "commit": commit,
           "cpu": cpu, "cores": os.cpu_count(), "mem": f"{mem_kb / 1024 / 1024:.0f} GB",
           "load_start": l0, "load_end": l1, "accuracy": acc,
           "peers": f"Python {sys.version.split()[0]}, NumPy {numpy.__version__}, SciPy {scipy.__version__}, scikit-image {skimage.__version__} (Debian packages)"},
          open(out, "w"))
EOF

mkdir -p "$ROOT/docs"
"$PY" "$ROOT/bench/report.py" "$WORK" "$ROOT/docs/benchmarks.md"
log "wrote docs/benchmarks.md"
# The headline numbers on the terminal.
"$PY" - "$WORK" <<'EOF'
import json, os, sys
w = sys.argv[1]
def load(n):
    try: return json.load(open(os.path.join(w, n)))
    except Exception: return None
c, p = load("colon.json"), load("peers.json")
if c:
    st = {s["name"]: s["median_s"] for s in c["stages"]}
    sk = sum(st.get(k, 0) for k in ("dfb", "tree", "centerline + branches"))
    print(f"colon {c['region_voxels']:,} voxels, {c['threads']} threads: " +
          ", ".join(f"{k} {v:.3f} s" for k, v in st.items()) +
          f"; whole skeleton {sk:.3f} s (target 0.6), DFB target 0.15; peak extra {c['memory']['peak_extra_mb']:.0f} MB (target 300)")
    if p:
        print(f"scipy EDT whole scan {p['scipy_edt_scan']['median_s']:.2f} s = {p['scipy_edt_scan']['median_s'] / st['dfb']:.1f}x ours; "
              f"box {p['scipy_edt_box']['median_s']:.2f} s = {p['scipy_edt_box']['median_s'] / st['dfb']:.1f}x ours")
        if "skimage_skeletonize_3d_box" in p:
            print(f"skimage skeletonize_3d {p['skimage_skeletonize_3d_box']['median_s']:.2f} s = "
                  f"{p['skimage_skeletonize_3d_box']['median_s'] / sk:.1f}x our whole skeleton")
EOF
