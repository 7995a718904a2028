"""Parametric harmonic-drive objects for FreeCAD (document side; works headless in freecadcmd).

* ``HarmonicDrive`` (``App::FeaturePython``, proxy :class:`DesignFeature`): every design key as a
  property (:mod:`.properties`), the value each automatic key resolved to, the wave-generator
  angle, and read-only results of the conjugate solver (zones, gap, teeth in contact, junction
  jump), the status and the messages (:mod:`.results`, :mod:`.design_warnings`).
* ``Flexspline``, ``CircularSpline``, ``WaveGenerator`` (``Part::FeaturePython``, or
  ``PartDesign::FeaturePython`` inside a Body; proxy :class:`PartFeature`): linked to the design
  object, built with FreeCAD's Part module by :mod:`.part_builder`.  The flexspline can show
  itself deformed at the wave-generator angle (:mod:`.deformed_builder`); the wave generator turns
  with it.
* ``EngagementZone`` / ``IngressionZone`` (:class:`DomainFeature`): the conjugate domains drawn as
  sectors on the circular spline's face, at both ends of the major axis.

A refused value makes the design object fail its recompute the FreeCAD way (error icon in the
tree, the message in the Report view and as the object's status): its results read "n/a (invalid
design)", Status reads "invalid", and the parts, which FreeCAD does not recompute after a failed
input, keep their last valid shapes.  After every successful recompute the design object writes
the solver's domain table and its warnings to the Report view.  Proxies keep no geometry in the
document (``__getstate__``/``__setstate__``): reopening recomputes from the properties.
"""

from __future__ import annotations

import hashlib
import math
from collections import OrderedDict

import FreeCAD as App

from hdcad.design.resolve import design_from_dict
from hdcad.errors import DesignError
from hdcad.geometry.coned import coned_geometry
from hdcad.geometry.parts import part_geometry
from hdcad.solver.solve import solve
from hdcad.solver.summary import summary_table

from . import properties as props
from . import rating_view, results
from .design_warnings import design_warnings

# documents saved before the view providers had their own module name them here
from .view_providers import ViewProviderDesign, ViewProviderDomains, ViewProviderPart  # noqa: F401

ROLES = ("flexspline", "circular spline", "wave generator")
OBJECT_NAMES = {"flexspline": "Flexspline", "circular spline": "CircularSpline",
                "wave generator": "WaveGenerator"}


class InvalidDesign(RuntimeError):
    """Raised by an object's ``execute`` so that FreeCAD marks it invalid; the text is the
    one-line message that names the property."""


def _restoring(obj) -> bool:
    return "Restore" in getattr(obj, "State", [])


# --- solving, shared by the objects of one design ----------------------------------------------
_CACHE: OrderedDict[str, tuple] = OrderedDict()


def solved(design):
    """``(solution, part geometry)`` of a design, cached by its TOML text (the three parts of a
    set solve once).  Raises :class:`DesignError`."""
    key = design.to_toml()
    if key in _CACHE:
        _CACHE.move_to_end(key)
        return _CACHE[key]
    sol = solve(design)
    value = (sol, part_geometry(sol))
    _CACHE[key] = value
    while len(_CACHE) > 4:
        _CACHE.popitem(last=False)
    return value


def clear_cache() -> None:
    """Forget the solved designs (benchmarks time the solver too)."""
    _CACHE.clear()
    _CONED.clear()


_CONED: OrderedDict[str, tuple] = OrderedDict()


def coned_state(sol, g):
    """``(part geometry, rim plan)`` of the parts as built: for a cup or hat with per-section
    teeth (``flexspline.face_teeth``), the flexspline's section profiles
    (:class:`~hdcad.geometry.coned.ConedRimPlan` of
    :func:`~hdcad.geometry.coned.coned_geometry`, as ``hdcad build`` takes them) and the circular spline
    synthesized for ``flexspline.cs_section``; otherwise ``(g, None)``.  Cached by the design's
    TOML text (the flexspline and the circular spline share one generation, about 3 s for
    the default cup).  Raises :class:`DesignError`."""
    design = sol.design
    if not design.flexspline.coned:
        return g, None
    key = design.to_toml()
    if key not in _CONED:
        _CONED[key] = coned_geometry(sol, g)
        while len(_CONED) > 4:
            _CONED.popitem(last=False)
    _CONED.move_to_end(key)
    return _CONED[key]


def _profile(obj) -> str:
    try:
        return str(obj.ToothProfile)
    except AttributeError:
        return "double-circular-arc"


def describe_error(obj, exc: DesignError) -> str:
    """One line: the object, the property as the editor shows it (group > name [design key]) and
    what is wrong, design keys in the text named the same way."""
    profile = _profile(obj)
    where = props.label_of(exc.key, profile) if exc.key else "design"
    table = exc.key.rpartition(".")[0] if exc.key else ""
    return f"Harmonic drive '{obj.Label}': {where} {props.editor_text(exc.message, profile, table)}"


