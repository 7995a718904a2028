"""Coned flexsplines: the coning law and flexspline teeth conjugate at every axial section.

A cup or hat flexspline cones: the diaphragm (cup) or flange (hat) holds the rim round at
``z = 0`` and the radial deformation grows with the distance from it.  To first order
``w(z, phi) = (z / L) w0 cos 2 phi``, ``L`` the distance to the wave generator's bearing centre
(the middle of the teeth, where the design's ``w0`` holds); the rim's generator line tilts by
``dw/dz``.  The law is data (:class:`ConingLaw`: a table of ``w(z) / w0``), so that a measured or
finite-element law can replace the linear default.  A section at ``z`` has the design's
kinematics with ``w0(z) = scale(z) w0`` (:func:`section_kinematics`).

The circular spline (CS) stays prismatic: it is synthesized once, for one reference section
(:data:`REFERENCE_SECTIONS`).  At every other section the flexspline tooth is the largest tooth
inside the design tooth that the CS tooth space admits along that section's motion
(:class:`ToothGenerator`): the design tooth minus every position of the CS material moved into
the tooth's frame by the inverse motion.

Method.  In the tooth frame (neutral point at the origin, tooth axis +y) the tooth is described
about its gear centre ``c = (0, -r_m)`` by its flank angles per radius level: ``right(r) > 0``
and ``left(r) < 0`` (clockwise from +y).  The CS outline (a few pitches, the polyline thinned to
``THIN_TOL_MM``) is mapped into the tooth frame at every sampled ``phi``; each of its segments
is cut with the level circles.  A crossing where the CS material begins (walking clockwise on the
circle) bounds the right flank, one where it ends the left flank; the nearest crossings to the
tooth axis over all ``phi`` (refined by a parabola through the three samples at the minimum,
its drop limited: :func:`refined_min`) are the envelope.  Levels are spaced evenly in the design
flank's arc length, so that the linear interpolation between them keeps the design flank to
well below 0.1 um; each section has its own levels (:func:`feature_levels`), the features (the
tip land's step, the traces' apexes, the design flank's segment junctions) at the same level
index in every section, so that point ``k`` of the sections moves smoothly along the face (the
CAD surfaces run through it).
Where the CS tip land cuts a step into the flank (a ledge), the level just above the step is its
inner corner (:func:`feature_spans`), so that the straight line across the step stays out of the
region the CS sweeps.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from hdcad.design.resolve import Design
from hdcad.design.schema import CS_SECTIONS
from hdcad.errors import DesignError
from hdcad.solver.conjugate import rotate_cw
from hdcad.solver.kinematics import Kinematics
from hdcad.solver.polyline import simplify
from hdcad.solver.poses import build_kinematics
from hdcad.solver.profile import ToothProfile
from hdcad.solver.solve import Solution, solve

REFERENCE_SECTIONS = CS_SECTIONS      # the sections the CS may be synthesized for (a design key)
THIN_TOL_MM = 1e-5          # the CS polyline is thinned to this chordal error
CONTACT_TOL_MM = 1e-3       # a flank closer than this to the CS is in contact
PHI_STEP_DEG = 0.2          # sampling of each section's motion
LEVELS_PER_SEGMENT = 80     # radius levels per flank segment (60 leaves 0.55 um on m = 0.81 mm)
FLAT_LEVEL_MM = 2e-4        # a level this far below a flat or apex, one twice this far above (not ledges)
LEDGE_TOP_MM = 2e-5         # a ledge's top level lies this far above its apex (see feature_spans)
LEDGE_FLANK_MM = 0.01       # the cut flank this far above a ledge's top has levels ...
LEDGE_FLANK_LEVELS = 3      # ... this many, evenly spaced (the CS tip corner's rounding cuts it)
REACH_MARGIN_MM = 0.01      # CS vertices this far beyond the tooth's reach still count
APEX_CLUSTER_MM = 5e-3      # apexes closer than this (mean radii) are one feature of the levels
LEVEL_GAP_MM = 1e-6         # the least distance between two levels of a section


# --- the coning law ---------------------------------------------------------------------------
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


# --- the coned flexspline ---------------------------------------------------------------------
@dataclass
class ConedTeeth:
    """Per-section flexspline teeth of a coned design against one prismatic CS.

    ``solution`` is the solve of the reference section (its ``cs_outline`` is the CS, its
    ``profile`` the design tooth); ``sections`` run from the inner end of the face to the open
    end, each with its own radius levels, ``features`` the level indices (the same in every
    section) where the flanks have a corner (:func:`feature_levels`)."""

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
    (:func:`rim_positions`)."""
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


