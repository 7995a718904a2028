"""FreeCAD ``Part`` solids: circular spline, flexspline (ring, cup, hat), wave generator.

The same construction as :mod:`hdcad.build123d_parts`, with FreeCAD's own Part module (OCC inside
FreeCAD) so that no second CAD kernel is loaded into FreeCAD: one B-spline per smooth piece of one
tooth pitch, the pitch rotated into place, bolt holes cut in 2-D, the face extruded; cup and hat
bodies revolved and fused with the toothed rim.  Importable only inside FreeCAD (``import Part``);
all dimensions come from :mod:`hdcad.dimensions`.

``deformed_flexspline_rim`` shows the toothed rim as the wave generator deforms it, every tooth
moved rigidly with its pose from the kinematics (the poses the solver and the interference check
use), at a wave-generator angle.
"""

from __future__ import annotations

import math

import numpy as np

import FreeCAD as App
import Part

from .dimensions import PartGeometry

V = App.Vector
Z = V(0, 0, 1)
O = V(0, 0, 0)


def _edge(points) -> "Part.Edge":
    pts = [V(float(x), float(y), 0.0) for x, y in points]
    if len(pts) == 2:
        return Part.LineSegment(pts[0], pts[1]).toShape()
    curve = Part.BSplineCurve()
    curve.interpolate(pts)
    return curve.toShape()


def _pitch_edges(pitch_pieces):
    return [_edge(p) for p in pitch_pieces]


def toothed_wire(pitch_pieces, teeth: int) -> "Part.Wire":
    """Closed wire of ``teeth`` copies of one pitch (angles clockwise from +y)."""
    one = _pitch_edges(pitch_pieces)
    edges = []
    for k in range(teeth):
        angle = -360.0 * k / teeth
        for e in one:
            c = e.copy()
            c.rotate(O, Z, angle)
            edges.append(c)
    return Part.Wire(edges)


def smooth_wire(closed_points) -> "Part.Wire":
    """Periodic B-spline through a closed polygon (cam and bearing curves)."""
    pts = [V(float(x), float(y), 0.0) for x, y in closed_points]
    curve = Part.BSplineCurve()
    curve.interpolate(pts, PeriodicFlag=True)
    return Part.Wire([curve.toShape()])


def _circle(r, centre=(0.0, 0.0)) -> "Part.Wire":
    return Part.Wire([Part.makeCircle(float(r), V(float(centre[0]), float(centre[1]), 0.0), Z)])


def _face(wires) -> "Part.Face":
    """Face from an outer wire and holes (nesting sorted out by the bullseye face maker)."""
    return Part.makeFace(wires, "Part::FaceMakerBullseye")


def _prism(face, z0, height) -> "Part.Solid":
    f = face.copy()
    f.translate(V(0, 0, z0))
    return f.extrude(V(0, 0, height))


def _hole_wires(bolts):
    if bolts is None:
        return []
    return [_circle(0.5 * bolts.diameter, c) for c in bolts.centres(phase=math.pi / max(bolts.count, 1))]


def _single(shape) -> "Part.Solid":
    solids = shape.Solids
    if len(solids) != 1:
        raise RuntimeError(f"expected one solid, the boolean gave {len(solids)}")
    return solids[0]


# ---------------------------------------------------------------------------------------------
def circular_spline_solid(g: PartGeometry) -> "Part.Solid":
    face = _face([_circle(g.cs_outer_radius), toothed_wire(g.cs_pitch_pieces, g.z2)]
                 + _hole_wires(g.cs_bolts))
    z0, z1 = g.cs_z
    solid = _prism(face, z0, z1 - z0)
    if g.cs_chamfer > 0:
        outer = [e for e in solid.Edges if isinstance(e.Curve, Part.Circle)
                 and abs(e.Curve.Radius - g.cs_outer_radius) < 1e-6]
        solid = solid.makeChamfer(g.cs_chamfer, outer)
    return solid


def _at_z(face, z) -> bool:
    bb = face.BoundBox
    return abs(bb.ZMin - z) < 1e-9 and abs(bb.ZMax - z) < 1e-9