def design_of(obj):
    """The :class:`hdcad.Design` held by a design object's properties (raises DesignError)."""
    return design_from_dict(props.design_dict(obj))


# --- the design object ----------------------------------------------------------------------------
def _add_results(obj) -> None:
    """The read-only result properties (strings: "n/a" where a value does not exist)."""
    for name, tip in results.RESULT_PROPERTIES.items():
        kind = "App::PropertyStringList" if name == "Messages" else "App::PropertyString"
        if name in obj.PropertiesList and (obj.getTypeIdOfProperty(name) != kind
                                           or obj.getGroupOfProperty(name) != props.RESULTS_GROUP):
            obj.removeProperty(name)               # a typed result of an earlier version
        if name not in obj.PropertiesList:
            obj.addProperty(kind, name, props.RESULTS_GROUP, tip)
            obj.setEditorMode(name, 1)


def _add_simulation(obj) -> None:
    if "WaveGeneratorAngle" not in obj.PropertiesList:
        obj.addProperty("App::PropertyAngle", "WaveGeneratorAngle", props.SIMULATION_GROUP,
                        "Wave-generator rotation (counter-clockwise, circular spline fixed): turns "
                        "the wave generator and the deformed flexspline with it")
    elif obj.getGroupOfProperty("WaveGeneratorAngle") != props.SIMULATION_GROUP:
        obj.setGroupOfProperty("WaveGeneratorAngle", props.SIMULATION_GROUP)
    if "AppliedToothProfile" not in obj.PropertiesList:
        obj.addProperty("App::PropertyString", "AppliedToothProfile", props.RESULTS_GROUP,
                        "the tooth profile whose properties the object holds", 4)   # hidden
        obj.AppliedToothProfile = _profile(obj)
    rating_view.add_rating_properties(obj)             # the Rate command's torque and material


def show_status(obj, status: str, messages: list[str]) -> None:
    """Status (short: it fits the editor's value column) and the messages in full (the Messages
    list, and the Status tooltip, wrapped)."""
    obj.Status = status
    obj.Messages = messages
    body = "\n\n".join(messages) if messages else "no errors, no warnings"
    obj.setDocumentationOfProperty("Status", f"{results.RESULT_PROPERTIES['Status']}\n\n{body}")


def show_solution(obj, sol) -> list[str]:
    """Results, resolved values, status and warnings of a solved design; returns the warnings."""
    for name, text in {**results.result_texts(sol), **results.resolved_texts(sol)}.items():
        setattr(obj, name, text)
    warnings = design_warnings(sol)
    show_status(obj, f"ok, {len(warnings)} warning{'s' * (len(warnings) != 1)}" if warnings else "ok",
                warnings)
    return warnings


def show_invalid(obj, text: str) -> None:
    """Every result and resolved value marked invalid, the message as status."""
    for name, value in results.stale_texts().items():
        setattr(obj, name, value)
    for spec in props.specs(_profile(obj)):
        if spec.resolved and spec.resolved_name in obj.PropertiesList:
            setattr(obj, spec.resolved_name, results.INVALID)
    show_status(obj, "invalid", [text])


class DesignFeature:
    """Proxy of the design object: properties, solving, results."""

    def __init__(self, obj, design=None):
        obj.Proxy = self
        profile = design.profile_type if design is not None else "double-circular-arc"
        props.add_properties(obj, profile)
        _add_simulation(obj)
        _add_results(obj)
        if design is not None:
            props.set_from_design(obj, design)
        obj.AppliedToothProfile = str(obj.ToothProfile)

    def onChanged(self, obj, prop):
        """A new ToothProfile swaps the tooth properties, keeping the old profile's values for
        later (not while the document is restored or an undo/redo replays its own changes)."""
        if prop != "ToothProfile" or _restoring(obj) or getattr(obj.Document, "Transacting", False):
            return
        if "AppliedToothProfile" not in obj.PropertiesList:
            return                                      # still being set up
        profile = str(obj.ToothProfile)
        if profile != obj.AppliedToothProfile:
            props.swap_tooth_properties(obj, profile, obj.AppliedToothProfile)
            obj.AppliedToothProfile = profile

    def onDocumentRestored(self, obj):
        """A file from an older hdcad: renamed properties, regrouped, new keys with defaults."""
        renamed = props.migrate(obj, _profile(obj))
        _add_simulation(obj)
        _add_results(obj)
        if renamed:
            App.Console.PrintMessage(f"Harmonic drive '{obj.Label}': properties of an earlier "
                                     f"version renamed: {', '.join(renamed)}\n")

    def execute(self, obj):
        try:
            sol, _ = solved(design_of(obj))
        except DesignError as exc:
            text = describe_error(obj, exc)
            show_invalid(obj, text)
            raise InvalidDesign(text + "; the parts keep their last valid shapes") from None
        warnings = show_solution(obj, sol)
        App.Console.PrintMessage(f"Harmonic drive '{obj.Label}':\n{summary_table(sol)}\n")
        for text in warnings:
            App.Console.PrintWarning(f"Harmonic drive '{obj.Label}': {text}\n")

    def state(self, obj):
        """``(solution, geometry)`` of the current properties; raises DesignError."""
        return solved(design_of(obj))

    def __getstate__(self):
        return {"version": 2}

    def __setstate__(self, state):
        return None


