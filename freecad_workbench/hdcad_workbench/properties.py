"""Design keys <-> FreeCAD properties.

Every key of the hdcad design schema (:mod:`hdcad.design.schema`) becomes one property of the
harmonic-drive design object, with the schema's text as tooltip and a unit: lengths in mm
(``App::PropertyDistance``), angles (``App::PropertyAngle``), dimensionless coefficients
(``App::PropertyFloat``), counts (``App::PropertyInteger``) and choices
(``App::PropertyEnumeration``).  Only the active tooth profile's keys exist; changing
``ToothProfile`` swaps them, and each profile's values are remembered for when it comes back.

How the property editor shows them (FreeCAD 0.20 sorts groups, and the properties inside a group,
by name, and splits names into words at capitals -- :func:`display_name`):

* groups are numbered in the order a designer works: Gear, Flexspline tooth, Wave generator,
  Flexspline body, Circular spline, Printing (the ``[print]`` compensations and the printed kit's
  ``[kit]`` table), Results, Simulation, Export and solver;
* names are short inside their group (the default name column shows 72 pixels, about ten
  characters, and cuts the rest to "..."): what the group already says is not repeated
  (``Type`` in "Wave generator", ``Profile`` and ``Width`` in "Circular spline"), and the names
  of a group stay distinct where the editor cuts them;
* a key whose 0 means "automatic" has a read-only partner ``<Name>Resolved`` in the group that
  follows its own ("4 Flexspline body", then "4 resolved"), showing the value the design uses
  ("12 mm (auto)") or "n/a" where the value does not exist for this design (a flange on a cup);
* messages name a property as the editor shows it, its group and the design key in brackets:
  ``Gear > Circular Spline Teeth [gear.z_circ]`` (:func:`label`, :func:`editor_text`).

No FreeCAD import: the mapping is plain Python (tests/test_freecad_properties.py runs it).
"""

from __future__ import annotations

import re

from hdcad.design.schema import PROFILES, schema

GROUPS = {
    "gear": "1 Gear",
    "flexspline.tooth": "2 Flexspline tooth",
    "wave_generator": "3 Wave generator",
    "flexspline": "4 Flexspline body",
    "circular_spline": "5 Circular spline",
    "print": "6 Printing",
    "kit": "6 Printing",
    "export": "9 Export and solver",
    "solver": "9 Export and solver",
}
RESULTS_GROUP = "7 Results"
SIMULATION_GROUP = "8 Simulation"
RESOLVED_SUFFIX = "Resolved"

