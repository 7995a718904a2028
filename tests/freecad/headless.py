"""Run by tests/test_freecad.py inside ``freecadcmd`` (FreeCAD's own Python, numpy 1.24):
exercises the workbench's document objects and writes what it saw as JSON to $HD_RESULT.  Each
step records its own error (res["errors"]), so that one failure does not hide the others."""
import contextlib
import json
import math
import os
import sys
import tempfile
import time
import traceback

import FreeCAD as App
import numpy
import Part
import scipy

res = {"python": sys.version, "errors": {}, "numpy": numpy.__version__, "scipy": scipy.__version__}


@contextlib.contextmanager
def step(name):
    t = time.perf_counter()
    try:
        yield
    except Exception:
        res["errors"][name] = traceback.format_exc()
    res.setdefault("step_s", {})[name] = round(time.perf_counter() - t, 1)


def vol(obj):
    return float(obj.Shape.Volume)


def solids(obj):
    return [float(s.Volume) for s in obj.Shape.Solids]


def full_circle_faces(shape, z0, z1):
    """Faces of ``shape`` spanning ``z0..z1`` that go all round the axis (bores, races)."""
    return [f for f in shape.Faces if abs(f.BoundBox.ZMin - z0) < 1e-6 and abs(f.BoundBox.ZMax - z1) < 1e-6
            and f.BoundBox.XLength > 10 and f.BoundBox.YLength > 10]


def face_samples(face, n=36):
    u0, u1, v0, v1 = face.ParameterRange
    return [face.valueAt(u0 + (u1 - u0) * (i + 0.5) / n, v0 + (v1 - v0) * j / 2)
            for i in range(n) for j in range(3)]


def bore_radii(fs_shape, g):
    """Largest and smallest radius (mm) of the flexspline's bore, sampled round it."""
    f0, f1 = g.flexspline.teeth_z
    bore = min(full_circle_faces(fs_shape, f0, f1), key=lambda f: f.BoundBox.DiagonalLength)
    u0, u1, v0, v1 = bore.ParameterRange
    radii = [math.hypot(p.x, p.y) for p in (bore.valueAt(u0 + (u1 - u0) * i / 2000, 0.5 * (v0 + v1))
                                            for i in range(2000))]
    return [max(radii), min(radii)]


def bore_to_bearing(fs_shape, wg_shape, g):
    """Largest distance (mm) from the flexspline's bore to the bearing's outer race and back,
    where they overlap axially (the race is the larger full-circle face of the WG's compound)."""
    f0, f1 = g.flexspline.teeth_z
    z0, z1 = g.wave_generator.teeth_z
    bore = min(full_circle_faces(fs_shape, f0, f1), key=lambda f: f.BoundBox.DiagonalLength)
    race = max(full_circle_faces(wg_shape, z0, z1), key=lambda f: f.BoundBox.DiagonalLength)
    one = max(bore.distToShape(Part.Vertex(p))[0] for p in face_samples(race) if f0 <= p.z <= f1)
    other = max(race.distToShape(Part.Vertex(p))[0] for p in face_samples(bore) if z0 <= p.z <= z1)
    return max(one, other)


