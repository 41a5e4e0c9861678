"""skelnav.skeletonize_labels gives each label exactly what skeletonize of that label alone gives."""

import numpy as np
import pytest

import skelnav
from conftest import same_skeleton, tube


@pytest.fixture(scope="module")
def labels():
    shape = (48, 40, 44)
    spacing = (1.0, 0.9, 1.1)
    v = np.zeros(shape, dtype=np.uint16)
    # Touching tubes (labels 3 and 7 share faces along their length), a separate one, a label
    # of two components (5: a long tube and a short stub), a tiny label (9, below min_voxels),
    # and a large label value (40000).
    tube(shape, [(10, 10, 3), (10, 10, 40)], 3.5, spacing, out=v, value=3)
    tube(shape, [(16, 10, 3), (16, 14, 40)], 3.0, spacing, out=v, value=7)
    tube(shape, [(35, 30, 5), (40, 20, 25), (30, 30, 40)], 3.0, spacing, out=v, value=40000)
    tube(shape, [(30, 5, 5), (44, 5, 40)], 2.5, spacing, out=v, value=5)
    tube(shape, [(4, 34, 30), (4, 34, 36)], 2.0, spacing, out=v, value=5)
    v[1:3, 1:3, 1:3] = 9
    return v, spacing


def test_each_label_as_alone(labels):
    v, spacing = labels
    got, skipped = skelnav.skeletonize_labels(v, spacing, min_voxels=50, threads=2, return_skipped=True)
    assert sorted(got) == [3, 5, 7, 40000]
    assert skipped[9] == 8
    for label, s in got.items():
        alone = skelnav.skeletonize(v == label, spacing)
        same_skeleton(s, alone)
        assert s.options["label"] == str(label)
    # The region is the label's largest 26-connected component (scipy's labelling, independent).
    from scipy import ndimage
    for label, s in got.items():
        components, n = ndimage.label(v == label, structure=np.ones((3, 3, 3)))
        assert s.region_voxels == np.bincount(components.ravel())[1:].max()
    # Label 5's stub (the smaller component) is left out, and reported.
    assert skipped[5] == int((v == 5).sum()) - got[5].region_voxels > 0


def test_threads_and_orders_agree(labels):
    v, spacing = labels
    a = skelnav.skeletonize_labels(v, spacing, min_voxels=50, threads=1)
    b = skelnav.skeletonize_labels(np.asfortranarray(v.astype(np.int64)), spacing, min_voxels=50, threads=2)
    assert sorted(a) == sorted(b)
    for label in a:
        same_skeleton(a[label], b[label])


def test_options_and_components(labels):
    v, spacing = labels
    got = skelnav.skeletonize_labels(v, spacing, min_voxels=20, levels=0, edge_cost="inverse-dfb", only=[5, 3])
    assert sorted(got) == [3, 5]
    same_skeleton(got[3], skelnav.skeletonize(v == 3, spacing, levels=0, edge_cost="inverse-dfb"))
    every = skelnav.skeletonize_labels(v, spacing, min_voxels=20, all_components=True, only=[5])
    assert len(every[5]) == 2  # the tube and the stub, largest first
    assert every[5][0].region_voxels > every[5][1].region_voxels
    same_skeleton(every[5][0], skelnav.skeletonize(v == 5, spacing))
    with pytest.raises(ValueError, match="no preview"):
        got[3].save_preview("/nonexistent/never.png")  # (regions dropped by default)
    kept = skelnav.skeletonize_labels(v, spacing, min_voxels=20, only=[3], keep_regions=True)
    assert kept[3].has_region and kept[3].preview().shape[2] == 4
    with pytest.raises(ValueError, match="does not hold"):
        skelnav.skeletonize_labels(v, spacing, only=[12])
    with pytest.raises(ValueError, match="unknown option"):
        skelnav.skeletonize_labels(v, spacing, source=(1, 2, 3))
    assert skelnav.skeletonize_labels(np.zeros((4, 4, 4), np.uint8), spacing) == {}
