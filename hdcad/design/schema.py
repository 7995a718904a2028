"""The design keys: every table and key of a design file, its default, type, meaning and limits.

This table is the one definition of the design's keys: files are validated against it
(:mod:`hdcad.design.resolve`), ``templates/default.toml`` is written from it, the FreeCAD
workbench makes one property per key from it, and sweeps look keys up in it.  Units are mm and
degrees; a length whose text says ``0 = ...`` is resolved to that automatic value.
"""

from __future__ import annotations

import copy
from typing import Any, NamedTuple

PROFILES = ("double-circular-arc", "double-circular-arc-offsets", "involute")
WG_TYPES = ("cosine", "two-roller", "four-roller", "elliptical-cam")
MODELS = ("precise", "linear", "approximate")
STYLES = ("ring", "cup", "hat")
CS_PROFILES = ("conjugate", "involute")
FACE_TEETH = ("per-section", "prismatic")
CS_SECTIONS = ("bearing-centre", "inner-end", "open-end")


class Key(NamedTuple):
    """One design key.

    ``kind``: ``"float"``, ``"int"`` or the tuple of allowed strings.  ``lo``/``hi``: the
    supported range, inclusive (``lo_open``: ``lo`` itself excluded; ``None``: no limit), checked
    for every design.  ``auto``: 0 means "automatic" (resolved from the other values), any other
    value must lie in the range."""

    default: Any
    kind: Any
    doc: str
    lo: float | None = None
    hi: float | None = None
    unit: str = ""
    lo_open: bool = False
    auto: bool = False


def _mm(default: float, doc: str, hi: float = 10000) -> Key:
    """A length in mm where 0 means automatic."""
    return Key(default, "float", doc, lo=0, hi=hi, unit="mm", auto=True)