# --- the parts -----------------------------------------------------------------------------------
def _digest(*values) -> str:
    """Hash of the inputs a part is built from (numpy arrays by their bytes)."""
    h = hashlib.sha1()

    def feed(v):
        if hasattr(v, "tobytes"):
            h.update(v.tobytes())
        elif isinstance(v, (list, tuple)):
            h.update(b"[")
            for x in v:
                feed(x)
            h.update(b"]")
        elif hasattr(v, "__dataclass_fields__"):
            feed([getattr(v, f) for f in v.__dataclass_fields__])
        else:
            h.update(repr(v).encode())
    for v in values:
        feed(v)
    return h.hexdigest()


class PartFeature:
    """Proxy of one part of the set; ``role`` is one of :data:`ROLES`."""

    def __init__(self, obj, role, design_obj):
        obj.Proxy = self
        self.role = role
        # a global link: parts inside PartDesign Bodies link to the design at the document root
        obj.addProperty("App::PropertyLinkGlobal", "Design", "Harmonic drive",
                        "the harmonic-drive design object this part is built from")
        # the inputs the shape was built from: saved and undone together with the Shape
        obj.addProperty("App::PropertyString", "BuildKey", "Harmonic drive",
                        "digest of the dimensions the shape was built from", 4 | 8)
        obj.addProperty("App::PropertyString", "Role", "Harmonic drive", "which part of the set")
        obj.Role = role
        obj.setEditorMode("Role", 1)
        if role == "flexspline":
            obj.addProperty("App::PropertyBool", "ShowDeformed", "Simulation",
                            "show the whole flexspline as the wave generator deforms it at the "
                            "design's WaveGeneratorAngle: the rim on the bearing, the teeth on their "
                            "kinematic poses, the cup or hat wall coned from its round base (the "
                            "design tooth along the face, also for per-section teeth)")
        if role == "wave generator":
            obj.addProperty("App::PropertyBool", "IncludeBearing", "Harmonic drive",
                            "add the flexible bearing (cam types) or the rollers (roller types) to "
                            "the shape; off inside a PartDesign Body (one solid)")
            obj.IncludeBearing = obj.TypeId != "PartDesign::FeaturePython"
        obj.Design = design_obj

    def _signature(self, obj, sol, g, coned):
        plan = {"flexspline": g.flexspline, "circular spline": g.circular_spline,
                "wave generator": g.wave_generator}[self.role]
        extra: list = []
        if self.role == "flexspline" and coned is not None:
            extra = [coned.z, coned.paths, coned.corners]
        angle = float(obj.Design.WaveGeneratorAngle.Value)
        if self.role == "flexspline" and obj.ShowDeformed:
            extra = [sol.design.to_toml(), angle]
        if self.role == "wave generator":
            extra = [angle, bool(obj.IncludeBearing)]
        base = getattr(obj, "BaseFeature", None)
        if base is not None:
            extra.append([base.Name, base.Shape.hashCode() if not base.Shape.isNull() else 0])
        return _digest(plan, extra)

    def build(self, obj, sol, g, coned=None):
        """The part's shape; ``coned``: the flexspline's per-section rim plan (None: prismatic
        teeth)."""
        import Part

        from . import part_builder as fp
        angle = float(obj.Design.WaveGeneratorAngle.Value)
        if self.role == "flexspline":
            if obj.ShowDeformed:
                from .deformed_builder import deformed_flexspline_solid
                return deformed_flexspline_solid(sol, g, angle)
            return fp.flexspline_solid(g.flexspline, coned)
        if self.role == "circular spline":
            return fp.circular_spline_solid(g.circular_spline)
        solids = fp.wave_generator_solids(g.wave_generator)
        shape = solids["wave generator"]
        if obj.IncludeBearing:
            extra = [s for k, s in solids.items() if k != "wave generator"]
            shape = Part.makeCompound([shape] + extra)
        # turn the geometry itself (a shape's own placement is replaced by the object's)
        return turned(shape, angle)

    def execute(self, obj):
        if obj.Design is None:
            raise InvalidDesign(f"Harmonic drive part '{obj.Label}': its Design link is empty")
        try:
            sol, g = obj.Design.Proxy.state(obj.Design)
            coned = None
            if self.role != "wave generator" and not (self.role == "flexspline" and obj.ShowDeformed):
                g, coned = coned_state(sol, g)
        except DesignError as exc:
            raise InvalidDesign(f"{describe_error(obj.Design, exc)}; '{obj.Label}' keeps its last "
                                "valid shape") from None
        key = self._signature(obj, sol, g, coned)
        if key == obj.BuildKey and not obj.Shape.isNull():
            return
        try:
            shape = self.build(obj, sol, g, coned)
            base = getattr(obj, "BaseFeature", None)
            if base is not None and not base.Shape.isNull():
                shape = base.Shape.fuse(shape)
            # cheap sanity checks (a full isValid of a 160-tooth B-spline solid costs ~0.5 s;
            # the tests run it)
            if shape.isNull() or not shape.Solids:
                raise RuntimeError("the build gave no solid")
        except Exception as exc:                  # OCC failures: report, keep the last shape
            raise InvalidDesign(f"Harmonic drive part '{obj.Label}': building the {self.role} "
                                f"failed ({exc}); it keeps its last valid shape") from None
        obj.Shape = shape
        obj.BuildKey = key

    def onDocumentRestored(self, obj):
        if "BuildKey" not in obj.PropertiesList:
            obj.addProperty("App::PropertyString", "BuildKey", "Harmonic drive", "", 4 | 8)

    def __getstate__(self):
        return {"role": self.role}

    def __setstate__(self, state):
        self.role = state["role"]


