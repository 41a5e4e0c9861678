#!/usr/bin/env python3
"""A whole command, file read included, timed as a user would: N runs under /usr/bin/time -v.

    bench/cli_runs.py --repeats 3 --json out.json -- BUILD_DIR/bin/skelnav skeleton m.nii.gz --mask -o s.skel.json --force

Prints (and writes with --json) {"command", "runs_s", "median_s", "peak_rss_mb" (the median of
the runs' maximum resident set sizes), "max_rss_mb"}. A run that fails stops it (exit 2).
"""
import argparse
import json
import re
import statistics
import subprocess
import sys
import time


def one_run(cmd):
    start = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v", *cmd], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        sys.stderr.write(p.stderr[-2000:])
        sys.exit(2)
    rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1))
    return wall, rss_kb / 1024.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = a.cmd[1:] if a.cmd and a.cmd[0] == "--" else a.cmd
    if not cmd:
        ap.error("give the command after --")
    runs = [one_run(cmd) for _ in range(a.repeats)]
    out = {
        "command": " ".join(cmd),
        "runs_s": [round(w, 4) for w, _ in runs],
        "median_s": statistics.median(w for w, _ in runs),
        "peak_rss_mb": statistics.median(r for _, r in runs),
        "max_rss_mb": max(r for _, r in runs),
    }
    text = json.dumps(out, indent=1)
    print(text)
    if a.json:
        with open(a.json, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
