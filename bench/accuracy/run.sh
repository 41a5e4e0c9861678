#!/usr/bin/env bash
# Accuracy of skelnav's skeletons against the phantoms' analytic truth, and the paper's
# comparison with a topological-thinning skeleton (docs/accuracy.md).
#
#   bench/accuracy/run.sh BUILD_DIR [SCALE] [SEEDS]
#
# BUILD_DIR: a CMake build folder of this project (configured here when empty).
# SCALE: phantom scale (default 1 = paper scale); SEEDS: space-separated (default "0").
# Builds skelnav-accuracy, runs it for colon, tree and ribcage, then
# thinning_compare.py (Debian's /usr/bin/python3 with python3-skimage/scipy).
# Writes BUILD_DIR/accuracy/accuracy.md (the tables and the commands that made them)
# and the per-phantom JSON beside it; prints the Markdown to stdout.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${1:?usage: bench/accuracy/run.sh BUILD_DIR [SCALE] [SEEDS]}"
SCALE="${2:-1}"
SEEDS="${3:-0}"
PY=/usr/bin/python3
mkdir -p "$BUILD"
BUILD="$(cd "$BUILD" && pwd)"
if [[ ! -f "$BUILD/CMakeCache.txt" ]]; then
  cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >&2
fi
cmake --build "$BUILD" --target skelnav-accuracy -j"$(nproc)" >&2
DRIVER="$(find "$BUILD" -name skelnav-accuracy -type f -perm -u+x | head -1)"
[[ -x "$DRIVER" ]] || { echo "skelnav-accuracy was not built" >&2; exit 1; }
if ! "$PY" -c "import skimage.morphology, scipy.spatial" 2>/dev/null; then
  echo "installing python3-skimage and python3-scipy (Debian)" >&2
  if [[ -x "$ROOT/scripts/install-deps.sh" ]]; then bash "$ROOT/scripts/install-deps.sh" >&2; fi
fi
OUT="$BUILD/accuracy"
mkdir -p "$OUT"
MD="$OUT/accuracy.md"
{
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "Commit: $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%dT%H:%MZ)"
  echo
} >"$MD"
for seed in $SEEDS; do
  echo "accuracy: seed $seed, scale $SCALE" >&2
  dir="$OUT/seed$seed"
  mkdir -p "$dir"
  echo "### Skeleton vs analytic truth (seed $seed, scale $SCALE)" >>"$MD"
  echo >>"$MD"
  echo "Command: \`skelnav-accuracy --scale $SCALE --seed $seed --out $dir\` (bench/accuracy/run.sh)" >>"$MD"
  echo >>"$MD"
  "$DRIVER" --scale "$SCALE" --seed "$seed" --out "$dir" >>"$MD"
  echo >>"$MD"
  echo "### Ours vs topological thinning (seed $seed, scale $SCALE)" >>"$MD"
  echo >>"$MD"
  echo "Command: \`/usr/bin/python3 bench/accuracy/thinning_compare.py $dir colon tree ribcage\`" >>"$MD"
  echo >>"$MD"
  "$PY" "$ROOT/bench/accuracy/thinning_compare.py" "$dir" colon tree ribcage >>"$MD"
  echo >>"$MD"
done
cat "$MD"
