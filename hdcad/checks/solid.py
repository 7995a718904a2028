"""The 3-D interference checks of cup and hat flexsplines, whose deformation varies along the face.

:func:`check_3d` is the check from real volumes (:mod:`hdcad.checks.volume`): the flexspline's
teeth as they are built (per-section conjugate teeth, or prismatic ones when
``flexspline.face_teeth = "prismatic"``), every vertex deformed at its own axial level, against
the prismatic circular spline; overlap depth per section, tooth and position, and overlap volume.

:func:`check_slices` is the fast path for prismatic teeth: the 2-D check (:mod:`.plane`) at a
few axial levels, each with that level's deformation.  :class:`Checker3D` warps the extruded
prismatic rim per axial level (an independent 3-D construction of the same prismatic teeth).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hdcad.cad.mesh import circle_polygon, cross_section
from hdcad.checks.common import cs_cross_section, positions_over
from hdcad.checks.plane import check_2d
from hdcad.checks.result import CheckResult, PositionResult
from hdcad.checks.volume import DEPTH_TOL_MM, VolumeChecker
from hdcad.errors import DesignError
from hdcad.geometry.outlines import ring_from_pitch
from hdcad.geometry.parts import PartGeometry, part_geometry
from hdcad.progress import progress as progress_bar
from hdcad.solver.coning import ConedTeeth, coned_teeth
from hdcad.solver.coning_law import coning_law
from hdcad.solver.solve import build_kinematics

SECTIONS = 21        # sections of the face the 3-D check examines by default


def cone_levels(sol, slices: int) -> tuple[PartGeometry, np.ndarray, np.ndarray]:
    """Axial levels of the toothed rim and the deformation scale at each (w / w0).

    Cup and hat flexsplines cone by the design's coning law (:func:`hdcad.solver.coning_law.coning_law`:
    by default the deformation grows linearly with the distance from the diaphragm/flange, the
    design's w0 holding in the middle of the tooth face, the section the solver and the 2-D
    check see).  A ring flexspline does not cone."""
    g = part_geometry(sol)
    z0, z1 = g.flexspline.teeth_z
    levels = np.linspace(z0, z1, slices + 1)
    return g, levels, np.asarray(coning_law(sol.design)(levels), float)


class Checker3D:
    """Deformed toothed rim (warped per axial level) against the extruded CS, in 3-D.

    ``w0_coeff`` deforms the flexspline off-design (see :mod:`hdcad.checks.common`): it is the
    coefficient at mid-face, scaled along the face like the design's own.  ``w0_coeffs`` holds
    the coefficient at each axial level."""

    def __init__(self, sol, slices: int = 4, *, w0_coeff: float | None = None):
        self.sol = sol
        d = sol.design
        self.g, self.levels, scale = cone_levels(sol, slices)
        w0c = w0_coeff if w0_coeff is not None else d.wave_generator.w0_coeff
        self.w0_coeffs = [w0c * s for s in scale]
        self.kins = [build_kinematics(d.with_values({"wave_generator.w0_coeff": c}))
                     for c in self.w0_coeffs]
        self.scale = scale
        g = self.g
        z0, z1 = g.flexspline.teeth_z
        rim = (cross_section([ring_from_pitch(g.flexspline.pitch_path, g.z1)])
               - cross_section([circle_polygon(g.flexspline.inner_radius, 0.005)]))
        self.rim = rim.extrude(z1 - z0, n_divisions=slices - 1 if slices > 1 else 0).translate((0, 0, z0))
        cs2 = cs_cross_section(sol, g.circular_spline.outer_radius)
        pad = 0.1 * (z1 - z0)                       # taller than the rim: no coplanar faces
        self.cs = cs2.extrude(z1 - z0 + 2 * pad).translate((0, 0, z0 - pad))
        self.z1n, self.z2n = d.z1, d.z2

    def _warp(self, phi0):
        """The vertex map that deforms the straight rim: each vertex moves with its tooth's
        pose at its axial level, tooth 0 at ``phi0``."""
        prof = self.sol.profile
        z1, z2 = self.z1n, self.z2n
        pitch1 = 2 * math.pi / z1
        levels = self.levels
        phis = phi0 + pitch1 * np.arange(z1)
        poses = [k.cs_pose(phis) for k in self.kins]

        def warp(v):
            v = np.asarray(v)
            out = v.copy()
            th = np.arctan2(v[:, 0], v[:, 1])
            k = np.round(th / pitch1).astype(int) % z1
            ang = k * pitch1
            c, s = np.cos(ang), np.sin(ang)
            # into tooth k's frame (rotate counter-clockwise by its angle), then deform
            x = v[:, 0] * c - v[:, 1] * s
            y = v[:, 0] * s + v[:, 1] * c - prof.r_m
            lev = np.clip(np.round((v[:, 2] - levels[0]) / (levels[1] - levels[0])), 0,
                          len(levels) - 1).astype(int) if len(levels) > 1 else np.zeros(len(v), int)
            for li, pose in enumerate(poses):
                sel = lev == li
                if not sel.any():
                    continue
                kk = k[sel]
                P = pose.Phi[kk]
                cp, sp = np.cos(P), np.sin(P)
                xs = x[sel] * cp + y[sel] * sp + pose.p[kk, 0]
                ys = -x[sel] * sp + y[sel] * cp + pose.p[kk, 1]
                turn = 2 * math.pi * kk / z2
                ct, st = np.cos(turn), np.sin(turn)
                out[sel, 0] = xs * ct + ys * st
                out[sel, 1] = -xs * st + ys * ct
            return out
        return warp

    def position(self, phi0: float) -> PositionResult:
        """Overlap volume, in total and per flexspline tooth, with tooth 0 at ``phi0`` (rad)."""
        fs = self.rim.warp_batch(self._warp(phi0))
        inter = fs ^ self.cs
        vol = inter.volume()
        per_tooth = np.zeros(self.z1n)
        if vol > 0:
            pitch1 = 2 * math.pi / self.z1n
            for piece in inter.decompose():
                mesh = piece.to_mesh()
                c = np.asarray(mesh.vert_properties)[:, :3].mean(axis=0)
                # undo the CS turn to find the FS tooth: nearest deformed tooth by angle
                th = math.atan2(c[0], c[1])
                k = int(np.argmin(np.abs(np.angle(np.exp(1j * (th - pitch1 * np.arange(self.z1n)
                                                               * self.z1n / self.z2n))))))
                per_tooth[k] += piece.volume()
        return PositionResult(math.degrees(phi0), overlap_volume=float(vol), tooth_volume=per_tooth)


def check_slices(sol, positions: int = 64, span: str = "pitch", slices: int = 4, progress=None, *,
                 w0_coeff: float | None = None) -> list[tuple[float, CheckResult]]:
    """The fast path for prismatic teeth: the 2-D check at ``slices + 1`` axial levels of the
    face, each deformed by the coning law there; ``[(z_mm, result), ...]``."""
    _, levels, scale = cone_levels(sol, slices)
    w0c = w0_coeff if w0_coeff is not None else sol.design.wave_generator.w0_coeff
    return [(float(z), check_2d(sol, positions, span, progress, w0_coeff=w0c * float(f)))
            for z, f in zip(levels, scale, strict=True)]


@dataclass
class SolidCheckResult(CheckResult):
    """:class:`CheckResult` of the volume check with what it measures along the face.

    ``depth[i, j]``: overlap depth at position ``i`` on section ``j`` (mm); ``tooth_depth``:
    ``(tooth angle from the major axis (deg), per-section depth (mm))`` of every tooth that
    overlaps at some position (the heat map); ``sections``: the per-section figures of the
    teeth (:meth:`hdcad.solver.coning.ConedTeeth.rows`); ``modified``: per-section teeth."""

    depth: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    tooth_depth: list[tuple[float, np.ndarray]] = field(default_factory=list)
    sections: list[dict] = field(default_factory=list)
    modified: bool = True
    cs_section: str = ""
    coned: ConedTeeth | None = None

    def to_dict(self) -> dict:
        out = super().to_dict()
        out.update({"modified_teeth": self.modified, "cs_section": self.cs_section,
                    "depth_tolerance_mm": DEPTH_TOL_MM, "max_overlap_depth_mm": self.max_depth,
                    "section_max_depth_mm": self.depth.max(axis=0).tolist() if self.depth.size else [],
                    "depth_mm": self.depth.tolist(), "sections": self.sections})
        return out


def check_3d(sol, positions: int = 64, span: str = "pitch", slices: int | None = None, progress=None,
             *, w0_coeff: float | None = None) -> SolidCheckResult:
    """The 3-D check from real volumes over ``positions`` positions through ``slices + 1``
    sections of the face (20 + 1 by default).  ``w0_coeff`` deforms the flexspline off-design
    (its bearing-centre value; the coning law scales it along the face)."""
    d = sol.design
    sections = (slices if slices is not None else SECTIONS - 1) + 1
    if sections < 2:
        raise DesignError("--slices", f"= {sections - 1} must be at least 1 (sections of the face)")
    modified = d.flexspline.coned
    coned = coned_teeth(d, sections, None if modified else "bearing-centre")
    factor = 1.0 if w0_coeff is None else w0_coeff / d.wave_generator.w0_coeff
    ch = VolumeChecker(coned, modified=modified, scale_factor=factor)
    phis = positions_over(sol, positions, span)
    done = [ch.position(float(p)) for p in progress_bar(phis, progress, "3-D volume check", "pos")]
    depth = np.array([p.section_depth for p in done])
    results = [PositionResult(p.phi0_deg, overlap_volume=p.overlap_volume,
                              max_depth=float(p.section_depth.max()),
                              tooth_volume=_per_tooth(p.tooth_volume, d.z1)) for p in done]
    heat = [(p.tooth_phi_deg[k], p.tooth_depth[k]) for p in done for k in p.tooth_depth]
    worst = float(depth.max()) if depth.size else 0.0
    return SolidCheckResult(
        results, worst > DEPTH_TOL_MM, worst, 0.0, "3d", slices=sections - 1, levels_mm=ch.z,
        deformation_scale=ch.scales, face_end_depth={float(ch.z[0]): float(depth[:, 0].max()),
                                                     float(ch.z[-1]): float(depth[:, -1].max())},
        depth=depth, tooth_depth=heat, sections=coned.rows() if modified else [],
        modified=modified, cs_section=str(coned.reference), coned=coned)


def _per_tooth(volumes: dict[int, float], teeth: int) -> np.ndarray:
    out = np.zeros(teeth)
    for k, v in volumes.items():
        out[k] = v
    return out
