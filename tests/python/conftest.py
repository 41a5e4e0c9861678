"""Shared fixtures of the Python tests (run by CTest as python_tests; PYTHONPATH and SKELNAV_CLI
come from python/CMakeLists.txt). Phantoms are small tubes drawn in NumPy: a voxel is inside
when its centre lies within a radius of a polyline."""

import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest


def tube(shape, points, radius, spacing=(1, 1, 1), out=None, value=1):
    """Marks (with `value`) the voxels of `shape` whose centre (mm) lies within `radius` mm of
    the polyline `points` (mm)."""
    out = np.zeros(shape, dtype=np.int32) if out is None else out
    grid = np.stack(np.meshgrid(*[np.arange(n) * s for n, s in zip(shape, spacing)], indexing="ij"), axis=-1)
    inside = np.zeros(shape, dtype=bool)
    pts = np.asarray(points, dtype=float)
    for a, b in zip(pts[:-1], pts[1:]):
        ab = b - a
        t = np.clip(((grid - a) @ ab) / (ab @ ab), 0, 1)
        d = np.linalg.norm(grid - (a + t[..., None] * ab), axis=-1)
        inside |= d <= radius
    out[inside] = value
    return out


def y_phantom(shape=(40, 36, 48), spacing=(1, 1, 1)):
    """A bent tube with one side branch (a centerline and one branch)."""
    m = tube(shape, [(20, 18, 3), (20, 18, 20), (14, 16, 44)], 4.5, spacing)
    tube(shape, [(20, 18, 22), (32, 28, 36)], 3.0, spacing, out=m)
    return m.astype(bool)


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("SKELNAV_CLI") or shutil.which("skelnav")
    if not path:
        root = pathlib.Path(__file__).resolve().parents[2]
        candidate = root / "build" / "bin" / "skelnav"
        path = str(candidate) if candidate.exists() else None
    if not path or not os.path.exists(path):
        pytest.fail("the skelnav CLI was not found: set SKELNAV_CLI (CTest does) or build it")
    return path


def run(*args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"{args} failed ({r.returncode}): {r.stderr}")
    return r


def same_skeleton(a, b):
    """Every path and link point for point, and the ends (ijk, xyz, radius, dfs, tree links)."""
    assert tuple(a.source_ijk) == tuple(b.source_ijk)
    assert tuple(a.end_ijk) == tuple(b.end_ijk)
    assert len(a.paths) == len(b.paths)
    for p, q in zip(a.paths, b.paths):
        assert (p.id, p.level, p.parent, p.parent_index) == (q.id, q.level, q.parent, q.parent_index)
        np.testing.assert_array_equal(p.ijk, q.ijk)
        np.testing.assert_allclose(p.xyz_mm, q.xyz_mm, rtol=0, atol=1e-9)
        np.testing.assert_allclose(p.radius_mm, q.radius_mm, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(p.dfs_mm, q.dfs_mm, rtol=1e-6, atol=1e-6)
    assert len(a.links) == len(b.links)
    for p, q in zip(a.links, b.links):
        assert (p.path_a, p.index_a, p.path_b, p.index_b) == (q.path_a, q.index_a, q.path_b, q.index_b)
        np.testing.assert_array_equal(p.ijk, q.ijk)