# (table, key) -> property name; the tooth table is keyed per profile
NAMES = {
    ("gear", "module"): "Module",
    ("gear", "z_flex"): "FlexsplineTeeth",
    ("gear", "z_circ"): "CircularSplineTeeth",
    ("wave_generator", "type"): "Type",
    ("wave_generator", "w0_coeff"): "Deformation",
    ("wave_generator", "model"): "Kinematics",
    ("wave_generator", "roller_angle_deg"): "RollerAngle",
    ("wave_generator", "bearing_thickness"): "BearingThickness",
    ("wave_generator", "bore_diameter"): "InputBore",
    ("wave_generator", "bore_flat"): "BoreFlat",
    ("wave_generator", "keyway_width"): "KeyWidth",
    ("wave_generator", "keyway_depth"): "KeyDepth",
    ("wave_generator", "roller_diameter"): "RollerDiameter",
    ("flexspline", "ds_coeff"): "NeutralLine",
    ("flexspline", "style"): "BodyStyle",
    ("flexspline", "face_width"): "FaceWidth",
    ("flexspline", "length"): "Length",
    ("flexspline", "wall_thickness"): "WallThickness",
    ("flexspline", "diaphragm_thickness"): "DiaphragmThickness",
    ("flexspline", "boss_diameter"): "BossDiameter",
    ("flexspline", "bore_diameter"): "BossBore",
    ("flexspline", "flange_diameter"): "FlangeDiameter",
    ("flexspline", "flange_bolt_count"): "FlangeBolts",
    ("flexspline", "flange_bolt_diameter"): "FlangeHoleDiameter",
    ("flexspline.tooth", "profile"): "ToothProfile",
    ("circular_spline", "profile"): "Profile",
    ("circular_spline", "pressure_angle_deg"): "InvolutePressureAngle",
    ("circular_spline", "space_width_coeff"): "SpaceWidth",
    ("circular_spline", "clearance_coeff"): "RootClearance",
    ("circular_spline", "tip_clearance_coeff"): "TipClearance",
    ("circular_spline", "outer_diameter"): "OuterDiameter",
    ("circular_spline", "face_width"): "Width",
    ("circular_spline", "bolt_count"): "BoltCount",
    ("circular_spline", "bolt_diameter"): "BoltDiameter",
    ("circular_spline", "bolt_circle_diameter"): "BoltCircle",
    ("circular_spline", "chamfer"): "Chamfer",
    ("circular_spline", "junction_blend_coeff"): "JunctionBlend",
    ("print", "xy_compensation"): "SizeCompensationXY",
    ("print", "tip_clearance"): "TipTrim",
    ("export", "chordal_tolerance"): "ChordalTolerance",
    ("solver", "phi_step_deg"): "MeshingStep",
    ("kit", "bed_x"): "BedX",
    ("kit", "bed_y"): "BedY",
    ("kit", "bed_height"): "BedHeight",
    ("kit", "layer_height"): "LayerHeight",
    ("kit", "nozzle"): "Nozzle",
    ("kit", "press_fit"): "PressFit",
    ("kit", "min_sleeve"): "MinSleeve",
    ("kit", "max_sleeve"): "MaxSleeve",
    ("kit", "coupon_teeth"): "TeethPerCoupon",
    ("kit", "coupon_height"): "CouponHeight",
    ("kit", "housing_thickness"): "MotorPlate",
    ("kit", "collar_length"): "CollarLength",
}

TOOTH_NAMES = {
    "double-circular-arc": {
        "ha": "Addendum", "hf": "Dedendum", "hl": "TangentPoint", "s": "Thickness",
        "rho_a": "ConvexRadius", "rho_f": "ConcaveRadius", "zeta_deg": "Inclination"},
    "double-circular-arc-offsets": {
        "r1": "ConvexRadius", "c1": "ConvexX", "e1": "ConvexDepth",
        "r2": "ConcaveRadius", "c2": "ConcaveX", "e2": "ConcaveHeight",
        "ha": "Addendum", "hf": "Dedendum"},
    "involute": {
        "pressure_angle_deg": "PressureAngle", "ha": "Addendum", "hf": "Dedendum", "s": "Thickness",
        "rho_f": "RootFillet"},
}

# names of earlier versions (documents saved with them are migrated on opening)
RENAMED = {
    "WaveGeneratorType": "Type", "DeformationCoefficient": "Deformation",
    "KinematicModel": "Kinematics", "InputBoreFlat": "BoreFlat", "KeywayWidth": "KeyWidth",
    "KeywayDepth": "KeyDepth", "NeutralLineDepthCoefficient": "NeutralLine",
    "FlangeBoltCount": "FlangeBolts", "FlangeBoltDiameter": "FlangeHoleDiameter",
    "CircularSplineProfile": "Profile", "CircularSplinePressureAngle": "InvolutePressureAngle",
    "CircularSplineFaceWidth": "Width", "SpaceWidthCoefficient": "SpaceWidth",
    "RootClearanceCoefficient": "RootClearance", "TipClearanceCoefficient": "TipClearance",
    "BoltCircleDiameter": "BoltCircle", "JunctionBlendCoefficient": "JunctionBlend",
    "PrintXYCompensation": "SizeCompensationXY", "PrintTipClearance": "TipTrim",
    "AddendumCoefficient": "Addendum", "DedendumCoefficient": "Dedendum",
    "TangentPointCoefficient": "TangentPoint", "ThicknessCoefficient": "Thickness",
    "AddendumArcRadiusCoefficient": "ConvexRadius", "DedendumArcRadiusCoefficient": "ConcaveRadius",
    "TangentInclination": "Inclination", "RootFilletCoefficient": "RootFillet",
    "ConvexArcRadius": "ConvexRadius", "ConvexArcCentreX": "ConvexX",
    "ConvexArcCentreDepth": "ConvexDepth", "ConcaveArcRadius": "ConcaveRadius",
    "ConcaveArcCentreX": "ConcaveX", "ConcaveArcCentreHeight": "ConcaveHeight",
}

