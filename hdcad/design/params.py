"""Typed, frozen parameters of a resolved design: one object per concern.

A :class:`~hdcad.design.resolve.Design` carries one of each (``design.gear``,
``design.tooth``, ``design.wave_generator``, ``design.flexspline``, ``design.circular_spline``,
``design.print``, ``design.export``, ``design.solver``, ``design.kit``).  Field names are the
design file's key names; every ``0 = automatic`` value is already resolved to millimetres, so
the solver, the CAD back ends, the checks, the kit and the FreeCAD workbench read attributes and
never string keys.  All objects are built with keyword arguments only, by
:func:`hdcad.design.resolve.design_from_dict`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar


@dataclass(frozen=True, kw_only=True)
class GearParams:
    """Tooth counts and module (``[gear]``)."""

    module: float
    z_flex: int
    z_circ: int

    @property
    def z1(self) -> int:
        return self.z_flex

    @property
    def z2(self) -> int:
        return self.z_circ

    @property
    def pitch_radius(self) -> float:
        """Flexspline pitch radius ``m z1 / 2`` (mm)."""
        return 0.5 * self.module * self.z_flex

    @property
    def pitch_diameter(self) -> float:
        return self.module * self.z_flex

    @property
    def ratio(self) -> float:
        """Reduction ratio with the circular spline fixed, ``z1 / (z2 - z1)``."""
        return self.z_flex / (self.z_circ - self.z_flex)


@dataclass(frozen=True, kw_only=True)
class DCATooth:
    """Double-circular-arc tooth from dimensionless coefficients (times the module)."""

    profile: ClassVar[str] = "double-circular-arc"
    ha: float
    hf: float
    hl: float
    s: float
    rho_a: float
    rho_f: float
    zeta_deg: float


@dataclass(frozen=True, kw_only=True)
class DCAOffsetsTooth:
    """Double-circular-arc tooth in the centre-offset form (all values in mm)."""

    profile: ClassVar[str] = "double-circular-arc-offsets"
    r1: float
    c1: float
    e1: float
    r2: float
    c2: float
    e2: float
    ha: float
    hf: float


@dataclass(frozen=True, kw_only=True)
class InvoluteTooth:
    """Involute flexspline tooth (the classic baseline)."""

    profile: ClassVar[str] = "involute"
    pressure_angle_deg: float
    ha: float
    hf: float
    s: float
    rho_f: float


ToothParams = DCATooth | DCAOffsetsTooth | InvoluteTooth
TOOTH_CLASSES: dict[str, type] = {c.profile: c for c in (DCATooth, DCAOffsetsTooth, InvoluteTooth)}


@dataclass(frozen=True, kw_only=True)
class WaveGeneratorParams:
    """Wave generator (``[wave_generator]``); lengths in mm, automatic values resolved."""

    type: str
    w0_coeff: float
    model: str
    roller_angle_deg: float
    w0: float                      # radial deformation at the major axis
    bearing_thickness: float
    bore_diameter: float
    bore_flat: float
    keyway_width: float
    keyway_depth: float
    roller_diameter: float

    @property
    def bore_radius(self) -> float:
        return 0.5 * self.bore_diameter

    @property
    def roller_radius(self) -> float:
        return 0.5 * self.roller_diameter

    @property
    def roller_angles(self) -> tuple[float, ...]:
        """Angles (rad, from the major axis) of the rollers of a roller wave generator."""
        beta = 0.0 if self.type == "two-roller" else math.radians(self.roller_angle_deg)
        if beta == 0.0:
            return (0.0, math.pi)
        return (beta, -beta, math.pi + beta, math.pi - beta)


@dataclass(frozen=True, kw_only=True)
class FlexsplineParams:
    """Flexspline rim and body (``[flexspline]``); lengths in mm, automatic values resolved.

    Radii: the neutral line ``neutral_radius`` (``r_m``), the root circle ``root_radius =
    r_m + ds`` and the bore ``inner_radius = r_m - ds`` (rim symmetric about the neutral line),
    the tip circle ``tip_radius``.  ``length`` of a ring is its face width."""

    ds_coeff: float
    ds: float
    style: str
    neutral_radius: float
    root_radius: float
    tip_radius: float
    face_width: float
    length: float
    wall_thickness: float
    diaphragm_thickness: float
    boss_diameter: float
    bore_diameter: float
    flange_diameter: float
    flange_bolt_count: int
    flange_bolt_diameter: float
    face_teeth: str = "per-section"          # per-section conjugate teeth or prismatic (cup/hat)
    cs_section: str = "bearing-centre"       # the section the CS is synthesized for
    coning_table: tuple[tuple[float, float], ...] = ()   # rows (z mm, w/w0); () = linear law

    @property
    def coned(self) -> bool:
        """Whether the teeth vary along the face: a cup or hat with per-section teeth."""
        return self.style != "ring" and self.face_teeth == "per-section"

    @property
    def inner_radius(self) -> float:
        return self.neutral_radius - self.ds

    @property
    def rim_thickness(self) -> float:
        """Radial thickness of the rim under the teeth (root circle to bore)."""
        return self.root_radius - self.inner_radius


@dataclass(frozen=True, kw_only=True)
class CircularSplineParams:
    """Circular spline (``[circular_spline]``); lengths in mm, automatic values resolved.

    ``tip_radius`` and ``root_radius`` bound the working band: the tip circle clears the
    flexspline root at the major axis by ``tip_clearance_coeff`` modules, the root circle clears
    its tip by ``clearance_coeff`` modules."""

    profile: str
    pressure_angle_deg: float
    space_width_coeff: float       # 0: the flexspline tooth's thickness + 0.04 (needs the profile)
    clearance_coeff: float
    tip_clearance_coeff: float
    tip_radius: float
    root_radius: float
    outer_diameter: float
    face_width: float
    bolt_count: int
    bolt_diameter: float
    bolt_circle_diameter: float
    chamfer: float
    junction_blend_coeff: float


@dataclass(frozen=True, kw_only=True)
class PrintParams:
    """Printed parts (``[print]``, mm)."""

    xy_compensation: float
    tip_clearance: float


@dataclass(frozen=True, kw_only=True)
class ExportParams:
    """Mesh export (``[export]``, mm)."""

    chordal_tolerance: float


@dataclass(frozen=True, kw_only=True)
class SolverParams:
    """Solver settings (``[solver]``)."""

    phi_step_deg: float


@dataclass(frozen=True, kw_only=True)
class KitParams:
    """The printed kit (``[kit]``, mm; read by ``hdcad build --kit`` only): the printer's bed
    ``bed_x`` x ``bed_y`` and build height ``bed_height``, the print settings the compensation
    assumes, the bearing's press fit and printed-sleeve limits, the fit coupons, the housing's
    motor plate and the coupling's collar."""

    bed_x: float
    bed_y: float
    bed_height: float
    layer_height: float
    nozzle: float
    press_fit: float
    min_sleeve: float
    max_sleeve: float
    coupon_teeth: int
    coupon_height: float
    housing_thickness: float
    collar_length: float

    @property
    def bed(self) -> tuple[float, float, float]:
        """The build volume (x, y, height)."""
        return (self.bed_x, self.bed_y, self.bed_height)