def teeth_to_kinematics(fs_shape, sol, g, angle_deg, teeth=(0, 1, 80, 121, 159)):
    """Largest distance (mm) from tooth points placed by the kinematics (an independent path:
    ``deformed_teeth_array``, the CS-frame poses the interference check uses) to the edges of
    the deformed flexspline's open end face.  The points are the plan's own tooth points on the
    top land and on the flanks above the depth the circular spline reaches (they move rigidly)."""
    from hdcad.geometry.deformed_rim import rigid_depth_radius
    from hdcad.geometry.outlines import deformed_teeth_array
    fs = g.flexspline
    pts = numpy.vstack(fs.pitch_pieces)
    keep = numpy.hypot(pts[:, 0], pts[:, 1]) > rigid_depth_radius(sol) + 0.02 * sol.design.module
    local = pts[keep] - numpy.array([0.0, sol.profile.r_m])
    phi0 = math.radians(angle_deg) * sol.design.z2 / sol.design.z1
    placed = deformed_teeth_array(sol, phi0, local, teeth=[k % fs.teeth for k in teeth])
    top = [f for f in fs_shape.Faces if abs(f.BoundBox.ZMin - fs.teeth_z[1]) < 1e-9
           and abs(f.BoundBox.ZMax - fs.teeth_z[1]) < 1e-9][0]
    edges = [(e, e.BoundBox) for e in top.OuterWire.Edges]
    z = fs.teeth_z[1]
    worst = 0.0
    for tooth in placed:
        x0, y0 = tooth.min(axis=0) - 0.5
        x1, y1 = tooth.max(axis=0) + 0.5
        near = Part.Compound([e for e, bb in edges if bb.XMax > x0 and bb.XMin < x1
                              and bb.YMax > y0 and bb.YMin < y1])
        for x, y in tooth[::2]:
            worst = max(worst, near.distToShape(Part.Vertex(App.Vector(float(x), float(y), z)))[0])
    return worst


try:
    from hdcad.design import design_from_dict, load_design
    from hdcad.design.templates import load_source
    from hdcad.geometry.parts import part_geometry
    from hdcad_workbench import features as F
    from hdcad_workbench import part_builder as fp
    from hdcad_workbench import sets as S
    from hdcad_workbench.deformed_builder import deformed_flexspline_solid
except Exception:
    res["errors"]["import"] = traceback.format_exc()

with step("create"):
    doc = App.newDocument("headless")
    t = time.perf_counter()
    objs = S.make_set(doc)
    res["create_s"] = time.perf_counter() - t
    d = objs["design"]
    res["types"] = {k: o.TypeId for k, o in objs.items()}
    res["valid"] = {k: o.Shape.isValid() for k, o in objs.items() if k != "design"}
    res["volumes"] = {k: solids(o) for k, o in objs.items() if k != "design"}
    res["status"] = d.Status
    res["zones"] = [d.EngagementZone, d.IngressionZone, d.ZoneGap, d.TeethInContact, d.JunctionJump]
    grouped = ("Module", "FlexsplineTeeth", "Inclination", "Deformation",
               "Kinematics", "BodyStyle", "FaceWidth", "RootClearance", "Width",
               "FaceWidthResolved", "Status", "WaveGeneratorAngle", "ChordalTolerance")
    res["groups"] = {p: d.getGroupOfProperty(p) for p in grouped}
    res["type_of"] = {p: d.getTypeIdOfProperty(p) for p in ("Module", "Inclination", "FlexsplineTeeth",
                                                            "Addendum", "Type")}
    res["tooltip_zeta"] = d.getDocumentationOfProperty("Inclination")
    res["resolved"] = {n: getattr(d, n) for n in d.PropertiesList if n.endswith("Resolved")}
    res["read_only_resolved"] = all(d.getEditorMode(n) == ["ReadOnly"] for n in res["resolved"])

with step("property change"):
    cs_before = vol(objs["circular spline"])
    t = time.perf_counter()
    d.Inclination = 10.3
    doc.recompute()
    res["recompute_s"] = time.perf_counter() - t
    res["after_change"] = {"zone": d.EngagementZone, "cs_volume": vol(objs["circular spline"]),
                           "cs_before": cs_before, "valid": objs["circular spline"].Shape.isValid(),
                           "status": d.Status}

