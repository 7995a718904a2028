"""Design files (TOML): keys, defaults, validation, and the derived quantities.

Units are mm and degrees.  Every key has a default (``SCHEMA`` below, also written out with
comments in ``templates/default.toml``); unknown keys are an error that names them.  A design is
immutable: :meth:`Design.with_values` returns a changed copy (used by sweeps and optimisation).

Derived quantities (all mm): pitch radius ``r1 = m z1 / 2``, root radius
``r_f1 = r1 - hf m``, neutral radius ``r_m = r_f1 - ds m``, and the maximum radial deformation
``w0 = w0_coeff * m * (z2 - z1) / 2``.  (For the ``double-circular-arc-offsets`` profile ``hf``
is given in mm.)
"""

from __future__ import annotations

import copy
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .errors import DesignError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PROFILES = ("double-circular-arc", "double-circular-arc-offsets", "involute")
WG_TYPES = ("cosine", "two-roller", "four-roller", "elliptical-cam")
MODELS = ("precise", "linear", "approximate")

# key -> (default, kind, doc).  kind: "float", "int", or a tuple of allowed strings.
_COMMON = {
    "gear": {
        "module": (0.5, "float", "module m (mm)"),
        "z_flex": (160, "int", "flexspline tooth count z1"),
        "z_circ": (162, "int", "circular-spline tooth count z2 (z2 - z1 even, > 0)"),
    },
    "wave_generator": {
        "type": ("cosine", WG_TYPES, "wave-generator type"),
        "w0_coeff": (1.0, "float", "max radial deformation w0 = w0_coeff * m * (z2 - z1) / 2"),
        "model": ("precise", MODELS, "kinematic model (theory.md section 1)"),
        "roller_angle_deg": (30.0, "float", "four-roller only: roller angle from the major axis"),
        "bearing_thickness": (0.0, "float", "radial thickness of the flexible bearing between cam "
                              "and flexspline (mm); 0 = 0.1 x pitch diameter"),
        "bore_diameter": (0.0, "float", "input shaft bore, mm; 0 = 0.2 x pitch diameter"),
        "bore_flat": (0.0, "float", "D-shaft flat depth, mm (0 = keyway instead)"),
        "keyway_width": (0.0, "float", "keyway width, mm; 0 = a quarter of the bore"),
        "keyway_depth": (0.0, "float", "keyway depth into the hub, mm; 0 = an eighth of the bore"),
        "roller_diameter": (0.0, "float", "roller types: roller diameter, mm; 0 = 0.25 x pitch "
                            "diameter"),
    },
    "flexspline": {
        "ds_coeff": (0.9, "float", "distance root circle -> neutral line, in modules"),
        "style": ("cup", ("ring", "cup", "hat"), "body: toothed ring (printable prototype), cup "
                  "(diaphragm and boss) or hat (outward flange)"),
        "face_width": (0.0, "float", "tooth face width, mm; 0 = 0.15 x pitch diameter"),
        "length": (0.0, "float", "cup/hat: axial length from the diaphragm/flange to the open end, "
                   "mm; 0 = 0.8 x pitch diameter"),
        "wall_thickness": (0.0, "float", "cup/hat wall, mm; 0 = 0.6 x the rim under the teeth"),
        "diaphragm_thickness": (0.0, "float", "cup/hat bottom, mm; 0 = 1.5 x the wall"),
        "boss_diameter": (0.0, "float", "cup: boss outer diameter, mm; 0 = 0.35 x pitch diameter"),
        "bore_diameter": (0.0, "float", "cup: boss bore, mm; 0 = 0.15 x pitch diameter"),
        "flange_diameter": (0.0, "float", "hat: flange outer diameter, mm; 0 = 1.35 x pitch diameter"),
        "flange_bolt_count": (8, "int", "hat: bolt holes in the flange"),
        "flange_bolt_diameter": (0.0, "float", "hat: flange bolt hole diameter, mm; 0 = 0.04 x "
                                 "pitch diameter"),
    },
    "circular_spline": {
        "profile": ("conjugate", ("conjugate", "involute"), "CS teeth: the synthesized conjugate, "
                    "or a standard internal involute (baseline)"),
        "pressure_angle_deg": (20.0, "float", "involute CS only: pressure angle"),
        "space_width_coeff": (0.0, "float", "involute CS only: tooth-space width on the pitch "
                              "circle, in modules; 0 = the flexspline tooth's thickness + 0.04"),
        "clearance_coeff": (0.25, "float", "radial clearance of the CS root circle over the FS tip, "
                            "in modules"),
        "tip_clearance_coeff": (-1.0, "float", "radial clearance of the CS tip circle over the FS "
                                "root, in modules; negative = same as clearance_coeff"),
        "outer_diameter": (0.0, "float", "CS outer diameter, mm; 0 = root diameter + 0.25 x pitch "
                           "diameter"),
        "face_width": (0.0, "float", "CS face width, mm; 0 = the flexspline's tooth face width"),
        "bolt_count": (8, "int", "axial bolt holes on the bolt circle (0 = none)"),
        "bolt_diameter": (0.0, "float", "bolt hole diameter, mm; 0 = 0.04 x pitch diameter"),
        "bolt_circle_diameter": (0.0, "float", "mm; 0 = midway between root circle and outer "
                                 "diameter"),
        "chamfer": (0.0, "float", "chamfer on the outer circular edges, mm"),
        "junction_blend_coeff": (0.05, "float", "half width (radial, in modules) of the blend that "
                                 "rounds each junction between conjugate branches; 0 = none"),
    },
    "print": {
        "xy_compensation": (0.0, "float", "printed parts (STL/3MF): every toothed outline moves "
                            "into its own material by this much, mm (0.05..0.15 for FDM)"),
        "tip_clearance": (0.0, "float", "printed parts: extra radial trim of every tooth tip, mm "
                          "(about 0.1 for FDM, 0.05 for resin)"),
    },
    "export": {
        "chordal_tolerance": (0.005, "float", "STL/3MF: largest distance of a facet from the true "
                              "surface, mm"),
    },
    "solver": {
        "phi_step_deg": (0.01, "float", "step of the meshing sweep over phi in [-90, 90] deg"),
    },
}

