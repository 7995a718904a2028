"""The workbench's plain-Python modules, without FreeCAD: the design-key <-> property mapping, the
names as FreeCAD's property editor shows them, the result and resolved-value texts, the warnings.
Expected values come from the design resolver's typed parameters, FreeCAD's own behaviour as seen
in its GUI (tests/test_freecad.py checks the same rule there), or hand-made solutions."""

import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "freecad_workbench"))

from hdcad.design import default_design, design_from_dict  # noqa: E402
from hdcad.design.schema import PROFILES, schema  # noqa: E402
from hdcad.design.templates import load_source  # noqa: E402
from hdcad.solver.solve import solve  # noqa: E402
from hdcad_workbench import properties as props  # noqa: E402
from hdcad_workbench import results  # noqa: E402
from hdcad_workbench.design_warnings import JUNCTION_JUMP_LIMIT_DEG, design_warnings  # noqa: E402


class FakeObject:
    """Just enough of a FreeCAD object: named properties with types, groups and plain values."""

    def __init__(self):
        self.PropertiesList = []
        self.types, self.groups, self.modes = {}, {}, {}

    def addProperty(self, kind, name, group, tip, *mode):
        self.PropertiesList.append(name)
        self.types[name], self.groups[name] = kind, group
        if kind == "App::PropertyMap":
            setattr(self, name, {})

    def setDocumentationOfProperty(self, name, text):
        pass

    def setEditorMode(self, name, mode):
        self.modes[name] = mode

    def getTypeIdOfProperty(self, name):
        return self.types[name]

    def getGroupOfProperty(self, name):
        return self.groups[name]

    def setGroupOfProperty(self, name, group):
        self.groups[name] = group

    def getPropertyByName(self, name):
        return getattr(self, name)

    def removeProperty(self, name):
        self.PropertiesList.remove(name)
        delattr(self, name)


@pytest.mark.parametrize("profile", PROFILES)
def test_every_key_has_one_unique_property(profile):
    specs = props.specs(profile)
    keys = {(t, k) for t, ks in schema(profile).items() for k in ks}
    assert {(s.table, s.key) for s in specs} == keys
    names = [s.name for s in specs] + [s.resolved_name for s in specs if s.resolved]
    assert len(names) == len(set(names)), "two keys share a property name"
    assert all(n[0].isupper() and n.isidentifier() for n in names)


def test_units():
    by_key = {s.dotted: s for s in props.specs("double-circular-arc-offsets")}
    assert by_key["gear.module"].type == "App::PropertyDistance"
    assert by_key["flexspline.tooth.r1"].type == "App::PropertyDistance"          # mm in the offsets form
    assert by_key["wave_generator.w0_coeff"].type == "App::PropertyFloat"
    assert by_key["wave_generator.roller_angle_deg"].type == "App::PropertyAngle"
    assert by_key["gear.z_flex"].type == "App::PropertyInteger"
    assert by_key["wave_generator.type"].type == "App::PropertyEnumeration"
    dca = {s.dotted: s for s in props.specs()}
    assert dca["flexspline.tooth.rho_a"].type == "App::PropertyFloat"             # coefficient
    assert dca["flexspline.tooth.zeta_deg"].type == "App::PropertyAngle"


def test_kit_keys_are_printing_properties():
    """The printed kit's [kit] table: lengths in mm and a count, in the Printing group, named
    there in messages (a kit refused on the bed names the bed's property)."""
    by_key = {s.dotted: s for s in props.specs()}
    kit = [s for s in by_key.values() if s.table == "kit"]
    assert len(kit) == len(schema()["kit"]) and {s.group for s in kit} == {"6 Printing"}
    assert by_key["kit.bed_x"].type == by_key["kit.nozzle"].type == "App::PropertyDistance"
    assert by_key["kit.coupon_teeth"].type == "App::PropertyInteger"
    assert not any(s.resolved for s in kit)
    assert props.label_of("kit.bed_x", "involute") == "Printing > Bed X [kit.bed_x]"
    assert props.editor_text("see kit.min_sleeve", "double-circular-arc") == \
        "see Printing > Min Sleeve [kit.min_sleeve]"