with step("invalid"):
    kept = {k: vol(o) for k, o in objs.items() if k != "design"}
    d.CircularSplineTeeth = 161
    doc.recompute()
    res["invalid"] = {"status": d.Status, "messages": list(d.Messages), "state": list(d.State),
                      "valid": d.isValid(), "error": d.getStatusString(),
                      "zone": d.EngagementZone, "face_width": d.FaceWidthResolved,
                      "parts_state": [list(o.State) for k, o in objs.items() if k != "design"],
                      "kept": kept == {k: vol(o) for k, o in objs.items() if k != "design"}}
    d.CircularSplineTeeth = 162
    doc.recompute()
    res["invalid"]["after_fix"] = [d.Status, list(d.State), d.FaceWidthResolved]
    d.WallThickness = 5.0                        # caught by the body checks, with key names inside
    doc.recompute()
    res["invalid_wall"] = list(d.Messages)
    d.WallThickness = 0.0
    doc.recompute()

with step("warnings"):
    d.FaceWidth = 0.01
    doc.recompute()
    res["thin"] = [d.Status, list(d.Messages), d.WidthResolved]
    d.FaceWidth = 0.0
    doc.recompute()
    res["thin_after"] = [d.Status, list(d.Messages)]

with step("second set"):
    second = S.make_set(doc)
    first_right = max(o.Shape.BoundBox.XMax for k, o in objs.items() if k != "design")
    res["second_set"] = {"first_right": first_right,
                         "second_left": min(o.Shape.BoundBox.XMin for k, o in second.items()
                                            if k != "design"),
                         "placements": [list(o.Placement.Base) for k, o in second.items() if k != "design"]}
    for o in reversed(list(second.values())):
        doc.removeObject(o.Name)

with step("reopen"):
    path = os.path.join(tempfile.mkdtemp(), "hd.FCStd")
    doc.saveAs(path)
    App.closeDocument(doc.Name)
    doc = App.openDocument(path)
    d = doc.getObject("HarmonicDrive")
    res["reopened"] = {"objects": [o.Name for o in doc.Objects], "zeta": float(d.Inclination.Value),
                       "proxy": type(d.Proxy).__name__,
                       "roles": [getattr(o, "Role", "") for o in doc.Objects]}
    for o in doc.Objects:
        o.touch()
    t = time.perf_counter()
    doc.recompute()
    res["reopened"]["recompute_s"] = time.perf_counter() - t
    res["reopened"]["valid"] = [o.Shape.isValid() for o in doc.Objects
                                if hasattr(o, "Shape") and o.Name != "HarmonicDrive"]
    res["reopened"]["cs_volume"] = vol(doc.getObject("CircularSpline"))
    d.FaceWidth = 11.0
    doc.recompute()
    res["reopened"]["fs_volume_after_face_change"] = vol(doc.getObject("Flexspline"))
    d.FaceWidth = 0.0
    doc.recompute()

with step("wave generator turns"):
    wg = doc.getObject("WaveGenerator")
    d.WaveGeneratorAngle = 0.0
    doc.recompute()
    bb0 = wg.Shape.BoundBox
    d.WaveGeneratorAngle = 90.0
    doc.recompute()
    bb90 = wg.Shape.BoundBox
    res["wg_turn"] = {"x0": bb0.XLength, "y0": bb0.YLength, "x90": bb90.XLength, "y90": bb90.YLength,
                      "placement_angle": float(wg.Placement.Rotation.Angle)}

with step("prismatic teeth"):
    # the steps from here on test the document's mechanics (undo, the deformed view, profile
    # swaps), not the coned rim (tests/test_freecad_coned.py): the design tooth along the face
    # builds in a fraction of the time
    d.FaceTeeth = "prismatic"
    doc.recompute()
    res["prismatic_status"] = d.Status

with step("undo"):
    fs_obj = doc.getObject("Flexspline")
    doc.UndoMode = 1
    fs_before = vol(fs_obj)
    doc.openTransaction("face width")
    d.FaceWidth = 9.0
    doc.commitTransaction()
    doc.recompute()
    fs_changed = vol(fs_obj)
    doc.undo()
    doc.recompute()
    res["undo"] = {"before": fs_before, "changed": fs_changed, "after_undo": vol(fs_obj),
                   "face": float(d.FaceWidth.Value)}

