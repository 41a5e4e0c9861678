#!/usr/bin/env python3
"""Compares the frames two builds of skelnav-render-bench wrote (bench/render/compare_builds.sh).

usage: compare_frames.py DIR_A DIR_B
For every PNG under DIR_A/POSE/ and its namesake under DIR_B/POSE/: the pixels that differ and how
many by more than 16 levels (worst channel); for the full-quality frames, each build's difference
from its own ray-per-pixel frame (mean worst-channel levels, pixels more than 16 levels off); and
the rays and samples of both builds' full-quality frames (from the bench's JSON).
"""
import glob
import json
import os
import sys

import numpy as np
from PIL import Image


def rgb(path):
    return np.asarray(Image.open(path)).astype(int)[..., :3]


def worst_channel(a, b):
    return np.abs(a - b).max(axis=2)


def main(a_dir, b_dir):
    for a_path in sorted(glob.glob(os.path.join(a_dir, '*', '*.png'))):
        name = os.path.relpath(a_path, a_dir)
        d = worst_channel(rgb(a_path), rgb(os.path.join(b_dir, name)))
        line = f'{name}: {int((d > 0).sum())} pixels differ, {int((d > 16).sum())} by more than 16 levels'
        if '_full_' in name:
            parts = []
            for label, root in (('A', a_dir), ('B', b_dir)):
                full = rgb(os.path.join(root, name))
                every = rgb(os.path.join(root, name.replace('_full_', '_every_pixel_')))
                e = worst_channel(full, every)
                parts.append(f'{label} {e.mean():.4f} levels, {int((e > 16).sum())} > 16')
            line += '; against a ray per pixel: ' + ', '.join(parts)
        print(line)
    for a_path in sorted(glob.glob(os.path.join(a_dir, '*', '*.json'))):
        name = os.path.relpath(a_path, a_dir)
        runs = [json.load(open(os.path.join(root, name)))['ours'] for root in (a_dir, b_dir)]
        cells = [[(o['size'], o['rays'], o['samples']) for o in r if o['quality'] == 'full'] for r in runs]
        print(f'{name}: (size, rays, samples) A {cells[0]} B {cells[1]}')


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
