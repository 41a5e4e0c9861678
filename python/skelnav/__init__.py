"""skelnav: distance-field skeletons (centerlines) of volumetric scans, from Python.

Arrays are indexed [i, j, k] as nibabel and kimimaro index them (i the fastest axis of the
file); any memory order; bool or any integer dtype (nonzero = inside). Spacing is in mm per
voxel along i, j, k. Every call runs the library functions the `skelnav` CLI runs, with the
CLI's defaults, so results equal `skelnav skeleton ... --mask` point for point. The compute
runs with the GIL released; Ctrl-C interrupts it (KeyboardInterrupt). Bad input raises
ValueError with the CLI's message (what is wrong, what to do).

    dfb(mask, spacing=(1, 1, 1), threads=0)                 -> float32 array (mm, 0 outside)
    skeletonize(mask, spacing=(1, 1, 1), *, source=None, end=None, source_side="farthest",
                levels=None, edge_cost=None, min_branch_length_mm=None, threads=0) -> Skeleton
    skeletonize_labels(labels, spacing, *, min_voxels=1000, threads=0, **options)
                                                            -> {label: Skeleton}
    skeletonize_file(path, *, mask=None, label=None, auto_lumen=False, threshold=None, seed=None,
                     ...)                                   -> Skeleton
    read_scan(path) -> (float32 array [i, j, k], Geometry);  load_skeleton(path) -> Skeleton
    Skeleton.paths, .links, .save(path), .save_preview(path), .to_networkx(), .edge_list()

docs/python.md has examples.
"""

import numbers

import numpy as np

from . import _skelnav
from ._skelnav import Geometry, Link, Path, Skeleton, load_skeleton
from .graph import edge_list, to_networkx

__all__ = ["dfb", "skeletonize", "skeletonize_labels", "skeletonize_file", "read_scan", "load_skeleton",
           "Skeleton", "Path", "Link", "Geometry", "to_networkx", "edge_list", "EDGE_COSTS", "SOURCE_SIDES"]

EDGE_COSTS = ("inverse-dfb-squared", "inverse-dfb", "length-over-dfb", "length-over-dfb-squared")
SOURCE_SIDES = ("farthest", "lowest-slice", "highest-slice")

Skeleton.to_networkx = to_networkx
Skeleton.edge_list = edge_list


def _volume(array, what):
    """A 3-D integer array as the compiled module wants it: native byte order, bool viewed as
    uint8, any strides (read in place: no copy of a C- or Fortran-ordered array or a view)."""
    a = np.asarray(array)
    if a.ndim != 3:
        raise ValueError(f"{what} has {a.ndim} dimension{'s' if a.ndim != 1 else ''} (shape {a.shape}); "
                         "give a 3-D array indexed [i, j, k] (a volume)")
    if a.size == 0:
        raise ValueError(f"{what} is empty (shape {a.shape}); give a volume with at least one voxel on each axis")
    if a.dtype == np.bool_:
        a = a.view(np.uint8)
    elif np.issubdtype(a.dtype, np.integer):
        if not a.dtype.isnative:
            a = a.astype(a.dtype.newbyteorder("="))
    else:
        raise ValueError(f"{what} has dtype {a.dtype}; give a bool or integer array (nonzero = inside), "
                         f"e.g. ({what.split()[-1]} > 0.5) for a probability map")
    if any(s % a.itemsize for s in a.strides):
        a = np.ascontiguousarray(a)  # (a view with strides of part of an element)
    return a


def _triple(value, what, kind=float):
    try:
        t = tuple(kind(x) for x in value)
    except TypeError:
        raise ValueError(f"{what} {value!r} is not valid: give three numbers (along i, j, k)") from None
    if len(t) != 3:
        raise ValueError(f"{what} {value!r} is not valid: give three numbers (along i, j, k)")
    return t


def _voxel(value, what):
    if value is None:
        return None
    t = _triple(value, what, kind=lambda x: x)
    if not all(isinstance(x, numbers.Integral) for x in t):
        raise ValueError(f"{what}={value!r} is not valid: give a voxel (i, j, k) of whole numbers")
    return tuple(int(x) for x in t)


