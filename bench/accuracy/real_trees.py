#!/usr/bin/python3
"""Real trees (issue 25, items 5 and 6): our skeleton's tips against the endpoints of a
topological thinning of the same mask.

Run with Debian's /usr/bin/python3 (python3-numpy, python3-scipy, python3-skimage 0.19):

    /usr/bin/python3 bench/accuracy/real_trees.py SKELNAV_BINARY OUT_DIR [--cases a,b,...]

For each case (a real segmentation mask, or the chest CT with the airway region options):
  1. `skelnav skeleton INPUT <region options> -o OUT_DIR/CASE.skel.json -q --force` with the
     default skeleton options, timed (wall clock of the whole command);
  2. `skelnav region INPUT <region options> -o OUT_DIR/CASE.region.nrrd -q --force` gives the
     region skelnav used as an array (we parse the NRRD here: no nibabel / SimpleITK);
  3. skimage.morphology.skeletonize_3d (Lee et al. 1994) on the region's bounding box (+1 voxel
     of padding), timed; its endpoints are the skeleton voxels with exactly one 26-neighbour;
  4. our free ends = E (first point of path 0), S (last point of path 0) and the first point of
     each branch, minus the ends at a link (a link point on the same path within 2 x the end's
     radius: the loop the tree cut continues there, so it is not a tip);
  5. ours and the thinning's ends are matched one-to-one, nearest pairs first, in mm, within
     tolerance = max(2 x largest spacing, our end's radius + largest spacing) mm.

Prints a Markdown table (one row per case) and writes OUT_DIR/real_trees.json with every number.
If the shared data directory is absent it prints a note and exits 0; missing cases are skipped.
"""
import argparse
import gzip
import json
import os
import subprocess
import sys
import time

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree
from skimage.morphology import skeletonize_3d

DATA = "/work/shared/data"
TREES = f"{DATA}/med-rad-trees"
TOTALSEG = f"{DATA}/totalsegmentator-example"
CHEST_DICOM = f"{DATA}/lidc-idri-0314-chest-ct/dicom"

# Region options of the chest CT for `skelnav region` ...
CHEST_REGION = ["--airway", "--seed", "240,236,260"]
# ... and for `skelnav skeleton` (which also takes where the source lies).
CHEST_SKELETON = CHEST_REGION + ["--source-side", "highest-slice"]


def mask_case(name, path, note=""):
    """A case whose input is a 0/1 mask: the mask is both the scan and the region."""
    return {"name": name, "input": path, "region_args": ["--mask", path],
            "skeleton_args": ["--mask", path], "note": note}


# Every case, in the order of the table. The colon's scan is ct.nii.gz, its region colon.nii.gz.
CASES = [
    mask_case("airway_resp1", f"{TREES}/airway_resp1.nii.gz"),
    mask_case("airway_resp2", f"{TREES}/airway_resp2.nii.gz"),
    mask_case("airway_resp3", f"{TREES}/airway_resp3.nii.gz"),
    mask_case("brain_vessels_1", f"{TREES}/brain_vessels_1.nii.gz"),
    mask_case("liver_portal_vein_1", f"{TREES}/liver_portal_vein_1.nii.gz"),
    {"name": "totalseg_colon", "input": f"{TOTALSEG}/ct.nii.gz",
     "region_args": ["--mask", f"{TOTALSEG}/masks/colon.nii.gz"],
     "skeleton_args": ["--mask", f"{TOTALSEG}/masks/colon.nii.gz"],
     "note": "a colon: no branch expected"},
    {"name": "lidc_0314_airway", "input": CHEST_DICOM,
     "region_args": CHEST_REGION, "skeleton_args": CHEST_SKELETON,
     "note": "chest CT, airway region from the seed"},
]


# ---------------------------------------------------------------------------------------------
# Running skelnav


def run_skelnav(binary, args, timeout_s=900):
    """Run `binary args...`, return its wall-clock time in seconds; raise on failure.

    The binary may be missing for a moment while another engineer relinks it: wait and retry."""
    for _ in range(10):
        if os.access(binary, os.X_OK):
            break
        print(f"note: {binary} is missing (being relinked?); waiting 30 s", file=sys.stderr)
        time.sleep(30)
    t0 = time.perf_counter()
    done = subprocess.run([binary] + args, capture_output=True, text=True, timeout=timeout_s)
    seconds = time.perf_counter() - t0
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join([binary] + args)} failed ({done.returncode}): "
                           f"{done.stderr.strip()[-500:]}")
    return seconds


# ---------------------------------------------------------------------------------------------
# Reading a NRRD (the region mask skelnav writes)