_TOOTH = {
    "double-circular-arc": {
        "ha": (0.6, "float", "addendum coefficient ha1*"),
        "hf": (0.9, "float", "dedendum coefficient hf1*"),
        "hl": (0.1, "float", "tangent point location hl1*: the convex arc meets the tangent hl*m "
               "above the pitch line"),
        "s": (1.18, "float", "tooth thickness at the pitch circle = s * m"),
        "rho_a": (1.1, "float", "addendum arc radius coefficient"),
        "rho_f": (1.1, "float", "dedendum arc radius coefficient"),
        "zeta_deg": (10.0, "float", "inclination of the common tangent to the tooth axis"),
    },
    "double-circular-arc-offsets": {
        "r1": (0.55, "float", "convex (addendum) arc radius, mm"),
        "c1": (0.2555, "float", "convex arc centre: distance left of the tooth axis, mm"),
        "e1": (0.0455, "float", "convex arc centre: distance below the pitch line, mm"),
        "r2": (0.55, "float", "concave (dedendum) arc radius, mm"),
        "c2": (0.0524, "float", "concave arc centre: distance beyond the tooth-space middle "
               "(pi m / 2), mm"),
        "e2": (0.0890, "float", "concave arc centre: distance above the pitch line, mm"),
        "ha": (0.3, "float", "addendum, mm"),
        "hf": (0.45, "float", "dedendum, mm"),
    },
    "involute": {
        "pressure_angle_deg": (20.0, "float", "pressure angle on the pitch circle"),
        "ha": (0.6, "float", "addendum coefficient"),
        "hf": (0.9, "float", "dedendum coefficient"),
        "s": (1.5708, "float", "arc tooth thickness on the pitch circle = s * m"),
        "rho_f": (0.3, "float", "root fillet radius coefficient"),
    },
}


def schema(profile: str = "double-circular-arc") -> dict:
    """Nested ``{table: {key: (default, kind, doc)}}`` for the given tooth profile."""
    out = copy.deepcopy(_COMMON)
    out["flexspline.tooth"] = {"profile": ("double-circular-arc", PROFILES, "tooth profile type"),
                               **_TOOTH[profile]}
    return out


def _defaults(profile: str) -> dict:
    return {table: {k: v[0] for k, v in keys.items()} for table, keys in schema(profile).items()}


