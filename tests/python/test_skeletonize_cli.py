"""skelnav.skeletonize on a phantom gives the CLI's skeleton point for point."""

import json

import numpy as np
import pytest

import skelnav
from conftest import run, same_skeleton


@pytest.fixture(scope="module")
def tree_phantom(cli, tmp_path_factory):
    d = tmp_path_factory.mktemp("tree")
    run(cli, "phantom", "tree", "--scale", "0.3", "-o", d / "ct.nrrd", "--mask", d / "mask.nrrd", "-q")
    run(cli, "skeleton", d / "ct.nrrd", "--mask", d / "mask.nrrd", "-o", d / "cli.skel.json", "-q")
    return d


def test_array_call_equals_cli(tree_phantom):
    d = tree_phantom
    mask, geometry = skelnav.read_scan(d / "mask.nrrd")
    assert mask.shape == tuple(geometry.dims)
    s = skelnav.skeletonize(mask > 0.5, geometry.spacing, origin=geometry.origin, direction=geometry.direction)
    cli_skeleton = skelnav.load_skeleton(str(d / "cli.skel.json"))
    assert len(cli_skeleton.paths) > 1, "the tree phantom should have branches"
    same_skeleton(s, cli_skeleton)
    assert s.region_voxels == cli_skeleton.region_voxels
    # Written by Python, the file holds the same paths as the CLI's.
    s.save(str(d / "py.skel.json"))
    a = json.loads((d / "py.skel.json").read_text())
    b = json.loads((d / "cli.skel.json").read_text())
    assert a["paths"] == b["paths"]
    assert a["volume"] == b["volume"]


def test_file_call_equals_cli(tree_phantom):
    d = tree_phantom
    s, description = skelnav.skeletonize_file(d / "ct.nrrd", mask=d / "mask.nrrd", return_description=True)
    same_skeleton(s, skelnav.load_skeleton(str(d / "cli.skel.json")))
    assert "voxels" in description
    # Its preview is the CLI's --preview.
    run_png = d / "py.png"
    s.save_preview(str(run_png))
    assert run_png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    image = s.preview()
    assert image.ndim == 3 and image.shape[2] == 4 and image.dtype == np.uint8


def test_options_equal_cli(cli, tree_phantom):
    d = tree_phantom
    run(cli, "skeleton", d / "ct.nrrd", "--mask", d / "mask.nrrd", "-o", d / "opt.skel.json", "-q", "--levels", "1",
        "--edge-cost", "inverse-dfb", "--source-side", "lowest-slice", "--min-branch-length", "6")
    mask, g = skelnav.read_scan(d / "mask.nrrd")
    s = skelnav.skeletonize(mask > 0.5, g.spacing, origin=g.origin, direction=g.direction, levels=1,
                            edge_cost="inverse-dfb", source_side="lowest-slice", min_branch_length_mm=6)
    same_skeleton(s, skelnav.load_skeleton(str(d / "opt.skel.json")))
    # A given source and end are kept exactly.
    src, end = tuple(s.paths[0].ijk[-1]), tuple(s.paths[0].ijk[len(s.paths[0].ijk) // 2])
    t = skelnav.skeletonize(mask > 0.5, g.spacing, source=src, end=end, levels=0)
    assert tuple(t.source_ijk) == src and tuple(t.end_ijk) == end


def test_exports_by_extension(tree_phantom, tmp_path):
    s = skelnav.load_skeleton(str(tree_phantom / "cli.skel.json"))
    for name in ["a.skel.json", "a.swc", "a.vtk", "a.mrk.json", "a.csv"]:
        s.save(str(tmp_path / name))
        assert (tmp_path / name).stat().st_size > 0
    assert (tmp_path / "a.vtk").read_text().startswith("# vtk DataFile")
    back = skelnav.load_skeleton(str(tmp_path / "a.skel.json"))
    same_skeleton(back, s)
    with pytest.raises(ValueError, match="extension"):
        s.save(str(tmp_path / "a.txt"))
    with pytest.raises(ValueError, match="no preview"):
        s.save_preview(str(tmp_path / "a.png"))


def test_pickle(tree_phantom):
    import pickle

    s = skelnav.skeletonize_file(tree_phantom / "ct.nrrd", mask=tree_phantom / "mask.nrrd")
    back = pickle.loads(pickle.dumps(s))
    same_skeleton(back, s)
    assert back.region_voxels == s.region_voxels and not back.has_region


def test_graph(tree_phantom):
    import networkx as nx

    s = skelnav.load_skeleton(str(tree_phantom / "cli.skel.json"))
    g = s.to_networkx()
    points = {tuple(x) for p in list(s.paths) + list(s.links) for x in p.ijk}
    assert g.number_of_nodes() == len(points)
    assert nx.is_connected(g)  # branches are joined to their parents
    if not s.links:
        assert nx.is_tree(g)
    xyz, radius, edges, ijk = s.edge_list()
    assert xyz.shape == (len(points), 3) and radius.shape == (len(points),)
    assert edges.shape == (g.number_of_edges(), 2)
    tips = [n for n in g.nodes if g.degree(n) == 1]
    assert len(tips) >= len(s.paths)  # every branch tip, plus E and S
