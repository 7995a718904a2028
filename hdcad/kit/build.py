"""``hdcad build --kit``: every printed part of the pancake kit (STL each, all in ``kit.3mf``),
the fit coupons (STL each, all in ``coupons.3mf``), ``bom.csv``, ``ASSEMBLY.md``, the dynamic
spline's outline and domains (``dynamic_spline_tooth.csv``, ``dynamic_spline.json``) and
``fit-report.md`` (:mod:`hdcad.kit.overlap`), into an :class:`~hdcad.atomic.OutputSet`; with
``--format step`` every printed part as a nominal STEP solid (:mod:`hdcad.kit.step`) and
``kit-assembly.step``.

Parts are laid out for printing (flat face down, centred on the bed's origin) and checked: each
mesh watertight (manifold3d status) and inside the design's bed (``kit.bed_x``, ``kit.bed_y``,
``kit.bed_height``).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass

import numpy as np

from hdcad.cad.mesh import write_stl
from hdcad.errors import DesignError
from hdcad.geometry.parts import CircularSplinePlan, PartGeometry, part_geometry
from hdcad.kit.coupons import fit_coupons
from hdcad.kit.documents import PrintedPart, assembly_markdown, bom_csv, bom_rows
from hdcad.kit.meshes import kit_meshes
from hdcad.kit.overlap import fit_markdown, fit_report
from hdcad.kit.pancake import PancakeLayout, dynamic_spline_plan, pancake_geometry, pancake_layout
from hdcad.kit.settings import BED_KEYS, KitSettings, check_printable, kit_settings
from hdcad.kit.stack import KitStack, kit_stack
from hdcad.kit.threemf import write_3mf_objects
from hdcad.kit.wave_generator import KitWaveGenerator, kit_wave_generator
from hdcad.solver import Solution
from hdcad.solver.dynamic_spline import DynamicSplineSolution, contact_summary, solve_dynamic_spline

# name -> (material, flipped for printing, how it lies, where it goes)
PRINTED = {
    "flexspline": ("PETG or nylon (PA)", False, "flat",
                   "the toothed ring on the wave generator, in both splines"),
    "circular spline": ("PLA or PETG", False, "flat", "fixed ring (motor side), bolted to the housing"),
    "dynamic spline": ("PLA or PETG", True, "toothed end down, spigot up",
                       "turns with the flexspline: the output, on the output bearing"),
    "output cover": ("PLA or PETG", False, "floor down",
                     "holds the output bearing, bolted under the circular spline"),
    "cam": ("PLA or PETG", True, "shoulder down", "wave generator: inside the flexible bearing"),
    "sleeve": ("PETG", False, "flat", "between the bearing's outer race and the flexspline bore"),
    "coupling": ("PETG", True, "collar down", "on the motor shaft, hexagon in the cam"),
    "housing": ("PLA or PETG", True, "plate down", "spacer ring on the circular spline, motor plate"),
}


@dataclass(frozen=True)
class KitPart:
    """One printed mesh as written: name, file, size on the bed (mm), triangles."""

    name: str
    file: str
    size: tuple[float, float, float]
    triangles: int


@dataclass(frozen=True)
class KitResult:
    """What ``build_kit`` wrote: the printed parts and coupons, and the timings (s)."""

    parts: list[KitPart]
    times: dict[str, float]


def file_stem(name: str) -> str:
    return name.replace(" ", "_").replace("+", "p").replace("-", "m").replace(".", "_")


def for_printing(mesh, flip: bool):
    """The mesh turned over (about x) when ``flip``, lying on z = 0, centred on the origin."""
    if flip:
        mesh = mesh.rotate((180.0, 0.0, 0.0))
    lo = np.asarray(mesh.bounding_box()[:3])
    hi = np.asarray(mesh.bounding_box()[3:])
    c = 0.5 * (lo + hi)
    return mesh.translate((-float(c[0]), -float(c[1]), -float(lo[2])))


def checked(name: str, mesh, settings: KitSettings) -> KitPart:
    """Refuse a mesh that is not watertight (a program error) or does not fit the bed (a
    DesignError naming the bed's key that is too small)."""
    import manifold3d as m3
    if mesh.status() != m3.Error.NoError or mesh.is_empty():
        raise RuntimeError(f"the {name} mesh is not a valid solid ({mesh.status()})")
    box = mesh.bounding_box()
    size = (float(box[3] - box[0]), float(box[4] - box[1]), float(box[5] - box[2]))
    for key, s, b in zip(BED_KEYS, size, settings.bed, strict=True):
        if s > b:
            raise DesignError(key, f"= {b:g} mm: the {name} ({size[0]:.1f} x {size[1]:.1f} x "
                              f"{size[2]:.1f} mm) does not fit the "
                              f"{' x '.join(f'{v:g}' for v in settings.bed)} mm bed")
    return KitPart(name, f"{file_stem(name)}.stl", size, mesh.num_tri())


CHORD_TOL_COEFF = 4e-4      # the dynamic spline's outline kept to this many modules, as the CS's


@dataclass(frozen=True)
class KitPlan:
    """Everything the kit's files are made from: part plans (the circular spline on its half of
    the ring), the dynamic spline's synthesis, plan and layout, wave generator, stack, settings."""

    sol: Solution
    geometry: PartGeometry
    wave_generator: KitWaveGenerator
    stack: KitStack
    settings: KitSettings
    dynamic: DynamicSplineSolution
    dynamic_plan: CircularSplinePlan
    layout: PancakeLayout


def plan_kit(sol: Solution, settings: KitSettings | None = None) -> KitPlan:
    """The kit of a solved design, every printability problem a DesignError naming its key;
    ``settings``: the design's own (:func:`~hdcad.kit.settings.kit_settings`) unless given."""
    settings = settings or kit_settings(sol.design)
    motor = check_printable(sol.design, settings)
    g = part_geometry(sol)
    layout = pancake_layout(g)
    g = pancake_geometry(g, layout)
    ds = solve_dynamic_spline(sol.design)
    ds_plan = dynamic_spline_plan(g, ds, layout, CHORD_TOL_COEFF * sol.design.module)
    wg = kit_wave_generator(sol, g.flexspline.teeth_z, motor, settings)
    stack = kit_stack(g, wg, motor, settings, layout.cover_bottom)
    return KitPlan(sol, g, wg, stack, settings, ds, ds_plan, layout)


def write_dynamic_spline(ds: DynamicSplineSolution, out) -> None:
    """``dynamic_spline_tooth.csv`` (one pitch of its outline, as ``circular_spline_tooth.csv``)
    and ``dynamic_spline.json`` (its teeth, radii and conjugate domains)."""
    np.savetxt(out.path("dynamic_spline_tooth.csv"), ds.outline, delimiter=",", header="x_mm,y_mm",
               comments="", fmt="%.9f")
    out.path("dynamic_spline.json").write_text(json.dumps(ds.to_dict(), indent=2) + "\n")


def write_step(plan: KitPlan, out) -> None:
    """Every printed part of the kit as a nominal STEP solid, and ``kit-assembly.step``."""
    import build123d as bd  # OCCT: only with --format step

    from hdcad.cad.build123d_parts import circular_spline_solid, flexspline_solid
    from hdcad.kit.step import check_step_solid, kit_solids
    g = plan.geometry
    shapes = {"flexspline": flexspline_solid(g.flexspline),
              "circular spline": circular_spline_solid(g.circular_spline)}
    shapes |= kit_solids(plan.wave_generator, plan.stack, plan.dynamic_plan, plan.layout)
    for name, shape in shapes.items():
        check_step_solid(name, shape)
        shape.label = name
    for name, shape in shapes.items():
        bd.export_step(shape, str(out.path(f"{file_stem(name)}.step")))
    bd.export_step(bd.Compound(label="pancake kit", children=list(shapes.values())),
                   str(out.path("kit-assembly.step")))


def build_kit(plan: KitPlan, out, step: bool = False) -> KitResult:
    """Write the kit into the OutputSet ``out`` (see module doc); with ``step`` every printed
    part's STEP too."""
    d, g, wg, stack, settings = plan.sol.design, plan.geometry, plan.wave_generator, plan.stack, plan.settings
    t = time.perf_counter()
    tol = d.export.chordal_tolerance
    assembled = kit_meshes(g, wg, stack, d.print.xy_compensation, d.print.tip_clearance, tol,
                           plan.dynamic_plan, plan.layout)
    coupons = fit_coupons(g, wg, d.print.tip_clearance, settings, tol, plan.dynamic_plan)
    times = {"kit meshes": time.perf_counter() - t}
    t = time.perf_counter()
    plate = {name: for_printing(m, PRINTED[name][1]) for name, m in assembled.items()}
    coupon_plate = {name: for_printing(m, False) for name, m in coupons.items()}
    written = [checked(n, m, settings) for n, m in (plate | coupon_plate).items()]
    for part, mesh in zip(written, (plate | coupon_plate).values(), strict=True):
        write_stl(mesh, out.path(part.file), part.name, tol)     # float32-watertight or an error
    write_3mf_objects(plate, out.path("kit.3mf"))
    write_3mf_objects(coupon_plate, out.path("coupons.3mf"))
    parts = [PrintedPart(n, f"{file_stem(n)}.stl", PRINTED[n][0], PRINTED[n][2], PRINTED[n][3])
             for n in plate]
    rows = bom_rows(parts, wg, stack, plan.layout)
    out.path("bom.csv").write_text(bom_csv(rows))
    text = assembly_markdown(d, parts, rows, wg, stack, settings, plan.layout, contact_summary(plan.dynamic),
                             [f"{file_stem(n)}.stl" for n in coupons])
    out.path("ASSEMBLY.md").write_text(text)
    write_dynamic_spline(plan.dynamic, out)
    times["kit files"] = time.perf_counter() - t
    t = time.perf_counter()
    out.path("fit-report.md").write_text(fit_markdown(fit_report(plan, printed=assembled)))
    times["fit report"] = time.perf_counter() - t
    if step:
        t = time.perf_counter()
        write_step(plan, out)
        times["kit step"] = time.perf_counter() - t
    return KitResult(written, times)
