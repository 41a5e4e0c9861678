"""skelnav.dfb against a brute-force nearest-background search."""

import numpy as np

import skelnav


def brute_force_dfb(mask, spacing):
    padded = np.pad(mask, 1)  # beyond the array counts as outside
    inside = np.argwhere(padded) * spacing
    outside = np.argwhere(~padded) * spacing
    out = np.zeros(padded.shape, dtype=np.float64)
    d2 = ((inside[:, None, :] - outside[None, :, :]) ** 2).sum(-1).min(axis=1)
    out[tuple(np.argwhere(padded).T)] = np.sqrt(d2)
    return out[1:-1, 1:-1, 1:-1]


def test_dfb_matches_brute_force():
    rng = np.random.default_rng(27)
    for spacing in [(1.0, 1.0, 1.0), (0.7, 1.1, 2.5)]:
        mask = rng.random((11, 9, 8)) < 0.75
        got = skelnav.dfb(mask, spacing)
        assert got.dtype == np.float32 and got.shape == mask.shape
        np.testing.assert_allclose(got, brute_force_dfb(mask, np.array(spacing)), rtol=1e-6, atol=1e-6)
        assert (got[~mask] == 0).all()


def test_dfb_threads_and_components():
    rng = np.random.default_rng(5)
    mask = rng.random((20, 18, 16)) < 0.8
    a = skelnav.dfb(mask, (1, 2, 3), threads=1)
    b = skelnav.dfb(mask, (1, 2, 3), threads=2)
    np.testing.assert_array_equal(a, b)
    assert (a[mask] > 0).all()  # every component counts, not only the largest
