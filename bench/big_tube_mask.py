#!/usr/bin/env python3
"""A huge uint8 mask holding a tortuous tube, written slice by slice (never held in memory).

    bench/big_tube_mask.py OUT.nrrd [--dims 2048,2048,1536] [--radius 60] [--spacing 0.5,0.5,0.5]

Writes a raw NRRD (uint8, LPS, identity direction) whose voxels are 1 inside a tube of the given
radius (voxels) around a wavy axis that runs from the first slice to the last, swinging across
the slice in x and y (about 17M voxels at the defaults, in a 2048x2048x1536 = 6.4 GB scan: the
case issue 30 names). Memory: one slice. Prints the tube's voxel count.
"""
import argparse
import math
import os

import numpy as np


def axis(k, nz, nx, ny):
    """The tube's centre in slice k: two swings across the slice in x, three in y."""
    t = k / max(nz - 1, 1)
    return (nx / 2 + 0.3 * nx * math.sin(2 * math.pi * 2 * t),
            ny / 2 + 0.3 * ny * math.sin(2 * math.pi * 3 * t + 0.7))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--dims", default="2048,2048,1536")
    ap.add_argument("--radius", type=float, default=60.0)
    ap.add_argument("--spacing", default="0.5,0.5,0.5")
    a = ap.parse_args()
    nx, ny, nz = (int(v) for v in a.dims.split(","))
    sx, sy, sz = (float(v) for v in a.spacing.split(","))
    r = a.radius
    header = ("NRRD0004\ntype: unsigned char\ndimension: 3\nspace: left-posterior-superior\n"
              f"sizes: {nx} {ny} {nz}\nspace directions: ({sx},0,0) (0,{sy},0) (0,0,{sz})\n"
              "kinds: domain domain domain\nencoding: raw\nspace origin: (0,0,0)\n\n")
    tmp = a.out + ".part"
    voxels = 0
    # The tube's cross-section within a slice: the disc around the axis, drawn in its square only.
    half = int(math.ceil(r)) + 1
    with open(tmp, "wb") as f:
        f.write(header.encode())
        for k in range(nz):
            cx, cy = axis(k, nz, nx, ny)
            slice_ = np.zeros((ny, nx), dtype=np.uint8)
            j0, j1 = max(int(cy) - half, 0), min(int(cy) + half + 1, ny)
            i0, i1 = max(int(cx) - half, 0), min(int(cx) + half + 1, nx)
            jj, ii = np.mgrid[j0:j1, i0:i1]
            disc = (ii - cx) ** 2 + (jj - cy) ** 2 < r * r
            slice_[j0:j1, i0:i1] = disc
            voxels += int(disc.sum())
            f.write(slice_.tobytes())
    os.replace(tmp, a.out)
    print(voxels)


if __name__ == "__main__":
    main()
