"""The 2-D interference check of prismatic parts (manifold3d ``CrossSection`` booleans).

At each wave-generator position every flexspline tooth is deformed as the kinematics say (moved
with the neutral line, tilted by the exact theta_uz) and intersected with the circular-spline
ring.  Per position and per tooth: overlap area and an overlap depth (2 area / perimeter of each
overlap piece), the smallest clearance of the tooth's loaded (right) flank to the CS, and the
circumferential backlash (rotation about the CS axis until the flank touches, times the pitch
radius).

Contact.  A tooth is in contact when its loaded flank comes within ``CONTACT_TOL_COEFF`` modules of
the CS.  Out of contact the gap grows with the square of the angle (the flank rolls off the CS
tangentially), so a tolerance also counts the teeth in a band of ``sqrt(tol / a)`` beyond each end
of the contact: a fixed angle, hence more teeth as the pitch shrinks with the tooth count.  At the
former 4e-5 modules (20 nm at m = 0.5) the band was 0.3 to 0.7 deg at each end and the check
counted 8 and 10 teeth at z = 400 and 1000 where the conjugate contact holds 5.8 and 5.4.  The
tolerance is now 2e-6 modules: about five times the largest clearance measured inside the contact
domains (2.2e-7 mm at m = 0.5, z = 400: the accuracy of the solver's CS outline).  The clearance of
every tooth near the CS is measured exactly (:meth:`Checker2D.exact_clearance`), so that the
tolerance means what it says, and
:attr:`~hdcad.checks.result.CheckResult.conjugate_teeth_in_contact` removes the remaining band.
"""

from __future__ import annotations

import math

import numpy as np

from hdcad.checks.common import cs_cross_section, cs_outline_pitch, off_design_kinematics, positions_over
from hdcad.checks.result import CheckResult, PositionResult
from hdcad.geometry.outlines import ccw, deformed_teeth, resample, ring_from_pitch, rotate
from hdcad.progress import progress as progress_bar
from hdcad.solver.conjugate import to_cs
from hdcad.solver.polyline import PolylineDistance

CONTACT_TOL_COEFF = 2e-6   # a loaded flank closer than this (x module) to the CS is in contact
EXACT_COEFF = 4e-4         # clearances below this (x module) are measured exactly
EXACT_SPACING_COEFF = 2e-3  # ... from CS outline points at most this (x module) apart
FAR_MM = 0.05              # clearances beyond this are reported as infinite (out of mesh)


