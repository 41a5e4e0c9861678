#!/usr/bin/python3
"""The paper's comparison (section 4): mean offset between our centerline and a
topological-thinning skeleton of the same mask.

Run with Debian's /usr/bin/python3 (python3-skimage, python3-scipy), not a pyenv python.

    thinning_compare.py DIR KIND [KIND...]

Reads what skelnav-accuracy wrote in DIR for each KIND: KIND.mask.npy (uint8, shape
(nz, ny, nx)), KIND.centerline.ijk.txt (our voxel centerline, i j k per line),
KIND.truth.json (analytic truth, ijk + spacing) and KIND.accuracy.json (end trim).
Thins the mask (skimage.morphology.skeletonize_3d, Lee et al. 1994, on the bounding box
of the mask) and reports, in voxels (ijk space) and mm:
  - ours -> thinning: for each point of our centerline, the distance to the nearest
    thinning voxel (the paper's "average offset", 0.9 voxels on its colon 1);
  - truth -> ours and truth -> thinning: for each point of truth curve 0, the distance to
    the nearest voxel of our centerline / of the whole thinning skeleton (the thinning
    gets every voxel of its skeleton, spurs included, which favours it).
The first and last end_trim_mm of the truth curve (the end caps) are left out.
Writes KIND.thinning.json and prints one Markdown table row per KIND.
"""
import json
import sys
import time

import numpy as np
from scipy.spatial import cKDTree
from skimage.morphology import skeletonize_3d


def stats(d):
    d = np.asarray(d, dtype=float)
    if d.size == 0:
        return {"mean": float("nan"), "max": float("nan"), "n": 0}
    return {"mean": float(d.mean()), "max": float(d.max()), "p95": float(np.percentile(d, 95)), "n": int(d.size)}


def main():
    out_dir, kinds = sys.argv[1], sys.argv[2:]
    print("| phantom | thinning voxels | thinning time (s) | ours -> thinning mean / max (voxels) | "
          "ours -> thinning mean (mm) | truth -> ours mean / max (voxels) | truth -> thinning mean / max (voxels) |")
    print("|---|---|---|---|---|---|---|")
    for kind in kinds:
        base = f"{out_dir}/{kind}"
        mask = np.load(base + ".mask.npy")
        truth = json.load(open(base + ".truth.json"))
        acc = json.load(open(base + ".accuracy.json"))
        spacing = np.array(truth["volume"]["spacing"], dtype=float)  # x, y, z
        ours = np.loadtxt(base + ".centerline.ijk.txt", dtype=float, ndmin=2)  # i, j, k

        zz, yy, xx = np.nonzero(mask)
        lo = np.array([zz.min(), yy.min(), xx.min()]) - 1
        hi = np.array([zz.max(), yy.max(), xx.max()]) + 2
        lo = np.maximum(lo, 0)
        box = mask[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]].astype(bool)
        t0 = time.perf_counter()
        thin = skeletonize_3d(box)
        seconds = time.perf_counter() - t0
        tz, ty, tx = np.nonzero(thin)
        thin_ijk = np.stack([tx + lo[2], ty + lo[1], tz + lo[0]], axis=1).astype(float)

        curve0 = truth["curves"][0]
        t_ijk = np.array(curve0["ijk"], dtype=float)
        t_mm = np.array(curve0["xyz_mm"], dtype=float)
        trim = float(acc["end_trim_mm"])
        keep = (np.linalg.norm(t_mm - t_mm[0], axis=1) >= trim) & (np.linalg.norm(t_mm - t_mm[-1], axis=1) >= trim)
        t_ijk = t_ijk[keep]
        # Our centerline points away from the caps, in the same sense.
        o_mm = ours * spacing  # identity direction: mm offsets relative to the origin
        origin = np.array(truth["volume"]["origin"], dtype=float)
        o_mm = o_mm + origin
        keep_o = (np.linalg.norm(o_mm - t_mm[0], axis=1) >= trim) & (np.linalg.norm(o_mm - t_mm[-1], axis=1) >= trim)
        ours_kept = ours[keep_o]

        thin_tree = cKDTree(thin_ijk)
        thin_tree_mm = cKDTree(thin_ijk * spacing)
        ours_tree = cKDTree(ours)
        d_ours_thin, _ = thin_tree.query(ours_kept)
        d_ours_thin_mm, _ = thin_tree_mm.query(ours_kept * spacing)
        d_truth_ours, _ = ours_tree.query(t_ijk)
        d_truth_thin, _ = thin_tree.query(t_ijk)
        result = {
            "kind": kind,
            "thinning": "skimage.morphology.skeletonize_3d (scikit-image %s)" % __import__("skimage").__version__,
            "thinning_voxels": int(len(thin_ijk)),
            "thinning_seconds": seconds,
            "ours_to_thinning_voxels": stats(d_ours_thin),
            "ours_to_thinning_mm": stats(d_ours_thin_mm),
            "truth_to_ours_voxels": stats(d_truth_ours),
            "truth_to_thinning_voxels": stats(d_truth_thin),
        }
        json.dump(result, open(base + ".thinning.json", "w"), indent=2)
        r = result
        print(f"| {kind} | {r['thinning_voxels']} | {seconds:.2f} | "
              f"{r['ours_to_thinning_voxels']['mean']:.2f} / {r['ours_to_thinning_voxels']['max']:.2f} | "
              f"{r['ours_to_thinning_mm']['mean']:.2f} | "
              f"{r['truth_to_ours_voxels']['mean']:.2f} / {r['truth_to_ours_voxels']['max']:.2f} | "
              f"{r['truth_to_thinning_voxels']['mean']:.2f} / {r['truth_to_thinning_voxels']['max']:.2f} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
