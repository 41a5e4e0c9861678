#!/usr/bin/env python3
"""Where skeletonize_labels spends its time on labels_bench.py's volume (384^3, 120 tubes): the
stage timings the skeletons carry (Skeleton.timings_s: mcs = the trees, links, edt = the DFB,
branches), summed over the labels, and the call's wall time; the best of --calls calls, one
thread. To compare two builds, run it on each in turn, pinned to one core:

    taskset -c 1 python3 bench/python/labels_stages.py --build BUILD_A [--calls 3]
    taskset -c 1 python3 bench/python/labels_stages.py --build BUILD_B
"""

import argparse
import collections
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from labels_bench import tube_volume  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--build", default="build")
    p.add_argument("--calls", type=int, default=3)
    a = p.parse_args()
    sys.path.insert(0, os.path.join(os.path.abspath(a.build), "python"))
    import skelnav

    v = tube_volume()
    best = collections.defaultdict(lambda: float("inf"))
    wall = float("inf")
    for _ in range(a.calls):
        t0 = time.perf_counter()
        result = skelnav.skeletonize_labels(v, (1, 1, 1), threads=1)
        wall = min(wall, time.perf_counter() - t0)
        total = collections.Counter()
        for s in result.values():
            for stage, seconds in s.timings_s.items():
                total[stage] += seconds
        for stage, seconds in total.items():
            best[stage] = min(best[stage], seconds)
    stages = " ".join(f"{k} {best[k]:.4f}" for k in ("mcs", "links", "edt", "branches") if k in best)
    print(f"wall {wall:.3f} s (best of {a.calls}, 1 thread); stages (s): {stages}")


if __name__ == "__main__":
    main()