NRRD_TYPES = {
    "unsigned char": np.uint8, "uchar": np.uint8, "uint8": np.uint8, "uint8_t": np.uint8,
    "signed char": np.int8, "char": np.int8, "int8": np.int8, "int8_t": np.int8,
    "short": np.int16, "int16": np.int16, "signed short": np.int16, "int16_t": np.int16,
    "unsigned short": np.uint16, "ushort": np.uint16, "uint16": np.uint16, "uint16_t": np.uint16,
    "int": np.int32, "int32": np.int32, "signed int": np.int32, "int32_t": np.int32,
    "unsigned int": np.uint32, "uint": np.uint32, "uint32": np.uint32, "uint32_t": np.uint32,
    "float": np.float32, "double": np.float64,
}


def read_nrrd(path):
    """Return (array of shape (nz, ny, nx), spacing (sx, sy, sz) in mm) of a 3D NRRD file.

    Handles what skelnav writes: an attached header ending at the first blank line,
    `encoding: raw` or `gzip`, `sizes`, `type`, `endian` and `space directions`."""
    with open(path, "rb") as f:
        blob = f.read()
    end = blob.find(b"\n\n")
    if not blob.startswith(b"NRRD") or end < 0:
        raise ValueError(f"{path}: not an attached-header NRRD")
    fields = {}
    for line in blob[:end].decode("ascii").splitlines()[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        fields[key.strip().lower()] = value.strip().lstrip("=").strip()
    sizes = [int(s) for s in fields["sizes"].split()]
    if len(sizes) != 3:
        raise ValueError(f"{path}: expected a 3D image, sizes are {sizes}")
    dtype = np.dtype(NRRD_TYPES[fields["type"].lower()])
    if dtype.itemsize > 1:
        dtype = dtype.newbyteorder("<" if fields.get("endian", "little") == "little" else ">")
    payload = blob[end + 2:]
    encoding = fields.get("encoding", "raw").lower()
    if encoding in ("gzip", "gz"):
        payload = gzip.decompress(payload)
    elif encoding != "raw":
        raise ValueError(f"{path}: unsupported encoding {encoding}")
    nx, ny, nz = sizes
    data = np.frombuffer(payload, dtype=dtype, count=nx * ny * nz).reshape(nz, ny, nx)
    # `space directions: (a,b,c) (d,e,f) (g,h,i)`: one vector per index axis; its length is
    # that axis' spacing.
    vectors = fields["space directions"].replace(")", "").split("(")[1:]
    spacing = np.array([np.linalg.norm([float(v) for v in vec.split(",")]) for vec in vectors])
    return data, spacing


# ---------------------------------------------------------------------------------------------
# Our free ends


def end_is_linked(path, at, links, path_id):
    """True when the end at index `at` of `path` has a link point on the same path within
    2 x the end's radius (the rule of skelnav's Skeleton::end_is_linked)."""
    end_xyz = np.asarray(path["xyz_mm"][at], dtype=float)
    reach = 2.0 * path["radius_mm"][at] + 1e-9
    for link in links:
        for on, index in ((link["path_a"], link["index_a"]), (link["path_b"], link["index_b"])):
            if on == path_id and np.linalg.norm(np.asarray(path["xyz_mm"][index]) - end_xyz) <= reach:
                return True
    return False


def our_free_ends(skel):
    """The skeleton's free ends as a list of dicts {kind, path, ijk, radius_mm}, and the number
    of ends left out because they are at a link."""
    links = skel.get("links", [])
    candidates = []
    for path in skel["paths"]:
        pid = path["id"]
        if path["level"] == 0:
            candidates.append(("E", pid, path, 0))                        # first point: the end E
            candidates.append(("S", pid, path, len(path["ijk"]) - 1))     # last point: the source S
        else:
            candidates.append(("tip", pid, path, 0))                      # a branch's tip T
    ends, linked = [], 0
    for kind, pid, path, at in candidates:
        if end_is_linked(path, at, links, pid):
            linked += 1
            continue
        ends.append({"kind": kind, "path": pid, "ijk": path["ijk"][at],
                     "radius_mm": float(path["radius_mm"][at])})
    return ends, linked


# ---------------------------------------------------------------------------------------------
# The thinning


def thinning_endpoints(mask):
    """Thin `mask` (shape (nz, ny, nx)) on its bounding box + 1 voxel of padding.

    Returns (endpoints as scan ijk, shape (n, 3), skeleton voxel count, isolated voxel count,
    number of 26-connected components of the skeleton, seconds spent in skeletonize_3d)."""
    zz, yy, xx = np.nonzero(mask)
    lo = np.array([zz.min(), yy.min(), xx.min()])
    hi = np.array([zz.max(), yy.max(), xx.max()]) + 1
    # The bounding box, then one voxel of background on every side (even where the box touches
    # the image border) so the thinning sees the region's surface everywhere.
    box = np.pad(mask[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] > 0, 1)
    shift = lo - 1  # box index + shift = scan index (z, y, x)

    t0 = time.perf_counter()
    skeleton = skeletonize_3d(box) > 0
    seconds = time.perf_counter() - t0

    # Neighbour count of each skeleton voxel: the 3x3x3 sum minus the voxel itself.
    neighbours = ndimage.convolve(skeleton.astype(np.uint8), np.ones((3, 3, 3), np.uint8),
                                  mode="constant") - 1
    ez, ey, ex = np.nonzero(skeleton & (neighbours == 1))
    isolated = int(np.count_nonzero(skeleton & (neighbours == 0)))
    components = ndimage.label(skeleton, structure=np.ones((3, 3, 3)))[1]  # 26-connected pieces
    endpoints = np.stack([ex + shift[2], ey + shift[1], ez + shift[0]], axis=1)  # scan i, j, k
    return endpoints, int(skeleton.sum()), isolated, components, seconds


# ---------------------------------------------------------------------------------------------
# Matching


def match_ends(ours, theirs_ijk, spacing):
    """One-to-one matching of our ends with the thinning's endpoints, nearest pairs first.

    Our end e may take an endpoint within max(2 x largest spacing, radius(e) + largest spacing)
    mm. Returns a list of (our index, their index, distance mm)."""
    largest = float(spacing.max())
    if not ours or len(theirs_ijk) == 0:
        return []
    ours_mm = np.array([e["ijk"] for e in ours], dtype=float) * spacing
    theirs_mm = np.asarray(theirs_ijk, dtype=float) * spacing
    tree = cKDTree(theirs_mm)
    pairs = []  # every candidate pair within its tolerance
    for a, e in enumerate(ours):
        tolerance = max(2.0 * largest, e["radius_mm"] + largest)
        for b in tree.query_ball_point(ours_mm[a], tolerance):
            pairs.append((float(np.linalg.norm(ours_mm[a] - theirs_mm[b])), a, b))
    pairs.sort()
    taken_a, taken_b, matches = set(), set(), []
    for d, a, b in pairs:  # greedy: the shortest remaining pair whose two ends are both free
        if a not in taken_a and b not in taken_b:
            taken_a.add(a)
            taken_b.add(b)
            matches.append((a, b, d))
    return matches


# ---------------------------------------------------------------------------------------------
# One case


def run_case(binary, case, out_dir):
    name = case["name"]
    skel_path = os.path.join(out_dir, f"{name}.skel.json")
    region_path = os.path.join(out_dir, f"{name}.region.nrrd")

    ours_s = run_skelnav(binary, ["skeleton", case["input"]] + case["skeleton_args"]
                         + ["-o", skel_path, "-q", "--force"])
    run_skelnav(binary, ["region", case["input"]] + case["region_args"]
                + ["-o", region_path, "-q", "--force"])
    with open(skel_path) as f:
        skel = json.load(f)
    mask, spacing = read_nrrd(region_path)
    spacing_skel = np.array(skel["volume"]["spacing"], dtype=float)
    if list(mask.shape[::-1]) != list(skel["volume"]["dims"]) or not np.allclose(spacing, spacing_skel,
                                                                                  rtol=1e-4):
        raise RuntimeError(f"{name}: region grid {mask.shape[::-1]} {spacing} differs from the "
                           f"skeleton's {skel['volume']['dims']} {spacing_skel}")

    ours, linked = our_free_ends(skel)
    theirs, thin_voxels, isolated, thin_components, thin_s = thinning_endpoints(mask)
    matches = match_ends(ours, theirs, spacing)

    n_ours, n_theirs, n_matched = len(ours), len(theirs), len(matches)
    matched_ours = {a for a, _, _ in matches}
    distances = [d for _, _, d in matches]
    # Our unmatched ends, each with its tolerance and the distance to the nearest thinning
    # endpoint (matched or not): tells a tip just outside the tolerance from one with nothing near.
    largest = float(spacing.max())
    tree = cKDTree(np.asarray(theirs, dtype=float) * spacing) if len(theirs) else None
    unmatched = []
    for i, e in enumerate(ours):
        if i in matched_ours:
            continue
        nearest = float(tree.query(np.array(e["ijk"], dtype=float) * spacing)[0]) if tree else None
        unmatched.append(dict(e, tolerance_mm=max(2.0 * largest, e["radius_mm"] + largest),
                              nearest_thinning_endpoint_mm=nearest))
    return {
        "case": name, "input": case["input"], "note": case["note"],
        "dims": skel["volume"]["dims"], "spacing_mm": spacing.tolist(),
        "region_voxels": int(np.count_nonzero(mask)),
        "paths": len(skel["paths"]),
        "branches": len(skel["paths"]) - 1,
        "max_level": max(p["level"] for p in skel["paths"]),
        "links": len(skel.get("links", [])),
        "linked_ends": linked,
        "our_free_ends": n_ours,
        "thinning_endpoints": n_theirs,
        "thinning_voxels": thin_voxels,
        "thinning_isolated_voxels": isolated,
        "thinning_components": thin_components,
        "matched": n_matched,
        "precision": n_matched / n_ours if n_ours else float("nan"),
        "recall": n_matched / n_theirs if n_theirs else float("nan"),
        "match_distance_mm": {"mean": float(np.mean(distances)) if distances else float("nan"),
                              "max": float(np.max(distances)) if distances else float("nan")},
        "tolerance_floor_mm": 2.0 * float(spacing.max()),
        "our_seconds": ours_s,
        "thinning_seconds": thin_s,
        "unmatched_ours": unmatched,
    }


# ---------------------------------------------------------------------------------------------


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("binary", help="the skelnav executable")
    parser.add_argument("out_dir", help="where the skeletons, regions and real_trees.json go")
    parser.add_argument("--cases", help="comma-separated case names (default: all): "
                        + ",".join(c["name"] for c in CASES))
    args = parser.parse_args()

    if not os.path.isdir(DATA):
        print(f"note: {DATA} is absent; no real trees to compare. Nothing done.")
        return 0
    cases = CASES
    if args.cases:
        wanted = args.cases.split(",")
        unknown = [w for w in wanted if w not in {c["name"] for c in CASES}]
        if unknown:
            parser.error(f"unknown case(s) {', '.join(unknown)}")
        cases = [c for c in CASES if c["name"] in wanted]
    os.makedirs(args.out_dir, exist_ok=True)

    results, skipped = [], []
    t_start = time.perf_counter()
    for case in cases:
        needed = [case["input"]] + [a for a in case["region_args"] if a.startswith("/")]
        missing = sorted({p for p in needed if not os.path.exists(p)})
        if missing:
            print(f"skip {case['name']}: missing {', '.join(missing)}", file=sys.stderr)
            skipped.append({"case": case["name"], "missing": missing})
            continue
        print(f"{case['name']} ...", file=sys.stderr, flush=True)
        try:
            results.append(run_case(args.binary, case, args.out_dir))
        except (RuntimeError, subprocess.TimeoutExpired, ValueError, KeyError) as err:
            print(f"skip {case['name']}: {err}", file=sys.stderr)
            skipped.append({"case": case["name"], "error": str(err)})
    total_s = time.perf_counter() - t_start

    # The Markdown table.
    print("Our free ends (E, S and branch tips, minus the ends at a link) against the endpoints of "
          "skimage.morphology.skeletonize_3d on the same region; `skelnav skeleton INPUT --mask "
          "INPUT -o CASE.skel.json -q --force` (default options; the chest CT: `--airway --seed "
          "240,236,260 --source-side highest-slice`). One-to-one matching, nearest pairs first, "
          "within max(2 x largest spacing, our end's radius + largest spacing) mm.")
    print()
    print("| case | spacing (mm) | region voxels | branches | links | our free ends | thinning endpoints "
          "| matched | precision | recall | mean match (mm) | our time (s) | thinning time (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        sp = " x ".join(f"{s:.3g}" for s in r["spacing_mm"])
        mean_match = r["match_distance_mm"]["mean"]
        mean_match = "-" if np.isnan(mean_match) else f"{mean_match:.2f}"
        print(f"| {r['case']} | {sp} | {r['region_voxels']} | {r['branches']} | {r['links']} "
              f"| {r['our_free_ends']} | {r['thinning_endpoints']} | {r['matched']} "
              f"| {r['precision']:.2f} | {r['recall']:.2f} | {mean_match} "
              f"| {r['our_seconds']:.2f} | {r['thinning_seconds']:.2f} |")
    for s in skipped:
        why = s.get("error") or "missing " + ", ".join(s["missing"])
        print(f"| {s['case']} | skipped: {why} |" + " |" * 11)

    report = {"format": "skelnav-real-trees", "binary": os.path.abspath(args.binary),
              "tolerance": "max(2 * largest_spacing_mm, our_end_radius_mm + largest_spacing_mm)",
              "total_seconds": total_s, "cases": results, "skipped": skipped}
    with open(os.path.join(args.out_dir, "real_trees.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(f"\n({len(results)} cases in {total_s:.0f} s; {args.out_dir}/real_trees.json)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