# keys without the schema's ``auto`` flag whose stored value still stands for another one
RESOLVED_TOO = {("circular_spline", "tip_clearance_coeff")}     # negative: as clearance_coeff


def display_name(name: str) -> str:
    """A property or group name as FreeCAD 0.20's property editor shows it: a space before each
    capital that follows a non-capital ("CircularSplineTeeth" -> "Circular Spline Teeth",
    "SizeCompensationXY" -> "Size Compensation XY")."""
    out = ""
    upper = False
    for ch in name:
        if ch.isupper() and out and not upper and not out[-1].isspace():
            out += " "
        upper = ch.isupper()
        out += ch
    return out


def group_title(group: str) -> str:
    """A group without its ordering number: "4 Flexspline body" -> "Flexspline body"."""
    return re.sub(r"^\d+ ", "", group)


def resolved_group(group: str) -> str:
    """The group of the resolved values of ``group``'s keys: "4 Flexspline body" -> "4 resolved"
    (short, so that the editor does not cut it to the same text as its own group; it sorts right
    after it, as a lower-case letter after every capital)."""
    return f"{group.split(' ', 1)[0]} resolved"


def camel(key: str) -> str:
    """Fallback name for a key the tables above do not know (new schema keys still appear)."""
    key = re.sub(r"_deg$", "", key)
    return "".join(part[:1].upper() + part[1:] for part in key.split("_"))


def unit(key: str, kind, doc: str) -> str:
    """``"deg"``, ``"mm"`` or ``""`` (dimensionless / count / choice)."""
    if isinstance(kind, tuple) or kind == "int":
        return ""
    if key.endswith("_deg"):
        return "deg"
    if "coeff" in key:
        return ""
    return "mm" if re.search(r"\bmm\b", doc) else ""


PROPERTY_TYPES = {"deg": "App::PropertyAngle", "mm": "App::PropertyDistance", "": "App::PropertyFloat"}


class Spec:
    """One design key as a property."""

    __slots__ = ("table", "key", "name", "group", "type", "unit", "default", "kind", "doc", "resolved")

    def __init__(self, table, key, name, default, kind, doc, auto=False):
        self.table, self.key, self.name = table, key, name
        self.group = GROUPS.get(table, table)
        self.default, self.kind, self.doc = default, kind, doc
        self.unit = unit(key, kind, doc)
        self.resolved = bool(auto) or (table, key) in RESOLVED_TOO
        if isinstance(kind, tuple):
            self.type = "App::PropertyEnumeration"
        elif kind == "int":
            self.type = "App::PropertyInteger"
        else:
            self.type = PROPERTY_TYPES[self.unit]

    @property
    def dotted(self) -> str:
        return f"{self.table}.{self.key}"

    @property
    def label(self) -> str:
        """How messages name the property: group, name as the editor shows it, design key."""
        return f"{group_title(self.group)} > {display_name(self.name)} [{self.dotted}]"

    @property
    def resolved_name(self) -> str:
        return self.name + RESOLVED_SUFFIX

    @property
    def tooltip(self) -> str:
        choices = f" ({', '.join(self.kind)})" if isinstance(self.kind, tuple) else ""
        return f"{self.doc}{choices} [design key {self.dotted}]"


def specs(profile: str = "double-circular-arc") -> list[Spec]:
    """The properties for a tooth profile, in schema order."""
    out = []
    for table, keys in schema(profile).items():
        for key, spec in keys.items():
            default, kind, doc = spec.default, spec.kind, spec.doc
            if table == "flexspline.tooth" and key != "profile":
                name = TOOTH_NAMES.get(profile, {}).get(key) or camel(key)
            else:
                name = NAMES.get((table, key)) or camel(key)
            if table == "flexspline.tooth" and key == "profile":
                default = profile
            out.append(Spec(table, key, name, default, kind, doc, spec.auto))
    return out


