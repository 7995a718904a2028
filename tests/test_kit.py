"""The printable pancake kit (``hdcad build --kit``): bill of materials against the standard
tables and the holes, meshes watertight and on the bed, the 3MF's named objects, the assembly's
fit report, coupons that differ by their compensation, and one-line errors for designs that
cannot be printed."""

from __future__ import annotations

import csv
import math
import re
import xml.etree.ElementTree as ET
import zipfile

import manifold3d as m3
import numpy as np
import pytest
import trimesh
from helpers import names_key

from hdcad.cli import main
from hdcad.design import default_design, load_design
from hdcad.design.templates import load_source
from hdcad.kit.build import plan_kit
from hdcad.kit.coupons import coupon_name, fit_coupons
from hdcad.kit.meshes import kit_meshes
from hdcad.kit.settings import kit_settings
from hdcad.kit.standard_parts import BEARINGS, SCREWS
from hdcad.solver.solve import solve

KITS = ("kit-nema17", "kit-nema23")
STEP_MARK = "kit-step-written"
BED = (220.0, 220.0, 250.0)
# ISO 273 clearance holes, fine .. coarse (mm), written out here independently of the kit's table
ISO_273 = {"M3": (3.2, 3.6), "M4": (4.3, 4.8), "M5": (5.3, 5.8)}
# ISO 4032 nut heights (mm)
NUT_HEIGHT = {"M3": 2.4, "M4": 3.2, "M5": 4.7}
# ISO 15 boundary dimensions d x D x B (mm) of the bearings the kits use (diameter series 8, width
# series 1: the 618xx rows of the SKF and NTN deep-groove ball bearing tables), written out here
# independently of hdcad.kit.standard_parts
ISO_15 = {"61804": (20.0, 32.0, 7.0), "61808": (40.0, 52.0, 7.0), "61809": (45.0, 58.0, 7.0),
          "61815": (75.0, 95.0, 10.0), "6709": (45.0, 55.0, 6.0)}


@pytest.fixture(scope="module", params=KITS)
def kit(request, tmp_path_factory):
    """The kit of each template, written by the command line: (template, folder, plan)."""
    folder = tmp_path_factory.mktemp(request.param)
    with pytest.MonkeyPatch.context() as mp:          # --format step: the kit's STEP writer (stood in)
        mp.setattr("hdcad.kit.build.write_step", lambda plan, out: out.path(STEP_MARK).write_text("1"))
        assert main(["build", "--template", request.param, "--kit", "--format", "step", "-o", str(folder),
                     "--no-plots"]) == 0
    plan = plan_kit(solve(load_source(None, request.param)))
    return request.param, folder, plan


def test_format_step_goes_to_the_kit_only(kit):
    """With ``--kit --format step`` the kit writes every part's STEP (tests/test_kit_step.py), and
    the plain export writes none of its own (its circular spline would sit mid-face)."""
    _, folder, _ = kit
    assert (folder / STEP_MARK).read_text() == "1"
    assert not list(folder.glob("*.step"))


def bom(folder):
    with open(folder / "bom.csv", newline="") as f:
        return list(csv.DictReader(f))


def test_bom_bearing_is_the_standard_part_and_fits_the_bore(kit):
    _, folder, plan = kit
    rows = [r for r in bom(folder) if r["part"] == "flexible bearing"]
    assert len(rows) == 1
    m = re.match(r"(\w+) \(ISO 15, ([\d.]+) x ([\d.]+) x ([\d.]+) mm\)", rows[0]["designation"])
    assert m, rows[0]["designation"]
    b = BEARINGS[m.group(1)]
    assert (b.bore, b.outer, b.width) == tuple(float(v) for v in m.groups()[1:]) == ISO_15[b.designation]
    count = int(rows[0]["quantity"])
    assert count * b.width <= plan.sol.design.flexspline.length - 1.0 < (count + 1) * b.width or count == 2
    # the outer race fills the flexspline bore, directly or through a printable sleeve
    bore = 2 * plan.sol.design.flexspline.inner_radius
    gap = 0.5 * (bore - b.outer)
    has_sleeve = any(r["part"] == "sleeve" for r in bom(folder))
    assert (0.8 <= gap <= 3.0) if has_sleeve else abs(gap) <= 0.025


