"""Memory orders and dtypes give the same result; bad arrays raise ValueError with a message."""

import numpy as np
import pytest

import skelnav
from conftest import same_skeleton, y_phantom


@pytest.fixture(scope="module")
def phantom():
    return y_phantom()


@pytest.fixture(scope="module")
def reference(phantom):
    return skelnav.skeletonize(phantom, (1.0, 1.0, 1.2))


@pytest.mark.parametrize("dtype", [bool, np.uint8, np.int8, np.int16, np.uint16, np.int32, np.uint32, np.int64,
                                   np.uint64])
def test_dtypes(phantom, reference, dtype):
    a = phantom.astype(dtype) * (3 if dtype is not bool else 1)
    same_skeleton(skelnav.skeletonize(a, (1.0, 1.0, 1.2)), reference)


def test_memory_orders(phantom, reference):
    spacing = (1.0, 1.0, 1.2)
    c = np.ascontiguousarray(phantom)
    f = np.asfortranarray(phantom)
    # A transposed view of a differently laid out array: the same [i, j, k] values.
    t = np.ascontiguousarray(phantom.transpose(2, 0, 1)).transpose(1, 2, 0)
    big = np.zeros((phantom.shape[0] * 2, phantom.shape[1], phantom.shape[2] * 3), dtype=bool)
    big[::2, :, ::3] = phantom
    strided = big[::2, :, ::3]
    swapped = phantom.astype(">i4")  # big-endian
    reversed_twice = np.ascontiguousarray(phantom[::-1, :, ::-1])[::-1, :, ::-1]  # negative strides
    for a in [c, f, t, strided, swapped, reversed_twice]:
        np.testing.assert_array_equal(np.asarray(a, dtype=bool), phantom)
        same_skeleton(skelnav.skeletonize(a, spacing), reference)
    np.testing.assert_array_equal(skelnav.dfb(c, spacing), skelnav.dfb(t, spacing))
    np.testing.assert_array_equal(skelnav.dfb(c, spacing), skelnav.dfb(strided, spacing))
    np.testing.assert_array_equal(skelnav.dfb(c, spacing), skelnav.dfb(reversed_twice, spacing))


def test_threads_do_not_change_the_result(phantom, reference):
    same_skeleton(skelnav.skeletonize(phantom, (1.0, 1.0, 1.2), threads=1), reference)


def test_largest_component(phantom, reference):
    a = phantom.copy()
    a[0:3, 0:3, 0:3] = True  # a small separate component: ignored
    same_skeleton(skelnav.skeletonize(a, (1.0, 1.0, 1.2)), reference)
    assert reference.region_voxels == int(phantom.sum())


def test_bad_arrays():
    good = np.ones((4, 4, 4), bool)
    with pytest.raises(ValueError, match="2 dimensions.*3-D array"):
        skelnav.skeletonize(np.ones((5, 5), bool))
    with pytest.raises(ValueError, match="is empty"):
        skelnav.skeletonize(np.ones((0, 5, 5), bool))
    with pytest.raises(ValueError, match=r"spacing .*nan.* finite numbers > 0"):
        skelnav.skeletonize(good, (1, float("nan"), 1))
    with pytest.raises(ValueError, match=r"spacing .* finite numbers > 0"):
        skelnav.dfb(good, (1, 0, 1))
    with pytest.raises(ValueError, match="has no nonzero voxel"):
        skelnav.skeletonize(np.zeros((5, 5, 5), np.uint8))
    with pytest.raises(ValueError, match="dtype float64; give a bool or integer array"):
        skelnav.skeletonize(np.ones((5, 5, 5)))
    with pytest.raises(ValueError, match="2 dimensions"):
        skelnav.dfb(np.ones((5, 5), bool))
    with pytest.raises(ValueError, match="2 dimensions"):
        skelnav.skeletonize_labels(np.ones((5, 5), np.int32))


def test_bad_options(phantom):
    with pytest.raises(ValueError, match="edge_cost=\"nope\" is not a known cost"):
        skelnav.skeletonize(phantom, edge_cost="nope")
    with pytest.raises(ValueError, match="source_side=\"up\" is not valid"):
        skelnav.skeletonize(phantom, source_side="up")
    with pytest.raises(ValueError, match=r"source=\(0, 0, 0\) lies outside the navigable region"):
        skelnav.skeletonize(phantom, source=(0, 0, 0))
    with pytest.raises(ValueError, match="lies outside the volume"):
        skelnav.skeletonize(phantom, end=(500, 0, 0))
    with pytest.raises(ValueError, match="levels=-1 is not valid"):
        skelnav.skeletonize(phantom, levels=-1)
    with pytest.raises(ValueError, match="no such file|does not exist|not found|cannot"):
        skelnav.read_scan("/nonexistent/scan.nrrd")
    with pytest.raises(ValueError):
        skelnav.load_skeleton("/nonexistent/a.skel.json")
