"""Section profiles of a coned flexspline's toothed rim, for the CAD back ends (numpy, scipy).

:func:`hdcad.solver.coning.coned_teeth` generates the flexspline tooth of every axial section;
:class:`ConedRimPlan` holds them as one-pitch paths with corresponding points at every section
(the same level indices, each feature at the same index: :func:`hdcad.solver.section_levels.feature_levels`;
the same land and tip counts), so that a B-spline surface or a mesh can run through
corresponding points from section to section.  :func:`kept_levels` keeps the levels a cubic
through them needs (0.3 um) and a polyline needs (the chordal tolerance).  :func:`band_mesh`
triangulates such a stack of polar graphs into a closed, consistently oriented mesh (the ring
of the whole rim or the sector of one tooth).

Frames as in :mod:`hdcad.geometry.outlines`: gear axis at the origin, angles clockwise from +y,
tooth 0 centred on +y, one pitch from ``-pi / z1`` to ``pi / z1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.interpolate import make_interp_spline

from hdcad.geometry.outlines import rotate
from hdcad.geometry.parts import PartGeometry, part_geometry
from hdcad.solver import Solution
from hdcad.solver.coning import ConedTeeth, coned_teeth
from hdcad.solver.coning_law import rim_positions
from hdcad.solver.polyline import segment_distance
from hdcad.solver.section_teeth import SectionTooth, polar_points

SPLINE_TOL_MM = 3e-4   # a section's cubic through the kept levels keeps this close to all levels


@dataclass(frozen=True)
class ConedRimPlan:
    """The toothed rim of a coned flexspline as section profiles.

    ``paths[i]`` is the one-pitch outline of section ``i`` at ``z[i]`` (mm from the diaphragm),
    ordered by angle; ``corners`` are the indices where its pieces meet (root land, left flank,
    tip land, right flank, root land; the lands only when the tooth has them); ``breaks`` the
    indices inside the flanks where every section's curve has a corner: the feature levels of
    :func:`hdcad.solver.section_levels.feature_levels` (where a flat or a trace's apex cuts the
    flank), the same points in every section, so that the curves of a piece break at the same
    parameters and a surface through them follows the features.  The paths hold the points a
    cubic through them needs (:func:`kept_levels`); ``mesh_points`` those a polyline needs
    (all when empty), for the meshes."""

    teeth: int
    z: np.ndarray                  # (n_sections,)
    scale: np.ndarray              # (n_sections,) w / w0
    paths: np.ndarray              # (n_sections, n_points, 2)
    corners: tuple[int, ...]       # path indices where the smooth pieces meet (ends included)
    rim_inner_radius: float
    root_radius: float
    tip_radius: float
    breaks: tuple[int, ...] = ()   # path indices inside the pieces where the curves break
    mesh_points: tuple[int, ...] = ()   # path indices a polyline within the chord tolerance needs

    @property
    def sections(self) -> int:
        return int(self.z.size)

    def pieces(self, i: int) -> list[np.ndarray]:
        """The smooth pieces of section ``i``'s pitch, consecutive pieces sharing end points."""
        c = self.corners
        return [self.paths[i, c[k]:c[k + 1] + 1] for k in range(len(c) - 1)]

    def piece_breaks(self) -> list[list[int]]:
        """Per piece, the indices (into the piece's points) where its curve breaks."""
        c = self.corners
        return [[b - c[k] for b in self.breaks if c[k] < b < c[k + 1]] for k in range(len(c) - 1)]

    def ring(self, i: int) -> np.ndarray:
        """Closed polygon (no repeated point) of section ``i``'s whole toothed outline, ordered
        clockwise (by increasing angle)."""
        return ring_of(self.paths[i], self.teeth)

    def rings(self) -> np.ndarray:
        """Every section's :meth:`ring`, ``(n_sections, teeth * (n_points - 1), 2)``."""
        return np.stack([self.ring(i) for i in range(self.sections)])

    def mesh_rings(self) -> np.ndarray:
        """Every section's whole outline through the :attr:`mesh_points` only (closed polygons
        as :meth:`rings`), for the meshes."""
        pick = list(self.mesh_points) if self.mesh_points else slice(None)
        return np.stack([ring_of(self.paths[i, pick], self.teeth) for i in range(self.sections)])


def ring_of(pitch_path, teeth: int) -> np.ndarray:
    """``teeth`` copies of an open one-pitch path (its last point is the next pitch's first)."""
    step = 2 * math.pi / teeth
    return np.vstack([rotate(pitch_path[:-1], k * step) for k in range(teeth)])