with step("deformed sweep"):
    # the deformed flexspline of the document at a sweep of angles: one valid solid, every face
    # meshes, the bore on the bearing, the teeth where the kinematics put them
    fs_obj = doc.getObject("Flexspline")
    wg = doc.getObject("WaveGenerator")
    fs_obj.ShowDeformed = True
    sweep = {}
    for angle in (0.0, 7.0, 10.0, 30.0, 45.0, 90.0, 137.3):
        d.WaveGeneratorAngle = angle
        doc.recompute()
        sol, g = d.Proxy.state(d)
        shape = fs_obj.Shape
        facets = [len(f.tessellate(0.1)[1]) for f in shape.Faces]
        sweep[str(angle)] = {"valid": shape.isValid(), "solids": len(shape.Solids),
                             "faces_without_facets": sum(1 for n in facets if n == 0),
                             "bore_gap": bore_to_bearing(shape, wg.Shape, g),
                             "teeth_gap": teeth_to_kinematics(shape, sol, g, angle),
                             "bore_radii": bore_radii(shape, g),
                             "volume": float(shape.Volume), "zmin": shape.BoundBox.ZMin,
                             "state": list(fs_obj.State)}
    res["deformed"] = sweep
    res["bore_on_major_axis"] = sol.design.flexspline.inner_radius + sol.design.w0
    fs_obj.ShowDeformed = False
    doc.recompute()
    res["undeformed_volume"] = fp.flexspline_solid(g.flexspline).Volume    # the design tooth, as deformed

with step("deformed styles"):
    styles = {}
    for style, wg_type in (("hat", "cosine"), ("ring", "elliptical-cam"), ("cup", "two-roller")):
        s_sol, s_g = F.solved(design_from_dict({"flexspline": {"style": style},
                                                "wave_generator": {"type": wg_type}}))
        undeformed = fp.flexspline_solid(s_g.flexspline)
        out = {"undeformed": float(undeformed.Volume)}
        for angle in (10.0, 90.0):
            shape = deformed_flexspline_solid(s_sol, s_g, angle)
            facets = [len(f.tessellate(0.1)[1]) for f in shape.Faces]
            out[str(angle)] = {"valid": shape.isValid(), "solids": len(shape.Solids),
                               "faces_without_facets": sum(1 for n in facets if n == 0),
                               "volume": float(shape.Volume)}
            if s_g.wave_generator.bearing_outer is not None:
                bearing = F.turned(fp.wave_generator_solids(s_g.wave_generator)["bearing"], angle)
                out[str(angle)]["bore_gap"] = bore_to_bearing(shape, bearing, s_g)
        styles[f"{style}/{wg_type}"] = out
    res["deformed_styles"] = styles

with step("meshing with the circular spline"):
    # FreeCAD's own 2-D boolean of the deformed flexspline's open-end face (wave generator at
    # 0.6 deg) with the circular spline's: conjugate teeth only touch; 20 % more deformation cuts in
    import copy

    from hdcad.solver.solve import solve
    ring_sol = solve(design_from_dict({"flexspline": {"style": "ring"}}))
    ring_g = part_geometry(ring_sol)
    cs_face = fp.planar_face(fp.circle_wire(ring_g.circular_spline.outer_radius),
                             [fp.toothed_wire(ring_g.circular_spline.pitch_pieces, ring_g.z2)])
    big = copy.copy(ring_sol)
    big.kinematics = solve(ring_sol.design.with_values({"wave_generator.w0_coeff": 1.2})).kinematics
    over = {}
    for name, s_ in (("on_design", ring_sol), ("w0_plus_20", big)):
        solid = deformed_flexspline_solid(s_, ring_g, 0.6)
        top = [f for f in solid.Faces if abs(f.BoundBox.ZMax - ring_g.flexspline.teeth_z[1]) < 1e-9
               and abs(f.BoundBox.ZMin - ring_g.flexspline.teeth_z[1]) < 1e-9][0]
        top.translate(App.Vector(0, 0, -ring_g.flexspline.teeth_z[1]))
        over[name] = float(fp.planar_face(top.OuterWire).common(cs_face).Area)
    res["overlap_mm2"] = over