# --- radius levels that follow the features ---------------------------------------------------
def feature_levels(base, apex, z, fixed=(), delta: float = FLAT_LEVEL_MM,
                   cluster_mm: float = APEX_CLUSTER_MM) -> tuple[np.ndarray, tuple[int, ...]]:
    """Every section's radius levels, each feature at the same level index in every section.

    ``base`` are the generator's levels (increasing), ``apex`` ``(n_sections, n_groups)`` the
    apex radius of each CS group per section (:meth:`ToothGenerator.apex_by_group`, NaN where
    it stays out of the tooth), ``z`` the sections' axial positions, ``fixed`` radii that are
    features of every section (one level each: the design flank's segment junctions, where
    its curvature jumps, which a cubic through levels on both sides would round off).  Any
    other feature is a cluster of apexes (groups whose mean radii lie within ``cluster_mm``: the
    tip land's flat, the CS root corners' traces): its levels run evenly from ``delta`` below
    its lowest apex to ``2 delta`` above its highest, one more than its distinct apexes (more
    than ``1.5 delta`` apart), the same number in every section; the tip land's cluster, when
    it has one distinct apex (a ledge), has its top level :data:`LEDGE_TOP_MM` above it
    (:func:`feature_spans`) and :data:`LEDGE_FLANK_LEVELS` more levels up to
    :data:`LEDGE_FLANK_MM` above that (there the envelope of the CS tip corner's rounding cuts
    the flank, tightly curved: its chords between the base levels, about 7 um apart, lay
    0.29 um inside the CS on the involute-baseline template).  Where a feature crosses a fixed
    radius along the face, the fixed level gives way (:func:`yield_fixed`).  In a section where
    a feature does not occur its radii are continued from the sections that have it (linear in
    ``z``), kept on the flank.
    Between features the base levels are spread the same way in every section (as many as the
    widest section's stretch needs to be as dense as the base levels, spread as the base
    levels are).  Then level ``k`` moves smoothly along the face, and a surface through point
    ``k`` of every section follows the features (levels shared by all sections put a flat's
    bottom level at one section on the cut flank at the next).  Returns ``(levels (n_sections,
    n_levels), level indices of the apex clusters' levels)``: the section curves break there
    (the fixed levels need none: the flank is tangent-continuous there, and a break costs the
    CAD faces poles and the boolean with the body seconds)."""
    base = np.asarray(base, float)
    n = len(z)
    spans = feature_spans(apex, np.asarray(z, float), delta, cluster_mm)
    fixed_spans = [(np.full(n, float(r)), np.full(n, float(r)), 1, False) for r in fixed]
    step = LEDGE_FLANK_MM / LEDGE_FLANK_LEVELS
    above = [(hi + step, hi + LEDGE_FLANK_MM, LEDGE_FLANK_LEVELS, False)
             for _, hi, _, ledge in spans if ledge]
    breaking = [True] * len(spans) + [False] * (len(above) + len(fixed_spans))
    moving = [True] * (len(spans) + len(above)) + [False] * len(fixed_spans)
    spans += above + fixed_spans
    if not spans:
        return np.tile(base, (n, 1)), ()
    order = np.argsort([float(np.mean(span[0])) for span in spans], kind="stable")
    spans = [spans[k] for k in order]
    breaks = np.concatenate([[breaking[k]] * spans[j][2] for j, k in enumerate(order)])
    moves = np.concatenate([[moving[k]] * spans[j][2] for j, k in enumerate(order)])
    feats = np.hstack([np.linspace(lo, hi, count, axis=1) for lo, hi, count, _ in spans])
    feats = spread_within(yield_fixed(feats, moves, delta), base[0], base[-1], LEVEL_GAP_MM)
    knots = np.column_stack([np.full(n, base[0]), feats, np.full(n, base[-1])])
    # between two knots, levels as dense as the base levels there in the widest section (in
    # fractional base-level index, evenly: the base levels' own spread, which keeps the design
    # flank's linear interpolation fine)
    index = np.interp(knots, base, np.arange(base.size))
    counts = np.ceil(np.diff(index, axis=1).max(axis=0)).astype(int) - 1
    rows, features = [], []
    for i in range(n):
        parts, pos = [knots[i, :1]], 1
        for j, count in enumerate(counts):
            u = np.linspace(index[i, j], index[i, j + 1], max(count, 0) + 2)[1:-1]
            parts += [np.interp(u, np.arange(base.size), base), knots[i, j + 1:j + 2]]
            pos += u.size
            if i == 0 and j < counts.size - 1 and breaks[j]:
                features.append(pos)
            pos += 1
        rows.append(np.concatenate(parts))
    levels = np.stack(rows)
    if np.any(np.diff(levels, axis=1) <= 0):
        raise RuntimeError("the per-section levels are not increasing")
    return levels, tuple(features)


