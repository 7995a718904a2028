"""The tooth pairs around the mesh at a wave-generator position, unloaded: gap, normal, arm.

Every flexspline tooth is placed on the deformed flexspline as the kinematics say (the same
placement as the interference check, :func:`hdcad.geometry.outlines.deformed_teeth_array`:
the tooth-frame points turned by the pose's ``Phi``, moved to its neutral point, and turned with
the tooth's CS space) and
its loaded (right) flank is compared with the circular spline's outline
(:func:`hdcad.checks.common.cs_outline_pitch`, the synthesized conjugate or the involute
baseline).  For each tooth the flank point nearest to the CS gives

* the **gap** ``g`` (mm): the distance to the CS along their common normal (the unloaded
  clearance the check calls the loaded-flank clearance);
* the **normal** ``n``: the flexspline flank's outward normal there (from the FS tooth towards
  the CS) -- for a contact at the flexspline's tip corner, which has no normal of its own, the
  CS outline's normal at its nearest point (the flank's end normal was up to 52 and 70 deg off on the
  default and the involute baseline) -- and the contact point ``p`` in the CS frame;
* the **arm** ``r = p_y n_x - p_x n_y`` (mm): a clockwise twist ``Delta`` of the flexspline
  against the circular spline moves the point by ``Delta (p_y, -p_x)``, so the pair closes by
  ``r Delta``: the pair deflects ``max(0, r Delta - g)``;
* the flank arc length ``s`` and the CS contact radius (the stations of the FE tables), the
  flexspline flank's curvature and the CS outline's curvature (Hertz), the radial direction
  cosine of the normal and the contact's polar angle (ratcheting);
* whether the contact is an **edge contact**: within ``EDGE_S_COEFF`` modules of the
  flexspline's tip corner (where the CS is the corner's own trajectory), or on a CS corner or
  junction blend (radius below ``CORNER_RADIUS_COEFF`` modules), where Hertz's smooth-surface
  pressure does not apply.

Teeth farther than ``FAR_COEFF`` modules from the CS, or whose normal passes within
``MIN_ARM_FRACTION`` of the pitch radius of the axis (they cannot carry torque), are left out.

The CS is the solver's own outline (not simplified), and its curvature is the local one at the
contact point: that of the circle through outline vertices ``CURVATURE_WINDOW_COEFF`` modules
either side (2.5 um at module 0.5), less than the Hertz half width of a loaded pair at the
contact limit (``b = 2 p0 / (E* (k1 + k2))``, 4-7 um on the default design).  On the default
design it agrees with the envelope of the addendum arc (the offset of its centre's path, an
exact construction independent of the synthesis) within 0.02 /mm.  A wider window (it was 20 um)
through a simplified outline read the junction blends and corners a few micrometres away and
the chords' errors into smooth contacts (issue 14): the involute baseline's conformal pair next
to its tip-corner blend read a 0.16 mm radius and 1700 MPa instead of about 300.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from hdcad.checks.common import cs_outline_pitch
from hdcad.geometry.outlines import resample
from hdcad.solver.conjugate import rotate_cw
from hdcad.solver.polyline import PolylineDistance

FAR_COEFF = 0.25            # teeth with a larger gap (modules) are out of mesh
MIN_ARM_FRACTION = 0.05     # pairs with a smaller arm (x pitch radius) carry no torque
FLANK_SAMPLES = 80          # points along the flank searched for the nearest one ...
REFINE_SAMPLES = 41         # ... then this many between its two neighbours
CURVATURE_WINDOW_COEFF = 0.005  # half-length (modules) of the CS outline arc a curvature spans
EDGE_S_COEFF = 0.05         # a contact this close (modules) to the flexspline's tip corner ...
CORNER_RADIUS_COEFF = 0.25  # ... or on a CS radius below this (modules) is an edge contact
# distances (modules) either side of the contact along the flank at which the unloaded separation
# of the two surfaces is sampled: they span the Hertz half widths of steel and printed pairs
SEPARATION_OFFSETS_COEFF = np.geomspace(0.0025, 0.16, 13)


@dataclass(frozen=True)
class PairSet:
    """The pairs in mesh at one position (arrays over the pairs, tooth order)."""

    phi0_deg: float               # material angle of tooth 0 from the major axis
    tooth: np.ndarray             # flexspline tooth index
    tooth_deg: np.ndarray         # its material angle from the major axis, (-180, 180]
    gap: np.ndarray               # mm
    arm: np.ndarray               # mm
    s: np.ndarray                 # flank arc length of the contact point, mm
    cs_radius: np.ndarray         # radius of the CS contact point, mm
    point: np.ndarray             # (n, 2) contact point, CS frame
    normal: np.ndarray            # (n, 2) FS outward normal, CS frame
    fs_curvature: np.ndarray      # 1/mm, convex positive
    cs_curvature: np.ndarray      # 1/mm, convex (towards the FS) positive, concave negative
    edge: np.ndarray              # bool: an edge contact (tip corner, CS corner or blend)
    offsets: np.ndarray           # (k,) mm: distances along the flank either side of the contact
    separation: np.ndarray        # (n, 2, k) mm: unloaded separation there, before and after (NaN
                                  # past the flank's ends), less the gap

    @property
    def radial_cosine(self) -> np.ndarray:
        """``n . e_r``: the share of a pair's force that pushes the flexspline inwards."""
        er = self.point / np.hypot(*self.point.T)[:, None]
        return (self.normal * er).sum(axis=1)

    @property
    def polar_deg(self) -> np.ndarray:
        """Polar angle of each contact point in the CS frame (clockwise from +y), degrees."""
        return np.degrees(np.arctan2(self.point[:, 0], self.point[:, 1]))

    def relative_curvature(self, half_width) -> np.ndarray:
        """The curvature sum ``1/R1 + 1/R2`` (1/mm) each pair's contact sees over ``half_width``
        (mm, per pair) either side: ``2 h / b^2`` with ``h`` the mean of the unloaded separations
        at ``-b`` and ``+b`` (a parabola ``h = k x^2 / 2`` on each side; the mean cancels a tilt).
        Where the two surfaces are smooth it is the sum of their curvatures; where one of them
        changes curvature within the contact (a flank's arc meeting its common tangent, a junction
        blend) it is the mean the contact spans, which is the one Hertz's parabolic gap stands
        for.  ``b`` is held inside the sampled offsets; one side alone where the other is past the
        flank's end."""
        b = np.clip(np.broadcast_to(np.asarray(half_width, float), self.gap.shape),
                    self.offsets[0], self.offsets[-1])
        j = np.clip(np.searchsorted(self.offsets, b) - 1, 0, len(self.offsets) - 2)
        x0, x1 = self.offsets[j], self.offsets[j + 1]
        w = ((b - x0) / (x1 - x0))[:, None]
        rows = np.arange(len(b))
        with np.errstate(invalid="ignore"):
            h = (1 - w) * self.separation[rows, :, j] + w * self.separation[rows, :, j + 1]   # (n, 2)
        sides = np.isfinite(h)
        count = sides.sum(axis=1)
        mean = np.where(sides, h, 0.0).sum(axis=1) / np.maximum(count, 1)
        local = self.fs_curvature + self.cs_curvature
        return np.where(count > 0, 2.0 * mean / b ** 2, local)

    @property
    def backlash_rad(self) -> float:
        """The free twist before the first pair touches (rad): the right flanks' backlash."""
        return float(np.min(self.gap / self.arm)) if len(self.gap) else math.inf