def test_every_standard_part_is_in_the_table(kit):
    """Every bearing and screw of the BOM: its designation names a part of the published tables
    written out here (ISO 15 boundary dimensions, ISO 4762 / 4032 / 4026 sizes)."""
    _, folder, plan = kit
    for row in bom(folder):
        text = row["designation"]
        if "ISO 15" in text:
            name, *dims = re.match(r"(\w+) \(ISO 15, ([\d.]+) x ([\d.]+) x ([\d.]+) mm\)", text).groups()
            assert tuple(float(v) for v in dims) == ISO_15[name], row
        elif text.startswith("ISO 4762") or text.startswith("ISO 4026"):
            size, length = re.match(r"ISO 4\d+ (M[\d.]+)x(\d+)$", text).groups()
            assert size in ISO_273 and int(length) in (3, 4, 5, 6, 8, 10, 12, 16, 20, 25, 30, 35, 40, 45, 50,
                                                         55, 60, 65, 70, 80), row
        elif text.startswith("ISO 4032"):
            assert text.split()[-1] in NUT_HEIGHT, row
    output = next(r for r in bom(folder) if r["part"] == "output bearing")
    assert plan.layout.bearing.designation in output["designation"]


def test_cam_perimeter_is_the_inner_ring_bore(kit):
    """The cam is the inner ring's deformed bore: an inextensible ring keeps its length pi d (the
    printed cam is smaller by the compensation: 2 pi c)."""
    _, _, plan = kit
    d = plan.sol.design
    cam = kit_meshes(plan.geometry, plan.wave_generator, plan.stack, d.print.xy_compensation,
                     d.print.tip_clearance, d.export.chordal_tolerance)["cam"]
    z0, z1 = plan.wave_generator.z_range
    polys = cam.slice(0.5 * (z0 + z1)).to_polygons()
    outer = max(polys, key=lambda p: np.ptp(p[:, 0]))
    closed = np.vstack([outer, outer[:1]])
    perimeter = float(np.sum(np.hypot(*np.diff(closed, axis=0).T)))
    expected = math.pi * plan.wave_generator.bearing.bore - 2 * math.pi * d.print.xy_compensation
    assert perimeter == pytest.approx(expected, abs=0.05)


def test_every_bolt_fits_its_hole(kit):
    """Each screw of the BOM: its hole is an ISO 273 clearance hole, a screw of the nominal size
    passes every printed part it goes through, a pin 0.4 mm larger than the hole does not, and
    the length covers the grip and the nut."""
    _, folder, plan = kit
    rows = {r["part"]: r for r in bom(folder)}
    d = plan.sol.design
    parts = kit_meshes(plan.geometry, plan.wave_generator, plan.stack, d.print.xy_compensation,
                       d.print.tip_clearance, d.export.chordal_tolerance, plan.dynamic_plan, plan.layout)
    solid = parts["circular spline"] + parts["housing"] + parts["output cover"]
    for s in plan.stack.screws:
        size, length = re.match(r"ISO 4762 (M[\d.]+)x(\d+)", rows[s.part]["designation"]).groups()
        assert size == s.size and int(length) == s.length and int(rows[s.part]["quantity"]) == s.count
        lo, hi = ISO_273[size]
        assert lo <= s.hole <= hi
        for cx, cy in s.centres:
            def pin(diameter, cx=cx, cy=cy, z0=s.z_head, z1=plan.stack.plate_top):
                return m3.Manifold.cylinder(z1 - z0, 0.5 * diameter, 0.5 * diameter, 48).translate(
                    (cx, cy, z0))
            assert (solid ^ pin(float(size[1:]))).volume() < 1e-6
            assert (solid ^ pin(s.hole + 0.4)).volume() > 1e-3
        motor = plan.wave_generator.coupling.motor
        grip = plan.stack.plate_top - s.z_head + (motor.flange_thickness if s.part == "motor screws" else 0)
        if s.nuts:
            assert grip + NUT_HEIGHT[size] <= s.length <= grip + NUT_HEIGHT[size] + 6
            assert rows[f"nuts for the {s.part}"]["designation"] == f"ISO 4032 {size}"
        else:                      # into the motor's threaded holes, not bottoming out
            assert 2.0 <= s.length - grip <= motor.tapped_depth