def yield_fixed(feats, moving, gap: float) -> np.ndarray:
    """The feature levels ``feats`` ``(n_sections, n_features)`` (ordered by their mean radius)
    with each fixed one (``moving`` False: a design flank's junction) kept ``gap`` beyond the
    moving ones on either side of it in the order.  Where a moving feature (a ledge, a trace's
    apex) crosses a fixed radius along the face, the fixed level gives way in the sections
    beyond the crossing instead of pushing the moving feature's levels off it (on the
    involute-baseline template the ledge's levels were pushed 29 um above the ledge, whose
    chord then lay 1.3 um inside the CS): a junction's level only keeps a cubic from rounding
    off the design flank's curvature jump (where the junction lies above a ledge the CS has cut
    it away)."""
    out = np.array(feats, float)
    moving = np.asarray(moving, bool)
    for j in np.flatnonzero(~moving):
        below, above = out[:, :j][:, moving[:j]], out[:, j + 1:][:, moving[j + 1:]]
        if below.shape[1]:
            out[:, j] = np.maximum(out[:, j], below.max(axis=1) + gap)
        if above.shape[1]:
            out[:, j] = np.minimum(out[:, j], above.min(axis=1) - gap)
    return out


def feature_spans(apex, z, delta: float,
                  cluster_mm: float) -> list[tuple[np.ndarray, np.ndarray, int, bool]]:
    """The features of :func:`feature_levels` as ``(lowest level, highest level, count, ledge)``
    per section, lowest feature first; ``ledge``: the cluster of the CS tip land (group 0 of
    :meth:`ToothGenerator.apex_by_group`) with one distinct apex, whose highest level lies only
    :data:`LEDGE_TOP_MM` above it.

    Such a cluster is the CS tip land cutting a step into the flank (about 80 um wide on the
    default cup's open end): the land's trace and its end corners' apexes lie within a few
    hundredths of a micrometre of each other, and the exact flank runs from the design flank
    below the apex across the step to the cut flank just above the corners' apex.  A level
    ``2 delta`` above would leave the straight line across the step up to ``2 delta`` inside
    the region the land sweeps (the chord of the step's inner corner, which the meshes, the
    STEP and the 3-D check see: 0.4 um); one just above the corners' apex keeps the step's
    corner.  (Just above the step the bound jumps beside its minimum over the motion:
    :func:`refined_min` keeps its parabola from overshooting there.)"""
    apex = np.asarray(apex, float)
    seen = np.flatnonzero(np.isfinite(apex).any(axis=0))
    if not seen.size:
        return []
    mean = np.array([np.mean(apex[np.isfinite(apex[:, g]), g]) for g in seen])
    order = np.argsort(mean)
    clusters = [[seen[order[0]]]]
    for k, gap in zip(order[1:], np.diff(mean[order]), strict=True):
        if gap > cluster_mm:
            clusters.append([])
        clusters[-1].append(seen[k])
    spans = []
    for c in clusters:
        a = apex[:, c]
        found = np.isfinite(a).any(axis=1)
        # a level about 2 delta above each distinct apex of the cluster (the CS root corners'
        # lie 2 delta apart; a tip land's and its end corners' are one), none near one: just
        # above an apex the cut's width grows steeply with the height, so a level there moves
        # erratically along the face; a ledge's top level is its corner instead (not a CS root
        # corner's lone apex: so placed, its levels left 0.22 um of chord inside the CS on
        # size14-ratio50-cup, twice what 2 delta does)
        distinct = max(distinct_count(row[np.isfinite(row)], 1.5 * delta) for row in a[found])
        ledge = distinct == 1 and 0 in c            # group 0: the CS tip land (apex_by_group)
        lo = np.where(found, np.min(np.where(np.isfinite(a), a, np.inf), axis=1), np.nan) - delta
        hi = (np.where(found, np.max(np.where(np.isfinite(a), a, -np.inf), axis=1), np.nan)
              + (LEDGE_TOP_MM if ledge else 2 * delta))
        # where the feature does not occur: its lowest level continued, its width the mean
        width = float(np.mean((hi - lo)[found]))
        lo = continued(z, lo)
        hi = np.where(found, hi, lo + width)
        spans.append((lo, hi, distinct + 1, ledge))
    return spans


