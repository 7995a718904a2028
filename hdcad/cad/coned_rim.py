"""The toothed rim of a coned flexspline: teeth that vary along the face.

build123d: every piece of every tooth (root lands, flanks, tip land) is one B-spline surface
through that piece's section curves (:func:`piece_surface`: each column of their poles a cubic
in z, so the face passes through every section curve exactly).  Each section curve
(:func:`section_edge`) is cubic through the section's points of
:class:`~hdcad.geometry.coned.ConedRimPlan` at parameters shared by every section
(:func:`piece_parameters`) with a corner (C0 knot) at the plan's breaks, the feature points
(where the tip land's step or a trace's apex cuts the flank), which are the same points in
every section: every section's curve of a piece has
the same knots and a surface point between sections follows the features.  The rim
(:func:`rim_solid`) is tooth 0's faces turned to every tooth, the end faces and the bore,
sewn.  :func:`section_deviation` measures how far the faces stray from exact section profiles
(of sections they were lofted through, or of others): for the default cup 0.29 um at the
sections and 0.23 um midway (``benchmarks/bench_coning.py --step``).

manifold3d: the same sections triangulated (:func:`hdcad.geometry.coned.band_mesh`) into a
watertight mesh for STL/3MF, through the points a polyline within the chordal tolerance needs
(``ConedRimPlan.mesh_points``).
"""

from __future__ import annotations

from collections.abc import Sequence

import build123d as bd
import numpy as np

from hdcad.geometry.coned import ConedRimPlan, band_mesh, inner_arc, mean_chord_parameters
from hdcad.solver.coning import ConedTeeth
from hdcad.solver.polyline import PolylineDistance
from hdcad.solver.section_teeth import polar_points


def piece_parameters(plan: ConedRimPlan) -> list[np.ndarray]:
    """One parameter per point of each piece, the same at every section (the mean of the
    sections' normalized chord lengths, :func:`~hdcad.geometry.coned.mean_chord_parameters`,
    as the plan's thinning assumed): every section's curve of a piece then has the same knots,
    so one surface runs through them with one curve's poles per section (curves with knots of
    their own made OCCT's loft insert every section's knots in every curve: tooth faces of
    thousands of poles, a 250 MB STEP for the default cup)."""
    return [mean_chord_parameters([plan.pieces(i)[piece] for i in range(plan.sections)], brk)
            for piece, brk in enumerate(plan.piece_breaks())]


def _interpolated(points, z: float, params):
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.gp import gp_Pnt
    from OCP.TColgp import TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfReal
    pts, par = TColgp_HArray1OfPnt(1, len(points)), TColStd_HArray1OfReal(1, len(points))
    for k, (x, y) in enumerate(points):
        pts.SetValue(k + 1, gp_Pnt(float(x), float(y), float(z)))
        par.SetValue(k + 1, float(params[k]))
    curve = GeomAPI_Interpolate(pts, par, False, 1e-9)
    curve.Perform()
    return curve.Curve()


def section_edge(points, z: float, params, breaks: Sequence[int] = ()) -> bd.Edge:
    """One piece of a section as one B-spline edge at level ``z`` through ``points`` at
    ``params``: cubic between the ``breaks`` (indices of the plan's feature points, the same in
    every section, where a flat or a trace's apex cuts the flank), a corner (C0 knot) at those
    (a cubic through a corner overshoots it by microns).  The knots are the parameters alone
    (never merged where two stretches happen to meet smoothly), so every section's curve of a
    piece has the same knots."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
    ends = [0, *breaks, len(points) - 1]
    curves = [_interpolated(points[a:b + 1], z, params[a:b + 1])
              for a, b in zip(ends[:-1], ends[1:], strict=True)]
    return bd.Edge(BRepBuilderAPI_MakeEdge(joined_cubic(curves)).Edge())


def joined_cubic(curves):
    """One cubic B-spline of consecutive B-spline curves (each ending where the next begins,
    parameters continuing): every curve raised to degree 3, a C0 knot at every joint."""
    from OCP.Geom import Geom_BSplineCurve
    from OCP.TColgp import TColgp_Array1OfPnt
    from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal
    poles: list = []
    knots: list[float] = []
    mults: list[int] = []
    for c in curves:
        if c.Degree() < 3:
            c.IncreaseDegree(3)
        p = [c.Pole(k) for k in range(1, c.NbPoles() + 1)]
        kn = [c.Knot(k) for k in range(1, c.NbKnots() + 1)]
        m = [c.Multiplicity(k) for k in range(1, c.NbKnots() + 1)]
        if poles:
            mults[-1] = 3                      # the joint: C0
            p, kn, m = p[1:], kn[1:], m[1:]
        poles += p
        knots += kn
        mults += m
    arr_p = TColgp_Array1OfPnt(1, len(poles))
    arr_k, arr_m = TColStd_Array1OfReal(1, len(knots)), TColStd_Array1OfInteger(1, len(knots))
    for k, pole in enumerate(poles):
        arr_p.SetValue(k + 1, pole)
    for k, (knot, mult) in enumerate(zip(knots, mults, strict=True)):
        arr_k.SetValue(k + 1, float(knot))
        arr_m.SetValue(k + 1, int(mult))
    return Geom_BSplineCurve(arr_p, arr_k, arr_m, 3)


def section_wire(plan: ConedRimPlan, i: int, teeth: Sequence[int] | None = None) -> bd.Wire:
    """Section ``i`` as a wire at its level: one B-spline edge per smooth piece
    (:func:`section_edge`), for the teeth given (all by default: a closed wire)."""
    one = [section_edge(p, plan.z[i], par, brk) for p, par, brk in
           zip(plan.pieces(i), piece_parameters(plan), plan.piece_breaks(), strict=True)]
    ks = range(plan.teeth) if teeth is None else teeth
    return bd.Wire([e.rotate(bd.Axis.Z, -360.0 * k / plan.teeth) for k in ks for e in one])


def loft_indices(plan: ConedRimPlan, count: int | None) -> list[int]:
    """``count`` sections spread evenly over the plan's (all of them for None), ends kept."""
    n = plan.sections
    if count is None or count >= n:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, max(count, 2)).round().astype(int).tolist()))