def test_kit_meshes_watertight_on_the_bed_and_named_in_3mf(kit):
    _, folder, _ = kit
    printed = [r for r in bom(folder) if r["file"]]
    assert {r["part"] for r in printed} >= {"flexspline", "circular spline", "dynamic spline", "output cover",
                                            "cam", "coupling", "housing"}
    files = [folder / r["file"] for r in printed] + sorted(folder.glob("coupon_*.stl"))
    assert len(files) == len(printed) + 15
    for path in files:
        mesh = trimesh.load(path, force="mesh")
        assert mesh.is_watertight and mesh.is_winding_consistent, path.name
        lo, hi = mesh.bounds
        assert lo[2] == pytest.approx(0.0, abs=1e-6), path.name
        assert all(hi - lo <= np.array(BED)), path.name
    with zipfile.ZipFile(folder / "kit.3mf") as z:
        root = ET.fromstring(z.read("3D/3dmodel.model"))
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    objects = root.findall(".//m:object", ns)
    assert [o.get("name") for o in objects] == [r["part"] for r in printed]
    assert len(root.findall(".//m:build/m:item", ns)) == len(objects)
    for o in objects:
        assert len(o.findall(".//m:triangle", ns)) > 100
    for file, count in (("kit.3mf", len(printed)), ("coupons.3mf", 15)):
        scene = trimesh.load(folder / file)
        assert len(scene.geometry) == count
        for name, mesh in scene.geometry.items():
            assert mesh.is_watertight and mesh.is_winding_consistent, (file, name)


def test_assembly_text_names_the_parts_and_settings(kit):
    _, folder, plan = kit
    text = (folder / "ASSEMBLY.md").read_text()
    assert plan.wave_generator.bearing.designation in text
    assert f"{plan.sol.design.print.xy_compensation:g} mm" in text
    assert "## Order of assembly" in text and "1. " in text
    assert plan.layout.bearing.designation in text and "Dynamic-spline contact: right flanks" in text


def test_fit_report_no_overlap_and_seats_as_printed(kit):
    """fit-report.md: no overlap deeper than 0.5 um between parts that are no designed fit, as
    designed and as printed, at every wave-generator angle; every designed fit listed; the
    bearing seats as printed clear by the compensation (the printer's error the compensation
    expects closes them), measured on the printed meshes' slices."""
    _, folder, plan = kit
    text = (folder / "fit-report.md").read_text()
    assert "## As designed: no overlap" in text and "## As printed (compensation" in text
    assert [line for line in text.splitlines() if line.startswith("## ") and "no overlap" in line] == [
        "## As designed: no overlap", "## As printed (compensation and tip clearance applied): no overlap"]
    rows = [line.strip("| ").split(" | ") for line in text.splitlines()
            if line.startswith("| ") and " / " in line]
    assert any(r[4] != "no" for r in rows)                 # the designed fits are listed
    for parts, angle, thickness, _, designed in rows:
        assert designed != "no" or float(thickness) <= 0.5, (parts, angle, thickness)
    comp = plan.sol.design.print.xy_compensation
    seats = text.split("## Bearing fits as printed")[1].splitlines()[4:]
    assert len(seats) == 3 + bool(plan.wave_generator.choice.sleeve)
    for line in seats:
        fit = float(line.split(" | ")[1])
        assert fit == pytest.approx(-comp, abs=0.005), line


