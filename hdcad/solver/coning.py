"""Coned flexsplines: flexspline teeth conjugate at every axial section of the face.

A cup or hat flexspline cones (:mod:`hdcad.solver.coning_law`): its deformation grows along the
axis, so a tooth exactly conjugate at one section interferes at the others.  The circular spline
(CS) stays prismatic: it is synthesized once, for one reference section.  At every other section
the flexspline tooth is the largest tooth inside the design tooth that the CS tooth space admits
along that section's motion (:mod:`hdcad.solver.section_teeth`), on radius levels that follow the
features along the face (:mod:`hdcad.solver.section_levels`).  :func:`coned_teeth` composes them
into :class:`ConedTeeth`, what the CAD back ends, the 3-D check and the reports read.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hdcad.design.resolve import Design
from hdcad.errors import DesignError
from hdcad.solver.coning_law import (
    ConingLaw,
    check_section_deformation,
    coning_law,
    reference_scale,
    section_kinematics,
    teeth_span,
)
from hdcad.solver.section_levels import feature_levels
from hdcad.solver.section_teeth import SectionTooth, ToothGenerator
from hdcad.solver.solve import Solution, solve


@dataclass
class ConedTeeth:
    """Per-section flexspline teeth of a coned design against one prismatic CS.

    ``solution`` is the solve of the reference section (its ``cs_outline`` is the CS, its
    ``profile`` the design tooth); ``sections`` run from the inner end of the face to the open
    end, each with its own radius levels, ``features`` the level indices (the same in every
    section) where the flanks have a corner (:func:`~hdcad.solver.section_levels.feature_levels`)."""

    design: Design
    law: ConingLaw
    reference: str | float
    reference_scale: float
    solution: Solution
    sections: list[SectionTooth]
    features: tuple[int, ...] = ()      # level indices where the flanks break (feature_levels)

    @property
    def z(self) -> np.ndarray:
        return np.array([s.z for s in self.sections])

    def reference_union_deg(self, flank: str = "right") -> float:
        """Union of the contact domains of the design tooth at the reference section."""
        kin = section_kinematics(self.design, self.reference_scale)
        gen = ToothGenerator(self.solution.profile, self.solution.cs_outline, self.design.z2)
        return gen.section(kin).union_width_deg(flank)

    def rows(self) -> list[dict]:
        """One row per section: z, w/w0, the material removed, contact and backlash."""
        return [dict(z_mm=s.z, scale=s.scale, removed_depth_um=1e3 * s.removed_depth_mm,
                     removed_area_um2=1e6 * s.removed_area_mm2, union_deg=s.union_width_deg(),
                     domains=[(r.start_deg, r.end_deg) for r in s.domains()],
                     teeth_in_contact=s.teeth_in_contact(), backlash_um=1e3 * s.backlash_mm)
                for s in self.sections]


def coned_teeth(design: Design, sections: int = 21, reference: str | float | None = None,
                law: ConingLaw | None = None, *, z=None, **generator_options) -> ConedTeeth:
    """Synthesize the CS for the ``reference`` section (the design's ``flexspline.cs_section``
    by default) and generate the flexspline tooth of ``sections`` equally spaced sections across
    the face (inner end to open end), or of the sections at ``z`` (mm, increasing) if given
    (:func:`~hdcad.solver.coning_law.rim_positions`)."""
    if z is None and sections < 2:
        raise DesignError("sections", f"= {sections} must be 2 or more")
    law = law or coning_law(design)
    reference = design.flexspline.cs_section if reference is None else reference
    check_section_deformation(design, law)
    s_ref = reference_scale(design, law, reference)
    ref_design = design if s_ref == 1.0 else design.with_values(
        {"wave_generator.w0_coeff": design.wave_generator.w0_coeff * s_ref})
    sol = solve(ref_design)
    z0, z1 = teeth_span(design)
    zs = np.linspace(z0, z1, sections) if z is None else np.asarray(z, float)
    gen = ToothGenerator(sol.profile, sol.cs_outline, design.z2, **generator_options)
    kins = [section_kinematics(design, float(law(z))) for z in zs]
    apex = np.stack([gen.apex_by_group(kin) for kin in kins])
    levels, features = feature_levels(gen.radii, apex, zs, gen.junction_radii)
    teeth = [gen.at_levels(lev).section(kin, float(z), float(law(z)))
             for lev, kin, z in zip(levels, kins, zs, strict=True)]
    return ConedTeeth(design, law, reference, s_ref, sol, teeth, features)