def turned(shape, angle_deg: float):
    """A copy of ``shape`` with its geometry turned counter-clockwise about the axis."""
    out = shape.copy()
    rotation = App.Placement(App.Vector(0, 0, 0), App.Rotation(App.Vector(0, 0, 1), angle_deg))
    out.transformShape(rotation.toMatrix(), True)
    return out


def parts_of(design_obj) -> dict:
    """``{role: part object}`` of a design object's set."""
    return {o.Role: o for o in design_obj.InList if getattr(o, "Role", None) in ROLES
            and getattr(o, "Design", None) == design_obj}


class DomainFeature:
    """The conjugate domains of one zone as sectors on the circular spline's open face: for each
    end of the major axis and each flank side, the band of angular positions (from the major axis,
    turned with the wave generator) in which a flexspline tooth is in conjugate contact.  Placed
    where the set's circular spline is."""

    def __init__(self, obj, zone, design_obj):
        obj.Proxy = self
        self.zone = zone
        obj.addProperty("App::PropertyLinkGlobal", "Design", "Harmonic drive", "design object")
        obj.addProperty("App::PropertyString", "Zone", "Harmonic drive", "engagement or ingression")
        obj.Zone = zone
        obj.setEditorMode("Zone", 1)
        obj.Design = design_obj

    def execute(self, obj):
        import Part
        try:
            sol, g = obj.Design.Proxy.state(obj.Design)
        except DesignError as exc:
            raise InvalidDesign(describe_error(obj.Design, exc)) from None
        cs = parts_of(obj.Design).get("circular spline")
        if cs is not None:
            obj.Placement = cs.Placement
        zone = sol.zones.get(self.zone)
        if zone is None:
            obj.Shape = Part.Shape()
            return
        r0, r1 = g.flexspline.root_radius, g.flexspline.tip_radius
        z = g.circular_spline.teeth_z[1] + 0.01 * g.flexspline.face_width
        theta = float(obj.Design.WaveGeneratorAngle.Value)
        faces = []
        for axis_end in (0.0, 180.0):
            for side in (1.0, -1.0):
                a0, a1 = sorted((side * zone.phi_start_deg, side * zone.phi_end_deg))
                faces.append(_sector(r0, r1, a0, a1, z, theta + axis_end))
        obj.Shape = Part.makeCompound(faces)

    def __getstate__(self):
        return {"zone": self.zone}

    def __setstate__(self, state):
        self.zone = state["zone"]


def _sector(r0, r1, a0_deg, a1_deg, z, turn_deg):
    """Planar annular sector between clockwise angles a0..a1 from +y, turned counter-clockwise."""
    import Part
    V = App.Vector
    pts = []
    n = max(2, int(abs(a1_deg - a0_deg) / 1.0) + 1)
    for r, rng in ((r1, (a0_deg, a1_deg)), (r0, (a1_deg, a0_deg))):
        for i in range(n + 1):
            a = math.radians(rng[0] + (rng[1] - rng[0]) * i / n - turn_deg)
            pts.append(V(r * math.sin(a), r * math.cos(a), z))
    return Part.Face(Part.makePolygon(pts + [pts[0]]))


def find_design_objects(doc) -> list:
    return [o for o in doc.Objects if isinstance(getattr(o, "Proxy", None), DesignFeature)]
