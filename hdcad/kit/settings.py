"""Kit settings (the design's ``[kit]`` table and the coupon compensations) and the printability
checks.

:class:`KitSettings` carries the kit's own choices: the design file's ``[kit]`` table
(:class:`~hdcad.design.params.KitParams`: the printer's bed, the print settings, the sleeve
limits of the flexible bearing, the coupons, the housing's plate and the coupling's collar) and
the fit-coupon compensations, which the command line chooses (``--compensations``).
:func:`kit_settings` makes them for a design, :func:`kit_motor` picks the stepper motor from the
design's input bore, and :func:`check_printable` refuses a design a maker cannot print and run,
each problem one :class:`~hdcad.errors.DesignError` naming the design key.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from hdcad.design.params import KitParams
from hdcad.design.resolve import Design
from hdcad.errors import DesignError
from hdcad.kit.standard_parts import MOTORS, Motor

DEFAULT_COMPENSATIONS = (-0.1, 0.0, 0.1)
COMPENSATION_LIMIT = 0.5          # mm: a larger XY compensation is a printer fault, not a fit
MIN_PRINTED_MODULE = 0.5          # mm: the smallest printed teeth the kit makes, whatever the nozzle
MODULE_PER_NOZZLE = 1.25          # and no module below 1.25 nozzle widths (0.5 mm at 0.4 mm)
BED_KEYS = ("kit.bed_x", "kit.bed_y", "kit.bed_height")     # the design keys of ``bed``, in order


@dataclass(frozen=True, kw_only=True)
class KitSettings(KitParams):
    """Choices of the printed kit (mm): the design's ``[kit]`` table (the fields of
    :class:`~hdcad.design.params.KitParams`, each a key of :mod:`hdcad.design.schema` with its
    meaning and range) and ``compensations``, the XY compensations of the fit coupons."""

    compensations: tuple[float, ...] = DEFAULT_COMPENSATIONS


def kit_settings(design: Design, compensations: tuple[float, ...] = DEFAULT_COMPENSATIONS) -> KitSettings:
    """The kit settings of ``design`` (its ``[kit]`` table) with the coupons' ``compensations``."""
    return KitSettings(**dataclasses.asdict(design.kit), compensations=compensations)


def parse_compensations(text: str) -> tuple[float, ...]:
    """``"-0.1,0,0.1"`` -> the coupon compensations; a bad list is one error naming ``--kit``."""
    try:
        values = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise DesignError("--compensations", f"{text!r}: give compensations in mm, comma separated "
                          "(e.g. -0.1,0,0.1)") from None
    if not 1 <= len(values) <= 9:
        raise DesignError("--compensations", f"{text!r}: give 1 to 9 compensations")
    for v in values:
        if not (math.isfinite(v) and abs(v) <= COMPENSATION_LIMIT):
            raise DesignError("--compensations", f"compensation {v:g} mm must lie in "
                              f"[-{COMPENSATION_LIMIT:g}, {COMPENSATION_LIMIT:g}] mm")
    if len(set(values)) < len(values):
        raise DesignError("--compensations", f"{text!r}: every compensation once")
    return values


def kit_motor(design: Design) -> Motor:
    """The stepper motor whose shaft is the design's input bore (5 mm: NEMA 17; 6.35 or 8 mm:
    NEMA 23)."""
    wg = design.wave_generator
    for motor in MOTORS.values():
        if abs(motor.shaft_diameter - wg.bore_diameter) < 1e-6:
            return motor
    shafts = ", ".join(f"{m.shaft_diameter:g} ({m.name})" for m in MOTORS.values())
    raise DesignError("wave_generator.bore_diameter", f"= {wg.bore_diameter:g} mm is no stepper "
                      f"shaft the kit couples to; use one of {shafts}")


def check_printable(design: Design, settings: KitSettings) -> Motor:
    """Refuse a design that cannot become a printed kit; return its motor."""
    fs, wg, cs = design.flexspline, design.wave_generator, design.circular_spline
    if fs.style != "ring":
        raise DesignError("flexspline.style", f"= {fs.style!r}: the kit is the pancake form, a ring "
                          "flexspline between the circular and the dynamic spline; use 'ring'")
    if wg.type not in ("cosine", "elliptical-cam"):
        raise DesignError("wave_generator.type", f"= {wg.type!r}: the kit builds a cam wave "
                          "generator on a thin-section bearing; use 'cosine' or 'elliptical-cam'")
    least = max(MIN_PRINTED_MODULE, MODULE_PER_NOZZLE * settings.nozzle)
    if design.module < least:
        raise DesignError("gear.module", f"= {design.module:g} mm: printed teeth need a module of at "
                          f"least {least:g} mm ({MODULE_PER_NOZZLE:g} nozzle widths, kit.nozzle = "
                          f"{settings.nozzle:g} mm; never below {MIN_PRINTED_MODULE:g} mm)")
    if not cs.bolt_count:
        raise DesignError("circular_spline.bolt_count", "= 0: the kit bolts the circular spline "
                          "to the housing; give 3 or more bolts")
    if settings.coupon_teeth > design.z1 // 4:
        raise DesignError("kit.coupon_teeth", f"= {settings.coupon_teeth}: a coupon is at most a "
                          f"quarter of the flexspline ({design.z1 // 4} of its {design.z1} teeth)")
    check_bed(design, settings)
    return kit_motor(design)


def check_bed(design: Design, settings: KitSettings) -> None:
    """Refuse a bed smaller than the circular spline (the widest printed part) or lower than the
    flexspline, naming the bed's key."""
    od, length = design.circular_spline.outer_diameter, design.flexspline.length
    bed_x, bed_y, bed_z = settings.bed
    for key, side in zip(BED_KEYS[:2], (bed_x, bed_y), strict=True):
        if od > side:
            raise DesignError(key, f"= {side:g} mm: the circular spline (outer diameter {od:.4g} mm) "
                              f"does not fit the {bed_x:g} x {bed_y:g} mm bed; give the printer's "
                              "bed or a smaller circular_spline.outer_diameter")
    if length > bed_z:
        raise DesignError(BED_KEYS[2], f"= {bed_z:g} mm: the flexspline ({length:.4g} mm long) does "
                          "not fit under it; give the printer's build height or a narrower "
                          "flexspline.face_width")
