#!/usr/bin/python3
"""The tree stage of today's default against the default of the day issue 25 was filed.

Issue 25 asks for a default edge cost "as fast as today's default": the tree stage no slower
than it was with the default of that day, the paper's inverse-dfb in the code of commit
1d62fe0 (the last commit before the issue's work). This script builds that commit's
skelnav-bench-stages in a git worktree under BUILD_DIR (once; kept for the next run), then
times the paper-scale colon phantom's stages with both builds, the two alternating, and prints
JSON: every run's tree time of each build, their medians and the ratio. The current build's
bench-stages also times the tree with the paper's cost in the same code ("tree, the paper's
cost"), which is reported beside it.

Usage: /usr/bin/python3 bench/filed_default_tree.py BUILD_DIR WORK_DIR [--rounds N] [--threads N]
Needs the project's git history (a fresh clone has it); without it, prints {"skipped": why}.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from filed_build import built_at, in_history  # noqa: E402

FILED_COMMIT = "1d62fe0"


def sh(args, **kw):
    return subprocess.run(args, check=True, **kw)


def stage_runs(exe, work, threads, repeats):
    path = os.path.join(work, "filed_default_tree.json")
    sh([exe, "--case", "colon", "--repeats", str(repeats), "--threads", str(threads), "--work-dir", work,
        "--json", path], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    report = json.load(open(path))
    os.remove(path)
    return {s["name"]: s["runs_s"] for s in report["stages"]}, report["region_voxels"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("build")
    ap.add_argument("work")
    ap.add_argument("--rounds", type=int, default=3, help="alternations of the two builds (default 3)")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per stage in each round (default 3)")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 2)
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    build = os.path.abspath(a.build)
    if not in_history(root, FILED_COMMIT):
        json.dump({"skipped": f"commit {FILED_COMMIT} is not in this clone's history"}, sys.stdout)
        return 0
    filed = built_at(root, build, FILED_COMMIT, "skelnav-bench-stages")
    now = os.path.join(build, "bin", "skelnav-bench-stages")
    runs = {"filed_default": [], "default": [], "paper_cost_now": []}
    voxels = {}
    for _ in range(a.rounds):
        stages, voxels["filed"] = stage_runs(filed, a.work, a.threads, a.repeats)
        runs["filed_default"] += stages["tree"]
        stages, voxels["now"] = stage_runs(now, a.work, a.threads, a.repeats)
        runs["default"] += stages["tree"]
        runs["paper_cost_now"] += stages.get("tree, the paper's cost", [])
    med = {k: statistics.median(v) for k, v in runs.items() if v}
    json.dump({"filed_commit": FILED_COMMIT, "region_voxels": voxels, "runs_s": runs, "median_s": med,
               "default_over_filed_default": med["default"] / med["filed_default"],
               "command": f"/usr/bin/python3 bench/filed_default_tree.py BUILD_DIR WORK --rounds {a.rounds} "
                          f"--repeats {a.repeats} --threads {a.threads}"}, sys.stdout, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