def flexspline_solid(g: PartGeometry) -> "Part.Solid":
    """Ring: the toothed prism.  Cup and hat: the revolved body below the teeth and the toothed
    rim above it, sewn along the annulus they share (a boolean fuse of the rim with a full-length
    wall cost 3.4 s for 160 teeth; sewing the faces 0.7 s) -- the same solid."""
    z0, z1 = g.teeth_z
    teeth = toothed_wire(g.fs_pitch_pieces, g.z1)
    section = g.fs_body_section()
    if section is None:
        return _prism(_face([teeth, _circle(g.rim_inner_radius)]), z0, z1 - z0)
    r_in, wall = g.fs_inner_radius, g.wall_thickness
    rim = _prism(_face([teeth, _circle(r_in)]), z0, z1 - z0)
    low = np.column_stack([section[:, 0], np.minimum(section[:, 1], z0)])
    keep = [0] + [i for i in range(1, len(low)) if np.hypot(*(low[i] - low[i - 1])) > 1e-9]
    pts = [V(float(r), 0.0, float(z)) for r, z in low[keep]]
    body = Part.Face(Part.makePolygon(pts + [pts[0]])).revolve(O, Z, 360)
    if g.fs_style == "hat" and g.flange_bolts is not None:
        b = g.flange_bolts
        cyls = [Part.makeCylinder(0.5 * b.diameter, g.flange_thickness + 2, V(float(x), float(y), -1.0), Z)
                for x, y in b.centres(phase=math.pi / max(b.count, 1))]
        body = _single(body.cut(Part.makeCompound(cyls)))
    ledge = _face([teeth.copy(), _circle(r_in + wall)])
    ledge.translate(V(0, 0, z0))
    faces = ([f for f in body.Faces if not _at_z(f, z0)]
             + [f for f in rim.Faces if not _at_z(f, z0)] + [ledge])
    shell = Part.Shell(faces)
    shell.sewShape()
    solid = Part.Solid(shell)
    if solid.Volume < 0:
        solid.reverse()
    if not shell.isClosed():            # sewing left a gap: the slow, sure boolean instead
        # (isClosed costs milliseconds; a full isValid of the 160-tooth solid 0.3 s)
        full = g.fs_body_section()
        pts = [V(float(r), 0.0, float(z)) for r, z in full]
        body = Part.Face(Part.makePolygon(pts + [pts[0]])).revolve(O, Z, 360)
        rim = _prism(_face([teeth.copy(), _circle(r_in + wall)]), z0, z1 - z0)
        solid = _single(body.fuse(rim).removeSplitter())
        if g.fs_style == "hat" and g.flange_bolts is not None:
            solid = _single(solid.cut(Part.makeCompound(cyls)))
    return solid


def _bore_cutter(g: PartGeometry, z0, height):
    r = g.wg_bore_radius
    cutter = Part.makeCylinder(r, height + 2, V(0, 0, z0 - 1), Z)
    if g.bore_flat > 0:
        keep = Part.makeBox(4 * r, 3 * r - g.bore_flat, height + 4, V(-2 * r, -2 * r, z0 - 2))
        cutter = cutter.common(keep)
    elif g.keyway_width > 0:
        key = Part.makeBox(g.keyway_width, r + g.keyway_depth, height + 2,
                           V(-0.5 * g.keyway_width, 0, z0 - 1))
        cutter = cutter.fuse(key)
    return cutter


def wave_generator_solids(g: PartGeometry) -> dict:
    """``{"wave generator": cam or hub, "bearing": ring}`` (cam types) or ``{"wave generator":
    hub, "rollers": compound}`` (roller types)."""
    z0, z1 = g.cs_z
    h = z1 - z0
    out = {}
    if g.cam_profile is not None:
        cam_wire = smooth_wire(g.cam_profile)
        cam = _prism(Part.Face(cam_wire), z0, h)
        out["wave generator"] = _single(cam.cut(_bore_cutter(g, z0, h)))
        out["bearing"] = _prism(_face([smooth_wire(g.bearing_outer), cam_wire]), z0, h)
    else:
        hub = Part.makeCylinder(g.hub_radius, h, V(0, 0, z0), Z)
        out["wave generator"] = _single(hub.cut(_bore_cutter(g, z0, h)))
        out["rollers"] = Part.makeCompound([
            Part.makeCylinder(g.roller_radius, h, V(float(x), float(y), z0), Z)
            for x, y in g.roller_centres])
    return out


