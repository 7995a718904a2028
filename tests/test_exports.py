"""``hdcad build`` outputs read back and compared with the solver's geometry: STL and 3MF
(trimesh: watertight, volumes, radii, one named object per 3MF), DXF (ezdxf: outlines on the
solver's curves within the chordal tolerance of the simplification), PNG (Pillow: size, not
blank); and the degenerate results that must be one-line errors instead of files."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

bd = pytest.importorskip("build123d", reason="install the CAD extras: pip install -e '.[cad]'")
m3 = pytest.importorskip("manifold3d")
trimesh = pytest.importorskip("trimesh")
ezdxf = pytest.importorskip("ezdxf")
Image = pytest.importorskip("PIL.Image")

from helpers import crossings, names_key
from reference_geometry import CHORD_TOL_COEFF, distance_to_polyline, into_pitch

import hdcad
from hdcad.cad import mesh as M
from hdcad.cad.export import check_solid
from hdcad.geometry.parts import part_geometry

EXE = Path(sys.executable).with_name("hdcad")
RING = '[flexspline]\nstyle = "ring"\n[gear]\nz_flex = 60\nz_circ = 62\nmodule = 1.0\n'


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """One ``hdcad build`` of a ring design (every format, with the plots), and the same
    design solved in this process."""
    tmp = tmp_path_factory.mktemp("build")
    design = tmp / "ring.toml"
    design.write_text(RING)
    out = tmp / "out"
    proc = subprocess.run([str(EXE), "build", str(design), "-o", str(out)], capture_output=True,
                          text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    sol = hdcad.solve(hdcad.load_design(design))
    g = part_geometry(sol)
    return out, sol, g, M.meshes(g, sol.design.export.chordal_tolerance)


def radii(points):
    return np.hypot(points[:, 0], points[:, 1])


def test_stl_read_back_equals_the_mesh_and_the_plans(built):
    out, sol, g, meshes = built
    for stem, name in (("flexspline", "flexspline"), ("circular_spline", "circular spline"),
                       ("wave_generator", "wave generator"), ("bearing", "bearing")):
        tm = trimesh.load(str(out / f"{stem}.stl"))
        assert tm.is_watertight and tm.is_winding_consistent, name
        # float32 coordinates (about 60 mm x 6e-8) move the volume by ~1e-7 of itself
        assert tm.volume == pytest.approx(meshes[name].volume(), rel=1e-6), name
    fs = trimesh.load(str(out / "flexspline.stl")).vertices
    cs = trimesh.load(str(out / "circular_spline.stl")).vertices
    # the radii the solver designed, on every vertex (float32: 1e-5 mm at 60 mm)
    assert radii(fs).max() == pytest.approx(sol.profile.tip_radius, abs=1e-5)
    assert radii(fs).min() == pytest.approx(g.flexspline.inner_radius, abs=1e-5)
    assert radii(cs).min() == pytest.approx(sol.cs_tip_radius, abs=1e-5)
    assert radii(cs).max() == pytest.approx(g.circular_spline.outer_radius, abs=1e-5)
    assert fs[:, 2].min() == pytest.approx(g.flexspline.teeth_z[0], abs=1e-5)
    assert fs[:, 2].max() == pytest.approx(g.flexspline.teeth_z[1], abs=1e-5)
    bearing = trimesh.load(str(out / "bearing.stl")).vertices
    assert radii(bearing).max() == pytest.approx(radii(g.wave_generator.bearing_outer).max(), abs=1e-5)


def test_3mf_holds_the_part_as_one_named_object(built):
    out, _, _, meshes = built
    for stem, name in (("flexspline", "flexspline"), ("circular_spline", "circular spline"),
                       ("wave_generator", "wave generator"), ("bearing", "bearing")):
        scene = trimesh.load(str(out / f"{stem}.3mf"))
        assert list(scene.geometry) == [name]
        mesh = scene.geometry[name]
        assert mesh.is_watertight, name
        assert mesh.volume == pytest.approx(meshes[name].volume(), rel=1e-6), name


def toothed_polyline(msp, layer):
    """The layer's closed polyline with the most vertices (the toothed outline)."""
    polys = [e for e in msp.query("LWPOLYLINE") if e.dxf.layer == layer and e.closed]
    best = max(polys, key=len)
    return np.array([(x, y) for x, y, *_ in best.get_points()])