def is_tooth(spec: Spec) -> bool:
    """A key of the tooth table other than the profile choice (swapped with the profile)."""
    return spec.table == "flexspline.tooth" and spec.key != "profile"


def tooth_property_names() -> set[str]:
    """Names of every profile's tooth properties (those swapped when the profile changes)."""
    return {s.name for p in PROFILES for s in specs(p) if is_tooth(s)}


def spec_for_key(dotted: str, profile: str) -> Spec | None:
    """The spec of a dotted design key (None: no property holds it)."""
    return next((s for s in specs(profile) if s.dotted == dotted), None)


def label_of(dotted: str, profile: str) -> str:
    """:attr:`Spec.label` of a dotted key, or the key itself when no property holds it."""
    spec = spec_for_key(dotted, profile)
    return spec.label if spec is not None else dotted


def editor_text(message: str, profile: str, table: str = "") -> str:
    """``message`` with each design key it mentions (dotted, or a bare ``snake_case`` key)
    followed by the property the editor shows for it: ``z_flex`` -> ``Flexspline Teeth
    [z_flex]``.  A bare key two tables share is read in ``table`` (that of the refused key)."""
    all_specs = specs(profile)
    by_key: dict[str, list[Spec]] = {}
    for s in all_specs:
        by_key.setdefault(s.key, []).append(s)

    def bare(match):
        key = match.group(0)
        found = by_key.get(key, [])
        if len(found) > 1:
            found = [s for s in found if s.table == table]
        return f"{display_name(found[0].name)} [{key}]" if len(found) == 1 else key

    dotted = {s.dotted: s for s in all_specs}
    text = re.sub(r"\b[a-z_]+(?:\.[a-z_]+)*\.[a-z0-9_]+\b",
                  lambda m: dotted[m.group(0)].label if m.group(0) in dotted else m.group(0), message)
    snake = sorted({s.key for s in all_specs if "_" in s.key}, key=len, reverse=True)
    if not snake:
        return text
    return re.sub(r"(?<![\w.\[])(?:" + "|".join(map(re.escape, snake)) + r")(?![\w\]])", bare, text)


# --- reading and writing FreeCAD objects --------------------------------------------------------
def _value_of(spec: Spec, prop):
    """FreeCAD property value -> design value (Quantity -> float in mm / deg)."""
    if spec.type in ("App::PropertyAngle", "App::PropertyDistance"):
        return float(prop.Value) if hasattr(prop, "Value") else float(prop)
    if spec.type == "App::PropertyInteger":
        return int(prop)
    if spec.type == "App::PropertyEnumeration":
        return str(prop)
    return float(prop)


def _add(obj, spec: Spec, value) -> None:
    obj.addProperty(spec.type, spec.name, spec.group, spec.tooltip)
    if spec.type == "App::PropertyEnumeration":
        setattr(obj, spec.name, list(spec.kind))
    setattr(obj, spec.name, value)


def add_resolved(obj, spec: Spec) -> None:
    """The read-only partner showing the value the design uses for an automatic key."""
    if spec.resolved and spec.resolved_name not in obj.PropertiesList:
        obj.addProperty("App::PropertyString", spec.resolved_name, resolved_group(spec.group),
                        f"the value the design uses for {display_name(spec.name)}: the "
                        f"automatic value where it asks for one, else as given [{spec.dotted}]")
        obj.setEditorMode(spec.resolved_name, 1)


def add_properties(obj, profile: str, only_tooth: bool = False) -> None:
    """Add the design properties (defaults) and their resolved partners to ``obj``;
    ``only_tooth``: the tooth table only."""
    for spec in specs(profile):
        if only_tooth and not is_tooth(spec):
            continue
        if spec.name not in obj.PropertiesList:
            _add(obj, spec, spec.default)
        add_resolved(obj, spec)


