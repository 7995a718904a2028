"""Pictures of the printable pancake kit for the README and the printing guide.

``docs/images/kit-assembled.png``: the kit of ``kit-nema17`` assembled (flexspline deformed by the
wave generator, bearings as their catalogue solids), a quarter cut away to show the stack;
``docs/images/kit-print-layout.png``: the printed parts laid out for printing on the 220 x 220 mm
beds (as ``hdcad build --kit`` writes them: flat face down, each part on its own
fits the bed; here packed on two).  Drawn with matplotlib's 3-D polygons
of the manifold3d meshes, shaded by a fixed light.

Run: ``.venv/bin/python docs/scripts/kit_pictures.py [template]``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import manifold3d as m3
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from hdcad.design.templates import load_source  # noqa: E402
from hdcad.kit.build import PRINTED, for_printing, plan_kit  # noqa: E402
from hdcad.kit.meshes import kit_meshes  # noqa: E402
from hdcad.kit.overlap import bearing_solids, flexspline_at  # noqa: E402
from hdcad.solver.solve import solve  # noqa: E402

IMAGES = Path(__file__).resolve().parents[1] / "images"
COLOURS = {"flexspline": "#d08c33", "circular spline": "#9aa3ad", "dynamic spline": "#5a9e5a",
           "output cover": "#c9ced4", "housing": "#76818d", "cam": "#3a6fb0", "sleeve": "#e0b060",
           "coupling": "#4a5058", "flexible bearings": "#e8e4d0", "output bearing": "#e8e4d0"}
LIGHT = np.array([0.35, -0.45, 0.82])
MESH_TOL = 0.03          # mm, the meshes of the pictures (coarser than the kit's)


def triangles(mesh) -> np.ndarray:
    """The mesh's triangles, (n, 3, 3)."""
    m = mesh.to_mesh()
    v = np.asarray(m.vert_properties)[:, :3]
    return v[np.asarray(m.tri_verts)]


def shaded(tris: np.ndarray, colour: str) -> np.ndarray:
    """One RGBA per triangle: the colour lit by ``LIGHT`` (ambient 0.35)."""
    n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)
    light = 0.35 + 0.65 * np.abs(n @ (LIGHT / np.linalg.norm(LIGHT)))
    rgb = np.array(matplotlib.colors.to_rgb(colour))
    return np.hstack([np.clip(light[:, None] * rgb, 0, 1), np.ones((len(tris), 1))])


def draw(ax, named: dict, elev: float, azim: float, beds=(), zoom: float = 1.0) -> None:
    """All meshes of ``named`` on ``ax`` as one depth-sorted collection (the ``beds`` drawn
    under them), equal axes, no frame."""
    tris, colours = [], []
    for name, mesh in named.items():
        t = triangles(mesh)
        tris.append(t)
        colours.append(shaded(t, COLOURS.get(name, "#999999")))
    every = np.vstack(tris)
    lo, hi = every.reshape(-1, 3).min(0), every.reshape(-1, 3).max(0)
    ax.computed_zorder = False
    for box in (m.bounding_box() for m in beds):
        quad = [[(box[0], box[1], 0), (box[3], box[1], 0), (box[3], box[4], 0), (box[0], box[4], 0)]]
        ax.add_collection3d(Poly3DCollection(quad, facecolors="#e6e6e6", edgecolors="#999999", zorder=0))
        lo, hi = np.minimum(lo, [box[0], box[1], 0]), np.maximum(hi, [box[3], box[4], 0])
    ax.add_collection3d(Poly3DCollection(every, facecolors=np.vstack(colours), linewidths=0, zorder=1))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(np.maximum(hi - lo, 1.0)), zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()


def assembled(plan) -> dict:
    """The kit assembled at wave-generator angle 0, a quarter (x > 0, y < 0) cut away."""
    d = plan.sol.design
    parts = kit_meshes(plan.geometry, plan.wave_generator, plan.stack, 0.0, 0.0, MESH_TOL,
                       plan.dynamic_plan, plan.layout)
    parts["flexspline"] = flexspline_at(plan.sol, plan, 0.0, 0.0, 0.0, MESH_TOL)
    parts |= bearing_solids(plan, 0.0)
    big = 2 * d.circular_spline.outer_diameter
    quarter = m3.Manifold.cube((big, big, 4 * big)).translate((0.0, -big, -2 * big))
    return {name: mesh - quarter for name, mesh in parts.items()}


def laid_out(plan, bed: float | None = None, gap: float = 6.0) -> list[dict]:
    """The printed parts as written (compensated, flat face down), packed in rows on as many
    beds of ``bed`` mm square (the design's ``kit.bed_x`` by default) as they need, the beds side
    by side."""
    d = plan.sol.design
    bed = d.kit.bed_x if bed is None else bed
    parts = kit_meshes(plan.geometry, plan.wave_generator, plan.stack, d.print.xy_compensation,
                       d.print.tip_clearance, MESH_TOL, plan.dynamic_plan, plan.layout)
    flat = {n: for_printing(m, PRINTED[n][1]) for n, m in parts.items()}
    order = sorted(flat, key=lambda n: -np.ptp(np.asarray(flat[n].bounding_box())[[0, 3]]))
    beds: list[dict] = [{}]
    x, y, row = gap, gap, 0.0
    for name in order:
        box = flat[name].bounding_box()
        w, h = box[3] - box[0], box[4] - box[1]
        if x + w > bed:
            x, y, row = gap, y + row + gap, 0.0
        if y + h > bed:
            beds.append({})
            x, y, row = gap, gap, 0.0
        origin = (len(beds) - 1) * (bed + 30.0)
        beds[-1][name] = flat[name].translate((origin + x + 0.5 * w, y + 0.5 * h, 0.0))
        x, row = x + w + gap, max(row, h)
    for i, plate in enumerate(beds):
        plate["bed"] = m3.Manifold.cube((bed, bed, 1.0)).translate((i * (bed + 30.0), 0.0, -1.0))
    return beds


def main(template: str = "kit-nema17") -> None:
    plan = plan_kit(solve(load_source(None, template)))
    fig = plt.figure(figsize=(8, 8), dpi=110)
    draw(fig.add_subplot(projection="3d"), assembled(plan), elev=24, azim=-60, zoom=1.25)
    fig.subplots_adjust(0, 0, 1, 1)
    fig.savefig(IMAGES / "kit-assembled.png", bbox_inches="tight", pad_inches=0.05)
    plt.close(fig)
    beds = laid_out(plan)
    parts = {name: mesh for plate in beds for name, mesh in plate.items() if name != "bed"}
    fig = plt.figure(figsize=(11, 6), dpi=110)
    draw(fig.add_subplot(projection="3d"), parts, elev=48, azim=-78, beds=[p["bed"] for p in beds],
         zoom=0.85)
    fig.subplots_adjust(0, 0, 1, 1)
    fig.savefig(IMAGES / "kit-print-layout.png", bbox_inches="tight", pad_inches=0.05)
    plt.close(fig)
    print(f"wrote {IMAGES / 'kit-assembled.png'} and {IMAGES / 'kit-print-layout.png'}")


if __name__ == "__main__":
    main(*sys.argv[1:])