_COMMON = {
    "gear": {
        "module": Key(0.5, "float", "module m (mm)", lo=0.05, hi=20, unit="mm"),
        "z_flex": Key(160, "int", "flexspline tooth count z1", lo=20, hi=1000),
        "z_circ": Key(162, "int", "circular-spline tooth count z2 (z2 - z1 even, > 0)", lo=22,
                      hi=1100),
    },
    "wave_generator": {
        "type": Key("cosine", WG_TYPES, "wave-generator type"),
        "w0_coeff": Key(1.0, "float", "max radial deformation w0 = w0_coeff * m * (z2 - z1) / 2",
                        lo=0.3, hi=2.0),
        "model": Key("precise", MODELS, "kinematic model: precise (inextensible neutral line, "
                     "exact tooth tilt), linear or approximate (the classic first-order models)"),
        "roller_angle_deg": Key(30.0, "float", "four-roller only: roller angle from the major axis",
                                lo=0, hi=75, unit="deg"),
        "bearing_thickness": _mm(0.0, "radial thickness of the flexible bearing between cam and "
                                 "flexspline, mm; 0 = 0.1 x pitch diameter"),
        "bore_diameter": _mm(0.0, "input shaft bore, mm; 0 = 0.2 x pitch diameter"),
        "bore_flat": Key(0.0, "float", "D-shaft flat depth, mm (0 = keyway instead)", lo=0,
                         hi=10000, unit="mm"),
        "keyway_width": _mm(0.0, "keyway width, mm; 0 = a quarter of the bore"),
        "keyway_depth": _mm(0.0, "keyway depth into the hub, mm; 0 = an eighth of the bore"),
        "roller_diameter": _mm(0.0, "roller types: roller diameter, mm; 0 = 0.25 x pitch diameter"),
    },
    "flexspline": {
        "ds_coeff": Key(0.9, "float", "distance root circle -> neutral line, in modules", lo=0.2,
                        hi=5),
        "style": Key("cup", STYLES, "body: toothed ring (printable prototype), cup (diaphragm and "
                     "boss) or hat (outward flange)"),
        "face_width": _mm(0.0, "tooth face width, mm; 0 = 0.15 x pitch diameter"),
        "length": _mm(0.0, "cup/hat: axial length from the diaphragm/flange to the open end, mm; "
                      "0 = 0.8 x pitch diameter"),
        "wall_thickness": _mm(0.0, "cup/hat wall, mm; 0 = 0.6 x the rim under the teeth"),
        "diaphragm_thickness": _mm(0.0, "cup/hat bottom, mm; 0 = 1.5 x the wall"),
        "boss_diameter": _mm(0.0, "cup: boss outer diameter, mm; 0 = 0.35 x pitch diameter"),
        "bore_diameter": _mm(0.0, "cup: boss bore, mm; 0 = 0.15 x pitch diameter"),
        "flange_diameter": _mm(0.0, "hat: flange outer diameter, mm; 0 = 1.35 x pitch diameter"),
        "flange_bolt_count": Key(8, "int", "hat: bolt holes in the flange", lo=0, hi=128),
        "flange_bolt_diameter": _mm(0.0, "hat: flange bolt hole diameter, mm; 0 = 0.04 x pitch "
                                    "diameter"),
        "face_teeth": Key("per-section", FACE_TEETH, "cup/hat: the rim cones along the face; "
                          "per-section = teeth conjugate to the CS at every axial section, "
                          "prismatic = the design tooth along the whole face (interferes where "
                          "the deformation differs); a ring is always prismatic"),
        "cs_section": Key("bearing-centre", CS_SECTIONS, "cup/hat, per-section teeth: the section the "
                          "circular spline is synthesized for (there the tooth is the design "
                          "tooth; every other section is cut to fit it)"),
    },
    "circular_spline": {
        "profile": Key("conjugate", CS_PROFILES, "CS teeth: the synthesized conjugate, or a "
                       "standard internal involute (baseline)"),
        "pressure_angle_deg": Key(20.0, "float", "involute CS only: pressure angle", lo=10, hi=35,
                                  unit="deg"),
        "space_width_coeff": Key(0.0, "float", "involute CS only: tooth-space width on the pitch "
                                 "circle, in modules; 0 = the flexspline tooth's thickness + 0.04",
                                 lo=0, hi=3, auto=True),
        "clearance_coeff": Key(0.25, "float", "radial clearance of the CS root circle over the FS "
                               "tip, in modules", lo=0, hi=2),
        "tip_clearance_coeff": Key(-1.0, "float", "radial clearance of the CS tip circle over the "
                                   "FS root, in modules; negative = same as clearance_coeff", hi=2),
        "outer_diameter": _mm(0.0, "CS outer diameter, mm; 0 = root diameter + 0.25 x pitch "
                              "diameter"),
        "face_width": _mm(0.0, "CS face width, mm; 0 = the flexspline's tooth face width"),
        "bolt_count": Key(8, "int", "axial bolt holes on the bolt circle (0 = none)", lo=0, hi=128),
        "bolt_diameter": _mm(0.0, "bolt hole diameter, mm; 0 = 0.04 x pitch diameter"),
        "bolt_circle_diameter": _mm(0.0, "bolt circle diameter, mm; 0 = midway between root "
                                    "circle and outer diameter"),
        "chamfer": Key(0.0, "float", "chamfer on the outer circular edges, mm", lo=0, hi=10000,
                       unit="mm"),
        "junction_blend_coeff": Key(0.05, "float", "half width (radial, in modules) of the blend "
                                    "that rounds each junction between conjugate branches; 0 = none",
                                    lo=0, hi=0.5),
    },
    "print": {
        "xy_compensation": Key(0.0, "float", "printed parts (STL/3MF): every toothed outline moves "
                               "into its own material by this much, mm (0.05..0.15 for FDM)",
                               lo=0, hi=0.5, unit="mm"),
        "tip_clearance": Key(0.0, "float", "printed parts: extra radial trim of every tooth tip, "
                             "mm (about 0.1 for FDM, 0.05 for resin)", lo=0, hi=1, unit="mm"),
    },
    "export": {
        "chordal_tolerance": Key(0.005, "float", "STL/3MF: largest distance of a facet from the "
                                 "true surface, mm", lo=0.0001, hi=0.5, unit="mm"),
    },
    "solver": {
        "phi_step_deg": Key(0.1, "float", "coarse step of the meshing sweep over phi in [-90, 90] "
                            "deg, at most a tooth pitch / 16 (domain ends and the CS flank are "
                            "refined between its samples)", lo=0.001, hi=0.5, unit="deg"),
    },
}

# The printed kit (``hdcad build --kit``, :mod:`hdcad.kit`): the printer and the kit's own choices.
# Every design holds them (the file's last table); only the kit reads them.
_KIT = {
    "kit": {
        "bed_x": Key(220.0, "float", "the printer's bed along x, mm (hdcad build --kit: every "
                     "printed part must fit the bed)", lo=20, hi=2000, unit="mm"),
        "bed_y": Key(220.0, "float", "the printer's bed along y, mm", lo=20, hi=2000, unit="mm"),
        "bed_height": Key(250.0, "float", "the printer's build height, mm; every printed part must "
                          "fit under it", lo=10, hi=2000, unit="mm"),
        "layer_height": Key(0.2, "float", "the layer height the compensation assumes (written "
                            "into ASSEMBLY.md), mm; at most the nozzle", lo=0.01, hi=1, unit="mm"),
        "nozzle": Key(0.4, "float", "the nozzle diameter the compensation assumes (written into "
                      "ASSEMBLY.md), mm", lo=0.1, hi=2, unit="mm"),
        "press_fit": Key(0.05, "float", "largest difference between the flexspline bore and the "
                         "flexible bearing's outer diameter taken as a direct press fit, mm; a "
                         "larger gap gets a printed sleeve", lo=0, hi=0.5, unit="mm"),
        "min_sleeve": Key(0.8, "float", "thinnest printed sleeve between the bearing and the "
                          "flexspline bore, mm; at least the nozzle, below max_sleeve", lo=0.1,
                          hi=10, unit="mm"),
        "max_sleeve": Key(3.0, "float", "thickest printed sleeve, mm (a larger gap: no bearing "
                          "fits the design)", lo=0.1, hi=20, unit="mm"),
        "coupon_teeth": Key(5, "int", "teeth (or tooth spaces) on each toothed fit coupon, at "
                            "most a quarter of the flexspline's", lo=1, hi=20),
        "coupon_height": Key(4.0, "float", "thickness of the fit coupons, mm", lo=1, hi=20,
                             unit="mm"),
        "housing_thickness": Key(5.0, "float", "thickness of the housing's plate the motor sits on, mm "
                                 "(the motor screws' lengths follow from it)", lo=3, hi=10, unit="mm"),
        "collar_length": Key(7.0, "float", "least length of the motor coupling's collar between the "
                             "cam and the housing's plate (room to reach its grub screw), mm",
                             lo=3, hi=20, unit="mm"),
    },
}