def _geometry(spacing, origin, direction):
    spacing = _triple(spacing, "spacing")
    origin = _triple(origin, "origin")
    d = np.eye(3) if direction is None else np.asarray(direction, dtype=float)
    if d.size != 9:
        raise ValueError("direction is not valid: give a 3x3 matrix (column c = index axis c in LPS)")
    return spacing, origin, tuple(d.reshape(9).tolist())


def _skeleton_call(source=None, end=None, source_side="farthest", levels=None, edge_cost=None,
                   min_branch_length_mm=None, min_branch_salience=None, tip_clearance=None):
    c = _skelnav._SkeletonCall()
    c.source_ijk = _voxel(source, "source")
    c.end_ijk = _voxel(end, "end")
    c.source_side = "farthest" if source_side is None else str(source_side)
    if levels is not None:
        if not isinstance(levels, numbers.Integral):
            raise ValueError(f"levels={levels!r} is not valid: give a whole number from 0 (centerline only), or None")
        c.levels = int(levels)
    if edge_cost is not None:
        c.edge_cost = str(edge_cost)
    if min_branch_length_mm is not None:
        c.min_branch_length_mm = float(min_branch_length_mm)
    if min_branch_salience is not None:
        c.min_branch_salience = float(min_branch_salience)
    if tip_clearance is not None:
        c.tip_clearance_ratio = float(tip_clearance)
    return c


def dfb(mask, spacing=(1, 1, 1), threads=0):
    """Exact Euclidean distance (mm) from each nonzero voxel's centre to the nearest zero voxel's
    centre (voxels beyond the array count as zero), with anisotropic spacing: a float32 array of
    the mask's shape, 0 outside. Every nonzero voxel counts, whatever component it is in."""
    a = _volume(mask, "mask")
    return _skelnav._dfb(a, _triple(spacing, "spacing"), int(threads))


def skeletonize(mask, spacing=(1, 1, 1), *, source=None, end=None, source_side="farthest", levels=None,
                edge_cost=None, min_branch_length_mm=None, min_branch_salience=None, tip_clearance=None,
                connectivity=26, origin=(0, 0, 0), direction=None, threads=0):
    """The skeleton (centerline + branches + links) of the mask's largest connected component
    (26-connected; `connectivity=6` for faces only), as `skelnav skeleton --mask` computes it
    with the same options. source/end: voxels (i, j, k) inside that component (automatic when
    None); source_side: "farthest", "lowest-slice" or "highest-slice"; levels: branch levels
    (None: all; 0: centerline only); edge_cost: one of EDGE_COSTS (None: "inverse-dfb-squared");
    min_branch_length_mm > 0: the paper's length test instead of the salience test.
    origin (mm, LPS) and direction (3x3) place the grid (default: identity at 0)."""
    a = _volume(mask, "mask")
    call = _skeleton_call(source, end, source_side, levels, edge_cost, min_branch_length_mm,
                          min_branch_salience, tip_clearance)
    s, o, d = _geometry(spacing, origin, direction)
    return _skelnav._skeletonize(a, s, o, d, int(connectivity), call, int(threads))


def skeletonize_labels(labels, spacing=(1, 1, 1), *, min_voxels=1000, threads=0, all_components=False,
                       only=None, connectivity=26, origin=(0, 0, 0), direction=None, return_skipped=False,
                       keep_regions=False, **options):
    """{label: Skeleton} for every nonzero label of a label volume (kimimaro.skeletonize's
    shape of result). One pass over the volume finds every label's voxel count and bounding box;
    each label is then cropped to its box and skeletonized, labels in parallel over `threads`
    (0: all cores) in C++ with the GIL released, each label serially (the same result for any
    thread count).

    Components of one label: by default a label's skeleton is that of its largest connected
    component (26-connected), exactly what skeletonize(labels == L) gives; its other components
    are left out. With all_components=True the value is a list of Skeletons, one per component
    of at least min_voxels voxels, largest first. Labels with fewer than min_voxels voxels are
    left out. keep_regions=True keeps each label's region and DFB with its Skeleton, for
    save_preview (12+ bytes per labelled voxel; by default they are dropped). return_skipped=True also returns {label: voxels left out} (small labels and the
    components not skeletonized). only=[labels] restricts the run to those labels.
    **options: skeletonize's keywords (source_side, levels, edge_cost, min_branch_length_mm,
    min_branch_salience, tip_clearance)."""
    unknown = set(options) - {"source_side", "levels", "edge_cost", "min_branch_length_mm",
                              "min_branch_salience", "tip_clearance"}
    if unknown:
        raise ValueError(f"skeletonize_labels got unknown option(s) {sorted(unknown)}; it takes source_side, levels, "
                         "edge_cost, min_branch_length_mm, min_branch_salience, tip_clearance (no source/end: "
                         "they would be voxels of one label)")
    a = _volume(labels, "labels")
    if not isinstance(min_voxels, numbers.Integral) or min_voxels < 1:
        raise ValueError(f"min_voxels={min_voxels!r} is not valid: give a whole number >= 1")
    lc = _skelnav._LabelsCall()
    lc.connectivity = int(connectivity)
    lc.all_components = bool(all_components)
    lc.min_voxels = int(min_voxels)
    lc.threads = int(threads)
    lc.keep_regions = bool(keep_regions)
    if only is not None:
        lc.labels = [int(x) for x in only]
    call = _skeleton_call(**options)
    s, o, d = _geometry(spacing, origin, direction)
    skeletons, skipped = _skelnav._skeletonize_labels(a, s, o, d, lc, call)
    return (skeletons, skipped) if return_skipped else skeletons