def distinct_count(values, gap: float) -> int:
    """How many groups ``values`` fall into when neighbours closer than ``gap`` are one."""
    v = np.sort(np.asarray(values, float))
    return int(1 + np.count_nonzero(np.diff(v) > gap)) if v.size else 0


def continued(z, values) -> np.ndarray:
    """``values`` with the NaN entries filled by the straight line fitted to the others in ``z``
    (their constant if only one)."""
    ok = np.isfinite(values)
    if ok.all():
        return values
    if ok.sum() == 1:
        return np.where(ok, values, values[ok][0])
    slope, offset = np.polyfit(z[ok], values[ok], 1)
    return np.where(ok, values, slope * z + offset)


def spread_within(levels, lo: float, hi: float, gap: float) -> np.ndarray:
    """Rows of increasing ``levels`` moved the least so that they lie in ``(lo, hi)`` at least
    ``gap`` apart from each other and from the ends."""
    out = np.array(levels, float)
    m = out.shape[1]
    for k in range(m):                  # from below: above lo, increasing
        floor = lo + gap if k == 0 else out[:, k - 1] + gap
        out[:, k] = np.maximum(out[:, k], floor)
    for k in range(m - 1, -1, -1):      # from above: below hi
        ceiling = hi - gap if k == m - 1 else out[:, k + 1] - gap
        out[:, k] = np.minimum(out[:, k], ceiling)
    return out


