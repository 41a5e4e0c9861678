#!/usr/bin/python3
"""Side-by-side peers for `make bench`: what a user would pick instead of skelnav.

Runs, on the very mask our driver (skelnav-bench-stages --mask-npy) segmented:
  scipy-edt-scan  scipy.ndimage.distance_transform_edt(mask, sampling=spacing) on the whole scan
  scipy-edt-box   the same on the region's bounding box grown by one zero voxel (our own domain)
  skimage-skel    skimage.morphology.skeletonize_3d on that box (topological thinning)
and checks scipy's distances against ours (--dfb: float32 per region voxel, in scan C
order, which is also numpy's order of mask.nonzero()).

Each measurement runs in a forked child whose peak RSS is reset first
(/proc/self/clear_refs), so peak_extra_mb is that peer's own memory beyond the mask.
Prints one JSON object. Debian's interpreter and packages: run with /usr/bin/python3.
"""

import argparse
import json
import multiprocessing as mp
import statistics
import sys
import time

import numpy as np
import scipy
import scipy.ndimage as ndi
import skimage
from skimage.morphology import skeletonize_3d


def status_mb(key):
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return float(line.split()[1]) / 1024.0
    return -1.0


def measured(fn, conn):
    """Child: reset the peak RSS, run fn, send (seconds, cpu seconds, peak extra MB, result)."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        reset = True
    except OSError:
        reset = False
    base = status_mb("VmRSS")
    t0, c0 = time.perf_counter(), time.process_time()
    result = fn()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    peak = status_mb("VmHWM") - base if reset else -1.0
    conn.send((wall, cpu, peak, result))
    conn.close()


def run_in_child(fn):
    parent, child = mp.Pipe(duplex=False)
    p = mp.get_context("fork").Process(target=measured, args=(fn, child))
    p.start()
    child.close()
    out = parent.recv()
    p.join()
    return out


def repeat(fn, repeats):
    runs = [run_in_child(fn) for _ in range(repeats)]
    walls = [r[0] for r in runs]
    return {
        "median_s": statistics.median(walls),
        "runs_s": walls,
        "cpu_median_s": statistics.median([r[1] for r in runs]),
        "peak_extra_mb": max(r[2] for r in runs),
        "result": runs[-1][3],
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mask", required=True, help="scan-sized uint8 .npy, shape (nz, ny, nx)")
    ap.add_argument("--spacing", required=True, help="sx,sy,sz in mm (x fastest, as skelnav prints it)")
    ap.add_argument("--dfb", help="our DFB .npy (float32 per region voxel) to compare with scipy's")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scan-repeats", type=int, default=1, help="runs of the whole-scan EDT (slow)")
    ap.add_argument("--no-skeleton", action="store_true", help="skip skimage's skeletonize_3d")
    a = ap.parse_args()

    sx, sy, sz = (float(v) for v in a.spacing.split(","))
    sampling = (sz, sy, sx)  # numpy axes (k, j, i)
    mask = np.load(a.mask)
    nz = np.nonzero(mask)
    lo = [max(0, int(c.min()) - 1) for c in nz]
    hi = [int(c.max()) + 2 for c in nz]
    # Our domain: the bounding box, grown by one zero voxel on every side even past the scan
    # border (outside the scan counts as outside the region, which scipy only sees if padded).
    box = np.pad(mask[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]], 1)
    out = {
        "versions": {"python": sys.version.split()[0], "numpy": np.__version__, "scipy": scipy.__version__,
                     "skimage": skimage.__version__},
        "scan_shape_kji": list(mask.shape),
        "box_shape_kji": list(box.shape),
        "region_voxels": int(len(nz[0])),
    }

    def edt_scan():
        d = ndi.distance_transform_edt(mask, sampling=sampling)
        if a.dfb:
            ours = np.load(a.dfb).astype(np.float64)
            theirs = d[mask != 0]
            diff = np.abs(theirs - ours)
            return {"max_abs_diff_mm": float(diff.max()), "mean_abs_diff_mm": float(diff.mean()),
                    "compared_voxels": int(len(ours))}
        return {}

    def edt_box():
        ndi.distance_transform_edt(box, sampling=sampling)
        return {}

    def skel_box():
        s = skeletonize_3d(box)
        return {"skeleton_voxels": int(np.count_nonzero(s))}

    out["scipy_edt_scan"] = repeat(edt_scan, a.scan_repeats)
    out["scipy_edt_box"] = repeat(edt_box, a.repeats)
    if not a.no_skeleton:
        out["skimage_skeletonize_3d_box"] = repeat(skel_box, 1)
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