def rim_solid(plan: ConedRimPlan, sections: int | None = None, tol: float = 1e-4) -> bd.Solid:
    """The toothed rim as one solid: tooth 0's B-spline faces lofted through ``sections``
    sections (all the plan's by default) and turned to every tooth, the two end faces and the
    bore, sewn (to ``tol`` mm) into one closed shell.  (Lofting the whole ring's wires at once
    takes OCCT many minutes; one tooth's faces take about a second.)"""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeSolid, BRepBuilderAPI_Sewing
    from OCP.TopAbs import TopAbs_SHELL
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS
    idx = loft_indices(plan, sections)
    one = tooth_surfaces(plan, sections)
    faces = [f.rotate(bd.Axis.Z, -360.0 * k / plan.teeth) for k in range(plan.teeth) for f in one]
    z0, z1 = float(plan.z[idx[0]]), float(plan.z[idx[-1]])
    r_in = plan.rim_inner_radius
    for i, z in ((idx[0], z0), (idx[-1], z1)):
        hole = bd.Wire([bd.Edge.make_circle(r_in, bd.Plane((0.0, 0.0, z)))])
        faces.append(bd.Face(section_wire(plan, i), [hole]))
    bore = bd.Solid.make_cylinder(r_in, z1 - z0, bd.Plane((0.0, 0.0, z0)))
    faces += [f for f in bore.faces() if f.geom_type == bd.GeomType.CYLINDER]
    sew = BRepBuilderAPI_Sewing(tol)
    for f in faces:
        sew.Add(f.wrapped)
    sew.Perform()
    shells = TopExp_Explorer(sew.SewedShape(), TopAbs_SHELL)
    if not shells.More():
        raise RuntimeError("the rim's faces did not sew into a shell")
    solid = bd.Solid(BRepBuilderAPI_MakeSolid(TopoDS.Shell_s(shells.Current())).Solid())
    if inside_out(solid):
        solid = bd.Solid(solid.wrapped.Reversed())
    return solid


def inside_out(solid: bd.Shape) -> bool:
    """Whether the solid's faces are oriented inwards (a point at infinity classified inside):
    the sign of its volume, without OCCT's volume integral (seconds for a toothed rim)."""
    from OCP.BRepClass3d import BRepClass3d_SolidClassifier
    from OCP.TopAbs import TopAbs_IN
    classifier = BRepClass3d_SolidClassifier(solid.wrapped)
    classifier.PerformInfinitePoint(1e-7)
    return classifier.State() == TopAbs_IN


def tooth_surfaces(plan: ConedRimPlan, sections: int | None = None) -> list[bd.Face]:
    """The B-spline faces of tooth 0 (one per smooth piece) through ``sections`` sections
    (:func:`piece_surface`)."""
    idx = loft_indices(plan, sections)
    faces: list[bd.Face] = []
    for piece, (params, brk) in enumerate(zip(piece_parameters(plan), plan.piece_breaks(), strict=True)):
        edges = [section_edge(plan.pieces(i)[piece], plan.z[i], params, brk) for i in idx]
        faces.append(piece_surface(edges, plan.z[idx]))
    return faces


