"""Polylines (numpy and scipy only): thinning to a chordal tolerance, and the distance from points
to a polyline.  The solver's per-section teeth, the plane geometry's outlines, the interference
checks and the rating all use them."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree


def simplify(path, tol):
    """Drop vertices whose removal moves the polyline by less than ``tol`` (greedy, keeps ends).
    A dropped vertex's distance is to the chord that replaces it (the segment, not the line
    through it: a hook folding back past the chord's end is kept).  The distance is
    :func:`segment_distance`'s, written out and squared: this loop runs once per vertex pair
    tried, and the call's overhead doubled its time (33 against 70 ms for the default CS
    outline, a share of every per-section synthesis)."""
    keep = [0]
    i = 0
    n = len(path)
    while i < n - 1:
        j = i + 2
        while j < n:
            a, ab = path[i], path[j] - path[i]
            rel = path[i + 1:j] - a
            t = np.clip(rel @ ab / max(float(ab @ ab), 1e-300), 0.0, 1.0)    # the segment's foot
            off = rel - t[:, None] * ab
            if (off[:, 0] ** 2 + off[:, 1] ** 2).max() > tol * tol:
                break
            j += 1
        i = j - 1
        keep.append(i)
    return path[keep]


def segment_distance(points, a, b) -> tuple[np.ndarray, np.ndarray]:
    """Distance from ``points`` ``(n, 2)`` to the segments ``a -> b`` (each ``(2,)`` or
    ``(n, 2)``) and the nearest point of each segment: ``(dist (n,), foot (n, 2))``."""
    points = np.asarray(points, float)
    a, b = np.broadcast_to(a, points.shape), np.broadcast_to(b, points.shape)
    ab = b - a
    length2 = np.einsum("ij,ij->i", ab, ab)
    t = np.einsum("ij,ij->i", points - a, ab) / np.where(length2 > 0.0, length2, 1.0)
    foot = a + np.clip(t, 0.0, 1.0)[:, None] * ab
    return np.hypot(*(points - foot).T), foot


class PolylineDistance:
    """Distances from points to one polyline ``vertices`` ``(n, 2)`` (``closed``: its last vertex
    joins its first): the nearest vertex (KD-tree), then the two segments that meet there.  That
    is the exact distance for points nearer to the polyline than its shortest segment is long
    and no less than the exact distance beyond, which is what a densely sampled outline needs."""

    def __init__(self, vertices, closed: bool):
        self.vertices = np.asarray(vertices, float)
        self.closed = closed
        self.tree = cKDTree(self.vertices)

    def nearest(self, points, far: float = math.inf) -> tuple[np.ndarray, np.ndarray]:
        """Distance (inf beyond ``far``) and the nearest polyline point (nan beyond ``far``)
        of each of ``points`` ``(m, 2)``."""
        points = np.asarray(points, float)
        v, n = self.vertices, len(self.vertices)
        dist = np.full(len(points), np.inf)
        foot = np.full((len(points), 2), np.nan)
        _, i = self.tree.query(points, distance_upper_bound=far)       # far points: i == n
        near = i < n
        p, i = points[near], i[near]
        best, best_foot = np.full(len(p), np.inf), np.zeros((len(p), 2))
        if self.closed:
            ends = [((i - 1) % n, i), (i, (i + 1) % n)]
        else:
            first = np.clip(i - 1, 0, n - 2)
            second = np.clip(i, 0, n - 2)
            ends = [(first, first + 1), (second, second + 1)]
        for j0, j1 in ends:
            d, f = segment_distance(p, v[j0], v[j1])
            better = d < best
            best[better], best_foot[better] = d[better], f[better]
        dist[near], foot[near] = best, best_foot
        return dist, foot

    def distance(self, points, far: float = math.inf) -> np.ndarray:
        """Distance from each of ``points`` to the polyline (inf beyond ``far``)."""
        return self.nearest(points, far)[0]