class CircularSplineSurface:
    """The CS outline of three pitches about tooth space 0 (CS frame), for nearest-point and
    curvature queries."""

    def __init__(self, sol):
        self.z2 = sol.design.z2
        self.module = sol.design.module
        self.pitch = 2 * math.pi / self.z2
        # the solver's own outline, not simplified: a simplified outline's chords stray from the
        # curve by 0.01 um, as much as the gap of a conformal pair changes over micrometres of
        # flank, and as much as the curve's sagitta over a Hertz width
        exact = cs_outline_pitch(sol, None)
        one = resample(exact, self.module / 150)
        self.line = self._three_pitches(one)
        self.polyline = PolylineDistance(self.line, closed=False)
        self.tip_radius = float(np.hypot(*one.T).min())
        vertices = self._three_pitches(exact)        # the curvature from points on the curve only
        self.curvature_tree = cKDTree(vertices)
        self.centres, self.radii = vertex_circumcircles(vertices, CURVATURE_WINDOW_COEFF * self.module)
        self.material_normals = material_normals(vertices)
        convex = ((self.centres - vertices) * self.material_normals).sum(axis=1) > 0.0
        corner = convex & (self.radii < CORNER_RADIUS_COEFF * self.module)
        # corner_count[i] = how many of the vertices before vertex i are corners or blends
        self.corner_count = np.concatenate([[0], np.cumsum(corner)])

    def _three_pitches(self, one: np.ndarray) -> np.ndarray:
        """One pitch of outline repeated over the tooth spaces -1, 0 and 1."""
        return np.vstack([rotate_cw(one[:-1], k * self.pitch) for k in (-1, 0, 1)]
                         + [rotate_cw(one[-1:], self.pitch)])

    def to_space0(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points turned into the frame of their own tooth space; returns them and the turn."""
        j = np.round(np.arctan2(points[..., 0], points[..., 1]) / self.pitch)
        turn = -j * self.pitch
        return rotate_cw(points, turn), turn

    def nearest(self, points: np.ndarray, far: float) -> tuple[np.ndarray, np.ndarray]:
        """Distance (inf beyond ``far``) and nearest outline point of each point (space-0 frame)."""
        return self.polyline.nearest(points, far)

    def normal(self, foot: np.ndarray) -> np.ndarray:
        """The CS outline's unit normal at ``foot`` points (space-0 frame), pointing into the
        CS (away from the flexspline): that of its nearest vertex."""
        _, i = self.curvature_tree.query(foot)
        return self.material_normals[i]

    def corners_between(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Whether the outline between the vertices nearest to points ``a`` and ``b`` (same
        shape, space-0 frame of one tooth space) passes a CS corner or junction blend (convex,
        radius below ``CORNER_RADIUS_COEFF`` modules), either end included."""
        _, i = self.curvature_tree.query(a.reshape(-1, 2))
        _, j = self.curvature_tree.query(b.reshape(-1, 2))
        lo, hi = np.minimum(i, j), np.maximum(i, j)
        return (self.corner_count[hi + 1] - self.corner_count[lo] > 0).reshape(a.shape[:-1])

    def curvature(self, foot: np.ndarray, normal: np.ndarray) -> np.ndarray:
        """Signed curvature of the CS outline at ``foot`` points (space-0 frame): that of the
        circle through the nearest outline point and the outline points just beyond
        ``CURVATURE_WINDOW_COEFF`` modules (of arc) either side (:func:`vertex_circumcircles`);
        positive when the CS is convex towards the flexspline (the circle's centre lies on the CS
        side, along ``normal``)."""
        if len(foot) == 0:
            return np.zeros(0)
        _, i = self.curvature_tree.query(foot)
        centre, radius = self.centres[i], self.radii[i]
        side = np.where(((centre - foot) * normal).sum(axis=1) > 0, 1.0, -1.0)
        return np.where(np.isfinite(radius), side / radius, 0.0)


def vertex_circumcircles(line: np.ndarray, half: float) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex of the polyline ``line``: centre and radius of the circle through it and the
    nearest vertices at least ``half`` (of arc length) before and after it -- its neighbours
    where the vertices lie farther apart (infinite radius where the three are in line, or at
    the polyline's ends).  Only vertices are used: they lie on the curve, the chords between them
    do not."""
    n = len(line)
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(line, axis=0).T))])
    index = np.arange(n)
    before = np.clip(np.minimum(np.searchsorted(arc, arc - half, side="right") - 1, index - 1), 0, n - 1)
    after = np.clip(np.maximum(np.searchsorted(arc, arc + half, side="left"), index + 1), 0, n - 1)
    a, b = line[before] - line, line[after] - line
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    aa, bb = (a * a).sum(axis=1), (b * b).sum(axis=1)
    straight = np.abs(cross) <= 1e-12 * np.sqrt(aa * bb)
    straight |= (index == 0) | (index == n - 1)
    safe = np.where(straight, 1.0, cross)
    ux = (b[:, 1] * aa - a[:, 1] * bb) / (2 * safe)
    uy = (a[:, 0] * bb - b[:, 0] * aa) / (2 * safe)
    radius = np.where(straight, np.inf, np.hypot(ux, uy))
    return line + np.column_stack([ux, uy]), radius


def material_normals(line: np.ndarray) -> np.ndarray:
    """Unit normals of the CS polyline ``line`` at its vertices (central chords), on the side
    of the CS's material: the side away from the axis at its innermost vertex (the middle of a
    tooth tip, where the normal is radial)."""
    tangent = np.gradient(line, axis=0)
    normal = np.column_stack([-tangent[:, 1], tangent[:, 0]])
    normal /= np.hypot(*normal.T)[:, None]
    tip = int(np.argmin(np.hypot(*line.T)))
    return normal if normal[tip] @ line[tip] > 0.0 else -normal


def mesh_pairs(sol, phi0: float, surface: CircularSplineSurface, kinematics=None) -> PairSet:
    """The pairs in mesh with tooth 0 at material angle ``phi0`` (rad) from the major axis."""
    d = sol.design
    prof = sol.profile
    kin = kinematics or sol.kinematics
    far = FAR_COEFF * d.module
    k = np.arange(d.z1)
    phis = phi0 + 2 * math.pi * k / d.z1
    pose = kin.cs_pose(phis)
    # a tooth whose deformed tip circle stays below the CS tip circle by more than far is out
    reach = np.hypot(*pose.p.T) + (prof.tip_radius - prof.r_m)
    k = k[reach >= surface.tip_radius - far]
    step = prof.length / (FLANK_SAMPLES - 1)
    s, gap, foot, p, n, turn = _nearest_on_flank(sol, phi0, surface, kin, k,
                                                 np.linspace(0.0, prof.length, FLANK_SAMPLES)[None, :])
    fine = np.clip(s[:, None] + np.linspace(-step, step, REFINE_SAMPLES)[None, :], 0.0, prof.length)
    s, gap, foot, p, n, turn = _nearest_on_flank(sol, phi0, surface, kin, k, fine)
    # a tip corner has no normal of its own: it pushes along the CS's normal at its foot
    tip = np.isfinite(gap) & (s > prof.length - EDGE_S_COEFF * d.module)
    n = np.array(n)
    n[tip] = rotate_cw(surface.normal(foot[tip]), -turn[tip])
    arm = p[:, 1] * n[:, 0] - p[:, 0] * n[:, 1]
    keep = np.isfinite(gap) & (arm > MIN_ARM_FRACTION * d.pitch_radius)
    deg = np.degrees(np.angle(np.exp(1j * phis[k[keep]])))
    n_local = rotate_cw(n[keep], turn[keep])
    cs_k = surface.curvature(foot[keep], n_local)
    edge = tip[keep] | (cs_k > 1.0 / (CORNER_RADIUS_COEFF * d.module))
    offsets = SEPARATION_OFFSETS_COEFF * d.module
    separation = flank_separation(sol, phi0, surface, kin, k[keep], s[keep], gap[keep], foot[keep],
                                  turn[keep], offsets)
    return PairSet(math.degrees(phi0), k[keep], deg, np.maximum(gap[keep], 0.0), arm[keep], s[keep],
                   np.hypot(*foot[keep].T), p[keep], n[keep], flank_curvature(prof, s[keep]), cs_k, edge,
                   offsets, separation)


def flank_separation(sol, phi0, surface, kin, teeth, s, gap, foot, turn, offsets) -> np.ndarray:
    """``(teeth, 2, offsets)``: the distance to the CS of the flank points ``offsets`` (mm of arc)
    before and after each contact ``s`` (CS foot ``foot`` in the space-0 frame its ``turn``
    leads to), less its ``gap``.  NaN past the flank's ends, and from where the CS outline
    between the contact's foot and the point's passes a CS corner or junction blend: the
    surface beyond one is not the one the contact lies on (the blend bounds it, as the flank's
    end does), and its curvature read into a smooth contact's made the half-width rounds of
    :meth:`hdcad.rating.mesh_model.MeshModel.contact_curvature` swing between the two
    (issue 14: 0.004 and 9 /mm for the involute baseline's conformal pairs 3 um from the CS's
    tip blend, 946 MPa instead of about 300)."""
    length = sol.profile.length
    grid = np.concatenate([s[:, None] - offsets[None, ::-1], s[:, None] + offsets[None, :]], axis=1)
    inside = (grid >= 0.0) & (grid <= length)
    _, dist, _, placed, _, _ = _flank_distances(sol, phi0, surface, kin, teeth, np.clip(grid, 0.0, length))
    local = rotate_cw(placed, turn[:, None])
    smooth = ~surface.corners_between(np.broadcast_to(foot[:, None, :], local.shape), local)
    sep = np.where(inside & smooth, dist - gap[:, None], np.nan)
    k = len(offsets)
    return np.stack([sep[:, :k][:, ::-1], sep[:, k:]], axis=1)


def _nearest_on_flank(sol, phi0, surface, kin, teeth, s_grid):
    """For teeth ``teeth``, the flank point nearest to the CS among ``s_grid`` (one row per
    tooth, or one row for all): its ``s``, gap, CS foot point (space-0 frame), CS-frame point
    and normal, and the turn into the space-0 frame."""
    grid, dist, foot, placed, normals, turns = _flank_distances(sol, phi0, surface, kin, teeth, s_grid)
    best = np.argmin(dist, axis=1)
    rows = np.arange(len(teeth))
    return (grid[rows, best], dist[rows, best], foot[rows, best],
            placed[rows, best], normals[rows, best], turns[rows, best])


def _flank_distances(sol, phi0, surface, kin, teeth, s_grid):
    """For teeth ``teeth`` and flank stations ``s_grid`` (one row per tooth, or one row for
    all): the stations, their distances to the CS (inf beyond ``FAR_COEFF`` modules), CS foot
    points (space-0 frame), CS-frame points and normals, and the turns into the space-0 frame,
    each ``(teeth, stations, ...)``."""
    prof = sol.profile
    d = sol.design
    grid = np.broadcast_to(s_grid, (len(teeth), s_grid.shape[1]))
    flank = prof.point(grid)                                      # (teeth, n, 2)
    t = prof.tangent(grid)
    out_normal = np.stack([t[..., 1], -t[..., 0]], axis=-1)
    phis = phi0 + 2 * math.pi * teeth / d.z1
    pose = kin.cs_pose(phis)
    angle = pose.Phi + 2 * math.pi * teeth / d.z2                  # each tooth with its CS space
    placed = rotate_cw(rotate_cw(flank, pose.Phi[:, None]) + pose.p[:, None, :],
                       (2 * math.pi * teeth / d.z2)[:, None])
    normals = rotate_cw(out_normal, angle[:, None])
    local, turns = surface.to_space0(placed)
    dist, foot = surface.nearest(local.reshape(-1, 2), FAR_COEFF * d.module)
    return (grid, dist.reshape(len(teeth), -1), foot.reshape(len(teeth), -1, 2), placed,
            np.broadcast_to(normals, placed.shape), turns)


def flank_curvature(profile, s) -> np.ndarray:
    """Curvature of the flexspline flank at ``s``, convex positive: ``-(dt/ds) . n_out``, by a
    central difference of the unit tangent (the same sign for arcs, lines and involutes)."""
    h = 1e-4 * profile.module
    lo = np.clip(s - h, 0.0, profile.length)
    hi = np.clip(s + h, 0.0, profile.length)
    dt = (profile.tangent(hi) - profile.tangent(lo)) / (hi - lo)[:, None]
    t = profile.tangent(s)
    n_out = np.column_stack([t[:, 1], -t[:, 0]])
    return -(dt * n_out).sum(axis=1)
