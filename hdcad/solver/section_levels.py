"""Radius levels of the per-section flexspline teeth that follow the features along the face.

Each section of a coned flexspline has its own radius levels (the flank is described by its
angle at each level: :mod:`hdcad.solver.section_teeth`), and every feature has the same level
index in every section: the step where the circular spline's tip land cuts the flank (a ledge),
the traces of its root corners, the design flank's segment junctions.  Then point ``k`` of the
sections moves smoothly along the face, and the CAD surfaces through point ``k`` of every
section follow the features (:func:`feature_levels`).  Where the CS tip land cuts a step, the
level just above it is the step's inner corner (:func:`feature_spans`), so that the straight line
across the step stays out of the region the CS sweeps.
"""

from __future__ import annotations

import numpy as np

FLAT_LEVEL_MM = 2e-4        # a level this far below a flat or apex, one twice this far above (not ledges)
LEDGE_TOP_MM = 2e-5         # a ledge's top level lies this far above its apex (see feature_spans)
LEDGE_FLANK_MM = 0.01       # the cut flank this far above a ledge's top has levels ...
LEDGE_FLANK_LEVELS = 3      # ... this many, evenly spaced (the CS tip corner's rounding cuts it)
APEX_CLUSTER_MM = 5e-3      # apexes closer than this (mean radii) are one feature of the levels
LEVEL_GAP_MM = 1e-6         # the least distance between two levels of a section


def feature_levels(base, apex, z, fixed=(), delta: float = FLAT_LEVEL_MM,
                   cluster_mm: float = APEX_CLUSTER_MM) -> tuple[np.ndarray, tuple[int, ...]]:
    """Every section's radius levels, each feature at the same level index in every section.

    ``base`` are the generator's levels (increasing), ``apex`` ``(n_sections, n_groups)`` the
    apex radius of each CS group per section
    (:meth:`~hdcad.solver.section_teeth.ToothGenerator.apex_by_group`, NaN where it stays out of
    the tooth), ``z`` the sections' axial positions, ``fixed`` radii that are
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
    :meth:`~hdcad.solver.section_teeth.ToothGenerator.apex_by_group`) with one distinct apex,
    whose highest level lies only :data:`LEDGE_TOP_MM` above it.

    Such a cluster is the CS tip land cutting a step into the flank (about 80 um wide on the
    default cup's open end): the land's trace and its end corners' apexes lie within a few
    hundredths of a micrometre of each other, and the exact flank runs from the design flank
    below the apex across the step to the cut flank just above the corners' apex.  A level
    ``2 delta`` above would leave the straight line across the step up to ``2 delta`` inside
    the region the land sweeps (the chord of the step's inner corner, which the meshes, the
    STEP and the 3-D check see: 0.4 um); one just above the corners' apex keeps the step's
    corner.  (Just above the step the bound jumps beside its minimum over the motion:
    :func:`~hdcad.solver.section_teeth.refined_min` keeps its parabola from overshooting there.)"""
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