@dataclass(frozen=True)
class Design:
    """A complete, validated design.  ``values[table][key]``; tables as in the TOML file, with
    the tooth table under ``"flexspline.tooth"``.  Build with :func:`load_design`,
    :func:`design_from_dict` or :func:`default_design`."""

    values: dict

    def __getitem__(self, dotted: str) -> Any:
        table, _, key = dotted.rpartition(".")
        return self.values[table][key]

    # --- derived quantities -------------------------------------------------------------
    @property
    def module(self) -> float:
        return self["gear.module"]

    @property
    def z1(self) -> int:
        return self["gear.z_flex"]

    @property
    def z2(self) -> int:
        return self["gear.z_circ"]

    @property
    def profile_type(self) -> str:
        return self["flexspline.tooth.profile"]

    @property
    def ds(self) -> float:
        return self["flexspline.ds_coeff"] * self.module

    @property
    def hf_mm(self) -> float:
        hf = self["flexspline.tooth.hf"]
        return hf if self.profile_type == "double-circular-arc-offsets" else hf * self.module

    @property
    def pitch_radius(self) -> float:
        return 0.5 * self.module * self.z1

    @property
    def neutral_radius(self) -> float:
        return self.pitch_radius - self.hf_mm - self.ds

    @property
    def w0(self) -> float:
        return self["wave_generator.w0_coeff"] * self.module * (self.z2 - self.z1) / 2.0

    @property
    def ratio(self) -> float:
        """Reduction ratio with the circular spline fixed, ``z1 / (z2 - z1)``."""
        return self.z1 / (self.z2 - self.z1)

    def with_values(self, changes: dict[str, Any]) -> "Design":
        """Copy with dotted keys changed (``{"flexspline.tooth.zeta_deg": 12}``), re-validated."""
        raw = copy.deepcopy(self.values)
        for dotted, value in changes.items():
            table, _, key = dotted.rpartition(".")
            if table not in raw or key not in raw[table]:
                raise DesignError(dotted, "is not a design key")
            raw[table][key] = value
        return design_from_dict(_nest(raw))

    def to_dict(self) -> dict:
        """Nested dictionary in the TOML file's layout."""
        return _nest(copy.deepcopy(self.values))

    def to_toml(self) -> str:
        return dumps_toml(self.to_dict())


def _nest(flat_tables: dict) -> dict:
    out: dict = {}
    for table, keys in flat_tables.items():
        node = out
        for part in table.split("."):
            node = node.setdefault(part, {})
        node.update(keys)
    return out


def _flatten_tables(data: dict, prefix: str = "") -> dict:
    """``{"flexspline": {"ds_coeff": .., "tooth": {...}}}`` -> ``{"flexspline": {...},
    "flexspline.tooth": {...}}``."""
    out: dict = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten_tables(value, name + "."))
        else:
            out.setdefault(prefix[:-1], {})[key] = value
    return out


def design_from_dict(data: dict) -> Design:
    """Validate a nested dictionary (as read from TOML) and fill in defaults."""
    if not isinstance(data, dict):
        raise DesignError("", "a design must be a table of tables")
    tables = _flatten_tables(data)
    tooth = tables.get("flexspline.tooth", {})
    profile = tooth.get("profile", "double-circular-arc")
    if profile not in PROFILES:
        raise DesignError("flexspline.tooth.profile", f"= {profile!r} is not one of {', '.join(PROFILES)}")
    sch = schema(profile)
    values = _defaults(profile)
    for table, keys in tables.items():
        if table not in sch:
            raise DesignError(table, f"unknown table [{table}]; known tables: {', '.join(sch)}")
        unknown = sorted(set(keys) - set(sch[table]))
        if unknown:
            hint = ""
            if table == "flexspline.tooth":
                hint = f" for profile {profile!r}"
            raise DesignError(f"{table}.{unknown[0]}", f"unknown key{hint} (unknown: {', '.join(unknown)}; "
                              f"known: {', '.join(sch[table])})")
        for key, value in keys.items():
            default, kind, _ = sch[table][key]
            values[table][key] = _coerce(f"{table}.{key}", value, kind)
    design = Design(values)
    _check_ranges(design)
    return design


