"""Figures for issue 11 (coned flexsplines): per-section synthesis time, the choice of the
section the CS is synthesized for (contact union of the worst section, material removed,
backlash), the 3-D check from volumes with the per-section teeth and with prismatic ones, and
the STEP rim (B-spline faces through the section profiles): its section count, how far its
faces stray from the exact section profiles at the lofted sections and between them, and the
build times (rim solid, whole `hdcad build`).

Run: python benchmarks/bench_coning.py [template ...]   (default: the default cup and a hat)
     python benchmarks/bench_coning.py --span [template]  (the worst section's union against the
                                                          coning across the face, 9 sections)
     python benchmarks/bench_coning.py --coefficients [n] (n random tooth coefficient sets and w0 on
                                                          the default cup, 5 sections: the worst
                                                          section's union and the design section's)
     python benchmarks/bench_coning.py --step [n]        (the STEP figures of the default cup only,
                                                          n equally spaced sections, 21 by default)
"""

import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import hdcad
from hdcad.checks import check_3d
from hdcad.design import default_design
from hdcad.design.templates import load_template
from hdcad.solver.coning import coned_teeth
from hdcad.solver.coning_law import REFERENCE_SECTIONS, bearing_centre_z, rim_positions, teeth_span


def reference_options(name, design):
    """Each choice of ``flexspline.cs_section``: the worst section's contact union against the
    union of the design tooth at the design's w0 (the solver's), cut depth, backlash."""
    design_union = coned_teeth(design, 3, "bearing-centre").reference_union_deg()
    for ref in REFERENCE_SECTIONS:
        t = time.perf_counter()
        ct = coned_teeth(design, 21, ref)
        dt = time.perf_counter() - t
        rows = ct.rows()
        worst = min(r["union_deg"] for r in rows)
        tic = [r["teeth_in_contact"] for r in rows]
        print(f"{name} cs_section={ref}: 21 sections {dt:.2f} s; worst union {worst:.1f} deg = "
              f"{worst / design_union:.2f} of the design section's {design_union:.1f} deg; teeth in "
              f"contact {min(tic):.1f}..{max(tic):.1f}; deepest cut "
              f"{max(r['removed_depth_um'] for r in rows):.1f} um; backlash at the major axis up to "
              f"{max(r['backlash_um'] for r in rows):.1f} um", flush=True)


def volume_checks(name, design, positions=64):
    """The 3-D check at ``positions`` positions with the per-section teeth, and at 8 with the
    prismatic ones (their overlaps are meshed tooth by tooth: minutes at 64 positions)."""
    for teeth, count in (("per-section", positions), ("prismatic", 8)):
        sol = hdcad.solve(design.with_values({"flexspline.face_teeth": teeth}))
        t = time.perf_counter()
        res = check_3d(sol, count)
        print(f"{name} 3-D check, {teeth} teeth: {count} positions {time.perf_counter() - t:.1f} s, "
              f"{'INTERFERENCE' if res.interfering else 'clear'}, max depth {res.max_depth * 1e3:.3f} um, "
              f"max volume {res.max_overlap_volume:.3g} mm^3", flush=True)


def profile_distance(a, b) -> float:
    """Largest distance (mm) from a section's exact points (flanks at every level) to another
    run's polyline of the same section: how exact the reference is."""
    from hdcad.solver.polyline import segment_distance
    worst = 0.0
    for side in ("right", "left"):
        p, q = a.flank_points(side), b.flank_points(side)
        d = np.min([segment_distance(p, q[k], q[k + 1])[0] for k in range(len(q) - 1)], axis=0)
        worst = max(worst, float(d.max()))
    return worst


