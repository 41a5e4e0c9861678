"""A skeleton as a graph, for graph users: nodes are the skeleton's distinct voxels, edges join
consecutive points of a path, a branch's last point to its attachment point on its parent, and
consecutive points of a link (a loop the spanning tree cut). Attributes: ijk, xyz_mm, radius_mm
on nodes; length_mm (Euclidean, mm) and kind ("path", "attach", "link") on edges."""

import numpy as np


def _nodes_and_edges(skeleton):
    index = {}
    ijk, xyz, radius = [], [], []
    edges = []

    def node(p_ijk, p_xyz, r):
        key = tuple(int(x) for x in p_ijk)
        n = index.get(key)
        if n is None:
            n = index[key] = len(ijk)
            ijk.append(key)
            xyz.append(tuple(float(x) for x in p_xyz))
            radius.append(float(r))
        return n

    def chain(points_ijk, points_xyz, radii, kind):
        ids = [node(a, b, r) for a, b, r in zip(points_ijk, points_xyz, radii)]
        for a, b in zip(ids, ids[1:]):
            if a != b:
                edges.append((a, b, kind))
        return ids

    paths = skeleton.paths
    ids_of = {}
    for p in paths:
        ids_of[p.id] = chain(p.ijk, p.xyz_mm, p.radius_mm, "path")
    for p in paths:
        if p.parent is not None and p.parent_index is not None and ids_of[p.id]:
            a, b = ids_of[p.id][-1], ids_of[p.parent][p.parent_index]
            if a != b:
                edges.append((a, b, "attach"))
    for link in skeleton.links:
        chain(link.ijk, link.xyz_mm, link.radius_mm, "link")
    return np.array(ijk, dtype=np.int64).reshape(-1, 3), np.array(xyz).reshape(-1, 3), np.array(radius), edges


def edge_list(skeleton):
    """(xyz_mm (N, 3), radius_mm (N,), edges (M, 2) int64, ijk (N, 3)): node i is voxel ijk[i]."""
    ijk, xyz, radius, edges = _nodes_and_edges(skeleton)
    e = np.array([(a, b) for a, b, _ in edges], dtype=np.int64).reshape(-1, 2)
    return xyz, radius, e, ijk


def to_networkx(skeleton):
    """A networkx.Graph of the skeleton (see the module's comment for its attributes)."""
    import networkx as nx

    ijk, xyz, radius, edges = _nodes_and_edges(skeleton)
    g = nx.Graph()
    for n in range(len(ijk)):
        g.add_node(n, ijk=tuple(ijk[n]), xyz_mm=tuple(xyz[n]), radius_mm=float(radius[n]))
    for a, b, kind in edges:
        g.add_edge(a, b, length_mm=float(np.linalg.norm(xyz[a] - xyz[b])), kind=kind)
    return g
