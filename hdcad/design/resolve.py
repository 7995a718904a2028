"""The design resolver: a nested dictionary (as read from TOML) in, a validated :class:`Design` out.

This is the one place where design values are checked and where every ``0 = automatic`` value
is resolved.  :func:`design_from_dict` coerces each key against the schema
(:mod:`hdcad.design.schema`), checks its limits and the relations between keys (tooth counts,
rim and body dimensions, bolt patterns), and builds the typed, frozen parameter objects of
:mod:`hdcad.design.params`.  Everything downstream reads those objects.

Derived quantities (all mm): pitch radius ``r1 = m z1 / 2``, root radius ``r_f1 = r1 - hf m``,
neutral radius ``r_m = r_f1 - ds m``, maximum radial deformation
``w0 = w0_coeff * m * (z2 - z1) / 2``.  (For the ``double-circular-arc-offsets`` profile ``hf``
and ``ha`` are given in mm.)  Every kinematic model puts the neutral line at ``r_m + w0`` on the
major axis, so the circular spline's working band is known here too: tip circle
``r_m + w0 + ds + c_tip m``, root circle ``r_m + w0 + (r_a1 - r_m) + c m``.

Checks that need the deformed curves (room for the cam or the rollers inside the bore) belong
to the part plans in :mod:`hdcad.geometry.parts`.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any

from hdcad.design import params as P
from hdcad.design.schema import PROFILES, TABLE_KEYS, Key, defaults, schema
from hdcad.design.writer import dumps_toml
from hdcad.errors import DesignError


@dataclass(frozen=True)
class Design:
    """A complete, validated design.

    ``values[table][key]`` holds the values as given (tables as in the TOML file, the tooth
    table under ``"flexspline.tooth"``); the typed attributes hold them resolved.  Build with
    :func:`design_from_dict`, :func:`hdcad.design.load_design` or :func:`default_design`."""

    values: dict
    gear: P.GearParams = field(compare=False, repr=False)
    tooth: P.ToothParams = field(compare=False, repr=False)
    wave_generator: P.WaveGeneratorParams = field(compare=False, repr=False)
    flexspline: P.FlexsplineParams = field(compare=False, repr=False)
    circular_spline: P.CircularSplineParams = field(compare=False, repr=False)
    print: P.PrintParams = field(compare=False, repr=False)
    export: P.ExportParams = field(compare=False, repr=False)
    solver: P.SolverParams = field(compare=False, repr=False)
    kit: P.KitParams = field(compare=False, repr=False)

    def __getitem__(self, dotted: str) -> Any:
        """The value of a dotted key as given in the file (``"gear.z_flex"``)."""
        table, _, key = dotted.rpartition(".")
        return self.values[table][key]

    # --- the quantities every layer uses ---------------------------------------------------
    @property
    def module(self) -> float:
        return self.gear.module

    @property
    def z1(self) -> int:
        return self.gear.z_flex

    @property
    def z2(self) -> int:
        return self.gear.z_circ

    @property
    def profile_type(self) -> str:
        return self.tooth.profile

    @property
    def ds(self) -> float:
        return self.flexspline.ds

    @property
    def hf_mm(self) -> float:
        return self.pitch_radius - self.flexspline.root_radius

    @property
    def pitch_radius(self) -> float:
        return self.gear.pitch_radius

    @property
    def neutral_radius(self) -> float:
        return self.flexspline.neutral_radius

    @property
    def w0(self) -> float:
        return self.wave_generator.w0

    @property
    def ratio(self) -> float:
        """Reduction ratio with the circular spline fixed, ``z1 / (z2 - z1)``."""
        return self.gear.ratio

    # --- changed copies and the file form -----------------------------------------------------
    def key(self, name: str) -> str:
        """The dotted key for ``name``: dotted already, or a short name unique in this design."""
        keys = [f"{t}.{k}" for t, ks in self.values.items() for k in ks]
        if name in keys:
            return name
        hits = [k for k in keys if k.rsplit(".", 1)[1] == name]
        if len(hits) == 1:
            return hits[0]
        if not hits:
            raise DesignError(name, "is not a design key (see templates/default.toml)")
        raise DesignError(name, f"is ambiguous: {', '.join(hits)}; give the dotted key")

    def with_values(self, changes: dict[str, Any]) -> Design:
        """Copy with dotted keys changed (``{"flexspline.tooth.zeta_deg": 12}``), re-validated."""
        raw = copy.deepcopy(self.values)
        for dotted, value in changes.items():
            table, _, key = dotted.rpartition(".")
            if table not in raw or (key not in raw[table] and key not in TABLE_KEYS.get(table, {})):
                raise DesignError(dotted, "is not a design key")
            raw[table][key] = value
        return design_from_dict(nest_tables(raw))

    def to_dict(self) -> dict:
        """Nested dictionary in the TOML file's layout."""
        return nest_tables(copy.deepcopy(self.values))

    def to_toml(self) -> str:
        return dumps_toml(self.to_dict())


