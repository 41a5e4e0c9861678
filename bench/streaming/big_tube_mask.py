#!/usr/bin/env python3
"""Writes issue 30's large case: a uint8 mask NRRD (raw) of 2048 x 2048 x 1536 voxels holding one
tortuous tube of about 17M voxels, slice by slice, so that the 6.4 GB volume never exists in
memory (peak about 100 MB).

The tube's axis is a smooth curve through the whole k range: i and j follow sums of sines of k
(amplitudes up to 600 voxels), so the tube bends in every direction, with a radius that
swells and narrows by 25% along it. A voxel is inside when it lies within the local radius of
the axis, measured in 3-D to the nearest axis sample (not only in its slice), so the tube is
round where it runs oblique to the slices.

    python3 bench/streaming/big_tube_mask.py OUT.nrrd [--dims 2048,2048,1536] [--voxels 17e6]

Prints the voxel count, the axis length (voxels) and the seconds taken.
"""

import argparse
import os
import sys
import time

import numpy as np


def axis_curve(nk, ni, nj, samples_per_slice=4):
    """Axis samples (k, i, j) in voxel units, 4 per slice, and the radius scale (0.75-1.25) at each."""
    k = np.linspace(0, nk - 1, (nk - 1) * samples_per_slice + 1)
    t = k / (nk - 1)
    i = ni / 2 + 0.29 * ni * np.sin(2 * np.pi * 1.5 * t) + 0.06 * ni * np.sin(2 * np.pi * 5 * t + 1.0)
    j = nj / 2 + 0.29 * nj * np.cos(2 * np.pi * 1.2 * t) + 0.06 * nj * np.sin(2 * np.pi * 4 * t + 2.0)
    scale = 1 + 0.25 * np.sin(2 * np.pi * 3 * t)
    return np.stack([k, i, j], axis=1), scale


def radius_for(voxels, curve, scale):
    """The base radius that gives about `voxels` voxels (volume of a tube = sum of pi r^2 ds)."""
    ds = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    mean_sq_scale = np.sum(0.5 * (scale[1:] ** 2 + scale[:-1] ** 2) * ds) / np.sum(ds)
    return float(np.sqrt(voxels / (np.pi * mean_sq_scale * np.sum(ds)))), float(np.sum(ds))


def slice_mask(k, ni, nj, curve, scale, r0):
    """The tube's voxels in slice k, as a bool array (nj, ni) (rows j, columns i): the union of
    the balls of the axis samples near k, each drawn in its own small window."""
    out = np.zeros((nj, ni), dtype=bool)
    rmax = r0 * scale.max()
    near = np.nonzero(np.abs(curve[:, 0] - k) <= rmax)[0]
    for n in near:  # (a few hundred samples a slice)
        pk, pi, pj = curve[n]
        r2 = (r0 * scale[n]) ** 2 - (pk - k) ** 2  # the ball's disk in this slice, squared radius
        if r2 <= 0:
            continue
        r = np.sqrt(r2)
        i0, i1 = max(int(np.floor(pi - r)), 0), min(int(np.ceil(pi + r)) + 1, ni)
        j0, j1 = max(int(np.floor(pj - r)), 0), min(int(np.ceil(pj + r)) + 1, nj)
        if i0 >= i1 or j0 >= j1:
            continue
        jj, ii = np.ogrid[j0:j1, i0:i1]
        out[j0:j1, i0:i1] |= (ii - pi) ** 2 + (jj - pj) ** 2 <= r2
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("--dims", default="2048,2048,1536", help="NI,NJ,NK (default 2048,2048,1536)")
    ap.add_argument("--voxels", type=float, default=17e6, help="tube voxels wanted (default 17e6)")
    a = ap.parse_args()
    ni, nj, nk = (int(x) for x in a.dims.split(","))
    t0 = time.perf_counter()
    curve, scale = axis_curve(nk, ni, nj)
    r0, length = radius_for(a.voxels, curve, scale)
    header = (
        "NRRD0004\n# skelnav bench: a tortuous tube (bench/streaming/big_tube_mask.py)\n"
        "type: uint8\ndimension: 3\nspace: left-posterior-superior\n"
        f"sizes: {ni} {nj} {nk}\nspace directions: (1,0,0) (0,1,0) (0,0,1)\nkinds: domain domain domain\n"
        "endian: little\nencoding: raw\nspace origin: (0,0,0)\n\n"
    )
    tmp = a.out + ".partial"
    count = 0
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        for k in range(nk):
            m = slice_mask(k, ni, nj, curve, scale, r0)
            count += int(m.sum())
            f.write(m.astype(np.uint8).tobytes())  # rows j, i fastest: NRRD's order
    os.replace(tmp, a.out)
    print(f"{a.out}: {ni}x{nj}x{nk} uint8, tube {count} voxels, axis {length:.0f} voxels, radius {r0:.1f} "
          f"(x0.75-1.25), {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    sys.exit(main())
