#!/usr/bin/env python3
"""Issue 29's item 6: a compressed DICOM series decoded over both cores.

    bench/dicom_decode.py BUILD_DIR WORK [--rounds 3] > dicom_decode.json

Re-encodes the shared chest CT (275 slices) as JPEG 2000 with GDCM's gdcmconv (lossless, once;
kept in WORK/chest_j2k), then times `skelnav info FOLDER` (every slice decoded for the value
range), one process per run, the cases alternating in each round:
  - "filed, one core": the reader of the day issue 29 was filed (commit FILED_COMMIT, built once in
    BUILD_DIR/filed-<commit>), pinned to core 0 as the issue measured it ("on one core");
  - "today, one core": today's reader, --threads 1, pinned to core 0;
  - "today": today's reader with its default threads (both cores);
  - "two one-core runs at once": today's reader twice, --threads 1, pinned to cores 0 and 1 and
    started together; their mean wall time over 2 is what perfect file-parallel decoding would
    reach on this machine, where two busy cores slow each other.
Also the uncompressed series' `info`, today. Prints JSON with every run and the medians; the
issue's target is today ÷ filed-one-core < 0.5. Without the git history or the chest CT, prints
{"skipped": why}.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from filed_build import built_at, in_history  # noqa: E402
import time

FILED_COMMIT = "9f77d5c"  # the last commit before issue 29's work
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CHEST = os.path.join(ROOT, "..", "shared", "data", "lidc-idri-0314-chest-ct", "dicom")


def sh(args, **kw):
    return subprocess.run(args, check=True, **kw)


def j2k_series(work):
    folder = os.path.join(work, "chest_j2k")
    names = sorted(os.listdir(CHEST))
    if os.path.isdir(folder) and len(os.listdir(folder)) == len(names):
        return folder
    os.makedirs(folder, exist_ok=True)
    for name in names:
        sh(["gdcmconv", "--j2k", os.path.join(CHEST, name), os.path.join(folder, name)])
    return folder


def wall(cmd):
    start = time.perf_counter()
    sh(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def two_at_once(cmd):
    """Two runs pinned to cores 0 and 1, started together: each one's wall time."""
    start = time.perf_counter()
    procs = [subprocess.Popen(["taskset", "-c", str(c), *cmd], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
             for c in (0, 1)]
    ends = []
    for p in procs:
        p.wait()
        ends.append(time.perf_counter() - start)
        if p.returncode != 0:
            sys.exit(2)
    return ends


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("build")
    ap.add_argument("work")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    if not os.path.isdir(CHEST):
        print(json.dumps({"skipped": "../shared/data/lidc-idri-0314-chest-ct is absent"}))
        return
    if not in_history(ROOT, FILED_COMMIT):
        print(json.dumps({"skipped": f"commit {FILED_COMMIT} is not in this clone's history"}))
        return
    today = os.path.join(a.build, "bin", "skelnav")
    filed = built_at(ROOT, a.build, FILED_COMMIT, "skelnav")
    series = j2k_series(a.work)
    runs = {"filed_one_core": [], "today_one_core": [], "today": [], "two_at_once": [], "uncompressed_today": []}
    for _ in range(a.rounds):
        runs["filed_one_core"].append(wall(["taskset", "-c", "0", filed, "info", series]))
        runs["today_one_core"].append(wall(["taskset", "-c", "0", today, "info", series, "--threads", "1"]))
        runs["today"].append(wall([today, "info", series]))
        runs["two_at_once"].append(statistics.mean(two_at_once([today, "info", series, "--threads", "1"])) / 2)
        runs["uncompressed_today"].append(wall([today, "info", CHEST]))
    med = {k: statistics.median(v) for k, v in runs.items()}
    print(json.dumps({
        "series": "chest CT LIDC-IDRI-0314, 275 slices 512x512 int16, gdcmconv --j2k (lossless)",
        "filed_commit": FILED_COMMIT,
        "runs_s": {k: [round(x, 3) for x in v] for k, v in runs.items()},
        "median_s": {k: round(v, 3) for k, v in med.items()},
        "today_over_filed_one_core": round(med["today"] / med["filed_one_core"], 3),
        "today_over_today_one_core": round(med["today"] / med["today_one_core"], 3),
        "target": "today / filed one core < 0.5",
    }, indent=1))


if __name__ == "__main__":
    main()
