"""The STEP (B-rep) flexspline of a cup with per-section teeth (issue 11): the coned rim glued to
the body, read back valid, its sections agreeing with the manifold3d mesh of the same rim and
smaller than the prismatic flexspline's by the material the per-section teeth remove."""

import numpy as np
import pytest

import hdcad
from hdcad.design import design_from_dict

SMALL = {"gear": {"z_flex": 60, "z_circ": 62}, "flexspline": {"style": "cup"},
         "export": {"chordal_tolerance": 0.001}}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """The small cup's STEP flexspline (coned and prismatic) read back, its plan and meshes."""
    import build123d as bd

    from hdcad.cad import build123d_parts as P
    from hdcad.cad import mesh as M
    from hdcad.geometry.coned import drive_geometry
    sol = hdcad.solve(design_from_dict(SMALL))
    g, plan = drive_geometry(sol)
    tmp = tmp_path_factory.mktemp("coned_step")
    out = {}
    for name, coned in (("coned", plan), ("prismatic", None)):
        bd.export_step(P.flexspline_solid(g.flexspline, coned), str(tmp / f"{name}.step"))
        out[name] = bd.import_step(str(tmp / f"{name}.step"))
    out["mesh"] = M.meshes(g, coned=plan)["flexspline"]
    return sol, g, plan, out


def shoelace(p) -> float:
    return float(0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1))))


def outer_area(shape, z: float) -> float:
    """Area inside the toothed outline of the B-rep at ``z``: the curves at ``z`` of its tooth
    faces (B-spline or extruded surfaces, z monotonic along v), densely sampled, ordered by
    angle (the outline is a polar graph), shoelace."""
    import build123d as bd

    from hdcad.cad.coned_rim import iso_section
    kinds = (bd.GeomType.BSPLINE, bd.GeomType.EXTRUSION)
    p = np.vstack([iso_section(f, z, 60) for f in shape.faces() if f.geom_type in kinds])
    return shoelace(p[np.argsort(np.arctan2(p[:, 0], p[:, 1]), kind="stable")])


def mesh_outer_area(mesh, z: float) -> float:
    """Area inside the mesh's outer loop at ``z``."""
    return max(shoelace(np.asarray(p)) for p in mesh.slice(z).to_polygons())


def test_step_flexspline_is_one_valid_solid(built):
    _, _, _, out = built
    for name in ("coned", "prismatic"):
        assert out[name].is_valid and len(out[name].solids()) == 1


def test_step_sections_agree_with_the_mesh_and_are_cut(built):
    """At the middle of the face and near the open end the STEP section encloses the mesh's
    area (within the toothed perimeter x the chordal tolerance: the mesh's chords and the
    B-rep's splines run through the same points), and less than the prismatic STEP by the
    area the per-section teeth remove there (the solver's, x teeth, same tolerance)."""
    from hdcad.solver.coning import coned_teeth
    sol, g, plan, out = built
    fs = g.flexspline
    bound = sol.design.export.chordal_tolerance * 2 * plan.teeth * (
        2 * (fs.tip_radius - fs.root_radius) + np.pi * fs.tip_radius / plan.teeth)
    z0, z1 = fs.teeth_z
    near_open = z1 - 0.05 * (z1 - z0)
    for z in (0.5 * (z0 + z1), near_open):
        step = outer_area(out["coned"], z)
        assert step == pytest.approx(mesh_outer_area(out["mesh"], z), abs=bound)
    middle, open_end = coned_teeth(sol.design, 3).sections[1:]
    # the removed area near the open end, linear between the middle and the open end
    expect = plan.teeth * (0.9 * open_end.removed_area_mm2 + 0.1 * middle.removed_area_mm2)
    assert expect > 2 * bound                       # the test can tell the cut from the tolerance
    diff = outer_area(out["prismatic"], near_open) - outer_area(out["coned"], near_open)
    assert diff == pytest.approx(expect, abs=bound)


def test_cadquery_flexspline_of_a_coned_cup_is_the_coned_one(built):
    """``cadquery_parts.flexspline`` of the coned cup hands over the coned B-rep: its section
    near the open end is the coned STEP's, not the prismatic one's."""
    from hdcad.cad import cadquery_parts as hcq
    sol, g, plan, out = built
    import build123d as bd
    sol, g, plan, out = built
    shape = hcq.flexspline(sol, g, plan).val()
    assert shape.isValid()
    fs = g.flexspline
    z = fs.teeth_z[1] - 0.05 * (fs.teeth_z[1] - fs.teeth_z[0])
    area = outer_area(bd.Shape.cast(shape.wrapped), z)
    assert area == pytest.approx(outer_area(out["coned"], z), abs=1e-6)
    assert area < outer_area(out["prismatic"], z) - 0.5


def test_step_faces_follow_exact_profiles_between_the_lofted_sections(built):
    """The coned rim's B-spline faces stay within 0.5 um of the exact section profiles midway
    between the sections they were lofted through (issue 11), and at those sections: the exact
    profiles from an independent ``coned_teeth`` run at those positions (its own radius levels,
    every level, not the plan's thinned points).  The same measure puts the design (uncut)
    tooth tens of micrometres off the faces near the open end, so it sees the cut."""
    from dataclasses import replace

    from hdcad.cad.coned_rim import section_deviation, tooth_surfaces
    from hdcad.solver.coning import coned_teeth
    sol, _, plan, _ = built
    faces = tooth_surfaces(plan)
    mid = 0.5 * (plan.z[1:] + plan.z[:-1])
    exact = coned_teeth(sol.design, z=np.sort(np.concatenate([plan.z, mid])))
    between = replace(exact, sections=exact.sections[1::2])
    assert section_deviation(faces, between)["deviation_mm"] < 0.5e-3
    assert section_deviation(faces, replace(exact, sections=exact.sections[0::2]))["deviation_mm"] < 0.5e-3
    design = replace(exact, sections=[s.unmodified() for s in exact.sections[-2:]])
    assert section_deviation(faces, design)["deviation_mm"] > 10e-3
