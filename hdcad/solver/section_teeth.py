"""The flexspline tooth of one axial section that a prismatic circular spline admits.

At a section of a coned flexspline the tooth is the largest tooth inside the design tooth that
the CS tooth space admits along that section's motion (:class:`ToothGenerator`): the design
tooth minus every position of the CS material moved into the tooth's frame by the inverse
motion.  :class:`SectionTooth` holds the result and how it meshes (contact domains, teeth in
contact, backlash, material removed).

Method.  In the tooth frame (neutral point at the origin, tooth axis +y) the tooth is described
about its gear centre ``c = (0, -r_m)`` by its flank angles per radius level: ``right(r) > 0``
and ``left(r) < 0`` (clockwise from +y).  The CS outline (a few pitches, the polyline thinned to
``THIN_TOL_MM``) is mapped into the tooth frame at every sampled ``phi``; each of its segments
is cut with the level circles.  A crossing where the CS material begins (walking clockwise on the
circle) bounds the right flank, one where it ends the left flank; the nearest crossings to the
tooth axis over all ``phi`` (refined by a parabola through the three samples at the minimum,
its drop limited: :func:`refined_min`) are the envelope.  Levels are spaced evenly in the design
flank's arc length, so that the linear interpolation between them keeps the design flank to
well below 0.1 um; a coned rim gives each section its own levels
(:func:`hdcad.solver.section_levels.feature_levels`, :meth:`ToothGenerator.at_levels`).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from hdcad.errors import DesignError
from hdcad.solver.conjugate import rotate_cw
from hdcad.solver.kinematics import Kinematics
from hdcad.solver.polyline import simplify
from hdcad.solver.profile import ToothProfile

THIN_TOL_MM = 1e-5          # the CS polyline is thinned to this chordal error
CONTACT_TOL_MM = 1e-3       # a flank closer than this to the CS is in contact
PHI_STEP_DEG = 0.2          # sampling of each section's motion
LEVELS_PER_SEGMENT = 80     # radius levels per flank segment (60 leaves 0.55 um on m = 0.81 mm)
REACH_MARGIN_MM = 0.01      # CS vertices this far beyond the tooth's reach still count


@dataclass(frozen=True)
class Run:
    """A contact domain: material angles (deg) of the tooth while it touches the CS."""

    start_deg: float
    end_deg: float

    @property
    def width_deg(self) -> float:
        return self.end_deg - self.start_deg


@dataclass
class SectionTooth:
    """The flexspline tooth of one section and how it meshes with the prismatic CS.

    ``radii`` are the levels (mm, about the tooth's gear centre), ``right``/``left`` the flank
    angles (rad, clockwise from the tooth axis; ``left < 0 < right``), ``design`` the design
    tooth's right flank angle (its left is ``-design``).  ``phi`` (rad) samples the motion and
    ``clearance_right``/``clearance_left`` (mm) are each flank's smallest normal gap to the CS
    there (inf: out of mesh)."""

    z: float
    scale: float
    radii: np.ndarray
    right: np.ndarray
    left: np.ndarray
    design: np.ndarray
    phi: np.ndarray
    clearance_right: np.ndarray
    clearance_left: np.ndarray
    r_m: float
    z1: int
    removed_depth_mm: float = 0.0
    removed_area_mm2: float = 0.0
    backlash_mm: float = 0.0
    notes: list[str] = field(default_factory=list)

    def unmodified(self) -> SectionTooth:
        """The design tooth at this section (what ``hdcad build`` makes), for comparisons; its
        clearances are not measured (inf)."""
        inf = np.full(self.phi.shape, np.inf)
        return SectionTooth(self.z, self.scale, self.radii, self.design.copy(), -self.design,
                            self.design, self.phi, inf, inf, self.r_m, self.z1)

    def domains(self, flank: str = "right", tol: float = CONTACT_TOL_MM) -> list[Run]:
        """Contact domains of a flank: runs of ``phi`` with the gap below ``tol`` (mm)."""
        gap = self.clearance_right if flank == "right" else self.clearance_left
        return contact_runs(self.phi, gap <= tol)

    def union_width_deg(self, flank: str = "right", tol: float = CONTACT_TOL_MM) -> float:
        return float(sum(r.width_deg for r in self.domains(flank, tol)))

    def teeth_in_contact(self, flank: str = "right", tol: float = CONTACT_TOL_MM) -> float:
        """Mean number of teeth whose flank touches the CS (both lobes of the wave)."""
        return 2.0 * self.union_width_deg(flank, tol) / (360.0 / self.z1)

    def flank_points(self, flank: str = "right") -> np.ndarray:
        """Flank points ``(n_levels, 2)`` in the tooth frame, root to tip."""
        ang = self.right if flank == "right" else self.left
        return polar_points(self.radii, ang) - np.array([0.0, self.r_m])

    def outline(self, tip_points: int = 24) -> np.ndarray:
        """One tooth in the gear frame, open, ordered like the design's pitch path: left flank
        root to tip, the tip land, the right flank tip to root (the same number of points at
        every section)."""
        left = polar_points(self.radii, self.left)
        right = polar_points(self.radii, self.right)[::-1]
        a = np.linspace(self.left[-1], self.right[-1], tip_points)[1:-1]
        tip = polar_points(np.full(a.size, self.radii[-1]), a)
        return np.vstack([left, tip, right])


def polar_points(r, ang) -> np.ndarray:
    """Points at radius ``r`` and angle ``ang`` (clockwise from +y) about the origin."""
    r, ang = np.asarray(r, float), np.asarray(ang, float)
    return np.stack([r * np.sin(ang), r * np.cos(ang)], axis=-1)


def contact_runs(phi, touching) -> list[Run]:
    """Runs of ``touching`` over the sorted angles ``phi`` (rad) as :class:`Run` (deg)."""
    t = np.concatenate([[False], np.asarray(touching, bool), [False]])
    starts = np.flatnonzero(~t[:-1] & t[1:])
    ends = np.flatnonzero(t[:-1] & ~t[1:]) - 1
    deg = np.degrees(phi)
    return [Run(float(deg[a]), float(deg[b])) for a, b in zip(starts, ends, strict=True)]


@dataclass(frozen=True)
class LevelBounds:
    """The CS material nearest to the tooth axis per sampled ``phi`` and radius level: the
    right flank must stay below ``right`` and the left above ``left`` (rad; inf / -inf: no
    material at that level)."""

    right: np.ndarray      # (n_phi, n_levels)
    left: np.ndarray


class ToothGenerator:
    """Per-section flexspline teeth for one design tooth and one prismatic CS outline.

    ``profile`` is the design tooth (right flank, tooth frame), ``cs_outline`` one pitch of the
    CS (CS frame, ordered by angle), ``z2`` the CS tooth count.  :meth:`section` generates the
    tooth of a section from that section's kinematics."""

    def __init__(self, profile: ToothProfile, cs_outline, z2: int, *,
                 phi_step_deg: float = PHI_STEP_DEG, levels_per_segment: int = LEVELS_PER_SEGMENT):
        self.profile = profile
        self.r_m = profile.r_m
        self.z1, self.z2 = profile.z, int(z2)
        s = np.concatenate([np.linspace(seg.s0, seg.s0 + seg.length, levels_per_segment, endpoint=False)
                            for seg in profile.segments] + [[profile.length]])
        g = profile.point(s) + np.array([0.0, self.r_m])
        radii = np.hypot(g[:, 0], g[:, 1])
        if np.any(np.diff(radii) <= 0):
            raise DesignError("tooth", "the flank must rise monotonically from root to tip for the "
                              "per-section tooth generation")
        self.radii = radii
        self.junction_radii = radii[levels_per_segment * np.arange(1, len(profile.segments))]
        self.design = self.design_angle(self.radii)
        pitch = 2 * math.pi / self.z2
        one = simplify(np.asarray(cs_outline, float), THIN_TOL_MM)
        self.cs = np.vstack([rotate_cw(one[:-1], k * pitch) for k in range(-2, 3)]
                            + [rotate_cw(one[-1:], 2 * pitch)])
        self.cs_angle = np.arctan2(self.cs[:, 0], self.cs[:, 1])      # increasing
        self.corners = sharp_vertices(self.cs, math.radians(5.0))
        self.cs_radius = np.hypot(self.cs[:, 0], self.cs[:, 1])
        self.cs_min_radius = float(self.cs_radius.min())
        # the design tooth's upper part (tooth frame): its reach decides which poses can touch
        upper = np.flatnonzero(self.radii > 0.5 * (self.radii[0] + self.radii[-1]))
        upper = np.union1d(upper[::8], [self.radii.size - 1])
        half = polar_points(self.radii[upper], self.design[upper]) - np.array([0.0, self.r_m])
        top = np.array([[0.0, self.radii[-1] - self.r_m]])
        self.upper = np.vstack([half, half * np.array([-1.0, 1.0]), top])
        self.half_width = float(self.radii[0] * math.sin(self.design[0]))
        self.height = float(self.radii[-1] - self.r_m)
        n = int(round(180.0 / phi_step_deg)) + 1
        self.phi = np.radians(np.linspace(-90.0, 90.0, n))

    def design_angle(self, radii) -> np.ndarray:
        """The design tooth's right flank angle (rad, about ``c``) at ``radii`` (exact to the
        flank's bisection: 1e-12 mm)."""
        prof = self.profile
        lo, hi = np.zeros(np.shape(radii)), np.full(np.shape(radii), prof.length)
        for _ in range(48):
            mid = 0.5 * (lo + hi)
            g = prof.point(mid) + np.array([0.0, self.r_m])
            below = np.hypot(g[..., 0], g[..., 1]) < radii
            lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
        g = prof.point(0.5 * (lo + hi)) + np.array([0.0, self.r_m])
        return np.arctan2(g[..., 0], g[..., 1])

    def at_levels(self, radii) -> ToothGenerator:
        """This generator with its own radius levels ``radii`` (increasing, the same first and
        last level): one section's levels (:func:`~hdcad.solver.section_levels.feature_levels`)."""
        out = copy.copy(self)
        out.radii = np.asarray(radii, float)
        out.design = self.design_angle(out.radii)
        return out

    def apex_radii(self, kin: Kinematics) -> np.ndarray:
        """Radii (about ``c``) where CS material turns back inside the tooth in the motion
        ``kin`` (:meth:`apex_by_group`, those that occur)."""
        apex = self.apex_by_group(kin)
        return apex[np.isfinite(apex)]

    def apex_by_group(self, kin: Kinematics, span_deg: float = 12.0, step_deg: float = 0.01) -> np.ndarray:
        """Per group of CS points (the tip land, then every CS corner), the radius (about ``c``)
        where it turns back inside the tooth in the motion ``kin``: the lowest point of its trace
        within the design tooth's width near the major axis (where the tooth sits deepest); NaN
        for a group whose trace stays out of the tooth.  There the cut boundary runs along the
        levels (a flat, a trace's apex), and a level just below and above each keeps it from
        falling between levels."""
        phi = np.radians(np.arange(-span_deg, span_deg + 0.5 * step_deg, step_deg))
        pose = kin.cs_pose(phi)
        land = np.flatnonzero(self.cs_radius < self.cs_min_radius + 1e-6)
        points = np.concatenate([land, self.corners])
        group = np.concatenate([np.zeros(land.size, int), 1 + np.arange(self.corners.size)])
        x, y = (u.ravel() for u in self.to_tooth(self.cs[points], pose))   # pose-major, point-minor
        r = np.hypot(x, y)
        below_tip = np.flatnonzero(r < self.radii[-1])               # only these can be inside
        r, ang = r[below_tip], np.abs(np.arctan2(x[below_tip], y[below_tip]))
        # inside the design tooth: the flank between levels exactly (grazing apexes too) where
        # its chord between levels (within 1e-5 rad of it) cannot tell
        off = ang - np.interp(r, self.radii, self.design)
        unsure = np.flatnonzero(np.abs(off) < 1e-5)
        inside = np.concatenate([np.flatnonzero(off <= -1e-5),
                                 unsure[ang[unsure] < self.design_angle(r[unsure])]])
        out = np.full(1 + self.corners.size, np.inf)
        np.minimum.at(out, group[below_tip[inside] % points.size], r[inside])
        return np.where(np.isfinite(out), out, np.nan)

    # --- the envelope -----------------------------------------------------------------------
    def bounds(self, kin: Kinematics) -> tuple[np.ndarray, LevelBounds]:
        """The sampled angles of the motion where the tooth can reach the CS, and the CS
        material bounds there (see :class:`LevelBounds`)."""
        pose = kin.cs_pose(self.phi)
        tops = rotate_cw(self.upper[:, None, :], pose.Phi) + pose.p        # (n_upper, n_phi, 2)
        reach = np.hypot(tops[..., 0], tops[..., 1]).max(axis=0) + REACH_MARGIN_MM
        near = np.convolve(reach > self.cs_min_radius, np.ones(3), "same") > 0
        pose, reach = pose.take(near), reach[near]
        n_phi, n_lev = pose.phi.size, self.radii.size
        right = np.full(n_phi * n_lev, np.inf)
        left = np.full(n_phi * n_lev, -np.inf)
        # the outline's segments at each sampled phi (those the tooth can reach): the side of
        # each crossing tells where the material is
        w = self.window(pose)
        x, y = self.to_tooth(self.cs[w], pose)                        # (n_phi, m) each
        low = self.cs_radius[w] < reach[:, None]
        row, col = np.nonzero(low[:, :-1] | low[:, 1:])
        lev, ang, inward, i, _ = self._crossings(x.ravel(), y.ravel(), row * w.shape[1] + col)
        _nearest_material(right, left, row[i] * n_lev + lev, ang, inward)
        # the CS corners along the motion (their trace bounds the tooth between samples)
        x, y = (u.T.ravel() for u in self.to_tooth(self.cs[self.corners], pose))  # corner-major
        start = (np.arange(self.corners.size)[:, None] * n_phi + np.arange(n_phi - 1)).ravel()
        lev, ang, _, i, t = self._crossings(x, y, start)
        key = (i % (n_phi - 1) + (t > 0.5)) * n_lev + lev
        pos = ang > 0
        np.minimum.at(right, key[pos], ang[pos])
        np.maximum.at(left, key[~pos], ang[~pos])
        return pose.phi, LevelBounds(right.reshape(n_phi, n_lev), left.reshape(n_phi, n_lev))

    def to_tooth(self, points, pose) -> tuple[np.ndarray, np.ndarray]:
        """CS-frame points into the tooth frame of every pose of ``pose``, about the tooth's gear
        centre ``c``: ``points`` ``(m, 2)`` (the same at every pose) or ``(n_phi, m, 2)`` (per
        pose) give the coordinates ``x``, ``y``, each ``(n_phi, m)``.  The rotation is that of
        :func:`~hdcad.solver.conjugate.rotate_cw` by ``-Phi``, its sine and cosine taken once
        per pose."""
        cos, sin = np.cos(-pose.Phi)[:, None], np.sin(-pose.Phi)[:, None]
        x = points[..., 0] - pose.p[:, None, 0]
        y = points[..., 1] - pose.p[:, None, 1]
        return x * cos + y * sin, -x * sin + y * cos + self.r_m

    def window(self, pose) -> np.ndarray:
        """Indices ``(n_phi, m)`` of the CS vertices (contiguous runs) within the angle the tooth
        can cover about the CS axis at each pose, one vertex of margin each side."""
        rho = np.hypot(pose.p[:, 0], pose.p[:, 1])
        half = 1.2 * (self.half_width + self.height * np.abs(pose.Phi - pose.gamma)) / rho
        lo = np.searchsorted(self.cs_angle, pose.gamma - half) - 1
        hi = np.searchsorted(self.cs_angle, pose.gamma + half) + 1
        m = int((hi - lo).max()) + 1
        return np.clip(lo[:, None] + np.arange(m), 0, self.cs_angle.size - 1)

    def _crossings(self, x, y, start):
        """Where the segments from vertex ``start`` to ``start + 1`` (vertex coordinates ``x``,
        ``y`` about ``c``, flat) cross the level circles: level index, angle (rad), whether the
        segment runs inwards, the segment's index (into ``start``) and the crossing's parameter
        along it (0 at its start).  Each vertex's radius and level are found once, however many
        segments share it."""
        radius = np.hypot(x, y)
        above = np.searchsorted(self.radii, radius)                   # levels below each vertex
        ja, jb = above[start], above[start + 1]
        j0 = np.minimum(ja, jb)
        count = np.maximum(ja, jb) - j0
        idx = np.flatnonzero(count)
        cnt = count[idx]
        rep = np.repeat(idx, cnt)                                     # segment of each crossing
        first = np.cumsum(cnt) - cnt                                  # its first crossing
        lev = np.arange(cnt.sum()) - np.repeat(first - j0[idx], cnt)
        ia = start[rep]
        ib = ia + 1
        xa, ya, r0, r1, r = x[ia], y[ia], radius[ia], radius[ib], self.radii[lev]
        # the radius is linear along a short segment to (tangential extent)^2 / 8 r: 1e-12 mm
        t = (r - r0) / (r1 - r0)
        qx, qy = xa + t * (x[ib] - xa), ya + t * (y[ib] - ya)
        return lev, np.arctan2(qx, qy), r1 < r0, rep, t

    # --- one section ------------------------------------------------------------------------
    def section(self, kin: Kinematics, z: float = math.nan, scale: float = math.nan) -> SectionTooth:
        """The tooth of the section whose motion ``kin`` gives (at ``z``, ``w/w0 = scale``)."""
        phi, b = self.bounds(kin)
        right = np.minimum(self.design, refined_min(b.right))
        left = np.maximum(-self.design, -refined_min(-b.left))
        r = self.radii
        cos_r = 1.0 / np.hypot(1.0, r * np.gradient(right, r))
        cos_l = 1.0 / np.hypot(1.0, r * np.gradient(left, r))
        clear_r = ((b.right - right) * r * cos_r).min(axis=1)
        clear_l = ((left - b.left) * r * cos_l).min(axis=1)
        tooth = SectionTooth(z, scale, r, right, left, self.design, phi, clear_r, clear_l, self.r_m,
                             self.z1)
        tooth.removed_depth_mm, tooth.removed_area_mm2 = self.removed(right, left)
        i0 = int(np.argmin(np.abs(phi)))
        rho0 = float(np.hypot(*kin.cs_pose(np.array([phi[i0]])).p[0]))
        gap = (b.right[i0] - right) * r / (r + rho0 - self.r_m)
        tooth.backlash_mm = float(0.5 * self.profile.module * self.z1 * gap.min())
        if np.any(right <= 0) or np.any(left >= 0):
            tooth.notes.append(f"the CS cuts the tooth through above r = "
                               f"{r[np.argmax((right <= 0) | (left >= 0))]:.4f} mm")
        return tooth

    def removed(self, right, left) -> tuple[float, float]:
        """Deepest cut (mm, normal to the design flank) and cut area (mm^2) of both flanks."""
        r = self.radii
        depth = max(float(cut_depths(self.profile, r, ang, self.design).max(initial=0.0))
                    for ang in (right, -left))
        wedge = (self.design - right) + (self.design + left)
        area = float(np.sum(0.5 * (wedge[1:] * r[1:] + wedge[:-1] * r[:-1]) * np.diff(r)))
        return depth, area


def cut_depths(profile: ToothProfile, radii, angle, design) -> np.ndarray:
    """Per level, how deep a flank is cut: the distance (mm) from its point at ``angle`` (rad,
    a right flank's; a left flank's negated) on the level ``radii`` to the design flank
    ``profile``, whose angle there is ``design``; 0 where the flank is not cut."""
    radii, angle = np.asarray(radii, float), np.asarray(angle, float)
    depth = np.zeros(radii.shape)
    cut = angle < design - 1e-12
    if cut.any():
        pts = polar_points(radii[cut], angle[cut]) - np.array([0.0, profile.r_m])
        depth[cut] = profile.distance(pts)
    return depth


def refined_min(values) -> np.ndarray:
    """Column minima of ``values`` (``(n_samples, n_columns)``), each refined by the vertex of
    the parabola through the three samples around it (equally spaced samples), lowered by at
    most the smaller of the rises to its two neighbours.  For samples of a smooth minimum that limit
    never binds (the vertex lies within half a step of the middle sample); where the bound
    jumps beside the minimum (a CS feature's crossing of the level appearing or vanishing
    between samples: just above the tip land's ledge) the bare parabola overshot by up to
    12 um; limited, the sections of the default cup, a 60-tooth cup and size20-ratio100-cup
    stay within 0.3 um of a motion sampled ten times finer, 0.013 um too full at most (see
    ``tests/test_coning.py``)."""
    n = values.shape[0]
    i = np.argmin(values, axis=0)
    cols = np.arange(values.shape[1])
    best = values[i, cols]
    inner = (i > 0) & (i < n - 1)
    i_in = np.clip(i, 1, max(n - 2, 1))
    b0, b1, b2 = values[i_in - 1, cols], values[i_in, cols], values[i_in + 1, cols]
    with np.errstate(invalid="ignore"):
        curv = b0 - 2 * b1 + b2
        ok = inner & np.isfinite(b0) & np.isfinite(b2) & (curv > 0)
        drop = np.minimum((b0 - b2) ** 2 / (8 * np.where(ok, curv, 1.0)), np.minimum(b0, b2) - b1)
        vertex = b1 - drop
    return np.where(ok, np.minimum(best, vertex), best)


def sharp_vertices(path, min_turn: float) -> np.ndarray:
    """Indices of the inner vertices of ``path`` where it turns by more than ``min_turn``."""
    d = np.diff(path, axis=0)
    a = np.arctan2(d[:, 1], d[:, 0])
    turn = np.abs(np.angle(np.exp(1j * np.diff(a))))
    return np.flatnonzero(turn > min_turn) + 1


def _nearest_material(right, left, key, ang, inward) -> None:
    """Per key, the crossing nearest the axis on each side bounds that flank: at the right's
    nearest crossing the material must begin (walking clockwise), at the left's it must end;
    otherwise the material covers the axis there and the bound is 0."""
    for side, out in ((1.0, right), (-1.0, left)):
        sel = side * ang > 0
        k, a, inw = key[sel], side * ang[sel], inward[sel]
        best = np.full(out.shape, np.inf)
        np.minimum.at(best, k, a)
        hit = a == best[k]
        covered = np.zeros(out.shape, bool)
        covered[k[hit & (inw != (side > 0))]] = True
        bound = side * np.where(covered, 0.0, best)
        np.copyto(out, np.minimum(out, bound) if side > 0 else np.maximum(out, bound))
