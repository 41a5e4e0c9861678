#!/usr/bin/env python3
"""How close the ray caster's surface refinement comes to the true crossing.

A ray entering the opaque range between two samples (ray_caster.cpp, RayCaster::step) places
the crossing of the first non-transparent HU by regula falsi with the Illinois correction,
kRefineEvaluations evaluations. This script measures the error of 0, 1 and 2 evaluations on
trilinear profiles: a sphere of tissue (+40 HU) around air (-1000 HU), its edge blended over
BLEND voxels (0.01: a sharp edge; 2: the phantoms' partial volume), 3000 random rays sampled
every half voxel, the true crossing found by 40 bisections. Pure Python, no dependencies.

Usage: python3 bench/render/refinement_error.py [BLEND]
"""
import math
import random
import sys

RADIUS, FIRST_OPAQUE_HU, STEP = 10.0, -650.0, 0.5


def voxel_hu(i, j, k, blend):
    r = math.sqrt(i * i + j * j + k * k)
    return -1000 + 1040 * min(1.0, max(0.0, 0.5 + (r - RADIUS) / blend))


def trilinear(voxels, x, y, z):
    i, j, k = math.floor(x), math.floor(y), math.floor(z)
    fx, fy, fz = x - i, y - j, z - k
    value = 0.0
    for di in (0, 1):
        for dj in (0, 1):
            for dk in (0, 1):
                weight = (fx if di else 1 - fx) * (fy if dj else 1 - fy) * (fz if dk else 1 - fz)
                value += weight * voxels(i + di, j + dj, k + dk)
    return value


def illinois(f, lo, hi, f_lo, f_hi, evaluations):
    # As in ray_caster.cpp: the false position after `evaluations` Illinois steps.
    side = 0
    for _ in range(evaluations):
        d = f_hi - f_lo
        mid = min(max(hi - f_hi * (hi - lo) / d if d > 0 else 0.5 * (lo + hi), lo), hi)
        f_mid = f(mid)
        if f_mid >= 0:
            hi, f_hi = mid, f_mid
            if side == -1:
                f_lo *= 0.5
            side = -1
        else:
            lo, f_lo = mid, f_mid
            if side == 1:
                f_hi *= 0.5
            side = 1
    d = f_hi - f_lo
    return min(max(hi - f_hi * (hi - lo) / d if d > 0 else 0.5 * (lo + hi), lo), hi)


def main():
    blend = float(sys.argv[1]) if len(sys.argv) > 1 else 2.0
    cache = {}

    def voxels(i, j, k):
        if (i, j, k) not in cache:
            cache[(i, j, k)] = voxel_hu(i, j, k, blend)
        return cache[(i, j, k)]

    rng = random.Random(1)
    errors = {0: [], 1: [], 2: []}
    for _ in range(3000):
        theta, phi = math.acos(rng.uniform(-1, 1)), rng.uniform(0, 2 * math.pi)
        d = (math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta))
        o = [rng.uniform(-3, 3) for _ in range(3)]

        def f(t):
            return trilinear(voxels, o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t) - FIRST_OPAQUE_HU

        t = rng.uniform(0, STEP)
        before = f(t)
        while t < 40:
            after = f(t + STEP)
            if after >= 0 > before:
                break
            t, before = t + STEP, after
        if t >= 40:
            continue
        lo, hi = t, t + STEP
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if f(mid) >= 0 else (mid, hi)
        truth = 0.5 * (lo + hi)
        for n in errors:
            errors[n].append(abs(illinois(f, t, t + STEP, before, after, n) - truth) / STEP)
    for n, e in errors.items():
        e.sort()
        print("blend %.2f voxels, %d evaluations: error mean %.4f, 99th percentile %.4f, max %.4f of a step"
              % (blend, n, sum(e) / len(e), e[int(0.99 * len(e))], e[-1]))


if __name__ == "__main__":
    main()