def _coerce(dotted, value, kind):
    if isinstance(kind, tuple):
        if value not in kind:
            raise DesignError(dotted, f"= {value!r} is not one of {', '.join(kind)}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DesignError(dotted, f"= {value!r} must be a number")
    if kind == "int":
        if float(value) != int(value):
            raise DesignError(dotted, f"= {value!r} must be a whole number")
        return int(value)
    value = float(value)
    if not math.isfinite(value):
        raise DesignError(dotted, f"= {value!r} must be finite")
    return value


def _check_ranges(d: Design):
    m = d.module
    if not 0.05 <= m <= 20:
        raise DesignError("gear.module", f"= {m:g} must lie in [0.05, 20] mm")
    if d.z1 < 20:
        raise DesignError("gear.z_flex", f"= {d.z1} must be at least 20")
    if d.z2 <= d.z1:
        raise DesignError("gear.z_circ", f"= {d.z2} must be greater than z_flex = {d.z1}")
    if (d.z2 - d.z1) % 2:
        raise DesignError("gear.z_circ", f"= {d.z2}: z_circ - z_flex = {d.z2 - d.z1} must be even "
                          "(two-wave drive)")
    if not 0.3 <= d["wave_generator.w0_coeff"] <= 2.0:
        raise DesignError("wave_generator.w0_coeff", f"= {d['wave_generator.w0_coeff']:g} must lie in "
                          "[0.3, 2.0]")
    if not 0.2 <= d["flexspline.ds_coeff"] <= 5.0:
        raise DesignError("flexspline.ds_coeff", f"= {d['flexspline.ds_coeff']:g} must lie in [0.2, 5]")
    for key, lo, hi in (("clearance_coeff", 0.0, 2.0), ("junction_blend_coeff", 0.0, 0.5)):
        v = d[f"circular_spline.{key}"]
        if not lo <= v <= hi:
            raise DesignError(f"circular_spline.{key}", f"= {v:g} must lie in [{lo:g}, {hi:g}]")
    tip_c = d["circular_spline.tip_clearance_coeff"]
    if tip_c > 2.0:
        raise DesignError("circular_spline.tip_clearance_coeff", f"= {tip_c:g} must be at most 2")
    step = d["solver.phi_step_deg"]
    if not 0.001 <= step <= 0.5:
        raise DesignError("solver.phi_step_deg", f"= {step:g} must lie in [0.001, 0.5] deg")
    if d["wave_generator.bearing_thickness"] < 0:
        raise DesignError("wave_generator.bearing_thickness", "must not be negative")
    if d.neutral_radius <= 0:
        raise DesignError("flexspline.ds_coeff", "puts the neutral line at or below the axis")


def default_design() -> Design:
    return design_from_dict({})


def load_design(path: str | Path) -> Design:
    """Read and validate a TOML design file; errors name the key (or the file)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise DesignError("", f"cannot read design file {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise DesignError("", f"design file {path} is not UTF-8 text") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignError("", f"design file {path} is not valid TOML: {exc}") from None
    return design_from_dict(data)


def dumps_toml(data: dict) -> str:
    """Minimal TOML writer for a design (tables of scalars)."""
    lines: list[str] = []

    def emit(prefix, node):
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict)}
        if scalars:
            lines.append(f"[{prefix}]")
            for k, v in scalars.items():
                lines.append(f"{k} = {_toml_value(v)}")
            lines.append("")
        for k, v in node.items():
            if isinstance(v, dict):
                emit(f"{prefix}.{k}" if prefix else k, v)

    emit("", data)
    return "\n".join(lines)


def _toml_value(v):
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def template_text(profile: str = "double-circular-arc") -> str:
    """The default design as a commented TOML file (every key, its default and meaning)."""
    sch = schema(profile)
    lines = ["# hdcad design file: every key with its default.  Units: mm and degrees.",
             "# Generated by hdcad.design.template_text(); remove what you do not change.", ""]
    for table, keys in sch.items():
        lines.append(f"[{table}]")
        for key, (default, kind, doc) in keys.items():
            if table == "flexspline.tooth" and key == "profile":
                default = profile
            value = _toml_value(default)
            choices = f" ({' | '.join(kind)})" if isinstance(kind, tuple) else ""
            lines.append(f"{f'{key} = {value}':<34} # {doc}{choices}")
        lines.append("")
    return "\n".join(lines)