def chord_around_zero(mesh, z, y):
    """Length of the stretch of the line at height ``y`` of the slice at ``z`` holding x = 0
    (material or space)."""
    xs = []
    for p in mesh.slice(z).to_polygons():
        a, b = p, np.roll(p, -1, axis=0)
        hit = (a[:, 1] - y) * (b[:, 1] - y) < 0
        t = (y - a[hit, 1]) / (b[hit, 1] - a[hit, 1])
        xs.extend(a[hit, 0] + t * (b[hit, 0] - a[hit, 0]))
    xs = np.sort(xs)
    i = int(np.searchsorted(xs, 0.0))
    return float(xs[i] - xs[i - 1])


@pytest.fixture(scope="module")
def coupons():
    sol = solve(load_source(None, "kit-nema17"))
    plan = plan_kit(sol)
    comps = (-0.1, 0.0, 0.1)
    settings = kit_settings(sol.design, comps)
    return plan, comps, fit_coupons(plan.geometry, plan.wave_generator, 0.1, settings, 0.005)


@pytest.mark.parametrize("kind", ["flexspline", "circular spline"])
def test_coupon_teeth_differ_by_the_compensation(coupons, kind):
    """Tooth (FS) or space (CS) width on a chord through the middle of the working depth: an
    offset ``c`` of the flank moves it along the chord by ``c sqrt(1 + slope^2)`` on each side,
    the flank's slope ``dx/dy`` measured on the uncompensated coupon."""
    plan, comps, meshes = coupons
    g = plan.geometry
    if kind == "flexspline":
        y, sign = 0.5 * (g.flexspline.root_radius + g.flexspline.tip_radius), -1.0   # teeth shrink
    else:
        y, sign = 0.5 * (g.circular_spline.root_radius + g.circular_spline.tip_radius), 1.0  # spaces grow
    z, dy = 2.0, 0.05
    zero = meshes[coupon_name(kind, 0.0)]
    width0 = chord_around_zero(zero, z, y)
    slope = 0.5 * (chord_around_zero(zero, z, y + dy) - chord_around_zero(zero, z, y - dy)) / (2 * dy)
    for c in comps:
        width = chord_around_zero(meshes[coupon_name(kind, c)], z, y)
        assert width - width0 == pytest.approx(sign * 2 * c * math.hypot(1.0, slope), abs=0.01), c
    assert chord_around_zero(meshes[coupon_name(kind, -0.1)], z, y) != pytest.approx(
        chord_around_zero(meshes[coupon_name(kind, 0.1)], z, y), abs=0.1)


def test_coupons_watertight_and_labelled_apart(coupons):
    _, comps, meshes = coupons
    assert len(meshes) == 4 * len(comps)
    for name, mesh in meshes.items():
        assert mesh.status() == m3.Error.NoError and not mesh.is_empty(), name
    # the label: i + 1 notches in the race ring's outline: runs of its vertices inside the circle
    for i, c in enumerate(comps):
        polys = meshes[coupon_name("race bore", c)].slice(1.0).to_polygons()
        outline = max(polys, key=lambda q: np.ptp(q[:, 0]))
        inside = np.hypot(*outline.T) < np.hypot(*outline.T).max() - 0.5
        assert np.count_nonzero(inside & ~np.roll(inside, 1)) == i + 1, c


DESIGN = """[gear]
module = {module}
z_flex = {z1}
z_circ = {z2}
[flexspline]
style = "{style}"
face_width = {face}
[wave_generator]
type = "{wg}"
bore_diameter = {bore}
bore_flat = 0.5
[circular_spline]
face_width = {cs_face}
outer_diameter = {od}
bolt_count = 6
bolt_diameter = {bolt}
[kit]
{kit}
"""
GOOD = {"module": 0.8, "z1": 80, "z2": 82, "style": "ring", "wg": "cosine", "bore": 5.0, "bolt": 3.4,
        "face": 21.0, "cs_face": 10.0, "od": 104.0, "kit": ""}