with step("profile swap"):
    d.ConvexRadius = 1.25          # a tuned DCA value
    d.ToothProfile = "involute"
    doc.recompute()
    inv = {"has_pressure": "PressureAngle" in d.PropertiesList,
           "has_zeta": "Inclination" in d.PropertiesList,
           "thickness": float(d.Thickness), "status": d.Status,
           "valid": doc.getObject("CircularSpline").Shape.isValid()}
    d.Thickness = 1.6                   # a tuned involute value
    d.ToothProfile = "double-circular-arc"
    doc.recompute()
    inv["dca_back"] = [float(d.ConvexRadius), float(d.Thickness), d.Status]
    d.ToothProfile = "involute"
    doc.recompute()
    inv["involute_back"] = float(d.Thickness)
    res["involute"] = inv

with step("template"):
    tpl = load_source(template="printable-m1-ratio30")
    S.apply_design(d, tpl)
    out = os.path.join(tempfile.mkdtemp(), "exported.toml")
    S.export_design(d, out)
    back = load_design(out)
    res["template_roundtrip"] = back.values == tpl.values
    res["template_status"] = [d.Status, list(d.Messages), d.JunctionJump]
    res["template_fs_valid"] = doc.getObject("Flexspline").Shape.isValid()
    try:
        load_source(template="no-such-template")
        res["bad_template"] = "accepted"
    except Exception as exc:
        res["bad_template"] = str(exc)

with step("check and domains"):
    doc2 = App.newDocument("check")
    objs2 = S.make_set(doc2)
    bad, text = S.check_text(objs2["design"], positions=8)
    res["check"] = {"interfering": bad, "text": text}
    dom = S.make_domains(objs2["design"])
    res["domains"] = {k: len(o.Shape.Faces) for k, o in dom.items()}
    res["domains_text"] = S.domains_text(objs2["design"])

with step("rate"):
    # the Rate command's function on the default set: the Report view's lines, hdcad's figures
    # (compared with `hdcad rate` in this venv by the test), the properties it adds, the torque
    # the designer sets (accepted, above ratcheting, negative) and the load-per-tooth plot
    from hdcad.errors import DesignError
    from hdcad_workbench import rating_view as R
    d2 = objs2["design"]
    had = [n for n in (R.TORQUE, R.MATERIAL) if n in d2.PropertiesList]
    told = []
    t = time.perf_counter()
    out = R.report_rating(d2, told.append)
    rating = out.rating.to_dict()
    keep = ("rated_torque", "ratcheting", "stiffness", "lost_motion", "bending", "backlash_arcmin")
    res["rate"] = {"seconds": time.perf_counter() - t, "had_properties": had, "steps": told,
                   "lines": out.lines, "tables_source": out.rating.tables_source,
                   "figures": {k: rating[k] for k in keep},
                   "levels": [{k: v for k, v in lv.items() if k != "loads"} for lv in rating["levels"]],
                   "at_rated": {k: v for k, v in out.at_rated.to_dict().items()},
                   "properties": {n: [d2.getGroupOfProperty(n), d2.getTypeIdOfProperty(n), getattr(d2, n)]
                                  for n in (R.TORQUE, R.MATERIAL)},
                   "materials": list(d2.getEnumerationsOfProperty(R.MATERIAL)),
                   "no_torque": out.at_torque is None and out.torque_error is None}
    d2.RatingTorque = 20.0
    t = time.perf_counter()
    out20 = R.rate_design(d2)
    res["rate"]["torque_20"] = {"seconds": time.perf_counter() - t, "line": out20.lines[-1],
                                "level": out20.at_torque.to_dict()}
    d2.RatingTorque = 1e6
    res["rate"]["above_ratcheting"] = R.rate_design(d2).torque_error
    d2.RatingTorque = -1.0
    try:
        R.rate_design(d2)
        res["rate"]["negative"] = "accepted"
    except DesignError as exc:
        res["rate"]["negative"] = R.error_text(d2, exc)
    d2.RatingTorque = 0.0
    t = time.perf_counter()
    png = R.write_load_plot(d2, out, tempfile.mkdtemp())
    with open(png, "rb") as fh:
        head = fh.read(8)
    res["rate"]["plot"] = {"seconds": time.perf_counter() - t, "png": head == b"\x89PNG\r\n\x1a\n",
                           "bytes": os.path.getsize(png), "can_plot": R.can_plot()}