def nest_tables(flat_tables: dict) -> dict:
    """``{"flexspline": {...}, "flexspline.tooth": {...}}`` -> the nested TOML layout."""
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


def default_design() -> Design:
    return design_from_dict({})


def design_from_dict(data: dict) -> Design:
    """Validate a nested dictionary (as read from TOML), fill in defaults, resolve."""
    values = _coerced_values(data)
    _check_limits(values)
    return _resolve(values)


# --- step 1: every key known and of its kind -------------------------------------------------
def _coerced_values(data: dict) -> dict:
    if not isinstance(data, dict):
        raise DesignError("", "a design must be a table of tables")
    tables = _flatten_tables(data)
    profile = tables.get("flexspline.tooth", {}).get("profile", "double-circular-arc")
    if profile not in PROFILES:
        raise DesignError("flexspline.tooth.profile",
                          f"= {profile!r} is not one of {', '.join(PROFILES)}")
    sch = schema(profile)
    values = defaults(profile)
    for table, keys in tables.items():
        if table not in sch:
            raise DesignError(table, f"unknown table [{table}]; known tables: {', '.join(sch)}")
        tabular = TABLE_KEYS.get(table, {})
        unknown = sorted(set(keys) - set(sch[table]) - set(tabular))
        if unknown:
            hint = f" for profile {profile!r}" if table == "flexspline.tooth" else ""
            raise DesignError(f"{table}.{unknown[0]}", f"unknown key{hint} (unknown: "
                              f"{', '.join(unknown)}; known: {', '.join(sch[table])})")
        for key, value in keys.items():
            dotted = f"{table}.{key}"
            values[table][key] = (_coerce_table(dotted, value, tabular[key]) if key in tabular
                                  else _coerce(dotted, value, sch[table][key]))
    return values


def _coerce_table(dotted: str, value: Any, spec: Key) -> list[list[float]]:
    """A table key: two or more ``[a, b]`` rows of finite numbers, ``a`` increasing, ``b`` in
    the key's range (an empty table is the key's default)."""
    if not isinstance(value, (list, tuple)):
        raise DesignError(dotted, f"= {value!r} must be a list of [z, w/w0] rows")
    rows = []
    for row in value:
        ok = isinstance(row, (list, tuple)) and len(row) == 2 and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in row)
        if not ok:
            raise DesignError(dotted, f"row {row!r} must be two finite numbers [z, w/w0]")
        rows.append([float(row[0]), float(row[1])])
    if len(rows) == 1:
        raise DesignError(dotted, "needs two or more rows (or none for the default law)")
    z = [r[0] for r in rows]
    if any(b <= a for a, b in zip(z[:-1], z[1:], strict=True)):
        raise DesignError(dotted, f"z = {', '.join(f'{v:g}' for v in z)} must increase from row to row")
    lo = -math.inf if spec.lo is None else spec.lo
    hi = math.inf if spec.hi is None else spec.hi
    bad = [r[1] for r in rows if not lo <= r[1] <= hi]
    if bad:
        raise DesignError(dotted, f"w/w0 = {bad[0]:g} must lie in [{lo!r}, {hi!r}]")
    return rows