def _text(value, sep, what, count):
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    try:
        parts = [float(x) for x in value]
    except TypeError:
        raise ValueError(f"{what}={value!r} is not valid") from None
    if len(parts) != count:
        raise ValueError(f"{what}={value!r} is not valid: give {count} numbers")
    return sep.join(repr(int(x)) if float(x).is_integer() else repr(x) for x in parts)


def skeletonize_file(path, *, mask=None, label=None, auto_lumen=False, threshold=None, seed=None, seed_mm=None,
                     airway=False, connectivity=None, air_max_hu=-800, keep_holes=False, fill_holes=False,
                     series=None, volume=None, source=None, end=None, source_side="farthest", levels=None, edge_cost=None,
                     min_branch_length_mm=None, min_branch_salience=None, tip_clearance=None, threads=0,
                     return_description=False):
    """`skelnav skeleton PATH [region options]` as a call: reads the scan, builds the navigable
    region with the CLI's region options and code, and returns its Skeleton (whose
    save_preview writes the CLI's --preview). Region options (exactly one mode):
      mask="m.nii.gz" (or mask=True: PATH is its own mask) [label=N];
      threshold=(lo, hi) or "lo:hi" with seed=(i, j, k) or seed_mm=(x, y, z);
      airway=True with seed=...;  auto_lumen=True [air_max_hu=-800].
    series=UID picks a DICOM series, volume=N a 4-D file's volume (default: the first).
    return_description=True also returns the CLI's description of the region chosen."""
    r = _skelnav._RegionOptions()
    if mask is True:
        r.mask_path = str(path)
    elif mask:
        r.mask_path = str(mask)
    if label is not None:
        r.label = int(label)
    r.threshold = _text(threshold, ":", "threshold", 2)
    r.seed_ijk = _text(seed, ",", "seed", 3)
    r.seed_mm = _text(seed_mm, ",", "seed_mm", 3)
    if connectivity is not None:
        r.connectivity = int(connectivity)
    r.airway = bool(airway)
    r.auto_lumen = bool(auto_lumen)
    r.air_max_hu = float(air_max_hu)
    r.keep_holes = bool(keep_holes)
    r.fill_holes = bool(fill_holes)
    r.series_uid = series or ""
    if volume is not None:
        r.volume = int(volume)
    call = _skeleton_call(source, end, source_side, levels, edge_cost, min_branch_length_mm,
                          min_branch_salience, tip_clearance)
    skeleton, description = _skelnav._skeletonize_file(str(path), r, call, int(threads))
    return (skeleton, description) if return_description else skeleton


def read_scan(path, series=None, volume=None):
    """Read a scan (DICOM folder, .nii/.nii.gz, .nrrd/.nhdr, .mha/.mhd) as the CLI reads it:
    (float32 array indexed [i, j, k], Geometry with spacing (mm), origin (mm, LPS), direction).
    series: a DICOM series UID; volume: the volume of a 4-D file (default: the first)."""
    return _skelnav.read_scan(str(path), series or "", -1 if volume is None else int(volume))
