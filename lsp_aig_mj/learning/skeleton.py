"""The skeleton of a partial map's free and unknown space, as vertices and edges.

The first half of the LSP-GNN graph (:mod:`lsp_aig_mj.learning.graph` adds the
subgoal and goal nodes and the features). In order:

1. *Space*: every cell of the partial map that is not occupied (free or
   unknown, no inflation). Each frontier's cells are blocked except two: its
   subgoal cell and the frontier cell nearest it (lab idea: otherwise the
   skeleton of free + unknown space crosses a frontier anywhere, or runs along
   it; with the frontier closed but for a two-cell gap every skeleton branch
   into the unknown leaves through the subgoal).
2. *Skeleton*: ``skimage.morphology.skeletonize`` of that space, kept only on
   observed free cells.
3. *Skeleton vertices*: endpoints (one skeleton neighbour), junctions (three or
   more; adjacent junction pixels merge into one vertex at the pixel nearest
   their centroid), isolated pixels, one pixel of each closed loop without
   junctions, and points every about ``node_spacing_cells`` of arc length along
   each branch (a branch of length ``L`` is cut into ``max(1, round(L /
   spacing))`` equal pieces, at least 2 when it would duplicate an edge and 3
   for a loop). Edges join consecutive vertices along the skeleton; the edge
   feature is the skeleton arc length in metres. Short artefacts are dropped:
   self-loops and duplicate branches with fewer than :data:`MIN_LOOP_INTERIOR`
   interior pixels.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage
from skimage.morphology import skeletonize

from lsp_aig_mj.grid import FREE, OCCUPIED
from lsp_aig_mj.mapping.partial_map import PartialMap
from lsp_aig_mj.planning.frontiers import Frontier

DEFAULT_NODE_SPACING_CELLS = 6
"""Target arc length (cells) between consecutive skeleton vertices along a branch."""

MIN_LOOP_INTERIOR = 4
"""Self-loops / duplicate branches with fewer interior pixels are skeleton artefacts."""

_OFFSETS = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)]
_EIGHT = np.ones((3, 3), dtype=bool)


def skeleton_mask(partial_map: PartialMap, frontiers: list[Frontier]) -> np.ndarray:
    """Skeleton of free + unknown space (frontiers closed but for two cells), on observed free."""
    occ = partial_map.occupancy
    space = occ != OCCUPIED
    for f in frontiers:
        cells = np.asarray(f.cells, dtype=np.int64).reshape(-1, 2)
        space[cells[:, 0], cells[:, 1]] = False
        sub = np.asarray(f.subgoal_rc, dtype=np.int64)
        keep = [sub]
        if len(cells) > 1:
            d2 = ((cells - sub) ** 2).sum(axis=1)
            d2[(cells == sub).all(axis=1)] = np.iinfo(np.int64).max
            keep.append(cells[int(np.argmin(d2))])
        for r, c in keep:
            space[r, c] = occ[r, c] != OCCUPIED
    return skeletonize(space) & (occ == FREE)


def skeleton_graph(
    skel: np.ndarray, spacing: float
) -> tuple[np.ndarray, list[tuple[int, int, float]]]:
    """Vertices ``(V, 2)`` and edges ``(u, v, arc length in cells)`` of a skeleton image."""
    rows, cols = skel.shape
    pix = np.argwhere(skel)  # raster order
    P = len(pix)
    if P == 0:
        return np.zeros((0, 2), dtype=np.int64), []
    index = np.full((rows + 2, cols + 2), -1, dtype=np.int64)
    index[pix[:, 0] + 1, pix[:, 1] + 1] = np.arange(P)
    nbr = np.stack(
        [index[pix[:, 0] + 1 + dr, pix[:, 1] + 1 + dc] for dr, dc in _OFFSETS], axis=1
    )  # (P, 8)
    degree = (nbr >= 0).sum(axis=1)

    # Vertex clusters: each junction blob (8-connected pixels of degree >= 3) is one
    # cluster; every other pixel of degree != 2 is its own cluster.
    junction = np.zeros(skel.shape, dtype=bool)
    jmask = degree >= 3
    junction[pix[jmask, 0], pix[jmask, 1]] = True
    blob, _ = ndimage.label(junction, structure=_EIGHT)
    cluster = np.full(P, -1, dtype=np.int64)  # pixel -> cluster id
    members: list[list[int]] = []
    blob_cluster: dict[int, int] = {}
    for p in np.flatnonzero(degree != 2):
        if degree[p] >= 3:
            b = int(blob[pix[p, 0], pix[p, 1]])
            if b not in blob_cluster:
                blob_cluster[b] = len(members)
                members.append([])
            cid = blob_cluster[b]
        else:
            cid = len(members)
            members.append([])
        cluster[p] = cid
        members[cid].append(int(p))

    nbr_l = nbr.tolist()
    pix_l = pix.tolist()
    cluster_l = cluster.tolist()
    vertices: list[tuple[int, int]] = []
    cluster_vertex: list[int] = []
    for mem in members:
        pts = pix[mem]
        centre = pts.mean(axis=0)
        best = mem[int(np.argmin(((pts - centre) ** 2).sum(axis=1)))]
        cluster_vertex.append(len(vertices))
        vertices.append((pix_l[best][0], pix_l[best][1]))

    edges: list[tuple[int, int, float]] = []
    seen_pairs: set[tuple[int, int]] = set()
    used_steps: set[tuple[int, int]] = set()
    visited = np.zeros(P, dtype=bool)
    visited[cluster >= 0] = True

    def rep_offset(cid: int, p: int) -> float:
        vr, vc = vertices[cluster_vertex[cid]]
        return math.hypot(pix_l[p][0] - vr, pix_l[p][1] - vc)

    def add_branch(c0: int, c1: int, path: list[int]) -> None:
        interior = len(path) - 2
        pair = (min(c0, c1), max(c0, c1))
        duplicate = pair in seen_pairs
        if (c0 == c1 or duplicate) and interior < MIN_LOOP_INTERIOR:
            return
        pts = np.asarray([pix_l[p] for p in path], dtype=float)
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        arc = np.concatenate([[0.0], np.cumsum(steps)]) + rep_offset(c0, path[0])
        total = float(arc[-1]) + rep_offset(c1, path[-1])
        k = max(1, int(round(total / spacing)))
        if c0 == c1:
            k = max(k, 3)
        elif duplicate:
            k = max(k, 2)
        k = min(k, interior + 1)
        chain = [cluster_vertex[c0]]
        chain_s = [0.0]
        last = 0
        for j in range(1, k):
            target = j * total / k
            i = int(np.argmin(np.abs(arc[1:-1] - target))) + 1
            i = max(i, last + 1)
            if i >= len(path) - 1 - (k - 1 - j):
                i = len(path) - 1 - (k - j)
            if i <= last:
                continue
            last = i
            chain.append(len(vertices))
            vertices.append((pix_l[path[i]][0], pix_l[path[i]][1]))
            chain_s.append(float(arc[i]))
        chain.append(cluster_vertex[c1])
        chain_s.append(total)
        for a in range(len(chain) - 1):
            edges.append((chain[a], chain[a + 1], chain_s[a + 1] - chain_s[a]))
        seen_pairs.add(pair)

    def walk(start: int, first: int) -> list[int]:
        path = [start, first]
        prev, cur = start, first
        for _ in range(P + 1):
            if cluster_l[cur] >= 0:
                break
            visited[cur] = True
            nxt = -1
            for q in nbr_l[cur]:
                if q >= 0 and q != prev:
                    nxt = q
                    break
            if nxt < 0:
                break
            path.append(nxt)
            prev, cur = cur, nxt
        return path

    for p in np.flatnonzero(cluster >= 0).tolist():
        for q in nbr_l[p]:
            if q < 0 or (p, q) in used_steps:
                continue
            if cluster_l[q] >= 0:
                if cluster_l[q] != cluster_l[p] and p < q:
                    add_branch(cluster_l[p], cluster_l[q], [p, q])
                continue
            path = walk(p, q)
            used_steps.add((p, q))
            used_steps.add((path[-1], path[-2]))
            if cluster_l[path[-1]] >= 0:
                add_branch(cluster_l[p], cluster_l[path[-1]], path)

    # Closed loops without any vertex pixel: seed one at the loop's first pixel.
    for p in np.flatnonzero(~visited).tolist():
        if visited[p]:
            continue
        visited[p] = True
        cid = len(cluster_vertex)
        cluster_l[p] = cid
        cluster_vertex.append(len(vertices))
        vertices.append((pix_l[p][0], pix_l[p][1]))
        q = next(n for n in nbr_l[p] if n >= 0)
        path = walk(p, q)
        if path[-1] == p:
            add_branch(cid, cid, path)
    return np.asarray(vertices, dtype=np.int64).reshape(-1, 2), edges