def run_about_top(points, half_angle):
    """The contiguous run of a closed outline's vertices within ``half_angle`` of +y, in order."""
    ang = np.arctan2(points[:, 0], points[:, 1])
    start = int(np.argmax(np.abs(ang)))                 # a vertex far from +y
    rolled, ang = np.roll(points, -start, axis=0), np.roll(ang, -start)
    return rolled[np.abs(ang) <= half_angle]


def test_dxf_outlines_lie_on_the_solver_curves(built):
    out, sol, g, _ = built
    d = sol.design
    tol = CHORD_TOL_COEFF * d.module
    msp = ezdxf.readfile(str(out / "outlines.dxf")).modelspace()
    # circular spline: every vertex on the solver's full-resolution outline, and that outline
    # within the chordal tolerance of the DXF polyline (the simplification's guarantee)
    cs = toothed_polyline(msp, "CIRCULAR_SPLINE")
    assert len(cs) % d.z2 == 0
    assert distance_to_polyline(into_pitch(cs, d.z2), sol.cs_outline).max() < 1e-9
    space = run_about_top(cs, math.pi / d.z2 * 1.05)
    assert distance_to_polyline(sol.cs_outline, space).max() <= tol * (1 + 1e-6)
    # flexspline: the same against the analytic tooth, sampled densely
    dense = sol.profile.tooth_outline(per_segment=4000, land_points=2000, closed=False)
    fs = toothed_polyline(msp, "FLEXSPLINE")
    assert distance_to_polyline(into_pitch(fs, d.z1), dense).max() < 1e-6
    tooth = run_about_top(fs, math.pi / d.z1 * 1.05)
    assert distance_to_polyline(dense, tooth).max() <= tol + 1e-6
    # the cam as planned, and a closed outer circle on each gear layer
    cam = toothed_polyline(msp, "WAVE_GENERATOR")
    assert np.abs(cam - g.wave_generator.cam_profile).max() < 1e-9
    for layer, r in (("CIRCULAR_SPLINE", g.circular_spline.outer_radius),
                     ("FLEXSPLINE", g.flexspline.inner_radius)):
        circles = [np.array([(x, y) for x, y, *_ in e.get_points()]) for e in msp.query("LWPOLYLINE")
                   if e.dxf.layer == layer and len(e) == 720]
        assert len(circles) == 1 and np.allclose(radii(circles[0]), r, atol=1e-9)


@pytest.mark.parametrize("name,size", [("phi_s.png", (968, 605)), ("envelope.png", (880, 770))])
def test_png_plots_decode_at_their_size_and_are_drawn(built, name, size):
    out = built[0]
    image = Image.open(out / name)
    image.load()
    assert image.size == size                 # figsize x 110 dpi (hdcad.studies.plots)
    pixels = np.asarray(image.convert("RGB"), dtype=float)
    ink = np.any(pixels < 200, axis=2)        # anything darker than a light grey
    assert 0.01 < ink.mean() < 0.6
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 20


# --- degenerate results are errors ---------------------------------------------------------------
def test_an_open_mesh_is_refused():
    cube = m3.Manifold.cube((1.0, 1.0, 1.0))
    mesh = cube.to_mesh()
    tris = np.asarray(mesh.tri_verts)[:-1]                      # one triangle left out
    assert M.bad_edges(tris) == 3
    with pytest.raises(hdcad.DesignError) as err:
        M.checked_trimesh(m3.Manifold(), "bearing", 0.005)
    assert err.value.key == "export.chordal_tolerance" and "bearing" in str(err.value)
    assert M.bad_edges(np.asarray(mesh.tri_verts)) == 0
    assert M.checked_trimesh(cube).is_watertight