def test_display_names_follow_freecads_rule():
    """As FreeCAD 0.20's property editor shows them (seen in its GUI): a space before a capital
    that follows a non-capital, none inside a run of capitals."""
    assert props.display_name("CircularSplineTeeth") == "Circular Spline Teeth"
    assert props.display_name("PrintXYCompensation") == "Print XYCompensation"
    assert props.display_name("3-D printing") == "3- D printing"
    assert props.display_name("SizeCompensationXY") == "Size Compensation XY"


def test_groups_sort_in_a_designers_order():
    """FreeCAD sorts groups by name: the numbered groups come out as a designer works, each
    resolved group right after its own, FreeCAD's "Base" last."""
    groups = {s.group for p in PROFILES for s in props.specs(p)}
    groups |= {props.resolved_group(s.group) for p in PROFILES for s in props.specs(p) if s.resolved}
    groups |= {props.RESULTS_GROUP, props.SIMULATION_GROUP, "Base"}
    titles = [props.group_title(g) for g in sorted(groups)]
    assert titles == ["Gear", "Flexspline tooth", "Wave generator", "resolved", "Flexspline body",
                      "resolved", "Circular spline", "resolved", "Printing", "Results", "Simulation",
                      "Export and solver", "Base"]
    assert props.resolved_group("4 Flexspline body") == "4 resolved"


def test_messages_name_properties_as_the_editor_shows_them():
    text = props.editor_text("= 161: z_circ - z_flex = 1 must be even", "double-circular-arc", "gear")
    assert text == "= 161: Circular Spline Teeth [z_circ] - Flexspline Teeth [z_flex] = 1 must be even"
    text = props.editor_text("(0.9 mm = 2 ds_coeff m); see flexspline.face_width", "double-circular-arc",
                             "flexspline")
    assert "2 Neutral Line [ds_coeff] m" in text
    assert "Flexspline body > Face Width [flexspline.face_width]" in text
    # a bare key two tables share is read in the table of the refused key
    assert props.editor_text("face_width", "double-circular-arc", "circular_spline") == "Width [face_width]"
    assert props.label_of("circular_spline.face_width", "involute") == \
        "Circular spline > Width [circular_spline.face_width]"


def test_round_trip_through_properties():
    obj = FakeObject()
    props.add_properties(obj, "double-circular-arc")
    assert design_from_dict(props.design_dict(obj)).values == default_design().values
    assert all(obj.modes[s.resolved_name] == 1 for s in props.specs() if s.resolved)     # read only
    target = design_from_dict({"flexspline": {"tooth": {"profile": "involute", "pressure_angle_deg": 25.0}},
                               "gear": {"module": 0.8}})
    props.set_from_design(obj, target)
    assert "PressureAngle" in obj.PropertiesList and "Inclination" not in obj.PropertiesList
    assert design_from_dict(props.design_dict(obj)).values == target.values


def test_a_profile_that_comes_back_brings_its_values_back():
    obj = FakeObject()
    props.add_properties(obj, "double-circular-arc")
    obj.ConvexRadius, obj.Thickness = 1.3, 1.2                         # tuned DCA values
    props.swap_tooth_properties(obj, "involute", "double-circular-arc")
    obj.ToothProfile = "involute"
    assert obj.Thickness == pytest.approx(1.5708)                     # the involute default
    obj.Thickness = 1.6
    props.swap_tooth_properties(obj, "double-circular-arc-offsets", "involute")
    assert obj.getTypeIdOfProperty("Addendum") == "App::PropertyDistance"     # mm in this form
    props.swap_tooth_properties(obj, "double-circular-arc", "double-circular-arc-offsets")
    assert (obj.ConvexRadius, obj.Thickness) == (pytest.approx(1.3), pytest.approx(1.2))
    props.swap_tooth_properties(obj, "involute", "double-circular-arc")
    assert obj.Thickness == pytest.approx(1.6)


