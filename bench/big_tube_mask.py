#!/usr/bin/env python3
"""A huge uint8 mask holding a tortuous tube, written slice by slice (never held in memory).

    bench/big_tube_mask.py OUT.nrrd [--dims 2048,2048,1536] [--radius 54] [--swing 80] [--spacing 0.5,0.5,0.5]

Writes a raw NRRD (uint8, LPS, identity direction) whose voxels are 1 within --radius voxels of
a wavy axis that runs from the first slice to the last, swinging --swing voxels either side of
the slice's centre (two swings in x, three in y): a tube whose cross-section across its axis is
a disc (about 17M voxels at the defaults, in a 2048x2048x1536 = 6.4 GB scan: the case issue 30
names). The swing keeps the axis within 50 degrees of the slice normal and its bends wider than
the tube (radius of curvature 1.4 radii or more), so the tube neither folds nor flattens. (Discs
drawn in each slice around a fast-moving centre make a sheared ribbon instead, up to 7 times
wider than thick, on which a curve skeleton rightly finds hundreds of branches.)
Memory: one slice. Prints the tube's voxel count.
"""
import argparse
import math
import os

import numpy as np


def axis(k, nz, nx, ny, swing):
    """The axis point at slice k (floats allowed): two swings across the slice in x, three in y."""
    t = np.asarray(k, dtype=float) / max(nz - 1, 1)
    return (nx / 2 + swing * np.sin(2 * math.pi * 2 * t), ny / 2 + swing * np.sin(2 * math.pi * 3 * t + 0.7))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--dims", default="2048,2048,1536")
    ap.add_argument("--radius", type=float, default=54.0)
    ap.add_argument("--swing", type=float, default=80.0)
    ap.add_argument("--spacing", default="0.5,0.5,0.5")
    a = ap.parse_args()
    nx, ny, nz = (int(v) for v in a.dims.split(","))
    sx, sy, sz = (float(v) for v in a.spacing.split(","))
    r = a.radius
    header = ("NRRD0004\n# skelnav bench: a tortuous tube (bench/big_tube_mask.py)\ntype: uint8\ndimension: 3\n"
              f"space: left-posterior-superior\nsizes: {nx} {ny} {nz}\n"
              f"space directions: ({sx},0,0) (0,{sy},0) (0,0,{sz})\n"
              "kinds: domain domain domain\nencoding: raw\nspace origin: (0,0,0)\n\n")
    # The axis sampled every half slice (samples under 0.8 voxels apart); a voxel's nearest axis
    # point lies within `reach` slices of its own, so only those samples are tested.
    step = 0.5
    samples = np.arange(0, nz - 1 + step / 2, step)
    ax, ay = axis(samples, nz, nx, ny, a.swing)
    reach = int(math.ceil(r)) + 2
    half = int(math.ceil(1.7 * r)) + 2  # the cross-section's half-width in a slice (r / cos 50 deg, and more)
    tmp = a.out + ".part"
    voxels = 0
    with open(tmp, "wb") as f:
        f.write(header.encode())
        empty = np.zeros((ny, nx), dtype=np.uint8)
        for k in range(nz):
            lo = max(0, int((k - reach) / step)), min(len(samples), int((k + reach) / step) + 1)
            px, py, pz = ax[lo[0]:lo[1]], ay[lo[0]:lo[1]], samples[lo[0]:lo[1]]
            cx, cy = axis(k, nz, nx, ny, a.swing)
            i0, i1 = max(int(cx) - half, 0), min(int(cx) + half + 1, nx)
            j0, j1 = max(int(cy) - half, 0), min(int(cy) + half + 1, ny)
            jj, ii = np.mgrid[j0:j1, i0:i1]
            near = np.full(ii.shape, np.inf)
            for x, y, z in zip(px, py, pz):  # squared distance to the nearest axis sample
                near = np.minimum(near, (ii - x) ** 2 + (jj - y) ** 2 + (k - z) ** 2)
            disc = near < r * r
            slice_ = empty.copy()
            slice_[j0:j1, i0:i1] = disc
            voxels += int(disc.sum())
            f.write(slice_.tobytes())
    os.replace(tmp, a.out)
    print(voxels)


if __name__ == "__main__":
    main()