# --- per-section teeth ------------------------------------------------------------------------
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
        last level): one section's levels (:func:`feature_levels`)."""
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
        rows = np.repeat(np.arange(phi.size), points.size)
        u = self.to_tooth(self.cs[np.tile(points, phi.size)], pose, rows)
        r, ang = np.hypot(u[:, 0], u[:, 1]), np.abs(np.arctan2(u[:, 0], u[:, 1]))
        # inside the design tooth: the flank between levels exactly (grazing apexes too) where
        # its chord between levels (within 1e-5 rad of it) cannot tell
        off = ang - np.interp(r, self.radii, self.design)
        unsure = np.flatnonzero((np.abs(off) < 1e-5) & (r < self.radii[-1]))
        inside = np.concatenate([np.flatnonzero((off <= -1e-5) & (r < self.radii[-1])),
                                 unsure[ang[unsure] < self.design_angle(r[unsure])]])
        out = np.full(1 + self.corners.size, np.inf)
        np.minimum.at(out, np.tile(group, phi.size)[inside], r[inside])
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
        low = self.cs_radius[w] < reach[:, None]
        row, col = np.nonzero(low[:, :-1] | low[:, 1:])
        a = self.to_tooth(self.cs[w[row, col]], pose, row)
        b = self.to_tooth(self.cs[w[row, col + 1]], pose, row)
        lev, ang, inward, i, _ = self._crossings(a, b)
        _nearest_material(right, left, row[i] * n_lev + lev, ang, inward)
        # the CS corners along the motion (their trace bounds the tooth between samples)
        rows = np.arange(n_phi)
        c = np.stack([self.to_tooth(np.broadcast_to(v, (n_phi, 2)), pose, rows)
                      for v in self.cs[self.corners]])                 # (corners, phi, 2)
        lev, ang, _, i, t = self._crossings(c[:, :-1].reshape(-1, 2), c[:, 1:].reshape(-1, 2))
        key = (i % (n_phi - 1) + (t > 0.5)) * n_lev + lev
        pos = ang > 0
        np.minimum.at(right, key[pos], ang[pos])
        np.maximum.at(left, key[~pos], ang[~pos])
        return pose.phi, LevelBounds(right.reshape(n_phi, n_lev), left.reshape(n_phi, n_lev))

    def to_tooth(self, points, pose, rows) -> np.ndarray:
        """CS-frame points ``(n, 2)`` into the tooth frame of ``pose[rows]``, about the tooth's
        gear centre ``c``."""
        u = rotate_cw(points - pose.p[rows], -pose.Phi[rows])
        u[:, 1] += self.r_m
        return u

    def window(self, pose) -> np.ndarray:
        """Indices ``(n_phi, m)`` of the CS vertices (contiguous runs) within the angle the tooth
        can cover about the CS axis at each pose, one vertex of margin each side."""
        rho = np.hypot(pose.p[:, 0], pose.p[:, 1])
        half = 1.2 * (self.half_width + self.height * np.abs(pose.Phi - pose.gamma)) / rho
        lo = np.searchsorted(self.cs_angle, pose.gamma - half) - 1
        hi = np.searchsorted(self.cs_angle, pose.gamma + half) + 1
        m = int((hi - lo).max()) + 1
        return np.clip(lo[:, None] + np.arange(m), 0, self.cs_angle.size - 1)

    def _crossings(self, a, b):
        """Where the segments ``a -> b`` (``(n, 2)``, about ``c``) cross the level circles:
        level index, angle (rad), whether the segment runs inwards, the segment's index and
        the crossing's parameter along it (0 at ``a``)."""
        ra, rb = np.hypot(a[:, 0], a[:, 1]), np.hypot(b[:, 0], b[:, 1])
        ja, jb = np.searchsorted(self.radii, ra), np.searchsorted(self.radii, rb)
        j0 = np.minimum(ja, jb)
        count = np.maximum(ja, jb) - j0
        idx = np.flatnonzero(count)
        cnt = count[idx]
        rep = np.repeat(idx, cnt)
        lev = j0[rep] + np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        pa, r0, r1, r = a[rep], ra[rep], rb[rep], self.radii[lev]
        d = b[rep] - pa
        # the radius is linear along a short segment to (tangential extent)^2 / 8 r: 1e-12 mm
        t = (r - r0) / (r1 - r0)
        q = pa + t[:, None] * d
        return lev, np.arctan2(q[:, 0], q[:, 1]), r1 < r0, rep, t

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
        depth = 0.0
        for ang, mirror in ((right, 1.0), (-left, -1.0)):
            cut = ang < self.design - 1e-12
            if cut.any():
                pts = polar_points(r[cut], ang[cut]) - np.array([0.0, self.r_m])
                depth = max(depth, float(self.profile.distance(pts).max()))
            del mirror
        wedge = (self.design - right) + (self.design + left)
        area = float(np.sum(0.5 * (wedge[1:] * r[1:] + wedge[:-1] * r[:-1]) * np.diff(r)))
        return depth, area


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