with step("partdesign body"):
    doc3 = App.newDocument("body")
    body = doc3.addObject("PartDesign::Body", "Body")
    objs3 = S.make_set(doc3, design_from_dict({"flexspline": {"style": "ring"}}), body=body)

    def parent(k, o):
        return o.getParentGeoFeatureGroup().Name if k != "design" and o.getParentGeoFeatureGroup() else None
    res["body"] = {k: [o.TypeId, o.Shape.isValid() if k != "design" else None, parent(k, o)]
                   for k, o in objs3.items()}

with step("base feature"):
    doc4 = App.newDocument("base")
    body4 = doc4.addObject("PartDesign::Body", "Body")
    box = body4.newObject("PartDesign::AdditiveBox", "Box")      # 10 mm cube inside the bore
    doc4.recompute()
    objs4 = S.make_set(doc4, design_from_dict({"flexspline": {"style": "ring"}}), body=body4)
    fs4 = objs4["flexspline"]
    v_with_box = vol(fs4)
    box.Length = 20.0
    doc4.recompute()
    res["base_feature"] = {"base": fs4.BaseFeature.Name if fs4.BaseFeature else None,
                           "with_box": v_with_box, "with_longer_box": vol(fs4),
                           "ring": vol(objs3["flexspline"]), "valid": fs4.Shape.isValid()}

with step("hat"):
    doc5 = App.newDocument("hat")
    objs5 = S.make_set(doc5, design_from_dict({"flexspline": {"style": "hat"}}))
    res["hat"] = {"valid": objs5["flexspline"].Shape.isValid(), "volume": vol(objs5["flexspline"]),
                  "solids": len(objs5["flexspline"].Shape.Solids)}

with step("earlier version"):
    # a document saved with the property names and typed results of the previous release
    doc6 = App.newDocument("old")
    objs6 = S.make_set(doc6, design_from_dict({"flexspline": {"style": "ring"}}))
    d6 = objs6["design"]
    d6.removeProperty("Width")
    d6.addProperty("App::PropertyDistance", "CircularSplineFaceWidth", "Circular spline", "old")
    d6.CircularSplineFaceWidth = 10.0
    d6.removeProperty("ZoneGap")
    d6.addProperty("App::PropertyAngle", "ZoneGap", "Conjugate solution", "old")
    d6.setGroupOfProperty("Module", "Gear")
    d6.removeProperty("Inclination")
    d6.addProperty("App::PropertyAngle", "TangentInclination", "Flexspline tooth", "old")
    d6.TangentInclination = 11.0
    path6 = os.path.join(tempfile.mkdtemp(), "old.FCStd")
    doc6.saveAs(path6)
    App.closeDocument(doc6.Name)
    doc6 = App.openDocument(path6)
    d6 = doc6.getObject("HarmonicDrive")
    doc6.recompute()
    res["migrated"] = {"width": float(d6.Width.Value), "inclination": float(d6.Inclination.Value),
                       "old_gone": not ({"CircularSplineFaceWidth", "TangentInclination"}
                                        & set(d6.PropertiesList)),
                       "module_group": d6.getGroupOfProperty("Module"),
                       "gap_type": d6.getTypeIdOfProperty("ZoneGap"),
                       "status": d6.Status}

res["ok"] = not res["errors"]
with open(os.environ["HD_RESULT"], "w") as fh:
    json.dump(res, fh, indent=1)
