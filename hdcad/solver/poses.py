"""Stage 1 of :func:`hdcad.solver.solve.solve`: the flexspline tooth and the grid of its poses.

A design gives the tooth profile (:func:`build_profile`, from ``design.tooth``), the kinematics
(:func:`build_kinematics`, from ``design.wave_generator``) and the coarse ``phi`` grid over the
half wave ``[-90, 90]`` deg; the enveloping profile adds the top land to the flank, because the
tooth's tip circle also bounds the space it sweeps.

The grid only has to see every event: the later stages refine run ends, folds and turns to the
exact angle and add samples wherever a curve needs them.  Its step is the design's
``solver.phi_step_deg``, but never more than a tooth pitch over ``SAMPLES_PER_PITCH``: the
conjugate domains shrink with the pitch as the tooth count grows.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from hdcad.design import params as P
from hdcad.design.resolve import Design
from hdcad.solver.kinematics import Kinematics
from hdcad.solver.profile import Arc, ToothProfile, dca_from_coefficients, dca_from_offsets, involute_tooth
from hdcad.solver.wave_generator import WaveGenerator

TOP_LAND = "top land"
SAMPLES_PER_PITCH = 16      # coarse samples per flexspline tooth pitch, at least

# the profile builder of each tooth class; its keyword arguments are the class's fields
PROFILE_BUILDERS: dict[type, Callable[..., ToothProfile]] = {
    P.DCATooth: dca_from_coefficients,
    P.DCAOffsetsTooth: dca_from_offsets,
    P.InvoluteTooth: involute_tooth,
}


def build_profile(design: Design) -> ToothProfile:
    """The flexspline tooth of ``design``: the class of ``design.tooth`` tells the profile."""
    return PROFILE_BUILDERS[type(design.tooth)](module=design.module, z=design.z1,
                                                 r_m=design.neutral_radius, ds=design.ds,
                                                 **asdict(design.tooth))


def build_kinematics(design: Design, mating_teeth: int | None = None,
                     w0_scale: float = 1.0) -> Kinematics:
    """The kinematics of a design (cached by the values it depends on: sweeps and optimisation
    over tooth coefficients reuse one, with its memoised poses), against the circular spline's
    ``z2`` teeth, or ``mating_teeth`` when given (the dynamic spline's ``z1``); ``w0_scale``
    scales the radial deformation (a section of a coned flexspline, already checked to lie in
    the range of ``wave_generator.w0_coeff``)."""
    wg = design.wave_generator
    z2 = design.z2 if mating_teeth is None else mating_teeth
    return _kinematics(design.neutral_radius, wg.type, wg.w0 * float(w0_scale), wg.roller_angle_deg,
                       wg.bearing_thickness + design.ds, design.z1, z2, wg.model)


@functools.lru_cache(maxsize=8)
def _kinematics(r_m, wg_type, w0, roller_angle_deg, offset, z1, z2, model) -> Kinematics:
    wg = WaveGenerator(wg_type, w0, roller_angle_deg, offset=offset)
    return Kinematics(r_m, wg, z1, z2, model)


def with_top_land(profile: ToothProfile) -> ToothProfile:
    """The flank plus the top land (tip-circle arc up to the tooth axis), for the envelope."""
    tip = profile.point(profile.length)
    axis = (0.0, -profile.r_m)
    a_tip = math.atan2(tip[1] - axis[1], tip[0] - axis[0])
    land = Arc(TOP_LAND, axis, profile.tip_radius, a_tip, 0.5 * math.pi, profile.length)
    return ToothProfile(profile.segments + (land,), profile.r_m, profile.root_radius,
                        profile.tip_radius, profile.module, profile.z, profile.kind, profile.params)


def grid_step_deg(step_deg: float, z1: int) -> float:
    """The coarse grid's step (deg): ``step_deg``, or a flexspline tooth pitch over
    ``SAMPLES_PER_PITCH`` when that is smaller."""
    return min(step_deg, 360.0 / z1 / SAMPLES_PER_PITCH)


def phi_grid(step_deg: float) -> np.ndarray:
    """Material angles (rad) from -90 to 90 deg, ``step_deg`` apart (rounded to a whole count)."""
    n = int(round(180.0 / step_deg)) + 1
    return np.radians(np.linspace(-90.0, 90.0, n))


@dataclass(frozen=True)
class Poses:
    """The flexspline tooth, its enveloping profile and the poses the solver places it in."""

    profile: ToothProfile             # the right flank, root to tip
    envelope: ToothProfile            # the flank plus the top land (bounds the swept space)
    kinematics: Kinematics
    phi: np.ndarray                   # the coarse grid of material angles (rad)
    step_deg: float                   # its step (deg): as asked for, at most a pitch / 16

    @property
    def n_flank(self) -> int:
        """Number of flank segments (the envelope's further segments are the top land)."""
        return len(self.profile.segments)

    @property
    def tip_corner(self) -> np.ndarray:
        """The tooth's tip corner in the tooth frame (end of the flank)."""
        return self.profile.point(self.profile.length)


def tooth_poses(design: Design, phi_step_deg: float | None = None,
                mating_teeth: int | None = None) -> Poses:
    """Profile, kinematics and the coarse ``phi`` grid of ``design`` (step: the design's by
    default, see :func:`grid_step_deg`), against the circular spline or, with ``mating_teeth``,
    another internal spline of that many teeth."""
    profile = build_profile(design)
    kinematics = build_kinematics(design, mating_teeth)
    step = grid_step_deg(phi_step_deg or design.solver.phi_step_deg, design.z1)
    return Poses(profile, with_top_land(profile), kinematics, phi_grid(step), step)