_TOOTH = {
    "double-circular-arc": {
        "ha": Key(0.6, "float", "addendum coefficient ha1*", lo=0.1, hi=2),
        "hf": Key(0.9, "float", "dedendum coefficient hf1*", lo=0.1, hi=3),
        "hl": Key(0.1, "float", "tangent point location hl1*: the convex arc meets the tangent "
                  "hl*m above the pitch line", lo=-2, hi=2),
        "s": Key(1.18, "float", "tooth thickness at the pitch circle = s * m", lo=0.1, hi=3),
        "rho_a": Key(1.1, "float", "addendum arc radius coefficient", lo=0.05, hi=10),
        "rho_f": Key(1.1, "float", "dedendum arc radius coefficient", lo=0.05, hi=10),
        "zeta_deg": Key(10.0, "float", "inclination of the common tangent to the tooth axis",
                        lo=0, hi=45, unit="deg"),
    },
    "double-circular-arc-offsets": {
        "r1": Key(0.55, "float", "convex (addendum) arc radius, mm", lo=0, lo_open=True, hi=1000,
                  unit="mm"),
        "c1": Key(0.2555, "float", "convex arc centre: distance left of the tooth axis, mm",
                  lo=-1000, hi=1000, unit="mm"),
        "e1": Key(0.0455, "float", "convex arc centre: distance below the pitch line, mm",
                  lo=-1000, hi=1000, unit="mm"),
        "r2": Key(0.55, "float", "concave (dedendum) arc radius, mm", lo=0, lo_open=True, hi=1000,
                  unit="mm"),
        "c2": Key(0.0524, "float", "concave arc centre: distance beyond the tooth-space middle "
                  "(pi m / 2), mm", lo=-1000, hi=1000, unit="mm"),
        "e2": Key(0.0890, "float", "concave arc centre: distance above the pitch line, mm",
                  lo=-1000, hi=1000, unit="mm"),
        "ha": Key(0.3, "float", "addendum, mm", lo=0, lo_open=True, hi=100, unit="mm"),
        "hf": Key(0.45, "float", "dedendum, mm", lo=0, lo_open=True, hi=100, unit="mm"),
    },
    "involute": {
        "pressure_angle_deg": Key(20.0, "float", "pressure angle on the pitch circle", lo=10,
                                  hi=35, unit="deg"),
        "ha": Key(0.6, "float", "addendum coefficient", lo=0.1, hi=2),
        "hf": Key(0.9, "float", "dedendum coefficient", lo=0.1, hi=3),
        "s": Key(1.5708, "float", "arc tooth thickness on the pitch circle = s * m", lo=0.1, hi=3),
        "rho_f": Key(0.3, "float", "root fillet radius coefficient", lo=0, hi=1),
    },
}


def schema(profile: str = "double-circular-arc") -> dict:
    """Nested ``{table: {key: Key}}`` for the given tooth profile (the tooth table under
    ``"flexspline.tooth"``, then the printed kit's ``"kit"``)."""
    out = copy.deepcopy(_COMMON)
    out["flexspline.tooth"] = {"profile": Key("double-circular-arc", PROFILES, "tooth profile type"),
                               **_TOOTH[profile]}
    out.update(copy.deepcopy(_KIT))
    return out




# Keys whose value is a table of numbers (TOML: an array of [a, b] rows).  They are kept out of
# :func:`schema` (whose every key is a scalar the TOML writer, the template file and the FreeCAD
# workbench handle) and are in a design's values only when its file gives them.
TABLE_KEYS = {
    "flexspline": {
        "coning_table": Key((), "table", "cup/hat: the coning law as rows [z, w/w0]: z (mm from the "
                            "diaphragm or flange) increasing, the radial deformation over the "
                            "design's w0 there, linear between rows and beyond the ends; none = "
                            "w/w0 = z / (z of the bearing centre)", lo=0, hi=3),
    },
}


def defaults(profile: str = "double-circular-arc") -> dict:
    """``{table: {key: default}}`` for the given tooth profile."""
    return {table: {k: v.default for k, v in keys.items()} for table, keys in schema(profile).items()}