def test_float32_merged_vertices_are_refused():
    """Two cubes touching along an edge: a valid manifold3d mesh (the edge's vertices kept
    apart), but once STL's float32 merges equal positions four faces share the edge."""
    a = m3.Manifold.cube((1.0, 1.0, 1.0))
    b = m3.Manifold.cube((1.0, 1.0, 1.0)).translate((1.0, 1.0, 0.0))
    both = a + b
    assert both.status() == m3.Error.NoError
    with pytest.raises(hdcad.DesignError) as err:
        M.write_stl(both, "/nonexistent/never-written.stl", "flexspline", 0.005)
    assert err.value.key == "export.chordal_tolerance"
    assert "not watertight" in str(err.value) and "0.005" in str(err.value)


def test_an_invalid_solid_is_an_error_naming_the_format():
    bowtie = bd.Face(bd.Wire.make_polygon([(0, 0, 0), (10, 10, 0), (10, 0, 0), (0, 10, 0)], close=True))
    solid = bd.Solid.extrude(bowtie, bd.Vector(0, 0, 5))
    with pytest.raises(hdcad.DesignError) as err:
        check_solid("circular spline", solid)
    assert str(err.value).startswith("--format step: the circular spline solid")
    check_solid("wave generator", bd.Solid.make_box(1, 2, 3))


@pytest.fixture(scope="module")
def ring_plans():
    return part_geometry(hdcad.solve(hdcad.default_design().with_values({"flexspline.style": "ring"})))


@pytest.mark.parametrize("part", ["flexspline", "circular spline"])
def test_compensation_limit_is_where_the_teeth_go(ring_plans, part):
    """The limit in the message: just below it every tooth still crosses the mid-depth circle
    (counted on the mesh's slice, by the tests' own helper), just above it the error."""
    plan = ring_plans.flexspline if part == "flexspline" else ring_plans.circular_spline
    build = M.flexspline_mesh if part == "flexspline" else M.circular_spline_mesh
    r_mid = 0.5 * (plan.root_radius + plan.tip_radius)
    z_mid = 0.5 * sum(plan.teeth_z)
    for key, kwargs in (("print.xy_compensation", "xy_comp"), ("print.tip_clearance", "tip_clear")):
        with pytest.raises(hdcad.DesignError) as err:
            build(plan, **{kwargs: 0.45})
        assert err.value.key == key
        text = str(err.value)
        assert f"leaves no {part} tooth" in text and text.endswith("mm for this tooth")
        limit = float(text.split("must be below ")[1].split(" mm")[0])
        below = build(plan, **{kwargs: limit - 2e-3}).slice(z_mid).to_polygons()
        assert crossings(below, r_mid) == 2 * plan.teeth
        with pytest.raises(hdcad.DesignError):
            build(plan, **{kwargs: limit + 2e-3})
        if key == "print.tip_clearance":
            # the trim reaches the mid-depth circle: half the tooth depth (less the circle
            # polygon's chord sag, at most the 0.005 mm tolerance)
            assert limit == pytest.approx(0.5 * abs(plan.tip_radius - plan.root_radius), abs=6e-3)


@pytest.mark.parametrize("text,key", [("[print]\nxy_compensation = 0.45\n", "print.xy_compensation"),
                                      ("[print]\ntip_clearance = 0.5\n", "print.tip_clearance")])
def test_build_with_a_compensation_that_eats_the_teeth_exits_2(tmp_path, text, key):
    path = tmp_path / "bad.toml"
    path.write_text('[flexspline]\nstyle = "ring"\n' + text)         # m = 0.5 mm
    out = tmp_path / "out"
    proc = subprocess.run([str(EXE), "build", str(path), "-o", str(out), "--format", "stl,3mf",
                           "--no-plots"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and names_key(lines[0], key)
    assert "must be below" in lines[0] and "Traceback" not in proc.stderr
    assert not out.exists()