def piece_surface(edges: Sequence[bd.Edge], z) -> bd.Face:
    """The B-spline face through section curves sharing their knots (``edges``, one per level
    ``z``): each column of their poles interpolated across the levels by a cubic in ``z``, so
    that the face's section at each level is that level's curve exactly and a point between
    levels moves along the face as smoothly as the sections' points do.  (OCCT's loft makes
    the surface of degree 8 across the sections: it overshoots between them by microns where
    the cut begins.)"""
    from OCP.BRep import BRep_Tool
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace
    from OCP.Geom import Geom_BSplineSurface
    from OCP.GeomAPI import GeomAPI_Interpolate
    from OCP.TColgp import TColgp_Array2OfPnt, TColgp_HArray1OfPnt
    from OCP.TColStd import TColStd_HArray1OfReal
    curves = [BRep_Tool.Curve_s(e.wrapped, 0.0, 1.0) for e in edges]
    first = curves[0]
    knots = [first.Knot(k) for k in range(1, first.NbKnots() + 1)]
    for c in curves[1:]:
        if c.NbPoles() != first.NbPoles() or not np.allclose(
                [c.Knot(k) for k in range(1, c.NbKnots() + 1)], knots, atol=1e-12, rtol=0.0):
            raise RuntimeError("the section curves of a piece do not share their knots")
    par = TColStd_HArray1OfReal(1, len(curves))
    for i, h in enumerate(z):
        par.SetValue(i + 1, float(h))
    columns = []
    for j in range(1, first.NbPoles() + 1):
        pts = TColgp_HArray1OfPnt(1, len(curves))
        for i, c in enumerate(curves):
            pts.SetValue(i + 1, c.Pole(j))
        column = GeomAPI_Interpolate(pts, par, False, 1e-9)
        column.Perform()
        columns.append(column.Curve())
    across = columns[0]
    poles = TColgp_Array2OfPnt(1, first.NbPoles(), 1, across.NbPoles())
    for j, col in enumerate(columns):
        for i in range(1, col.NbPoles() + 1):
            poles.SetValue(j + 1, i, col.Pole(i))
    surface = Geom_BSplineSurface(poles, first.Knots(), across.Knots(), first.Multiplicities(),
                                  across.Multiplicities(), first.Degree(), across.Degree())
    return bd.Face(BRepBuilderAPI_MakeFace(surface, 1e-7).Face())


def iso_section(face: bd.Face, z: float, count: int = 4000) -> np.ndarray:
    """``count`` points ``(x, y)`` of a face's curve at level ``z``, for faces whose z depends
    on the v parameter only (lofted through sections at constant z, or extruded along z): the
    v-iso line found by bisection, over the face's own u range."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepTools import BRepTools
    surface = BRep_Tool.Surface_s(face.wrapped)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face.wrapped)
    um = 0.5 * (u0 + u1)
    rising = surface.Value(um, v1).Z() > surface.Value(um, v0).Z()
    lo, hi = v0, v1
    for _ in range(60):
        vm = 0.5 * (lo + hi)
        if (surface.Value(um, vm).Z() < z) == rising:
            lo = vm
        else:
            hi = vm
    v = 0.5 * (lo + hi)
    return np.array([(p.X(), p.Y()) for p in (surface.Value(u, v) for u in np.linspace(u0, u1, count))])


def section_deviation(faces: Sequence[bd.Face], teeth: ConedTeeth, tip_points: int = 200) -> dict:
    """How far tooth 0's faces stray from the exact profiles of ``teeth``'s sections (every
    flank level, the tip arc): the largest distance from an exact point to the faces' curve
    at its level (dense points, nearest point refined to its two segments).  Returns
    ``{"deviation_mm", "z", "radius"}`` of the worst point.  Pass sections the faces were not
    lofted through to measure between sections."""
    worst = {"deviation_mm": 0.0, "z": float("nan"), "radius": float("nan")}
    for s in teeth.sections:
        curves = [iso_section(f, s.z) for f in faces]
        a = np.linspace(s.left[-1], s.right[-1], tip_points)
        exact = np.vstack([polar_points(s.radii, s.left), polar_points(s.radii, s.right),
                           polar_points(np.full(a.size, s.radii[-1]), a)])
        dist = np.min([PolylineDistance(c, closed=False).distance(exact) for c in curves], axis=0)
        i = int(dist.argmax())
        if dist[i] > worst["deviation_mm"]:
            worst = {"deviation_mm": float(dist[i]), "z": s.z, "radius": float(np.hypot(*exact[i]))}
    return worst


def rim_mesh(plan: ConedRimPlan, inner_radius: float | None = None):
    """The toothed rim as a watertight manifold3d mesh through every section, its bore at
    ``inner_radius`` (the plan's by default)."""
    import manifold3d as m3
    rings = plan.mesh_rings()
    r_in = plan.rim_inner_radius if inner_radius is None else inner_radius
    verts, tris = band_mesh(rings, inner_arc(rings, r_in), plan.z, closed=True)
    mesh = m3.Mesh(vert_properties=verts.astype(np.float32), tri_verts=tris.astype(np.uint32))
    solid = m3.Manifold(mesh)
    if solid.status() != m3.Error.NoError:
        raise RuntimeError(f"the rim mesh is not a manifold: {solid.status()}")
    return solid