def section_path(tooth: SectionTooth, keep: np.ndarray, tip_points: int, land_points: int,
                 features=()) -> tuple[np.ndarray, tuple[int, ...], tuple[int, ...]]:
    """One section's pitch path through the flank levels ``keep``, its piece corners and the
    path indices of the levels ``features`` (which ``keep`` holds) on both flanks."""
    half_pitch = math.pi / tooth.z1
    r = tooth.radii[keep]
    left = polar_points(r, tooth.left[keep])                       # root -> tip
    right = polar_points(r, tooth.right[keep])[::-1]               # tip -> root
    a = np.linspace(tooth.left[-1], tooth.right[-1], tip_points)[1:-1]
    tip = polar_points(np.full(a.size, tooth.radii[-1]), a)
    parts, corners = [], [0]
    land = half_pitch - tooth.design[0] > 1e-9
    if land:
        a0 = np.linspace(-half_pitch, tooth.left[0], land_points, endpoint=False)
        parts.append(polar_points(np.full(a0.size, tooth.radii[0]), a0))
        corners.append(land_points)
    n = sum(len(p) for p in parts)
    parts += [left, tip, right]
    corners += [n + len(left) - 1, n + len(left) + len(tip), n + 2 * len(left) + len(tip) - 1]
    if land:
        a1 = np.linspace(tooth.right[0], half_pitch, land_points)[1:]
        parts.append(polar_points(np.full(a1.size, tooth.radii[0]), a1))
    path = np.vstack(parts)
    corners.append(len(path) - 1)
    breaks = flank_path_indices(keep, features, n, len(tip))
    return path, tuple(dict.fromkeys(corners)), tuple(breaks)


def flank_path_indices(keep, levels, lead: int, tip: int) -> list[int]:
    """Path indices (sorted) of the points at ``levels`` (which ``keep`` holds) on both flanks
    of a :func:`section_path` through ``keep`` with ``lead`` root land points before the left
    flank and ``tip`` tip land points between the flanks."""
    at = np.searchsorted(keep, np.asarray(levels, int))
    right_root = lead + 2 * len(keep) + tip - 1
    return sorted([lead + int(j) for j in at] + [right_root - int(j) for j in at])