def _coerce(dotted: str, value: Any, spec: Key) -> Any:
    kind = spec.kind
    if isinstance(kind, tuple):
        if value not in kind:
            raise DesignError(dotted, f"= {value!r} is not one of {', '.join(kind)}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DesignError(dotted, f"= {value!r} must be a number")
    if isinstance(value, float) and not math.isfinite(value):
        raise DesignError(dotted, f"= {value!r} must be finite")
    if kind == "int":
        if isinstance(value, float) and not value.is_integer():
            raise DesignError(dotted, f"= {value!r} must be a whole number")
        return int(value)
    return float(value)


# --- step 2: limits of single keys and relations between them --------------------------------
def _check_limits(values: dict) -> None:
    profile = values["flexspline.tooth"]["profile"]
    for table, keys in schema(profile).items():
        for key, spec in keys.items():
            _check_key(f"{table}.{key}", values[table][key], spec)
    z1, z2 = values["gear"]["z_flex"], values["gear"]["z_circ"]
    if z2 <= z1:
        raise DesignError("gear.z_circ", f"= {z2} must be greater than z_flex = {z1}")
    if (z2 - z1) % 2:
        raise DesignError("gear.z_circ", f"= {z2}: z_circ - z_flex = {z2 - z1} must be even "
                          "(two-wave drive)")


def _check_key(dotted: str, value: Any, spec: Key) -> None:
    """The supported range of one key (``0`` passes where it means automatic)."""
    if isinstance(spec.kind, tuple) or (spec.auto and value == 0):
        return
    lo, hi = spec.lo, spec.hi
    below = lo is not None and (value <= lo if spec.lo_open else value < lo)
    if not below and (hi is None or value <= hi):
        return
    unit = f" {spec.unit}" if spec.unit else ""
    if spec.auto and value < 0:
        raise DesignError(dotted, f"= {value:g} must not be negative (0 = automatic)")
    if lo is not None and hi is not None:
        interval = f"({lo!r}, {hi!r}]" if spec.lo_open else f"[{lo!r}, {hi!r}]"
        raise DesignError(dotted, f"= {value:g} must lie in {interval}{unit}")
    if lo is not None:
        bound = "greater than" if spec.lo_open else "at least"
        raise DesignError(dotted, f"= {value:g} must be {bound} {lo:g}{unit}")
    raise DesignError(dotted, f"= {value:g} must be at most {hi:g}{unit}")


# --- step 3: typed parameters with every automatic value resolved ----------------------------
def _auto(value: float, default: float) -> float:
    """``0 = automatic``: the value itself when positive, else ``default``."""
    return value if value > 0 else default


def _resolve(values: dict) -> Design:
    g = values["gear"]
    gear = P.GearParams(module=g["module"], z_flex=g["z_flex"], z_circ=g["z_circ"])
    t = dict(values["flexspline.tooth"])
    tooth = P.TOOTH_CLASSES[t.pop("profile")](**t)
    flex = _flexspline(values["flexspline"], gear, tooth)
    wg = _wave_generator(values["wave_generator"], gear, flex)
    cs = _circular_spline(values["circular_spline"], gear, flex, wg)
    return Design(values, gear=gear, tooth=tooth, wave_generator=wg, flexspline=flex,
                  circular_spline=cs, print=P.PrintParams(**values["print"]),
                  export=P.ExportParams(**values["export"]),
                  solver=P.SolverParams(**values["solver"]), kit=_kit(values["kit"]))


def _tooth_heights(gear: P.GearParams, tooth: P.ToothParams) -> tuple[float, float]:
    """Addendum and dedendum in mm."""
    if isinstance(tooth, P.DCAOffsetsTooth):
        return tooth.ha, tooth.hf
    return tooth.ha * gear.module, tooth.hf * gear.module


def _flexspline(v: dict, gear: P.GearParams, tooth: P.ToothParams) -> P.FlexsplineParams:
    m, dia = gear.module, gear.pitch_diameter
    ha, hf = _tooth_heights(gear, tooth)
    ds = v["ds_coeff"] * m
    root = gear.pitch_radius - hf
    r_m = root - ds
    if r_m <= 0:
        raise DesignError("flexspline.ds_coeff", "puts the neutral line at or below the axis")
    style = v["style"]
    face = _auto(v["face_width"], 0.15 * dia)
    length = _auto(v["length"], 0.8 * dia) if style != "ring" else face
    rim = 2 * ds
    wall = _auto(v["wall_thickness"], 0.6 * rim)
    td = _auto(v["diaphragm_thickness"], 1.5 * wall)
    fs = P.FlexsplineParams(
        ds_coeff=v["ds_coeff"], ds=ds, style=style, neutral_radius=r_m, root_radius=root,
        tip_radius=gear.pitch_radius + ha, face_width=face, length=length, wall_thickness=wall,
        diaphragm_thickness=td, boss_diameter=_auto(v["boss_diameter"], 0.35 * dia),
        bore_diameter=_auto(v["bore_diameter"], 0.15 * dia),
        flange_diameter=_auto(v["flange_diameter"], 1.35 * dia),
        flange_bolt_count=v["flange_bolt_count"],
        flange_bolt_diameter=_auto(v["flange_bolt_diameter"], 0.04 * dia),
        face_teeth=v["face_teeth"], cs_section=v["cs_section"],
        coning_table=tuple(tuple(row) for row in v.get("coning_table", ())))
    if style != "ring":
        _check_body(fs)
    return fs


def _check_body(fs: P.FlexsplineParams) -> None:
    """Cup and hat bodies that can be built: wall, length, diaphragm, boss, flange, bolts."""
    wall, face, length, td = fs.wall_thickness, fs.face_width, fs.length, fs.diaphragm_thickness
    rim, r_in = fs.rim_thickness, fs.inner_radius
    if wall >= rim - 1e-9:
        raise DesignError("flexspline.wall_thickness", f"= {wall:g} mm is not thinner than the rim "
                          f"under the teeth ({rim:.4g} mm = 2 ds_coeff m); the wall must be less")
    if length < face + 2 * wall:
        raise DesignError("flexspline.length", f"= {length:g} mm leaves no wall below the teeth "
                          f"(face width {face:g} mm); it must exceed {face + 2 * wall:.4g} mm")
    boss, bore = 0.5 * fs.boss_diameter, 0.5 * fs.bore_diameter
    if fs.style == "cup":
        if not bore < boss < r_in:
            raise DesignError("flexspline.boss_diameter", f"= {2 * boss:g} mm must lie between the "
                              f"bore ({2 * bore:g} mm) and the flexspline bore ({2 * r_in:.4g} mm)")
        if 3 * td >= length - face:
            raise DesignError("flexspline.diaphragm_thickness", f"= {td:g} mm: diaphragm and boss "
                              f"({3 * td:.4g} mm) do not fit below the teeth ({length - face:.4g} mm)")
        return
    if td >= length - face:
        raise DesignError("flexspline.diaphragm_thickness", f"= {td:g} mm: the hat's flange (as "
                          f"thick as the diaphragm) does not fit below the teeth "
                          f"({length - face:.4g} mm)")
    flange_r, wall_out = 0.5 * fs.flange_diameter, r_in + wall
    if flange_r <= wall_out:
        raise DesignError("flexspline.flange_diameter", f"= {2 * flange_r:g} mm must exceed the "
                          f"wall's outer diameter {2 * wall_out:.4g} mm")
    if fs.flange_bolt_count and fs.flange_bolt_diameter >= flange_r - wall_out:
        raise DesignError("flexspline.flange_bolt_diameter", f"= {fs.flange_bolt_diameter:g} mm "
                          f"does not fit on the flange (radial width {flange_r - wall_out:.4g} mm)")


def _wave_generator(v: dict, gear: P.GearParams, fs: P.FlexsplineParams) -> P.WaveGeneratorParams:
    dia = gear.pitch_diameter
    bore = _auto(v["bore_diameter"], 0.2 * dia)
    if v["bore_flat"] >= 0.5 * bore:
        raise DesignError("wave_generator.bore_flat", f"= {v['bore_flat']:g} mm must be less than "
                          "the bore radius")
    return P.WaveGeneratorParams(
        type=v["type"], w0_coeff=v["w0_coeff"], model=v["model"],
        roller_angle_deg=v["roller_angle_deg"],
        w0=v["w0_coeff"] * gear.module * (gear.z_circ - gear.z_flex) / 2.0,
        bearing_thickness=_auto(v["bearing_thickness"], 0.1 * dia), bore_diameter=bore,
        bore_flat=v["bore_flat"], keyway_width=_auto(v["keyway_width"], 0.25 * bore),
        keyway_depth=_auto(v["keyway_depth"], 0.125 * bore),
        roller_diameter=_auto(v["roller_diameter"], 0.25 * dia))


def _circular_spline(v: dict, gear: P.GearParams, fs: P.FlexsplineParams,
                     wg: P.WaveGeneratorParams) -> P.CircularSplineParams:
    m, dia = gear.module, gear.pitch_diameter
    c_tip = v["clearance_coeff"] if v["tip_clearance_coeff"] < 0 else v["tip_clearance_coeff"]
    rho0 = fs.neutral_radius + wg.w0              # the neutral line on the major axis
    tip = rho0 + fs.ds + c_tip * m
    root = rho0 + (fs.tip_radius - fs.neutral_radius) + v["clearance_coeff"] * m
    r_out = 0.5 * _auto(v["outer_diameter"], 2 * root + 0.25 * dia)
    if r_out <= root + 0.5 * m:
        raise DesignError("circular_spline.outer_diameter", f"= {2 * r_out:g} mm must exceed the "
                          f"CS root diameter + one module ({2 * root + m:.4g} mm)")
    face = _auto(v["face_width"], fs.face_width)
    n = v["bolt_count"]
    bdia = _auto(v["bolt_diameter"], 0.04 * dia)
    bc = _auto(v["bolt_circle_diameter"], root + r_out)
    if n:
        if not root + 0.5 * bdia < 0.5 * bc < r_out - 0.5 * bdia:
            raise DesignError("circular_spline.bolt_circle_diameter",
                              f"= {bc:g} mm puts the holes (diameter {bdia:g} mm) outside the ring "
                              f"between the root circle ({2 * root:.4g} mm) and the outer "
                              f"diameter ({2 * r_out:.4g} mm)")
        if bc * math.sin(math.pi / n) <= bdia:
            raise DesignError("circular_spline.bolt_count", f"= {n}: holes of {bdia:g} mm overlap "
                              f"on the {bc:g} mm bolt circle")
    chamfer = v["chamfer"]
    if chamfer < 0 or chamfer >= min(0.5 * face, r_out - root):
        raise DesignError("circular_spline.chamfer", f"= {chamfer:g} mm must be below half the "
                          "face width and the ring's radial width")
    return P.CircularSplineParams(
        profile=v["profile"], pressure_angle_deg=v["pressure_angle_deg"],
        space_width_coeff=v["space_width_coeff"], clearance_coeff=v["clearance_coeff"],
        tip_clearance_coeff=c_tip, tip_radius=tip, root_radius=root, outer_diameter=2 * r_out,
        face_width=face, bolt_count=n, bolt_diameter=bdia, bolt_circle_diameter=bc,
        chamfer=chamfer, junction_blend_coeff=v["junction_blend_coeff"])


def _kit(v: dict) -> P.KitParams:
    """The printed kit's settings, checked against each other: a layer no higher than the nozzle
    is wide, a sleeve range from at least one nozzle width up to a larger maximum."""
    kit = P.KitParams(**v)
    if kit.layer_height > kit.nozzle:
        raise DesignError("kit.layer_height", f"= {kit.layer_height:g} mm must not exceed the "
                          f"nozzle (kit.nozzle = {kit.nozzle:g} mm)")
    if kit.min_sleeve < kit.nozzle:
        raise DesignError("kit.min_sleeve", f"= {kit.min_sleeve:g} mm is thinner than one line of "
                          f"the nozzle (kit.nozzle = {kit.nozzle:g} mm); it must be at least that")
    if kit.min_sleeve >= kit.max_sleeve:
        raise DesignError("kit.min_sleeve", f"= {kit.min_sleeve:g} mm must be less than "
                          f"kit.max_sleeve = {kit.max_sleeve:g} mm")
    return kit
