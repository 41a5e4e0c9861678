#!/usr/bin/env python3
"""Issue 30's whole-command targets, each command timed as a user runs it (file read included).

    bench/streaming_targets.py BUILD_DIR WORK [--repeats 3] [--big WORK/big_tube.nrrd] > streaming.json

Writes the paper-scale colon phantom as skelnav phantom does (int16 gzip NRRD) and as raw int16
(.nii), with its lumen mask as .nii.gz, then times (median of --repeats runs; peak RSS the median
of the runs' maxima, from /usr/bin/time -v):
  - skelnav phantom colon, and --scale 2;
  - skelnav skeleton colon.nrrd --auto-lumen, and from colon.nii;
  - skelnav skeleton lumen.nii.gz --mask, against its own skeleton stages (the "time (s)" line
    the command prints: dfb, tree, centerline, branches, links);
  - with --big, skeleton BIG --mask (bench/big_tube_mask.py's 2048x2048x1536 file).
Prints JSON: {"cases": [{"key", "what", "command", "median_s", "peak_rss_mb", "goal_s", "goal_mb",
"runs_s"}...], "mask_stages_s"}.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_runs import one_run  # noqa: E402


def timed(cmd, repeats):
    runs = [one_run(cmd) for _ in range(repeats)]
    return {"runs_s": [round(w, 4) for w, _ in runs], "median_s": statistics.median(w for w, _ in runs),
            "peak_rss_mb": statistics.median(r for _, r in runs)}


def skeleton_stages_s(cmd):
    """The skeleton stages the command reports (its 'time (s):' line), summed."""
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    line = next(l for l in out.splitlines() if l.strip().startswith("time (s):"))
    times = dict(re.findall(r"([a-z+]+) ([0-9.]+)", line))
    return sum(float(times[k]) for k in ("dfb", "tree", "centerline", "branches", "links") if k in times)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build")
    ap.add_argument("work")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--big", help="the big tube mask, when written (SKELNAV_BENCH_BIG=1)")
    a = ap.parse_args()
    sk = os.path.join(a.build, "bin", "skelnav")
    w = lambda name: os.path.join(a.work, name)  # noqa: E731
    subprocess.run([sk, "phantom", "colon", "-o", w("colon.nrrd"), "--mask", w("lumen.nii.gz"), "--force", "-q"],
                   check=True)
    subprocess.run([sk, "phantom", "colon", "-o", w("colon.nii"), "--force", "-q"], check=True)
    cases = []

    def case(key, what, cmd, goal_s=None, goal_mb=None):
        r = timed(cmd, a.repeats)
        r.update(key=key, what=what, command=" ".join(cmd), goal_s=goal_s, goal_mb=goal_mb)
        cases.append(r)
        print(f"{key}: {r['median_s']:.2f} s, {r['peak_rss_mb']:.0f} MB", file=sys.stderr)
        return r

    case("phantom", "`phantom colon` (512×512×361, int16 gzip NRRD)",
         [sk, "phantom", "colon", "-o", w("p1.nrrd"), "--force", "-q"])
    case("phantom_scale2", "`phantom colon --scale 2` (1024×1024×722)",
         [sk, "phantom", "colon", "--scale", "2", "-o", w("p2.nrrd"), "--force", "-q"], goal_s=8.0, goal_mb=2048)
    for name in ("p1.nrrd", "p2.nrrd"):
        os.remove(w(name))
    case("auto_lumen_gz", "`skeleton colon.nrrd --auto-lumen` (int16 gzip NRRD)",
         [sk, "skeleton", w("colon.nrrd"), "--auto-lumen", "-o", w("s.skel.json"), "--force", "-q"], goal_s=1.0)
    case("auto_lumen_raw", "`skeleton colon.nii --auto-lumen` (raw int16)",
         [sk, "skeleton", w("colon.nii"), "--auto-lumen", "-o", w("s.skel.json"), "--force", "-q"], goal_s=0.7)
    mask_cmd = [sk, "skeleton", w("lumen.nii.gz"), "--mask", "-o", w("s.skel.json"), "--force"]
    stages = statistics.median(skeleton_stages_s(mask_cmd) for _ in range(a.repeats))
    case("mask_nii_gz", "`skeleton lumen.nii.gz --mask` (the phantom's lumen, uint8)", mask_cmd + ["-q"],
         goal_s=2 * stages)
    if a.big and os.path.exists(a.big):
        case("big_mask", "`skeleton big_tube.nrrd --mask` (2048×2048×1536 uint8, 18M-voxel tube)",
             [sk, "skeleton", a.big, "--mask", "-o", w("s.skel.json"), "--force", "-q"], goal_s=30.0, goal_mb=3072)
    json.dump({"cases": cases, "mask_stages_s": stages}, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