def kept_levels(sections: list[SectionTooth], features, chord_tol: float,
                spline_tol: float | None = SPLINE_TOL_MM, among=None) -> np.ndarray:
    """Indices of the radius levels the plan keeps, the same in every section: the first and
    the last, every feature level (``features``, where the curves break), and as many others as
    every section's flanks need so that the polyline through the kept points stays within
    ``chord_tol`` (mm) of the full one (the meshes), and the cubic through them between breaks
    (parametrized by chord length, as :mod:`hdcad.cad.coned_rim` makes it) within ``spline_tol``
    (the B-spline surfaces; None: no such bound).  Distances are to segments, not lines.
    ``among``: the levels to choose from (all by default; it must hold the first, the last and
    the features)."""
    n = sections[0].radii.size
    among = np.arange(n) if among is None else np.asarray(among, int)
    breaks = np.union1d([0, n - 1], np.asarray(features, int))
    kept = np.union1d(breaks, among[::max(1, among.size // 4)])
    flanks = [polar_points(s.radii, ang) for s in sections for ang in (s.right, s.left)]
    while True:
        bad = np.zeros(kept.size - 1, bool)
        params = mean_chord_parameters([full[kept] for full in flanks],
                                       np.searchsorted(kept, breaks[1:-1]).tolist())
        for full in flanks:
            bad |= polyline_spans_off(full, kept, chord_tol)
            if spline_tol is not None:
                bad |= spline_spans_off(full, kept, params, breaks, spline_tol)
        lo = np.searchsorted(among, kept[:-1], "right")
        hi = np.searchsorted(among, kept[1:], "left")
        wide = bad & (hi > lo)
        if not wide.any():
            return kept
        kept = np.union1d(kept, among[(lo[wide] + hi[wide]) // 2])


def polyline_spans_off(full, kept, tol: float) -> np.ndarray:
    """Per span between consecutive ``kept`` points of the polyline ``full``, whether a point
    it skips lies farther than ``tol`` from the span's segment."""
    skipped = np.setdiff1d(np.arange(kept[0], kept[-1] + 1), kept)
    span = np.searchsorted(kept, skipped) - 1
    d, _ = segment_distance(full[skipped], full[kept[span]], full[kept[span + 1]])
    bad = np.zeros(kept.size - 1, bool)
    bad[span[d > tol]] = True
    return bad


def mean_chord_parameters(paths, breaks=()) -> np.ndarray:
    """Parameters for the points of ``paths`` (one piece in every section, the same point
    count) that every section's curve shares: at the ``breaks`` (point indices) the mean over
    the sections of the normalized chord length, and between two breaks the mean of each
    section's chord length normalized over that stretch (so that a stretch whose share of the
    piece varies along the face, a flat that widens, is still parametrized as in each
    section)."""
    stack = np.stack(paths)
    cum = np.concatenate([np.zeros((stack.shape[0], 1)),
                          np.cumsum(np.hypot(*np.diff(stack, axis=1).transpose(2, 0, 1)), axis=1)], axis=1)
    whole = (cum / np.maximum(cum[:, -1:], 1e-300)).mean(axis=0)
    ends = [0, *breaks, stack.shape[1] - 1]
    out = whole.copy()
    for a, b in zip(ends[:-1], ends[1:], strict=True):
        part = cum[:, a:b + 1] - cum[:, a:a + 1]
        frac = (part / np.maximum(part[:, -1:], 1e-300)).mean(axis=0)
        out[a:b + 1] = whole[a] + frac * (whole[b] - whole[a])
    return out


def spline_spans_off(full, kept, params, breaks, tol: float) -> np.ndarray:
    """Per span between consecutive ``kept`` points, whether a point of ``full`` in it lies
    farther than ``tol`` from the cubic through the kept points at ``params`` (between
    consecutive ``breaks``, not-a-knot ends, as OCCT's interpolation).  Each
    skipped point's nearest curve point is found by Newton's method from its place along the
    span's chord."""
    bad = np.zeros(kept.size - 1, bool)
    for a, b in zip(breaks[:-1], breaks[1:], strict=True):
        inside = (kept >= a) & (kept <= b)
        run, t = kept[inside], params[inside]
        first = int(np.searchsorted(kept, a))
        if run.size < 3:                          # a line
            bad[first:first + run.size - 1] |= polyline_spans_off(full, run, tol)
            continue
        pts = full[run]
        curve = make_interp_spline(t, pts, k=min(3, run.size - 1))
        d1, d2 = curve.derivative(1), curve.derivative(2)
        skipped = np.setdiff1d(np.arange(a, b + 1), run)
        span = np.searchsorted(run, skipped) - 1
        frac = (skipped - run[span]) / (run[span + 1] - run[span])
        u = t[span] + frac * (t[span + 1] - t[span])
        target = full[skipped]
        for _ in range(4):
            off, v, w = curve(u) - target, d1(u), d2(u)
            u = u - np.einsum("ij,ij->i", off, v) / (np.einsum("ij,ij->i", v, v)
                                                     + np.einsum("ij,ij->i", off, w))
            u = np.clip(u, t[span], t[span + 1])
        d = np.hypot(*(curve(u) - target).T)
        bad[first + span[d > tol]] = True
    return bad


def coned_rim_plan(coned: ConedTeeth, chord_tol: float = 1e-4, tip_points: int = 8,
                   land_points: int = 12, spline_tol: float | None = SPLINE_TOL_MM) -> ConedRimPlan:
    """The rim plan of a coned flexspline: the flank levels :func:`kept_levels` keeps
    (``chord_tol``, ``spline_tol``, mm), the same in every section, breaking at the features."""
    fs = coned.design.flexspline
    keep = kept_levels(coned.sections, coned.features, chord_tol, spline_tol)
    polyline = kept_levels(coned.sections, coned.features, chord_tol, None, among=keep)
    paths: list[np.ndarray] = []
    corners: tuple[int, ...] = ()
    breaks: tuple[int, ...] = ()
    for s in coned.sections:
        path, corners, breaks = section_path(s, keep, tip_points, land_points, coned.features)
        paths.append(path)
    lead = corners[1] if len(corners) > 4 else 0          # root land points before the left flank
    skipped = flank_path_indices(keep, np.setdiff1d(keep, polyline), lead, tip_points - 2)
    mesh_points = tuple(int(i) for i in np.setdiff1d(np.arange(paths[0].shape[0]), skipped))
    style_inner = fs.inner_radius + (fs.wall_thickness if fs.style != "ring" else 0.0)
    return ConedRimPlan(coned.design.z1, coned.z, np.array([s.scale for s in coned.sections]),
                        np.stack(paths), corners, style_inner, fs.root_radius, fs.tip_radius, breaks,
                        mesh_points)


# --- meshes --------------------------------------------------------------------------------
def band_mesh(outer, inner, z, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """A closed triangle mesh between two stacks of polar graphs: ``outer`` and ``inner``
    (``(n_sections, n, 2)``, point ``k`` of both at about the same angle, ordered by increasing
    angle) at the levels ``z``.  ``closed``: the graphs go all round (a ring); otherwise the
    band is a sector closed by walls at its first and last points.  Returns ``(vertices
    (m, 3), triangles (t, 3))``, triangles counter-clockwise seen from outside."""
    outer, inner = np.asarray(outer, float), np.asarray(inner, float)
    ns, n = outer.shape[:2]
    zz = np.repeat(np.asarray(z, float), n)
    verts = np.vstack([np.column_stack([outer.reshape(-1, 2), zz]),
                       np.column_stack([inner.reshape(-1, 2), zz])])
    o = np.arange(ns * n).reshape(ns, n)
    i = o + ns * n
    k = np.arange(n if closed else n - 1)
    k1 = (k + 1) % n
    quads = []
    for s in range(ns - 1):                     # outer and inner walls
        quads.append(np.stack([o[s, k], o[s, k1], o[s + 1, k1], o[s + 1, k]], 1))
        quads.append(np.stack([i[s, k], i[s + 1, k], i[s + 1, k1], i[s, k1]], 1))
    quads.append(np.stack([o[0, k], i[0, k], i[0, k1], o[0, k1]], 1))            # bottom cap
    quads.append(np.stack([o[-1, k], o[-1, k1], i[-1, k1], i[-1, k]], 1))        # top cap
    if not closed:
        rows = np.arange(ns - 1)
        quads.append(np.stack([o[rows, 0], o[rows + 1, 0], i[rows + 1, 0], i[rows, 0]], 1))  # first wall
        last = n - 1
        quads.append(np.stack([o[rows, last], i[rows, last], i[rows + 1, last], o[rows + 1, last]], 1))
    q = np.vstack(quads)
    tris = np.vstack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]])
    return verts, orient_outwards(verts, tris)


def orient_outwards(verts, tris) -> np.ndarray:
    """The triangles, all flipped if their signed volume is negative."""
    a, b, c = verts[tris[:, 0]], verts[tris[:, 1]], verts[tris[:, 2]]
    volume = np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0
    return tris if volume > 0 else tris[:, ::-1].copy()


def inner_arc(path, radius: float) -> np.ndarray:
    """Points at ``radius`` at the angles of ``path``'s points (the inner graph of a band)."""
    ang = np.arctan2(path[..., 0], path[..., 1])
    return polar_points(np.full(ang.shape, radius), ang)


# --- the part geometry of a coned design ----------------------------------------------------
def coned_geometry(sol: Solution, g: PartGeometry | None = None,
                   sections: int = 21) -> tuple[PartGeometry, ConedRimPlan]:
    """The part geometry of a cup or hat with per-section teeth and its flexspline rim plan:
    ``(PartGeometry, ConedRimPlan)``, through the sections of :func:`rim_positions`.  The rim
    keeps the flank levels a cubic needs (:data:`SPLINE_TOL_MM`) and marks those a polyline
    within the design's ``export.chordal_tolerance`` needs (the meshes); the circular spline is
    synthesized for the design's
    ``flexspline.cs_section`` (that of ``sol`` for the bearing centre).  ``g`` is
    ``part_geometry(sol)`` when not given."""
    g = part_geometry(sol) if g is None else g
    teeth = coned_teeth(sol.design, z=rim_positions(sol.design, sections))
    if teeth.reference_scale != 1.0:
        g = replace(g, circular_spline=part_geometry(teeth.solution).circular_spline)
    return g, coned_rim_plan(teeth, chord_tol=sol.design.export.chordal_tolerance)


def drive_geometry(sol: Solution, geometry: PartGeometry | None = None,
                   coned: ConedRimPlan | None = None) -> tuple[PartGeometry, ConedRimPlan | None]:
    """The part plans of a solved design as every back end builds them: for a cup or hat with
    per-section teeth, with its rim plan (:func:`coned_geometry`, made here unless ``coned`` is
    given; the circular spline then synthesized for ``flexspline.cs_section``);
    ``(geometry, None)`` for prismatic teeth."""
    if not sol.design.flexspline.coned:
        return geometry or part_geometry(sol), None
    if coned is not None:
        return geometry or part_geometry(sol), coned
    return coned_geometry(sol, geometry)