def test_documents_with_earlier_names_are_migrated():
    obj = FakeObject()
    props.add_properties(obj, "double-circular-arc")
    for new, old, value in (("Inclination", "TangentInclination", 11.0),
                            ("Width", "CircularSplineFaceWidth", 9.0)):
        obj.removeProperty(new)
        obj.addProperty("App::PropertyFloat", old, "old group", "")
        setattr(obj, old, value)
    obj.setGroupOfProperty("Module", "Gear")
    renamed = props.migrate(obj, "double-circular-arc")
    assert sorted(renamed) == ["CircularSplineFaceWidth", "TangentInclination"]
    assert (obj.Inclination, obj.Width) == (11.0, 9.0)
    assert obj.getGroupOfProperty("Module") == "1 Gear"
    assert "TangentInclination" not in obj.PropertiesList


def _zone(start, end):
    return SimpleNamespace(phi_start_deg=start, phi_end_deg=end)


def test_result_texts_say_na_where_a_value_does_not_exist():
    design = default_design()
    one_zone = SimpleNamespace(design=design, zones={"engagement": _zone(-0.25, 10.5), "ingression": None},
                               gap_deg=float("nan"), union_width_deg=10.75, teeth_in_contact=12.345,
                               junction_angle_jump_deg=1.5)
    t = results.result_texts(one_zone)
    assert t["ZoneGap"] == "n/a (no ingression zone)" and t["IngressionZone"] == "none"
    assert t["EngagementZone"] == "-0.25 .. 10.50 deg" and t["TeethInContact"] == "12.35"
    involute_cs = SimpleNamespace(**{**vars(one_zone), "design": design_from_dict(
        {"circular_spline": {"profile": "involute"}})})
    assert results.result_texts(involute_cs)["JunctionJump"] == "n/a (involute circular spline)"


RING_ROLLERS_INVOLUTE = {"flexspline": {"style": "ring"}, "wave_generator": {"type": "two-roller"},
                         "circular_spline": {"profile": "involute", "bolt_count": 0}}


@pytest.mark.parametrize("changes", [{}, {"flexspline": {"style": "hat", "face_width": 11.0}},
                                     RING_ROLLERS_INVOLUTE])
def test_resolved_texts_are_the_designs_values(changes):
    design = design_from_dict(changes)
    sol = SimpleNamespace(design=design)
    texts = {s.dotted: results.resolved_text(sol, s) for s in props.specs() if s.resolved
             and s.dotted != "circular_spline.space_width_coeff"}
    fs, wg, cs = design.flexspline, design.wave_generator, design.circular_spline
    given = changes.get("flexspline", {}).get("face_width")
    assert texts["flexspline.face_width"] == f"{fs.face_width:g} mm" + ("" if given else " (auto)")
    outer = float(texts["circular_spline.outer_diameter"].split()[0])
    assert outer == pytest.approx(cs.outer_diameter, abs=5e-4)
    assert texts["circular_spline.outer_diameter"].endswith(" mm (auto)")
    if fs.style == "ring":
        assert texts["flexspline.wall_thickness"] == "n/a (ring body)"
        assert texts["wave_generator.bearing_thickness"] == "n/a (roller wave generator)"
        assert texts["circular_spline.bolt_diameter"] == "n/a (no bolts)"
        assert texts["wave_generator.roller_diameter"] == f"{wg.roller_diameter:g} mm (auto)"
    elif fs.style == "hat":
        assert texts["flexspline.boss_diameter"] == "n/a (hat body)"
        assert texts["flexspline.flange_diameter"] == f"{fs.flange_diameter:g} mm (auto)"
    else:
        assert texts["flexspline.flange_diameter"] == "n/a (cup body)"
        assert texts["wave_generator.roller_diameter"] == "n/a (cam wave generator)"