class Checker2D:
    """Reusable 2-D interference checker for one solved design; ``w0_coeff`` deforms the
    flexspline off-design (see :mod:`hdcad.checks.common`)."""

    def __init__(self, sol, *, w0_coeff: float | None = None):
        self.sol = sol
        self.kin = off_design_kinematics(sol, w0_coeff)
        self.cs = cs_cross_section(sol)
        d = sol.design
        self.z1, self.z2 = d.z1, d.z2
        pitch = cs_outline_pitch(sol)
        self.cs_pitch = pitch
        ring = ring_from_pitch(resample(pitch, 5e-3), self.z2)
        self.ring = ring
        self.outline = PolylineDistance(ring, closed=True)
        # loaded-flank sample of the tooth (right flank, tooth frame) for clearance/backlash
        prof = sol.profile
        s = np.linspace(0, prof.length, 600)
        self.flank = prof.point(s)
        # CS right flank as a polar graph theta(r) of space 0 (for the backlash)
        ang = np.arctan2(pitch[:, 0], pitch[:, 1])
        rad = np.hypot(pitch[:, 0], pitch[:, 1])
        right = ang >= 0
        order = np.argsort(rad[right])
        self.flank_r = rad[right][order]
        self.flank_theta = ang[right][order]
        self.r_ref = 0.5 * d.module * d.z1
        # space 0 unsimplified, no segment longer than 2e-3 modules (see exact_clearance)
        self.cs_full = resample(cs_outline_pitch(sol, chord_tol_coeff=None), EXACT_SPACING_COEFF * d.module)

    def position(self, phi0: float) -> PositionResult:
        """Overlap, clearance and backlash of every tooth with tooth 0 at ``phi0`` (rad)."""
        teeth = deformed_teeth(self.sol, phi0, self.kin)
        total, tooth_area, tooth_depth = self._overlap(teeth)
        # loaded flank: clearance to the CS and backlash (one torque direction)
        phis = phi0 + 2 * math.pi * np.arange(self.z1) / self.z1
        pose = self.kin.cs_pose(phis)
        fl = to_cs(self.flank[:, None, :], pose)                      # (n, z1, 2)
        fl = rotate(fl, 2 * math.pi * np.arange(self.z1) / self.z2)
        clearance = self.outline.distance(fl.reshape(-1, 2), FAR_MM).reshape(fl.shape[:2]).min(axis=0)
        near = np.flatnonzero(clearance < EXACT_COEFF * self.sol.design.module)
        clearance[near] = self.exact_clearance(self.kin.cs_pose(phis[near]))
        backlash = self._backlash(fl)
        deg = np.degrees(np.angle(np.exp(1j * phis)))
        return PositionResult(math.degrees(phi0), total, float(tooth_depth.max()), tooth_area,
                              tooth_depth, clearance, backlash, deg,
                              CONTACT_TOL_COEFF * self.sol.design.module)

    def exact_clearance(self, pose) -> np.ndarray:
        """The loaded flank's distance to the CS polyline, per tooth of ``pose`` (CS-frame poses
        from :meth:`~hdcad.solver.kinematics.Kinematics.cs_pose`), in closed form on the flank.

        Each tooth is turned by whole CS pitches into space 0.  The unsimplified CS outline,
        with points added so that none is more than ``h = EXACT_SPACING_COEFF`` modules from the
        next, goes into the tooth's frame, and
        :meth:`~hdcad.solver.profile.ToothProfile.distance` measures every point to the flank's
        arcs and lines (and its ends); the two segments at the nearest point are then sampled 128
        times each.  Exact on the flank side; on the CS side the points can miss the least
        distance by ``(h/2)^2 k / 2`` where the nearest point lies on another stretch (``k`` the
        curves' relative curvature: at most 4.5e-7 modules for the default arcs of 1.1 modules,
        well below the contact tolerance) and by ``(h/256) sin(a)`` (the curves meeting at the
        angle ``a``) once refined."""
        prof = self.sol.profile
        cs = self.cs_full
        if pose.phi.size == 0:
            return np.zeros(0)
        pitch = 2 * math.pi / self.z2
        turn = -pitch * np.round(np.arctan2(pose.p[:, 0], pose.p[:, 1]) / pitch)
        p, Phi = rotate(pose.p, turn), pose.Phi + turn                       # in space 0
        own = rotate(cs[:, None, :] - p[None], -Phi[None])                   # (n, teeth, 2)
        dist = prof.distance(own.reshape(-1, 2)).reshape(own.shape[:2])
        j = np.clip(np.argmin(dist, axis=0), 1, len(cs) - 2)
        t = np.linspace(0.0, 1.0, 129)[:, None, None]
        window = np.concatenate([cs[j - 1] + t * (cs[j] - cs[j - 1]),
                                 cs[j] + t * (cs[j + 1] - cs[j])])           # (258, teeth, 2)
        near = rotate(window - p[None], -Phi[None])
        fine = prof.distance(near.reshape(-1, 2)).reshape(near.shape[:2])
        return np.minimum(dist.min(axis=0), fine.min(axis=0))

    def _overlap(self, teeth) -> tuple[float, np.ndarray, np.ndarray]:
        """Total overlap area of the deformed teeth with the CS, and per tooth its area and the
        depth (2 area / perimeter) of its deepest overlap piece."""
        import manifold3d as m3  # optional CAD extra: the checks import without it
        fs = m3.CrossSection([ccw(t) for t in teeth], m3.FillRule.Positive)
        inter = fs ^ self.cs
        tooth_area = np.zeros(self.z1)
        tooth_depth = np.zeros(self.z1)
        total = inter.area()
        if total > 0:
            centres = np.array([np.mean(t, axis=0) for t in teeth])
            for piece in inter.decompose():
                area = piece.area()
                rings = piece.to_polygons()
                perim = sum(float(np.hypot(*np.diff(np.vstack([r, r[:1]]), axis=0).T).sum()) for r in rings)
                pts = np.vstack(rings)
                c = pts.mean(axis=0)
                k = int(np.argmin(np.hypot(*(centres - c).T)))
                tooth_area[k] += area
                tooth_depth[k] = max(tooth_depth[k], 2 * area / max(perim, 1e-300))
        return total, tooth_area, tooth_depth

    def _backlash(self, fl):
        pitch = 2 * math.pi / self.z2
        r = np.hypot(fl[..., 0], fl[..., 1])
        th = np.arctan2(fl[..., 0], fl[..., 1])
        j = np.round(th / pitch)
        rel = th - j * pitch
        inside = (r >= self.flank_r[0]) & (r <= self.flank_r[-1])
        gap = np.where(inside, np.interp(r, self.flank_r, self.flank_theta) - rel, np.inf)
        return self.r_ref * gap.min(axis=0)


def check_2d(sol, positions: int = 64, span: str = "pitch", progress=None, *,
             w0_coeff: float | None = None) -> CheckResult:
    """Run the 2-D check at ``positions`` wave-generator positions over one tooth-passing period
    (``span="pitch"``: tooth 0 from 0 to one FS pitch, every distinct meshing state) or a full
    turn of the wave generator (``span="turn"``: tooth 0 passes ``2 pi z2 / z1`` of material
    angle).  ``w0_coeff`` runs the as-designed parts with another deformation (off-design)."""
    ch = Checker2D(sol, w0_coeff=w0_coeff)
    phis = positions_over(sol, positions, span)
    results = [ch.position(float(phi0)) for phi0 in progress_bar(phis, progress, "interference", "pos")]
    return CheckResult.from_positions(results, "2d")