def step_figures(name, design, sections=21, build=True):
    """The STEP rim through the sections of :func:`rim_positions` (``sections`` equally spaced
    and more near the section the CS is synthesized for): deviation from the exact profiles of
    an independent run through those sections and the ones midway between them (its own
    levels), at the lofted sections and midway (which the faces were not lofted through); the
    reference checked against a run with twice the levels; the rim solid's time, the whole
    build's."""
    from hdcad.cad.coned_rim import rim_solid, section_deviation, tooth_surfaces
    from hdcad.geometry.coned import coned_rim_plan
    sol = hdcad.solve(design)
    zs = rim_positions(design, sections)
    t = time.perf_counter()
    teeth = coned_teeth(design, z=zs)
    dt = time.perf_counter() - t
    plan = coned_rim_plan(teeth, chord_tol=design.export.chordal_tolerance)
    print(f"{name} STEP rim: {zs.size} sections ({sections} equally spaced and "
          f"{zs.size - sections} near the CS section), coned_teeth {dt:.2f} s, "
          f"{plan.paths.shape[1]} points a pitch", flush=True)
    mid = 0.5 * (zs[1:] + zs[:-1])
    ref = coned_teeth(design, z=np.sort(np.concatenate([zs, mid])))
    finer = coned_teeth(design, z=mid, levels_per_segment=160)
    exact = max(profile_distance(f, r) for f, r in zip(finer.sections, ref.sections[1::2], strict=True))
    print(f"{name} reference against twice the levels (midway sections): {exact * 1e3:.3f} um", flush=True)
    faces = tooth_surfaces(plan)
    for label, picked in (("at the lofted sections", ref.sections[0::2]),
                          ("midway between them", ref.sections[1::2])):
        worst = section_deviation(faces, replace(ref, sections=picked))
        print(f"{name} STEP rim faces: deviation {label} {worst['deviation_mm'] * 1e3:.2f} um at "
              f"z {worst['z']:.2f} mm, r {worst['radius']:.4f} mm", flush=True)
    t = time.perf_counter()
    rim = rim_solid(plan)
    print(f"{name} STEP rim solid ({sol.design.z1} teeth): {time.perf_counter() - t:.1f} s, "
          f"valid {rim.is_valid}", flush=True)
    if not build:
        return
    exe = Path(sys.executable).with_name("hdcad")
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        subprocess.run([str(exe), "build", "-o", tmp, "--no-plots"], check=True, capture_output=True)
        size = Path(tmp, "flexspline.step").stat().st_size / 1e6
        print(f"{name} hdcad build (every format, no plots): {time.perf_counter() - t:.1f} s; "
              f"flexspline.step {size:.1f} MB", flush=True)


def worst_union(design, sections: int) -> tuple[float, float]:
    """(worst section's contact union, the design section's), deg, CS at the bearing centre."""
    ct = coned_teeth(design, sections, "bearing-centre")
    return min(r["union_deg"] for r in ct.rows()), ct.reference_union_deg()


def span_figures(name, design, spans=(0.01, 0.02, 0.03, 0.05, 0.075, 0.10)):
    """The worst section's union when w/w0 runs from 1 - s to 1 + s across the face (a
    ``coning_table`` through the bearing centre): how much coning the design tooth tolerates."""
    z0, z1 = teeth_span(design)
    zc = bearing_centre_z(design)
    for s in spans:
        k = s / (0.5 * (z1 - z0))
        table = [[z0, 1 - k * (zc - z0)], [z1, 1 + k * (z1 - zc)]]
        worst, ref = worst_union(design.with_values({"flexspline.coning_table": table}), 9)
        print(f"{name} w/w0 {1 - s:.3f}..{1 + s:.3f} across the face: worst union {worst:.1f} deg = "
              f"{worst / ref:.2f} of the design section's {ref:.1f} deg", flush=True)


COEFFICIENT_RANGES = {"wave_generator.w0_coeff": (0.85, 1.15), "flexspline.tooth.ha": (0.4, 0.8),
                      "flexspline.tooth.hf": (0.7, 1.1), "flexspline.tooth.s": (1.0, 1.4),
                      "flexspline.tooth.rho_a": (0.8, 1.6), "flexspline.tooth.rho_f": (0.8, 1.6),
                      "flexspline.tooth.zeta_deg": (4.0, 16.0)}


def coefficient_figures(n: int, seed: int = 1):
    """Random designs over COEFFICIENT_RANGES on the default cup (its own coning): the worst
    section's union hardly depends on the tooth, the design section's does."""
    from hdcad.errors import DesignError
    rng = np.random.default_rng(seed)
    base, found = default_design(), []
    for _ in range(n):
        values = {k: float(rng.uniform(*b)) for k, b in COEFFICIENT_RANGES.items()}
        try:
            found.append(worst_union(base.with_values(values), 5))
        except DesignError:
            continue
    w, ref = np.array(found).T
    touching = w > 0
    reach = touching & (w >= 0.7 * ref)
    print(f"{len(found)} valid designs of {n}; {int(touching.sum())} touch at every section: worst "
          f"section's union {w[touching].min():.1f}..{w[touching].max():.1f} deg (median "
          f"{np.median(w[touching]):.1f}), the design section's {ref[touching].min():.1f}.."
          f"{ref[touching].max():.1f} deg; {int(reach.sum())} reach 0.7 of the design section's"
          + (f", all with a design section's union of {ref[reach].max():.1f} deg or less" if reach.any()
             else ""), flush=True)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--span"]:
        n = sys.argv[2] if len(sys.argv) > 2 else "default"
        span_figures(n, default_design() if n == "default" else load_template(n))
        sys.exit(0)
    if sys.argv[1:2] == ["--coefficients"]:
        coefficient_figures(*map(int, sys.argv[2:3]))
        sys.exit(0)
    if sys.argv[1:2] == ["--step"]:
        step_figures("default", default_design(), *map(int, sys.argv[2:3]))
        sys.exit(0)
    names = sys.argv[1:] or ["default", "size20-ratio100-hat"]
    for n in names:
        d = default_design() if n == "default" else load_template(n)
        reference_options(n, d)
        volume_checks(n, d)
    step_figures("default", default_design())
