"""python3 -m skelnav.batch on a local cluster of 2 workers: small phantoms plus one corrupt
file and one empty mask: every good output, a summary that names the failures, exit status 2,
and a rerun that skips what is done."""

import csv
import json
import os
import subprocess
import sys

import numpy as np

import skelnav
from conftest import same_skeleton, tube


def write_nrrd(path, mask, spacing):
    header = ("NRRD0004\ntype: uint8\ndimension: 3\nspace: left-posterior-superior\n"
              f"sizes: {mask.shape[0]} {mask.shape[1]} {mask.shape[2]}\n"
              f"space directions: ({spacing[0]},0,0) (0,{spacing[1]},0) (0,0,{spacing[2]})\n"
              "space origin: (0,0,0)\nendian: little\nencoding: raw\n\n")
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.asfortranarray(mask.astype(np.uint8)).tobytes(order="F"))


def batch(*args):
    return subprocess.run([sys.executable, "-m", "skelnav.batch", *map(str, args)], capture_output=True, text=True,
                          timeout=240)


def read_summary(path):
    with open(path, newline="") as f:
        return {row["input"]: row for row in csv.DictReader(f)}


def test_batch_local_cluster(tmp_path):
    masks = {}
    shape = (30, 28, 36)
    for n, (bend, r) in enumerate([(6, 4.0), (-4, 3.5), (0, 3.0)]):
        m = tube(shape, [(15, 14, 2), (15 + bend, 14, 18), (15, 14 - bend, 33)], r).astype(bool)
        masks[f"tube{n}"] = m
        write_nrrd(tmp_path / f"tube{n}.nrrd", m, (1.0, 1.0, 1.5))
    (tmp_path / "corrupt.nrrd").write_bytes(b"NRRD0004\ntype: uint8\nsizes: 3 zz\n\ngarbage")
    write_nrrd(tmp_path / "empty.nrrd", np.zeros(shape, bool), (1, 1, 1))
    inputs = [tmp_path / f"{name}.nrrd" for name in ["tube0", "corrupt", "tube1", "empty", "tube2"]]
    out = tmp_path / "out"

    r = batch(*inputs, "--out", out, "--workers", 2, "--mask")
    assert r.returncode == 2, r.stderr
    assert "FAILED" in r.stderr and "[5/5]" in r.stderr  # progress as tasks finish
    rows = read_summary(out / "summary.csv")
    assert len(rows) == 5
    assert rows[str(tmp_path / "corrupt.nrrd")]["status"] == "failed"
    assert rows[str(tmp_path / "corrupt.nrrd")]["error"] != ""
    assert rows[str(tmp_path / "empty.nrrd")]["status"] == "failed"
    assert "no nonzero voxel" in rows[str(tmp_path / "empty.nrrd")]["error"]
    for name, m in masks.items():
        row = rows[str(tmp_path / f"{name}.nrrd")]
        assert row["status"] == "ok", row
        assert int(row["region_voxels"]) == int(m.sum())
        assert float(row["seconds"]) > 0
        written = skelnav.load_skeleton(str(out / f"{name}.skel.json"))
        same_skeleton(written, skelnav.skeletonize(m, (1.0, 1.0, 1.5)))
        assert float(row["centerline_mm"]) == round(written.centerline_length_mm, 1)
        assert (out / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    assert not [f for f in os.listdir(out) if f.startswith(".")]  # no temporary left behind
    assert not (out / "corrupt.skel.json").exists()

    before = {f: os.stat(out / f).st_mtime_ns for f in os.listdir(out) if f.endswith((".json", ".png"))}
    r = batch(*inputs, "--out", out, "--workers", 2, "--mask")
    assert r.returncode == 2, r.stderr
    assert "skipping 3 of 5" in r.stderr
    rows = read_summary(out / "summary.csv")
    for name in masks:
        assert rows[str(tmp_path / f"{name}.nrrd")]["status"] == "skipped"
        assert rows[str(tmp_path / f"{name}.nrrd")]["region_voxels"] == str(int(masks[name].sum()))
    assert rows[str(tmp_path / "corrupt.nrrd")]["status"] == "failed"  # retried, still failing
    after = {f: os.stat(out / f).st_mtime_ns for f in before}
    assert before == after

    # Only good inputs: exit 0; --force redoes them.
    r = batch(*inputs[::2], "--out", out, "--workers", 2, "--mask", "--force", "--levels", "0")
    assert r.returncode == 0, r.stderr
    assert json.loads((out / "tube0.skel.json").read_text())["paths"][0]["level"] == 0
    assert all(row["status"] == "ok" for row in read_summary(out / "summary.csv").values())