# --- tooth profiles: swapped, each remembered ----------------------------------------------------
MEMORY = "ToothValues"          # hidden App::PropertyMap: "profile/key" -> repr(value)


def remember_tooth_values(obj, profile: str) -> None:
    """Store the tooth values ``obj`` holds for ``profile`` in its hidden memory."""
    if MEMORY not in obj.PropertiesList:
        obj.addProperty("App::PropertyMap", MEMORY, RESULTS_GROUP,
                        "tooth values of the profiles not in use (restored when one comes back)", 4)
    memory = dict(obj.getPropertyByName(MEMORY))
    for spec in specs(profile):
        if is_tooth(spec) and spec.name in obj.PropertiesList:
            memory[f"{profile}/{spec.key}"] = repr(_value_of(spec, getattr(obj, spec.name)))
    setattr(obj, MEMORY, memory)


def remembered(obj, profile: str, spec: Spec):
    """The value ``profile``'s tooth key had when it was last in use, else its default."""
    memory = obj.getPropertyByName(MEMORY) if MEMORY in obj.PropertiesList else {}
    text = memory.get(f"{profile}/{spec.key}")
    if text is None:
        return spec.default
    return int(float(text)) if spec.type == "App::PropertyInteger" else float(text)


def swap_tooth_properties(obj, profile: str, previous: str | None = None) -> None:
    """Show ``profile``'s tooth properties: the values of ``previous`` (the profile in use until
    now) are remembered, those of other profiles removed, and ``profile``'s come back as they
    were when it was last used (or at their defaults)."""
    if previous is not None and previous != profile:
        remember_tooth_values(obj, previous)
    tooth = [s for s in specs(profile) if is_tooth(s)]
    wanted = {s.name: s for s in tooth}
    for name in tooth_property_names():
        if name in obj.PropertiesList and (name not in wanted or obj.getTypeIdOfProperty(name)
                                           != wanted[name].type):
            obj.removeProperty(name)
    for spec in tooth:
        value = remembered(obj, profile, spec)
        if spec.name in obj.PropertiesList:
            setattr(obj, spec.name, value)
            obj.setDocumentationOfProperty(spec.name, spec.tooltip)
        else:
            _add(obj, spec, value)


def design_dict(obj) -> dict:
    """The nested design dictionary (TOML layout) that ``obj``'s properties hold."""
    profile = str(obj.ToothProfile)
    out: dict = {}
    for spec in specs(profile):
        node = out
        for part in spec.table.split("."):
            node = node.setdefault(part, {})
        node[spec.key] = _value_of(spec, getattr(obj, spec.name))
    return out


def set_from_design(obj, design) -> None:
    """Write a :class:`hdcad.Design` into ``obj``'s properties (swapping tooth properties)."""
    profile = design.profile_type
    previous = str(obj.ToothProfile)
    if previous != profile:
        obj.ToothProfile = profile
    swap_tooth_properties(obj, profile, previous)
    for spec in specs(profile):
        value = design[spec.dotted]
        if spec.type == "App::PropertyInteger":
            value = int(value)
        setattr(obj, spec.name, value)


# --- documents of earlier versions ----------------------------------------------------------------
def migrate(obj, profile: str) -> list[str]:
    """Bring a design object saved by an earlier version up to date: renamed properties get their
    new names (values kept), every property its current group, missing keys their defaults.
    Returns the old names it renamed."""
    renamed = []
    for old, new in RENAMED.items():
        if old in obj.PropertiesList and new not in obj.PropertiesList:
            spec = next((s for s in specs(profile) if s.name == new), None)
            if spec is None:
                continue
            value = getattr(obj, old)
            obj.removeProperty(old)
            _add(obj, spec, value)
            renamed.append(old)
    for spec in specs(profile):
        wanted = [(spec.name, spec.group), (spec.resolved_name, resolved_group(spec.group))]
        for name, group in wanted[:1 + spec.resolved]:
            if name in obj.PropertiesList and obj.getGroupOfProperty(name) != group:
                obj.setGroupOfProperty(name, group)
    add_properties(obj, profile)
    return renamed