# --- the deformed flexspline --------------------------------------------------------------------
def deformed_ring_pieces(sol, g: PartGeometry, wg_angle_deg: float) -> list[np.ndarray]:
    """The deformed toothed outline of the flexspline as smooth pieces in order (numpy only).

    The wave generator is turned counter-clockwise by ``wg_angle_deg`` with the circular spline
    fixed, so flexspline tooth ``k`` sits at material angle ``phi_k = theta z2 / z1 + 2 pi k / z1``
    from the major axis (the frame of :func:`hdcad.outlines.deformed_teeth`).  Flanks and top land
    move rigidly with the tooth's pose (what the solver and the check use); each root land, which
    joins two teeth with different poses, follows the deformed neutral line point by point and
    ends exactly on both flanks."""
    from .conjugate import rotate_cw
    kin = sol.kinematics
    z1, z2 = g.z1, g.z2
    r_m, r_f = sol.profile.r_m, sol.profile.root_radius
    theta = math.radians(wg_angle_deg)
    base = theta * z2 / z1

    def place(local, phi):
        ps = kin.pose(np.asarray(phi, float))
        ang = ps.phi1 + ps.mu - theta
        centre = np.stack([ps.rho * np.sin(ps.phi1 - theta), ps.rho * np.cos(ps.phi1 - theta)], axis=-1)
        return rotate_cw(local, ang) + centre

    pieces = list(g.fs_pitch_pieces)
    is_land = [bool(np.all(np.abs(np.hypot(*p.T) - r_f) < 1e-9)) for p in pieces]
    left = pieces[0] if is_land[0] else None
    right = pieces[-1] if is_land[-1] else None
    tooth = pieces[int(is_land[0]): len(pieces) - int(is_land[-1])]
    local = [p - np.array([0.0, r_m]) for p in tooth]
    # the land between tooth 0 and tooth 1, in tooth 0's gear frame (clockwise angles)
    step = 2 * math.pi / z1
    parts_ = [q for q in (right, rotate_cw(left, step) if left is not None else None) if q is not None]
    land = np.vstack([parts_[0]] + [q[1:] for q in parts_[1:]]) if parts_ else None
    out = []
    for k in range(z1):
        phik = base + k * step
        placed = [place(p, phik) for p in local]
        out.extend(placed)
        nxt_start = place(local[0][:1], phik + step)[0]
        end = placed[-1][-1]
        if land is not None and len(land) > 2:
            alpha = np.arctan2(land[:, 0], land[:, 1])
            h = np.hypot(land[:, 0], land[:, 1]) - r_m
            pts = place(np.stack([np.zeros_like(h), h], axis=1), phik + alpha)
            pts[0], pts[-1] = end, nxt_start
            out.append(pts)
        else:
            out.append(None)                     # flanks meet at a corner: joined below
    # where flanks meet without a land, the rigidly moved ends cross or leave a gap: cut both at
    # their crossing, else bridge the gap with a line
    n = len(out)
    for i, q in enumerate(out):
        if q is None:
            a, b = out[i - 1], out[(i + 1) % n]
            hit = _crossing(a[-8:], b[:8])
            if hit is not None:
                ia, ib, x = hit
                off = len(a) - len(a[-8:])
                keep_a, keep_b = a[:off + ia + 1], b[ib + 1:]
                if len(keep_a) and math.hypot(*(keep_a[-1] - x)) < 1e-9:
                    keep_a = keep_a[:-1]                 # no repeated point for the spline
                if len(keep_b) and math.hypot(*(keep_b[0] - x)) < 1e-9:
                    keep_b = keep_b[1:]
                out[i - 1] = np.vstack([keep_a, x])
                out[(i + 1) % n] = np.vstack([x, keep_b])
            elif math.hypot(*(b[0] - a[-1])) > 1e-7:
                out[i] = np.array([a[-1], b[0]])
    return [q for q in out if q is not None]


def _crossing(a, b):
    """First crossing of polyline ``a``'s segments with ``b``'s: ``(i, j, point)`` or None."""
    for i in range(len(a) - 1):
        p, r = a[i], a[i + 1] - a[i]
        for j in range(len(b) - 1):
            q, s = b[j], b[j + 1] - b[j]
            den = r[0] * s[1] - r[1] * s[0]
            if abs(den) < 1e-300:
                continue
            t = ((q[0] - p[0]) * s[1] - (q[1] - p[1]) * s[0]) / den
            u = ((q[0] - p[0]) * r[1] - (q[1] - p[1]) * r[0]) / den
            if 0 <= t <= 1 and 0 <= u <= 1:
                return i, j, p + t * r
    return None


def deformed_flexspline_rim(sol, g: PartGeometry, wg_angle_deg: float) -> "Part.Solid":
    """The toothed rim (teeth zone of the face width) deformed by the wave generator at
    ``wg_angle_deg`` (:func:`deformed_ring_pieces`), its bore the deformed inner surface."""
    from .conjugate import rotate_cw
    from .dimensions import _offset_closed
    outer = Part.Wire([_edge(p) for p in deformed_ring_pieces(sol, g, wg_angle_deg)])
    neutral = sol.kinematics.neutral_curve(np.linspace(0, 2 * math.pi, 361)[:-1])
    inner = rotate_cw(_offset_closed(neutral, -(sol.profile.r_m - g.rim_inner_radius)),
                      -math.radians(wg_angle_deg))
    z0, z1 = g.teeth_z
    return _prism(_face([outer, smooth_wire(inner)]), z0, z1 - z0)


def parts(sol, geometry: PartGeometry | None = None) -> dict:
    """All solids of a solved design: flexspline, circular spline, wave generator (and bearing or
    rollers), as FreeCAD Part shapes."""
    from .dimensions import part_geometry
    g = geometry or part_geometry(sol)
    out = {"flexspline": flexspline_solid(g), "circular spline": circular_spline_solid(g)}
    out.update(wave_generator_solids(g))
    return out
