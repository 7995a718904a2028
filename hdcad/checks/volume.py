"""A 3-D interference check from real deformed volumes (manifold3d).

Every flexspline tooth is a closed mesh through its section profiles
(:class:`~hdcad.geometry.coned.ConedRimPlan`: the per-section teeth of a coned flexspline, or
the design tooth at every section).  At each wave-generator position every vertex is moved by
the kinematics of its own axial level (:func:`hdcad.solver.coning_law.section_kinematics` with that
level's ``w/w0``): the coning is in the geometry, and so is the tilt of the rim's generator line
(a point at height ``y`` above the neutral line moves axially by ``-y dw/dz``).

Per position and per tooth, the overlap depth on every section: the deepest deformed vertex of
the tooth inside the circular spline (CS) material (the CS is prismatic: a point is in it when
it lies beyond the CS outline's radius at its angle, as deep as its distance to the outline)
and the deepest CS outline vertex inside the tooth's section.  The teeth deeper than the
tolerance are meshed and intersected in 3-D with the CS extruded along the face (a sector of
it around them), which gives their overlap volumes.  Only the teeth that can reach the CS at a
position are examined (the tooth top's radius in the CS frame against the CS tip circle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hdcad.checks.common import cs_outline_pitch, positions_over
from hdcad.geometry.coned import ConedRimPlan, band_mesh, coned_rim_plan, inner_arc
from hdcad.geometry.outlines import ccw, resample, ring_from_pitch, rotate
from hdcad.progress import progress as progress_bar
from hdcad.solver.coning import ConedTeeth
from hdcad.solver.coning_law import section_kinematics
from hdcad.solver.conjugate import to_cs
from hdcad.solver.polyline import PolylineDistance
from hdcad.solver.section_teeth import polar_points

DEPTH_TOL_MM = 5e-4          # an overlap deeper than this is interference (issue 11: 0.5 um)
SECTOR_GAP_RAD = 2e-5        # teeth sectors are narrowed by this so that their meshes are disjoint
CROP_MARGIN_MM = 0.01        # the tooth mesh reaches this far below where any CS point can come
VOLUME_MIN_DEPTH_MM = DEPTH_TOL_MM   # teeth overlapping deeper than this get their 3-D volume


@dataclass
class VolumePosition:
    """One wave-generator position: tooth 0 at ``phi0_deg``."""

    phi0_deg: float
    overlap_volume: float            # mm^3
    tooth_volume: dict[int, float]   # FS tooth -> mm^3
    section_depth: np.ndarray        # (n_sections,) mm, deepest overlap on each section
    tooth_depth: dict[int, np.ndarray] = field(default_factory=dict)   # tooth -> per-section mm
    tooth_phi_deg: dict[int, float] = field(default_factory=dict)      # tooth -> angle from the major axis


@dataclass
class VolumeCheckResult:
    """The positions checked and the verdict (any section deeper than :data:`DEPTH_TOL_MM`)."""

    positions: list[VolumePosition]
    z: np.ndarray                    # section levels (mm)
    modified: bool

    @property
    def depth(self) -> np.ndarray:
        """``(n_positions, n_sections)`` overlap depth (mm)."""
        return np.array([p.section_depth for p in self.positions])

    @property
    def max_depth(self) -> float:
        return float(self.depth.max()) if self.positions else 0.0

    @property
    def max_volume(self) -> float:
        return max((p.overlap_volume for p in self.positions), default=0.0)

    @property
    def interfering(self) -> bool:
        return self.max_depth > DEPTH_TOL_MM


class VolumeChecker:
    """The deformed toothed rim of a coned flexspline against the prismatic CS, in 3-D.

    ``coned`` gives the sections, the CS (its reference solution) and the coning law;
    ``modified=False`` meshes the design tooth at every section (the parts as ``hdcad build``
    writes them); ``scale_factor`` multiplies every section's deformation (off-design)."""

    def __init__(self, coned: ConedTeeth, *, modified: bool = True, scale_factor: float = 1.0,
                 chord_tol: float = 1e-4, tilt: bool = True):
        self.coned = coned
        d = coned.design
        self.z1, self.z2 = d.z1, d.z2
        # polylines through the levels (the check needs no spline accuracy: about 8 % faster)
        self.plan = (coned_rim_plan(coned, chord_tol, spline_tol=None) if modified
                     else design_plan(coned, chord_tol))
        self.z = self.plan.z
        self.scales = self.plan.scale * scale_factor
        self.kins = [section_kinematics(d, float(s)) for s in self.scales]
        self.tilt = tilt
        self.template, self.level = self._tooth_template()
        self.outer = np.arange(self.template.shape[0] // 2)     # the tooth surface's vertices
        pitch = cs_outline_pitch(self.coned.solution)
        self.cs_angle = np.arctan2(pitch[:, 0], pitch[:, 1])
        if np.any(np.diff(self.cs_angle) <= 0):
            raise ValueError("the CS outline turns back on itself (not a polar graph): the "
                             "3-D volume check cannot place points in it")
        self.cs_radius = np.hypot(pitch[:, 0], pitch[:, 1])
        # the CS outline of space 0 and its neighbours' halves: what a tooth in space 0 can touch
        three = np.vstack([rotate(pitch[:-1], k * 2 * math.pi / self.z2) for k in (-1, 0, 1)])
        half = np.arctan2(three[:, 0], three[:, 1])
        self.cs_local = three[np.abs(half) < 1.1 * math.pi / self.z2 + 2 * math.pi / self.z1]
        self.r_m = self.coned.solution.profile.r_m
        teeth_used = coned.sections if modified else [t.unmodified() for t in coned.sections]
        self.flanks = [(t.radii, t.right, t.left) for t in teeth_used]
        self.cs_outline, self.cs_ring = self._cs_mesh()
        self.cs_polyline = PolylineDistance(self.cs_ring, closed=True)
        self.cs_tip = float(np.hypot(*self.cs_ring.T).min())
        self.tooth_top = float(self.plan.tip_radius - self.coned.solution.profile.r_m)
        self.modified = modified

    def _tooth_template(self) -> tuple[np.ndarray, np.ndarray]:
        """Tooth 0's closed mesh in the tooth frame: vertices ``(n, 3)`` (x, y about the neutral
        point, z) and each vertex's section index (the triangles are kept on ``self``).

        The mesh keeps the flank from just below the lowest radius any CS point reaches in the
        tooth frame (the CS tip circle less the largest deformation): below it the tooth is
        replaced by the sector walls, which no CS material comes near."""
        paths = self.plan.paths
        r_m = self.coned.solution.profile.r_m
        phi = np.linspace(-math.pi, math.pi, 721)
        shift = 0.0                       # how far the tooth's gear centre moves off the CS axis
        for kin in self.kins:
            pose = kin.cs_pose(phi)
            c = pose.p - r_m * np.stack([np.sin(pose.Phi), np.cos(pose.Phi)], -1)
            shift = max(shift, float(np.hypot(c[:, 0], c[:, 1]).max()))
        reach = self.coned.solution.cs_tip_radius - shift - CROP_MARGIN_MM
        r = np.hypot(paths[..., 0], paths[..., 1]).min(axis=0)
        keep = np.flatnonzero(r >= reach)
        keep = np.arange(max(keep[0] - 1, 0), min(keep[-1] + 2, paths.shape[1]))
        paths = paths[:, keep].copy()
        self.kept = keep
        half = math.pi / self.z1 - SECTOR_GAP_RAD
        for end in (0, -1):
            ang = np.arctan2(paths[:, end, 0], paths[:, end, 1])
            paths[:, end] = polar_points(np.hypot(paths[:, end, 0], paths[:, end, 1]),
                                         np.clip(ang, -half, half))
        floor = float(np.hypot(paths[..., 0], paths[..., 1]).min()) - CROP_MARGIN_MM
        verts, self.tris = band_mesh(paths, inner_arc(paths, floor), self.z, closed=False)
        level = np.tile(np.repeat(np.arange(paths.shape[0]), paths.shape[1]), 2)
        verts = verts.copy()
        verts[:, 1] -= r_m
        return verts, level

    def _cs_mesh(self):
        """The CS tooth outline as a closed ring (ordered by increasing angle) and, for the
        distances, that ring resampled every 2 um."""
        inner = ring_from_pitch(cs_outline_pitch(self.coned.solution), self.z2)
        return inner, resample(np.vstack([inner, inner[:1]]), 2e-3)

    def cs_near(self, angles):
        """The CS material near the CS-frame angles ``angles`` (rad, clockwise from +y) as one
        manifold extruded along the face: one sector per run of angles, each reaching one CS
        pitch beyond them (no flexspline tooth meshed here comes near the sector walls)."""
        import manifold3d as m3
        pitch = 2 * math.pi / self.z2
        a = np.sort(np.mod(np.asarray(angles, float), 2 * math.pi))
        gaps = np.diff(np.concatenate([a, [a[0] + 2 * math.pi]]))
        cut = np.flatnonzero(gaps > 4 * pitch)
        polys = []
        ring_ang = np.mod(np.arctan2(self.cs_outline[:, 0], self.cs_outline[:, 1]), 2 * math.pi)
        r_out = self.coned.solution.cs_root_radius + 2 * self.coned.design.module
        starts = a[(cut + 1) % a.size] if cut.size else a[:1]
        ends = a[cut] if cut.size else a[-1:]
        for lo, hi in zip(starts - 1.5 * pitch, ends + 1.5 * pitch, strict=True):
            hi = hi if hi > lo else hi + 2 * math.pi
            rel = np.mod(ring_ang - lo, 2 * math.pi)
            order = np.argsort(rel[rel <= hi - lo])
            pts = self.cs_outline[rel <= hi - lo][order]
            arc = np.linspace(hi, lo, max(8, int((hi - lo) / 0.01)))
            polys.append(ccw(np.vstack([pts, polar_points(np.full(arc.size, r_out), arc)])))
        section = m3.CrossSection(polys, m3.FillRule.NonZero)
        z0, z1 = float(self.z[0]), float(self.z[-1])
        pad = 0.1 * (z1 - z0)
        return section.extrude(z1 - z0 + 2 * pad).translate((0.0, 0.0, z0 - pad))

    def poses(self, phi0: float):
        """Every section's poses of every tooth, tooth 0 at ``phi0``, and the teeth whose top
        comes beyond the CS tip circle at some section (the others cannot touch the CS)."""
        self.phi0 = phi0
        k = np.arange(self.z1)
        phis = phi0 + 2 * math.pi * k / self.z1
        poses = [kin.cs_pose(phis) for kin in self.kins]
        top = np.array([np.hypot(*(to_cs(np.array([[0.0, self.tooth_top]])[:, None, :], p)[0].T))
                        for p in poses]).max(axis=0)
        return poses, k[top > self.cs_tip - 1e-3]

    def deformed_teeth(self, phi0: float, teeth=None):
        """``teeth`` (default: those that can reach the CS) deformed as one manifold, and their
        indices."""
        import manifold3d as m3
        poses, reach = self.poses(phi0)
        teeth = reach if teeth is None else np.asarray(teeth, int)
        if teeth.size == 0:
            return None, teeth
        xy, z = self._deform(np.arange(self.template.shape[0]), poses, teeth)
        verts = np.concatenate([xy, z[..., None]], -1).transpose(1, 0, 2).reshape(-1, 3)
        nv = self.template.shape[0]
        tris = (self.tris[None] + nv * np.arange(teeth.size)[:, None, None]).reshape(-1, 3)
        mesh = m3.Mesh(vert_properties=np.ascontiguousarray(verts, np.float32),
                       tri_verts=np.ascontiguousarray(tris, np.uint32))
        return m3.Manifold(mesh), teeth

    def vertex_depth(self, phi0: float) -> tuple[np.ndarray, np.ndarray]:
        """How deep every outer vertex of every tooth that can reach the CS lies in the CS
        material (mm, 0 outside), per tooth and section: ``(teeth, depth (n_teeth,
        n_sections))``.  The CS outline is a polar graph (radius by angle), so a vertex is in the
        material when it lies beyond the outline's radius at its angle; its depth is then its
        distance to the outline."""
        poses, teeth = self.poses(phi0)
        depth = np.zeros((teeth.size, self.z.size))
        if teeth.size == 0:
            return teeth, depth
        xy, _ = self._deform(self.outer, poses, teeth)                   # (n_outer, n_teeth, 2)
        pts = xy.reshape(-1, 2)
        ang = np.mod(np.arctan2(pts[:, 0], pts[:, 1]) - self.cs_angle[0], 2 * math.pi / self.z2)
        inside = np.hypot(pts[:, 0], pts[:, 1]) > np.interp(ang, self.cs_angle - self.cs_angle[0],
                                                            self.cs_radius)
        hit = np.flatnonzero(inside)
        if hit.size:
            d = self.cs_distance(pts[hit])
            row, col = np.divmod(hit, teeth.size)
            np.maximum.at(depth, (col, self.level[self.outer][row]), d)
        for lev, pose in enumerate(poses):
            np.maximum(depth[:, lev], self.cs_in_tooth(lev, pose.take(teeth), teeth), out=depth[:, lev])
        return teeth, depth

    def cs_in_tooth(self, lev: int, pose, teeth) -> np.ndarray:
        """How deep the CS outline's vertices near each of ``teeth`` lie inside that tooth's
        section ``lev`` (mm, 0: none inside): the vertices taken into the tooth's frame, where
        the tooth is a polar graph about its gear centre (flank angles by radius)."""
        pitch = 2 * math.pi / self.z2
        # poses are in the frame of each tooth's own CS space, where the CS repeats space 0
        turn = np.round(pose.gamma / pitch) * pitch
        pts = rotate(self.cs_local[None], turn[:, None])
        u = rotate(pts - pose.p[:, None, :], -pose.Phi[:, None]) + np.array([0.0, self.r_m])
        r, a = np.hypot(u[..., 0], u[..., 1]), np.arctan2(u[..., 0], u[..., 1])
        radii, right, left = self.flanks[lev]
        inside = ((r > radii[0]) & (r < radii[-1]) & (a < np.interp(r, radii, right))
                  & (a > np.interp(r, radii, left)))
        depth = np.zeros(teeth.size)
        row, col = np.nonzero(inside)
        if row.size:
            d = self.path_distance(u[row, col], lev)
            np.maximum.at(depth, row, d)
        return depth

    def path_distance(self, pts, lev: int) -> np.ndarray:
        """Distance from gear-frame points to section ``lev``'s pitch path."""
        path = self.plan.paths[lev]
        a, b = path[:-1], path[1:]
        ab = b - a
        t = np.clip(((pts[:, None] - a[None]) * ab[None]).sum(-1) / (ab * ab).sum(-1)[None], 0.0, 1.0)
        foot = a[None] + t[..., None] * ab[None]
        return np.hypot(*(pts[:, None] - foot).transpose(2, 0, 1)).min(axis=1)

    def _deform(self, rows, poses, teeth) -> tuple[np.ndarray, np.ndarray]:
        """Template vertices ``rows`` of each of ``teeth`` moved by their own section's pose:
        CS-frame ``xy`` ``(n_rows, n_teeth, 2)`` and ``z`` ``(n_rows, n_teeth)`` (the tilt
        shifting each point axially by its height times the rim's slope)."""
        X, L = self.template[rows], self.level[rows]
        Phi = np.stack([p.Phi for p in poses])[:, teeth][L]              # (n_v, n_teeth)
        P = np.stack([p.p for p in poses])[:, teeth][L]                  # (n_v, n_teeth, 2)
        c, s = np.cos(Phi), np.sin(Phi)
        x = X[:, 0:1] * c + X[:, 1:2] * s + P[..., 0]
        y = -X[:, 0:1] * s + X[:, 1:2] * c + P[..., 1]
        xy = rotate(np.stack([x, y], -1), 2 * math.pi * teeth / self.z2)
        z = np.repeat(X[:, 2:3], teeth.size, axis=1)
        if self.tilt:
            z = z - X[:, 1:2] * self._dw_dz(poses, teeth)[L]
        return xy, z

    def _dw_dz(self, poses, teeth) -> np.ndarray:
        """The rim's tilt per section and tooth: d|p|/dz between neighbouring sections."""
        rho = np.stack([np.hypot(p.p[teeth, 0], p.p[teeth, 1]) for p in poses])
        return np.gradient(rho, self.z, axis=0) if len(self.z) > 1 else np.zeros_like(rho)

    def position(self, phi0: float) -> VolumePosition:
        """Per-section overlap depth of every tooth (from the deformed vertices) and, for the
        teeth deeper than :data:`VOLUME_MIN_DEPTH_MM`, the 3-D overlap volume with the CS (a
        manifold3d intersection), tooth 0 at ``phi0`` (rad)."""
        teeth, depth = self.vertex_depth(phi0)
        deepest = depth.max(axis=1) if teeth.size else np.zeros(0)
        phis = np.degrees(np.angle(np.exp(1j * (phi0 + 2 * math.pi * teeth / self.z1))))
        cut = deepest > 0
        out = VolumePosition(math.degrees(phi0), 0.0, {}, depth.max(axis=0) if teeth.size else
                             np.zeros(self.z.size),
                             {int(k): depth[i] for i, k in enumerate(teeth) if cut[i]},
                             {int(k): float(phis[i]) for i, k in enumerate(teeth) if cut[i]})
        deep = teeth[deepest > VOLUME_MIN_DEPTH_MM]
        if deep.size == 0:
            return out
        fs, _ = self.deformed_teeth(phi0, deep)
        inter = fs ^ self.cs_near(self.tooth_angles(phi0, deep))
        out.overlap_volume = float(inter.volume())
        for piece in inter.decompose():
            v = np.asarray(piece.to_mesh().vert_properties)[:, :3].astype(float)
            k = self._tooth_of(v.mean(axis=0), phi0, deep)
            out.tooth_volume[k] = out.tooth_volume.get(k, 0.0) + float(piece.volume())
        return out

    def tooth_angles(self, phi0: float, teeth) -> np.ndarray:
        """CS-frame angles (rad) of the neutral points of flexspline ``teeth`` at the middle
        section, tooth 0 at ``phi0``."""
        mid = self.kins[len(self.kins) // 2].cs_pose(phi0 + 2 * math.pi * np.asarray(teeth) / self.z1)
        return 2 * math.pi * np.asarray(teeth) / self.z2 + mid.gamma

    def _tooth_of(self, centre, phi0, teeth) -> int:
        """The meshed tooth whose CS-frame angle is nearest to ``centre``'s."""
        ang = math.atan2(centre[0], centre[1])
        k_ang = self.tooth_angles(phi0, teeth)
        return int(teeth[np.argmin(np.abs(np.angle(np.exp(1j * (ang - k_ang)))))])

    def cs_distance(self, pts) -> np.ndarray:
        """Distance from points to the CS outline polyline."""
        return self.cs_polyline.distance(pts)


def design_plan(coned: ConedTeeth, chord_tol: float = 1e-4) -> ConedRimPlan:
    """The rim plan with the design tooth at every section (the unmodified, prismatic teeth)."""
    plain = ConedTeeth(coned.design, coned.law, coned.reference, coned.reference_scale,
                       coned.solution, [s.unmodified() for s in coned.sections])
    return coned_rim_plan(plain, chord_tol, spline_tol=None)


def check_volume(coned: ConedTeeth, positions: int = 64, *, modified: bool = True,
                 scale_factor: float = 1.0, progress=None) -> VolumeCheckResult:
    """The 3-D volume check over one tooth-passing period at ``positions`` positions."""
    ch = VolumeChecker(coned, modified=modified, scale_factor=scale_factor)
    phis = positions_over(coned.solution, positions, "pitch")
    results = [ch.position(float(p)) for p in progress_bar(phis, progress, "3-D volume", "pos")]
    return VolumeCheckResult(results, ch.z, modified)
