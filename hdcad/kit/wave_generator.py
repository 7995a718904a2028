"""The kit's wave generator: a standard thin-section bearing on a printed cam, and the coupling
to the motor shaft.

The bearing is the one whose outer race fits the flexspline bore: directly (within
``press_fit``) or through a printed sleeve ``min_sleeve`` .. ``max_sleeve`` thick.  The
flexspline's neutral line follows the design's deformed curve, so every ring inside it follows
the curve offset inwards: the sleeve's bore (the bearing's outer race) by ``ds + sleeve``, the cam
(the bearing inner ring's bore) by ``ds + sleeve + (D - d) / 2``.  With the precise kinematics the
neutral line keeps its length, so the cam's perimeter is the inner ring's ``pi d``.

The cam takes the motor through a hexagonal socket; the coupling is a hexagon in that socket and
a round collar with the motor shaft's D-bore and an M3 grub screw on the flat.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hdcad.errors import DesignError
from hdcad.geometry.outlines import offset_closed
from hdcad.kit.settings import KitSettings
from hdcad.kit.standard_parts import FLEXIBLE_BEARINGS, Bearing, Motor

CAM_SAMPLES = 720
SOCKET_CLEARANCE = 0.1      # mm per side between the coupling's hexagon and the cam's socket
MIN_CAM_WALL = 2.0          # mm of cam between its socket and its outline
BEARING_INSET = 0.5         # mm at least between the bearings and the flexspline's ends


@dataclass(frozen=True)
class BearingChoice:
    """The flexible bearing and the printed sleeve that fills the flexspline bore (0: none)."""

    bearing: Bearing
    sleeve: float
    count: int = 1         # bearings side by side on the cam (two under a pancake's wide ring)

    @property
    def width(self) -> float:
        """Axial length of the bearings together."""
        return self.count * self.bearing.width


@dataclass(frozen=True)
class Coupling:
    """The printed motor coupling (mm): hexagon ``across_flats`` wide in the cam, collar
    ``collar_diameter`` x ``collar_length`` on the motor shaft."""

    motor: Motor
    across_flats: float
    collar_diameter: float
    collar_length: float
    grub_screw: str = "M3"

    @property
    def hex_circumradius(self) -> float:
        return self.across_flats / math.sqrt(3.0)


@dataclass(frozen=True)
class KitWaveGenerator:
    """The kit's wave generator: bearing, sleeve, deformed outlines, axial place, coupling."""

    choice: BearingChoice
    cam: np.ndarray             # closed polygon: the inner ring's bore, deformed (cam outline)
    race_outer: np.ndarray      # closed polygon: the outer race, deformed (sleeve bore)
    sleeve_outer: np.ndarray    # closed polygon: the flexspline bore, deformed
    z_range: tuple[float, float]
    shoulder: float             # radial height of the cam's shoulder holding the inner ring
    coupling: Coupling

    @property
    def bearing(self) -> Bearing:
        return self.choice.bearing

    @property
    def cam_min_radius(self) -> float:
        return float(np.hypot(*self.cam.T).min())


def choose_bearing(bore_diameter: float, max_width: float, settings: KitSettings) -> BearingChoice:
    """The flexible bearing for a flexspline bore: no sleeve when one fits directly, else the
    thinnest sleeve; among equals the thinner section (the more flexible race); two side by side
    when two fit in ``max_width``."""
    fits = []
    for b in FLEXIBLE_BEARINGS:
        gap = 0.5 * (bore_diameter - b.outer)
        if b.width > max_width:
            continue
        if abs(gap) <= 0.5 * settings.press_fit:
            fits.append((0.0, b.section, b, 0.0))
        elif settings.min_sleeve <= gap <= settings.max_sleeve:
            fits.append((gap, b.section, b, gap))
    if not fits:
        below = [b for b in FLEXIBLE_BEARINGS if b.outer < bore_diameter]
        near = max(below, key=lambda b: b.outer) if below else FLEXIBLE_BEARINGS[0]
        raise DesignError("gear.module", f"flexspline bore {bore_diameter:.3f} mm: no 618xx/67xx "
                          f"bearing {max_width:g} mm wide or less fits it directly or through a "
                          f"{settings.min_sleeve:g}..{settings.max_sleeve:g} mm sleeve (nearest "
                          f"{near.designation}, D {near.outer:g} mm); change gear.module or z_flex, or "
                          "kit.min_sleeve / kit.max_sleeve")
    _, _, bearing, sleeve = min(fits, key=lambda f: (f[0], f[1]))
    return BearingChoice(bearing, sleeve, 2 if 2 * bearing.width <= max_width else 1)


def coupling_for(motor: Motor, settings: KitSettings) -> Coupling:
    """A hexagon 5 mm wider than the shaft (even mm), a collar 3 mm wider than the hexagon."""
    across = 2.0 * math.ceil(0.5 * (motor.shaft_diameter + 5.0))
    collar = round(2.0 * across / math.sqrt(3.0) + 3.0, 1)
    return Coupling(motor, across, collar, settings.collar_length)


def kit_wave_generator(sol, teeth_z: tuple[float, float], motor: Motor,
                       settings: KitSettings) -> KitWaveGenerator:
    """The bearings, sleeve and cam for a solved design (see module doc), the bearings centred
    axially on ``teeth_z``; checked for a cam wall around the coupling's socket."""
    d = sol.design
    fs = d.flexspline
    choice = choose_bearing(2.0 * fs.inner_radius, fs.length - 2 * BEARING_INSET, settings)
    b = choice.bearing
    neutral = sol.kinematics.neutral_curve(np.linspace(0, 2 * math.pi, CAM_SAMPLES + 1)[:-1])
    sleeve_outer = offset_closed(neutral, -d.ds)
    race_outer = offset_closed(neutral, -(d.ds + choice.sleeve))
    cam = offset_closed(neutral, -(d.ds + choice.sleeve + b.section))
    mid = 0.5 * (teeth_z[0] + teeth_z[1])
    coupling = coupling_for(motor, settings)
    half = 0.5 * choice.width
    wg = KitWaveGenerator(choice, cam, race_outer, sleeve_outer, (mid - half, mid + half),
                          min(1.0, 0.3 * b.section), coupling)
    socket_r = coupling.hex_circumradius + SOCKET_CLEARANCE
    if wg.cam_min_radius - socket_r < MIN_CAM_WALL:
        raise DesignError("wave_generator.bore_diameter", f"= {motor.shaft_diameter:g} mm: its "
                          f"coupling's {coupling.across_flats:g} mm hexagon leaves less than "
                          f"{MIN_CAM_WALL:g} mm of cam inside the {b.designation} bearing")
    return wg