@pytest.mark.parametrize("change, key", [
    ({"style": "cup"}, "flexspline.style"),
    ({"cs_face": 14.0}, "circular_spline.face_width"),
    ({"od": 92.0}, "circular_spline.bolt_circle_diameter"),
    ({"wg": "four-roller"}, "wave_generator.type"),
    ({"module": 0.3, "z1": 200, "z2": 202}, "gear.module"),
    ({"module": 1.5, "z1": 160, "z2": 162}, "circular_spline.outer_diameter"),
    ({"bore": 7.0}, "wave_generator.bore_diameter"),
    ({"bolt": 2.0}, "circular_spline.bolt_diameter"),
    ({"module": 1.0, "z1": 112, "z2": 114, "od": 160.0}, "gear.module"),   # bore 106.6: no bearing fits
    # the [kit] table: a bed smaller than the circular spline (104 mm) or lower than the flexspline
    # (21 mm) is refused before any mesh, one lower than the coupling (26.5 mm) by the mesh's check
    ({"kit": "bed_x = 100"}, "kit.bed_x"),
    ({"kit": "bed_y = 103.5"}, "kit.bed_y"),
    ({"kit": "bed_height = 20"}, "kit.bed_height"),
    ({"kit": "bed_height = 26"}, "kit.bed_height"),
    ({"kit": "nozzle = 0.8\nmin_sleeve = 0.8"}, "gear.module"),      # m 0.8 < 1.25 nozzles
    ({"kit": "min_sleeve = 0.9\nmax_sleeve = 2"}, "gear.module"),   # 61809: 0.84 mm sleeve, 6709: 2.34
    ({"kit": "coupon_teeth = 12", "z1": 44, "z2": 46}, "kit.coupon_teeth"),   # a quarter: 11 of 44
])
def test_unprintable_design_is_one_line_naming_the_key(tmp_path, capsys, change, key):
    path = tmp_path / "design.toml"
    path.write_text(DESIGN.format(**(GOOD | change)))
    out = tmp_path / "out"
    assert main(["build", str(path), "--kit", "-o", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names_key(err[0], key), err
    assert not out.exists()


@pytest.mark.parametrize("argv, key", [
    (["--compensations=0.1,x"], "--compensations"),
    (["--compensations=0.7"], "--compensations"),
    (["--format", "stl"], "--format"),
])
def test_bad_kit_options_are_one_line(tmp_path, capsys, argv, key):
    out = tmp_path / "out"
    assert main(["build", "--template", "kit-nema17", "--kit", "-o", str(out), *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and names_key(err[0], key), err
    assert not out.exists()


def test_screw_table_holds_iso_273():
    for size, (lo, hi) in ISO_273.items():
        assert (SCREWS[size].hole_fine, SCREWS[size].hole_coarse) == (lo, hi)


# --- the [kit] table of the design file -----------------------------------------------------------
# the settings the kit had before the [kit] table existed (hdcad.kit.settings.KitSettings' defaults)
KIT_BEFORE = {"bed_x": 220.0, "bed_y": 220.0, "bed_height": 250.0, "layer_height": 0.2, "nozzle": 0.4,
              "press_fit": 0.05, "min_sleeve": 0.8, "max_sleeve": 3.0, "coupon_teeth": 5,
              "coupon_height": 4.0, "housing_thickness": 5.0, "collar_length": 7.0}
KIT_CHANGED = {"bed_x": 300.0, "bed_y": 280.0, "bed_height": 300.0, "layer_height": 0.3, "nozzle": 0.6,
               "press_fit": 0.1, "min_sleeve": 0.9, "max_sleeve": 2.5, "coupon_teeth": 3,
               "coupon_height": 3.0, "housing_thickness": 8.0, "collar_length": 12.0}


def test_kit_table_defaults_are_the_settings_of_before():
    """Every kit builds as before: the [kit] table's defaults are the kit's former settings, and
    the kit templates' beds are those of before."""
    settings = kit_settings(default_design())
    assert {k: getattr(settings, k) for k in KIT_BEFORE} == KIT_BEFORE
    assert settings.bed == (220.0, 220.0, 250.0) and settings.compensations == (-0.1, 0.0, 0.1)
    for name in KITS:
        assert load_source(None, name).kit == default_design().kit


def test_kit_keys_round_trip_and_machining_ignores_them(tmp_path):
    """The [kit] keys are written into the design file and read back; they change nothing the
    solver or the part plans compute (a design for machining ignores them)."""
    template = load_source(None, "kit-nema17")
    design = template.with_values({f"kit.{k}": v for k, v in KIT_CHANGED.items()})
    path = tmp_path / "kit.toml"
    path.write_text(design.to_toml())
    assert "[kit]" in path.read_text() and load_design(path) == design
    settings = kit_settings(load_design(path), (0.05,))
    assert {k: getattr(settings, k) for k in KIT_CHANGED} == KIT_CHANGED and settings.compensations == (0.05,)
    a, b = solve(template), solve(design)
    assert np.array_equal(a.flexspline_tooth_xy(), b.flexspline_tooth_xy())
    assert np.array_equal(a.cs_outline, b.cs_outline)
    assert {k: v for k, v in a.to_dict().items() if k != "design"} == \
        {k: v for k, v in b.to_dict().items() if k != "design"}


@pytest.mark.parametrize("thickness", [3.0, 6.5, 10.0])
def test_housing_plate_and_collar_follow_the_design(thickness):
    """kit.housing_thickness is the motor plate, and over its whole range the NEMA 17's screws
    reach 2 mm or more into the motor's threaded holes without bottoming out; the coupling's
    collar is at least kit.collar_length long."""
    d = load_source(None, "kit-nema17").with_values({"kit.housing_thickness": thickness,
                                                     "kit.collar_length": 12.0})
    plan = plan_kit(solve(d))
    stack = plan.stack
    assert stack.plate_top - stack.plate_bottom == pytest.approx(thickness, abs=1e-9)
    assert stack.plate_bottom == pytest.approx(stack.cam_top + 12.0, abs=1e-9)     # the collar decides
    screws = next(s for s in stack.screws if s.part == "motor screws")
    assert 2.0 <= screws.length - thickness <= plan.wave_generator.coupling.motor.tapped_depth


def test_sleeve_limits_choose_the_bearing():
    """kit.min_sleeve = 0.9 mm rules out the 61809 (a 0.84 mm sleeve in the 59.68 mm flexspline
    bore of kit-nema17); the 6709 (D 55 mm, ISO 15) on a 2.34 mm sleeve is taken instead."""
    d = load_source(None, "kit-nema17")
    bore = 2 * d.flexspline.inner_radius
    assert 0.5 * (bore - ISO_15["61809"][1]) < 0.9
    plan = plan_kit(solve(d.with_values({"kit.min_sleeve": 0.9})))
    choice = plan.wave_generator.choice
    assert choice.bearing.designation == "6709"
    assert choice.sleeve == pytest.approx(0.5 * (bore - ISO_15["6709"][1]), abs=1e-9)


def shell_pieces(mesh, radius: float, z: float) -> int:
    """How many pieces of ``mesh`` a thin cylindrical shell of ``radius`` at height ``z`` cuts."""
    shell = (m3.Manifold.cylinder(0.2, radius + 0.01, radius + 0.01, 2000)
             - m3.Manifold.cylinder(0.2, radius - 0.01, radius - 0.01, 2000))
    return len((mesh ^ shell.translate((0.0, 0.0, z - 0.1))).decompose())


def test_larger_bed_builds_with_the_designs_settings(tmp_path, capsys, monkeypatch):
    """A kit wider than the former 220 mm bed (circular spline 230 mm) is refused on the default
    bed, naming kit.bed_x, and builds on a 300 x 280 mm bed; its coupons have the design's height
    and teeth (3 flexspline teeth, 3 circular-spline spaces between 4 pieces of teeth, at mid
    working depth), and ASSEMBLY.md states its nozzle and layer height.  (The fit report, two
    thirds of the build's time and not what is tested here, is stood in.)"""
    monkeypatch.setattr("hdcad.kit.build.fit_report", lambda plan, printed: None)
    monkeypatch.setattr("hdcad.kit.build.fit_markdown", lambda report: "stood in\n")
    wide = load_source(None, "kit-nema17").with_values({"circular_spline.outer_diameter": 230.0})
    path, out = tmp_path / "kit.toml", tmp_path / "out"
    path.write_text(wide.to_toml())
    assert main(["build", str(path), "--kit", "-o", str(out), "--no-plots"]) == 2
    assert capsys.readouterr().err.startswith("hdcad: error: kit.bed_x = 220 mm: ") and not out.exists()
    changed = {f"kit.{k}": v for k, v in KIT_CHANGED.items() if k not in ("min_sleeve", "max_sleeve")}
    path.write_text(wide.with_values(changed).to_toml())
    assert main(["build", str(path), "--kit", "-o", str(out), "--no-plots"]) == 0
    lo, hi = trimesh.load(out / "circular_spline.stl", force="mesh").bounds
    assert 220.0 < hi[0] - lo[0] <= 230.0 + 1e-6
    assert "nozzle 0.6 mm, layer height 0.3 mm" in (out / "ASSEMBLY.md").read_text()
    coupons = sorted(out.glob("coupon_*.stl"))
    assert len(coupons) == 15
    for file in coupons:
        lo, hi = trimesh.load(file, force="mesh").bounds
        assert hi[2] - lo[2] == pytest.approx(3.0, abs=1e-6), file.name
    plan = plan_kit(solve(load_design(path)))
    meshes = fit_coupons(plan.geometry, plan.wave_generator, 0.1, plan.settings, 0.005)
    for kind, pieces in (("flexspline", 3), ("circular spline", 4)):
        part = plan.geometry.flexspline if kind == "flexspline" else plan.geometry.circular_spline
        mid = 0.5 * (part.root_radius + part.tip_radius)
        assert shell_pieces(meshes[coupon_name(kind, 0.0)], mid, 1.5) == pieces, kind


@pytest.mark.parametrize("line, key, phrase", [
    ("nozzle = -0.4", "kit.nozzle", "[0.1, 2] mm"),
    ("min_sleeve = 3.0", "kit.min_sleeve", "less than kit.max_sleeve = 3 mm"),
    ("min_sleeve = 1.5\nmax_sleeve = 1.2", "kit.min_sleeve", "less than kit.max_sleeve = 1.2 mm"),
    ("min_sleeve = 0.3", "kit.min_sleeve", "kit.nozzle = 0.4 mm"),
    ("layer_height = 0.5", "kit.layer_height", "kit.nozzle = 0.4 mm"),
    ("coupon_teeth = 2.5", "kit.coupon_teeth", "whole number"),
    ("bed_x = 10", "kit.bed_x", "[20, 2000] mm"),
    ("housing_thickness = 12", "kit.housing_thickness", "[3, 10] mm"),
    ("bed = 200", "kit.bed", "unknown key"),
])
def test_bad_kit_values_are_one_line(tmp_path, capsys, line, key, phrase):
    """Every design is checked, with or without --kit: a bad [kit] value is one line, exit 2."""
    path = tmp_path / "design.toml"
    path.write_text(f"[kit]\n{line}\n")
    for argv in (["build", str(path), "--kit"], ["solve", str(path)]):
        out = tmp_path / "out"
        assert main([*argv, "-o", str(out), "--no-plots"]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and names_key(err[0], key) and phrase in err[0], err
        assert not out.exists()