def test_resolved_space_width_of_an_involute_circular_spline():
    from hdcad.checks.common import fs_thickness_coeff
    sol = solve(design_from_dict({"circular_spline": {"profile": "involute"}}))
    spec = next(s for s in props.specs() if s.dotted == "circular_spline.space_width_coeff")
    assert results.resolved_text(sol, spec) == results.number(fs_thickness_coeff(sol) + 0.04) + " (auto)"


def test_warnings_for_a_junction_corner_and_thin_parts():
    assert design_warnings(solve(default_design())) == []
    printable = solve(load_source(template="printable-m1-ratio30"))
    assert printable.junction_angle_jump_deg > JUNCTION_JUMP_LIMIT_DEG
    [jump] = design_warnings(printable)
    assert f"{printable.junction_angle_jump_deg:.1f} deg" in jump
    assert "Circular spline > Junction Blend [circular_spline.junction_blend_coeff]" in jump
    thin = design_warnings(solve(design_from_dict({"flexspline": {"face_width": 0.01}})))
    assert len(thin) == 2
    assert thin[0].startswith("Flexspline body > Face Width [flexspline.face_width]: the flexspline teeth "
                              "measure 0.01 mm")
    assert thin[1].startswith("Circular spline > Width [circular_spline.face_width]")


# --- the deformed flexspline's curves (numpy, hdcad.geometry.deformed_rim) -------------------------
@pytest.fixture(scope="module")
def solved_default():
    from hdcad.geometry.parts import part_geometry
    sol = solve(default_design())
    return sol, part_geometry(sol)


@pytest.mark.parametrize("angle", [0.0, 13.0, 90.0])
def test_deformed_outline_closes_with_the_teeth_on_their_poses(solved_default, angle):
    """Consecutive pieces share their end points (no gaps, no micro-edges); above the depth the
    circular spline reaches every point is where the CS-frame poses of the interference check
    (deformed_teeth_array, another code path) put it."""
    import math

    import numpy as np

    from hdcad.geometry.deformed_rim import deformed_outline, rigid_depth_radius
    from hdcad.geometry.outlines import deformed_teeth_array
    sol, g = solved_default
    fs = g.flexspline
    out = deformed_outline(sol, fs, angle)
    assert len(out) == fs.teeth * len(fs.pitch_pieces)
    assert all(np.array_equal(a[-1], b[0]) for a, b in zip(out, out[1:] + out[:1], strict=True))
    shortest = min(float(np.hypot(*np.diff(p, axis=0).T).min()) for p in out)
    assert shortest > 1e-3 * sol.design.module
    pitch = np.vstack(fs.pitch_pieces)
    rigid = np.hypot(pitch[:, 0], pitch[:, 1]) >= rigid_depth_radius(sol)
    ref = deformed_teeth_array(sol, math.radians(angle) * sol.design.z2 / sol.design.z1,
                               pitch[rigid] - np.array([0.0, sol.profile.r_m]))
    n = len(fs.pitch_pieces)
    mine = np.array([np.vstack(out[k * n:(k + 1) * n])[rigid] for k in range(fs.teeth)])
    assert np.abs(mine - ref).max() < 1e-9


def test_deformed_bore_is_the_bearing_turned(solved_default):
    """The bore is the bearing's outer race turned with the wave generator: on the major axis at
    r_in + w0 (the precise model puts the neutral line at r_m + w0 there), the race's points turned
    counter-clockwise."""
    import math

    import numpy as np

    from hdcad.geometry.deformed_rim import deformed_bore
    sol, g = solved_default
    race = g.wave_generator.bearing_outer
    for angle in (0.0, 30.0):
        bore = deformed_bore(sol, g.wave_generator, angle)
        a = math.radians(angle)
        turned = race @ np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
        assert np.abs(bore.points - turned).max() < 1e-12
        r = np.hypot(*bore.points.T)
        assert r.max() == pytest.approx(sol.design.flexspline.inner_radius + sol.design.w0, abs=1e-6)
        ring = bore.round_points(10.0)                       # the same material points, undeformed
        assert np.hypot(*ring.T) == pytest.approx(10.0)
        assert np.arctan2(ring[0, 0], ring[0, 1]) == pytest.approx(-a)
