"""The coning law of a cup or hat flexspline: how its radial deformation grows along the axis.

The diaphragm (cup) or flange (hat) holds the rim round at ``z = 0`` and the radial deformation
grows with the distance from it.  To first order ``w(z, phi) = (z / L) w0 cos 2 phi``, ``L`` the
distance to the wave generator's bearing centre (the middle of the teeth, where the design's
``w0`` holds); the rim's generator line tilts by ``dw/dz``.  The law is data (:class:`ConingLaw`:
a table of ``w(z) / w0``), so that a measured or finite-element law (``flexspline.coning_table``)
can replace the linear default.  A section at ``z`` has the design's kinematics with
``w0(z) = scale(z) w0`` (:func:`section_kinematics`).  The circular spline is synthesized for one
section (:data:`REFERENCE_SECTIONS`, :func:`reference_z`); :func:`rim_positions` places the
sections a coned rim's CAD surfaces run through.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdcad.design.resolve import Design
from hdcad.design.schema import CS_SECTIONS
from hdcad.errors import DesignError
from hdcad.solver.kinematics import Kinematics
from hdcad.solver.poses import build_kinematics

REFERENCE_SECTIONS = CS_SECTIONS      # the sections the CS may be synthesized for (a design key)


@dataclass(frozen=True)
class ConingLaw:
    """Radial deformation along the axis as a table: ``scale = w(z) / w0`` at ``z`` (mm from the
    diaphragm or flange), linear between the entries and beyond the ends."""

    z: tuple[float, ...]
    scale: tuple[float, ...]

    def __post_init__(self):
        z, s = np.asarray(self.z, float), np.asarray(self.scale, float)
        if z.ndim != 1 or z.size < 2 or z.size != s.size or np.any(np.diff(z) <= 0):
            raise DesignError("flexspline.coning_table",
                              "needs two or more (z, scale) rows with z increasing")
        if np.any(s < 0) or not np.all(np.isfinite(s)):
            raise DesignError("flexspline.coning_table", "scales must be finite and not negative")

    def __call__(self, z) -> np.ndarray:
        """``w(z) / w0`` at ``z`` (mm)."""
        z = np.asarray(z, float)
        zt, st = np.asarray(self.z), np.asarray(self.scale)
        i = np.clip(np.searchsorted(zt, z) - 1, 0, zt.size - 2)
        return st[i] + (z - zt[i]) * (st[i + 1] - st[i]) / (zt[i + 1] - zt[i])

    def slope(self, z) -> np.ndarray:
        """``d(w/w0)/dz`` (1/mm) at ``z``: times ``w0 f(phi)`` it is the rim's tilt in the axial
        plane (the generator line's angle, rad)."""
        z = np.asarray(z, float)
        zt, st = np.asarray(self.z), np.asarray(self.scale)
        i = np.clip(np.searchsorted(zt, z) - 1, 0, zt.size - 2)
        return (st[i + 1] - st[i]) / (zt[i + 1] - zt[i]) + 0.0 * z


def bearing_centre_z(design: Design) -> float:
    """Axial position (mm from the diaphragm/flange) of the wave generator's bearing centre: the
    middle of the flexspline teeth (the CS and the wave generator are centred on them)."""
    fs = design.flexspline
    return fs.length - 0.5 * fs.face_width


def teeth_span(design: Design) -> tuple[float, float]:
    """Axial span of the flexspline teeth, ``(length - face_width, length)``."""
    fs = design.flexspline
    return fs.length - fs.face_width, fs.length


def coning_law(design: Design, table=None) -> ConingLaw:
    """The coning law of ``design``: ``table`` (rows ``(z_mm, w/w0)``) if given, else none for a
    ring flexspline, the design's ``flexspline.coning_table`` if it has one, and the linear law
    ``z / L`` (``L``: :func:`bearing_centre_z`) for cup and hat."""
    z0, z1 = teeth_span(design)
    if design.flexspline.style == "ring":
        return ConingLaw((z0, z1), (1.0, 1.0))
    measured = table is None and bool(design.flexspline.coning_table)
    if measured:
        table = design.flexspline.coning_table
    if table is not None:
        rows = np.asarray(table, float)
        if rows.ndim != 2 or rows.shape[1] != 2:
            raise DesignError("flexspline.coning_table", "must be rows of (z_mm, scale)")
        law = ConingLaw(tuple(rows[:, 0]), tuple(rows[:, 1]))
        zb = bearing_centre_z(design)
        if measured and abs(float(law(zb)) - 1.0) > 1e-3:
            raise DesignError("flexspline.coning_table", f"gives w/w0 = {float(law(zb)):.4g} at the "
                              f"bearing centre z = {zb:g} mm; the design's w0 holds there, so it must "
                              "be 1 (within 0.001)")
        return law
    zb = bearing_centre_z(design)
    return ConingLaw((0.0, z1), (0.0, z1 / zb))


def check_section_deformation(design: Design, law: ConingLaw) -> None:
    """Every section of the face deformed within the supported ``w0_coeff`` range: one line
    naming the coning table otherwise."""
    z0, z1 = teeth_span(design)
    w0c = design.wave_generator.w0_coeff * law(np.linspace(z0, z1, 41))
    if w0c.min() < 0.3 or w0c.max() > 2.0:
        raise DesignError("flexspline.coning_table", f"deforms the face by w0_coeff {w0c.min():.3g} "
                          f"to {w0c.max():.3g}; every section must lie in [0.3, 2.0]")


def section_kinematics(design: Design, scale: float) -> Kinematics:
    """The kinematics of a section whose deformation is ``scale`` times the design's (the law
    is checked by :func:`check_section_deformation`)."""
    return build_kinematics(design, w0_scale=scale)


def reference_z(design: Design, reference: str | float) -> float:
    """Axial position (mm from the diaphragm/flange) of the section the CS is synthesized for:
    one of :data:`REFERENCE_SECTIONS` or a position on the face."""
    z0, z1 = teeth_span(design)
    where = {"bearing-centre": bearing_centre_z(design), "open-end": z1, "inner-end": z0}
    if isinstance(reference, str):
        if reference not in where:
            raise DesignError("flexspline.cs_section", f"= {reference!r} is not one of "
                              f"{', '.join(REFERENCE_SECTIONS)}")
        return float(where[reference])
    if not z0 <= reference <= z1:
        raise DesignError("flexspline.cs_section", f"= {reference:g} mm is off the face "
                          f"[{z0:g}, {z1:g}] mm")
    return float(reference)


def reference_scale(design: Design, law: ConingLaw, reference: str | float) -> float:
    """``w/w0`` of the section the CS is synthesized for (:func:`reference_z`)."""
    return float(law(reference_z(design, reference)))


def rim_positions(design: Design, sections: int = 21, reference: str | float | None = None) -> np.ndarray:
    """Axial positions of the sections a coned rim's surfaces run through: ``sections`` equally
    spaced across the face, the section the CS is synthesized for (the design's
    ``flexspline.cs_section`` by default), and two more each side of it, a quarter and half a
    spacing away.  There the cut begins from nothing and its depth grows like the square root
    of the distance along the face (the CS's tip corner enters the tooth's tip corner); a cubic
    across the face through sections ``h`` apart misses such a start by about
    ``0.2 a sqrt(h)`` (``a`` about 3.6 um/sqrt(mm) on the default cup: 0.58 um midway between
    21 sections, 0.6 mm apart), and a quarter spacing keeps it below 0.3 um; elsewhere the
    features move smoothly and 0.6 mm leaves 0.2 um (see ``benchmarks/bench_coning.py
    --step``)."""
    z0, z1 = teeth_span(design)
    grid = np.linspace(z0, z1, sections)
    zr = reference_z(design, design.flexspline.cs_section if reference is None else reference)
    h = (z1 - z0) / (sections - 1)
    extra = zr + h * np.array([-0.5, -0.25, 0.0, 0.25, 0.5])
    extra = extra[(extra >= z0 - 1e-9) & (extra <= z1 + 1e-9)]
    far = np.abs(extra[:, None] - grid[None, :]).min(axis=1) > h / 8
    return np.sort(np.concatenate([grid, np.clip(extra[far], z0, z1)]))
