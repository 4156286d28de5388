"""Exact convex decomposition of a 2-D polygon with holes (Hertel-Mehlhorn).

The polygon is cut into triangles by shapely's constrained Delaunay triangulation (which keeps the
holes empty), then neighbouring pieces are merged across their shared edge whenever the merged
piece stays convex, the merge that makes the largest piece first (on the scissors' rings this gives
about a quarter fewer pieces than merging in edge order). The pieces tile the polygon exactly (same area, no overlap); for a simple
polygon there are at most four times as many as in an optimal decomposition. Extruding each piece gives a compound of
convex prisms whose union is the extruded profile: holes stay open and concave parts concave.
"""

from __future__ import annotations

import heapq

import numpy as np
import shapely
from shapely.geometry import Polygon

#: Cross products below this (m^2) count as collinear when testing convexity.
CONVEX_EPS_M2 = 1e-12


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _is_convex_at(cycle: list[int], i: int, xy: np.ndarray) -> bool:
    n = len(cycle)
    return _cross(xy[cycle[i - 1]], xy[cycle[i]], xy[cycle[(i + 1) % n]]) >= -CONVEX_EPS_M2


def _merge(p: list[int], q: list[int], u: int, v: int) -> list[int]:
    """Join CCW cycles ``p`` (holding edge u->v) and ``q`` (holding v->u) across that edge."""
    i = p.index(v)
    p_path = p[i:] + p[:i]  # v ... u   (walks p from v round to u)
    j = q.index(u)
    q_path = q[j:] + q[:j]  # u ... v
    return p_path + q_path[1:-1]  # v ... u ... (q's interior) ... back to v


def _area(cycle: list[int], xy: np.ndarray) -> float:
    p = xy[cycle]
    return 0.5 * float(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))


def convex_pieces(polygon: Polygon) -> list[Polygon]:
    """Cut ``polygon`` into convex polygons that tile it exactly.

    Args:
        polygon: a valid shapely Polygon, holes allowed (any units; metres here).

    Returns:
        Convex polygons, counter-clockwise, whose union is ``polygon`` and whose areas sum to it.
    """
    triangles = shapely.constrained_delaunay_triangles(polygon).geoms
    index: dict[tuple[float, float], int] = {}
    cycles: list[list[int]] = []
    for tri in triangles:
        coords = list(shapely.orient_polygons(tri).exterior.coords)[:-1]
        cycles.append([index.setdefault((float(x), float(y)), len(index)) for x, y in coords])
    xy = np.array(list(index), dtype=float).reshape(-1, 2)
    pieces: dict[int, list[int]] = dict(enumerate(cycles))
    owner: dict[tuple[int, int], int] = {}
    for k, cyc in pieces.items():
        for a, b in zip(cyc, cyc[1:] + cyc[:1], strict=False):
            owner[(a, b)] = k
    heap: list[tuple[float, int, int, int, int]] = []

    def offer(k: int) -> None:
        """Queue every convex merge of piece k with a neighbour, largest result first."""
        cyc = pieces[k]
        for u, v in zip(cyc, cyc[1:] + cyc[:1], strict=False):
            q = owner.get((v, u))
            if q is None or q == k or q not in pieces:
                continue
            cand = _merge(cyc, pieces[q], u, v)
            if _is_convex_at(cand, cand.index(u), xy) and _is_convex_at(cand, cand.index(v), xy):
                heapq.heappush(heap, (-_area(cand, xy), k, q, u, v))

    for k in list(pieces):
        offer(k)
    next_id = len(pieces)
    while heap:
        _, kp, kq, u, v = heapq.heappop(heap)
        if kp not in pieces or kq not in pieces:
            continue  # one side has merged since: stale
        merged = _merge(pieces.pop(kp), pieces.pop(kq), u, v)
        pieces[next_id] = merged
        for a, b in zip(merged, merged[1:] + merged[:1], strict=False):
            owner[(a, b)] = next_id
        offer(next_id)
        next_id += 1
    return [Polygon(xy[cyc]) for cyc in pieces.values()]
