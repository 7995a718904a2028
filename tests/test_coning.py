"""Coned flexsplines (issue 11): the coning law, per-section teeth, and an independent sweep."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hdcad
from hdcad.design import default_design, design_from_dict
from hdcad.design.reader import load_design
from hdcad.errors import DesignError
from hdcad.geometry.outlines import simplify
from hdcad.solver.coning import coned_teeth
from hdcad.solver.coning_law import ConingLaw, coning_law, section_kinematics
from hdcad.solver.conjugate import rotate_cw, to_cs
from hdcad.solver.section_teeth import polar_points


@pytest.fixture(scope="module")
def coned():
    return coned_teeth(default_design(), 5)               # the CS synthesized for the middle


def test_linear_law_holds_w0_at_the_bearing_centre():
    d = default_design()
    law = coning_law(d)
    fs = d.flexspline
    assert law(fs.length - 0.5 * fs.face_width) == pytest.approx(1.0, abs=1e-12)
    assert law(fs.length) == pytest.approx(64.0 / 58.0, abs=1e-12)      # z / L
    assert float(law.slope(60.0)) == pytest.approx(1.0 / 58.0, abs=1e-12)
    ring = coning_law(d.with_values({"flexspline.style": "ring"}))
    assert ring(0.0) == ring(100.0) == 1.0
    with pytest.raises(DesignError, match="coning_table"):
        ConingLaw((1.0, 0.0), (1.0, 1.0))


def test_coning_keys_in_the_design_file():
    d = default_design()
    assert d.flexspline.coned and d.flexspline.cs_section == "bearing-centre"
    assert not d.with_values({"flexspline.face_teeth": "prismatic"}).flexspline.coned
    assert not d.with_values({"flexspline.style": "ring"}).flexspline.coned
    measured = design_from_dict({"flexspline": {"coning_table": [[51, 0.8], [65, 1.2]]}})
    law = coning_law(measured)
    assert law(58.0) == pytest.approx(1.0) and law(65.0) == pytest.approx(1.2)   # bearing centre 58
    off = design_from_dict({"flexspline": {"coning_table": [[50, 0.8], [64, 1.2]]}})
    with pytest.raises(DesignError, match="w/w0 = 1.029 at the bearing centre") as err:
        coning_law(off)
    assert err.value.key == "flexspline.coning_table"
    assert measured.with_values({"flexspline.coning_table": []}).flexspline.coning_table == ()
    for bad, says in (([[1, 2, 3]], "two finite numbers"), ([[1, 1.0]], "two or more"),
                      ([[5, 1.0], [2, 1.0]], "must increase"), ([[0, 1.0], [9, 4.0]], "must lie in"),
                      ("linear", "list of")):
        with pytest.raises(DesignError, match=says) as err:
            design_from_dict({"flexspline": {"coning_table": bad}})
        assert err.value.key == "flexspline.coning_table"
    with pytest.raises(DesignError, match="0.3, 2.0"):
        coned_teeth(design_from_dict({"flexspline": {"coning_table": [[0, 0.0], [52, 0.05], [58, 1.0],
                                                                        [64, 3.0]]}}), 3)


def test_reference_section_keeps_the_design_tooth(coned):
    ref = coned.sections[2]                      # the middle of 5: the bearing centre
    assert ref.scale == pytest.approx(coned.reference_scale) == pytest.approx(1.0)
    assert np.max(np.abs(ref.right - ref.design) * ref.radii) < 0.5e-3
    assert np.max(np.abs(ref.left + ref.design) * ref.radii) < 0.5e-3


def test_coned_sections_are_cut_and_touch(coned):
    for s in coned.sections:
        assert s.union_width_deg() > 0.0         # every section touches the CS somewhere
    depth = [s.removed_depth_mm for s in coned.sections]
    assert depth[-1] > 30e-3                     # the open end, deformed most, is cut deepest
    assert depth[0] > 1e-3                       # the inner end is cut too (its path differs)
    assert np.all(np.diff(depth[2:]) > 0)        # beyond the middle the cut grows with w


def test_removed_material_map_measures_what_the_rows_report(coned):
    """The heat map of ``hdcad check --3d`` shows, per section and level, the loaded flank's
    distance to the design flank: never more than the section's reported deepest cut (both
    flanks), and that cut itself at the open end (the loaded flank is cut deepest there)."""
    from hdcad.studies.coning_plots import removed_grid
    height, z, removed = removed_grid(coned)
    assert height.shape == z.shape == removed.shape == (5, coned.sections[0].radii.size)
    assert np.all(height[:, 0] == 0.0) and np.all(np.diff(height, axis=1) > 0)
    depth_um = np.array([s.removed_depth_mm for s in coned.sections]) * 1e3
    assert np.all(removed.max(axis=1) <= depth_um + 1e-3)
    assert removed[-1].max() == pytest.approx(depth_um[-1], abs=1e-3)       # 1 nm
    assert removed[2].max() < 0.5                # the reference section keeps the design tooth


def _seg_distance(pts, poly):
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((pts[:, None] - a[None]) * ab[None]).sum(-1) / (ab * ab).sum(-1)[None], 0, 1)
    foot = a[None] + t[..., None] * ab[None]
    return np.hypot(*(pts[:, None] - foot).transpose(2, 0, 1)).min(1)


def _inside(pts, poly):
    x, y = pts[:, :1], pts[:, 1:]
    x0, y0 = poly[None, :, 0], poly[None, :, 1]
    x1, y1 = np.roll(poly[:, 0], -1)[None], np.roll(poly[:, 1], -1)[None]
    cross = (y0 > y) != (y1 > y)
    xc = x0 + (y - y0) * (x1 - x0) / np.where(y1 != y0, y1 - y0, 1.0)
    return np.count_nonzero(cross & (x < xc), axis=1) % 2 == 1


@pytest.mark.parametrize("index", [0, 4])
def test_independent_sweep_never_penetrates_and_touches_where_domains_say(coned, index):
    """Sweep the generated tooth polygon along its own section's motion (written here, not with
    the generator): no FS vertex deeper than 0.5 um in the CS and no CS vertex deeper than 0.5 um
    in the tooth; and the tooth comes within 1 um of the CS inside its contact domains."""
    d = coned.design
    s = coned.sections[index]
    kin = section_kinematics(d, s.scale)
    sol = coned.solution
    pitch = 2 * math.pi / d.z2
    one = simplify(np.asarray(sol.cs_outline), 5e-5)       # the solver's CS outline to 0.05 um
    cs = np.vstack([rotate_cw(one[:-1], k * pitch) for k in range(-2, 3)])
    cs_r, cs_a = np.hypot(*cs.T), np.arctan2(cs[:, 0], cs[:, 1])
    tooth = s.outline() - np.array([0.0, s.r_m])
    ends = np.arctan2(tooth[[-1, 0], 0], tooth[[-1, 0], 1] + s.r_m)
    closed = np.vstack([tooth, polar_points(np.full(2, s.r_m - 0.3), ends) - np.array([0.0, s.r_m])])
    domains = s.domains()
    touched = 0
    phis = np.radians(np.arange(-10.0, 40.0, 0.2))
    poses = kin.cs_pose(phis)
    for i, phi in enumerate(phis):
        pose = poses.take(np.array([i]))
        near = np.flatnonzero(np.abs(cs_a - pose.gamma[0]) < 0.018)    # the CS the tooth can reach
        local_cs = cs[near[0]:near[-1] + 1]
        fs = to_cs(tooth[:, None, :], pose)[:, 0]
        deep = np.hypot(*fs.T) > np.interp(np.arctan2(fs[:, 0], fs[:, 1]), cs_a, cs_r)
        assert not deep.any() or _seg_distance(fs[deep], local_cs).max() < 0.5e-3
        local = rotate_cw(local_cs - pose.p[0], -pose.Phi[0])
        inside = _inside(local, closed)
        assert not inside.any() or _seg_distance(local[inside], tooth).max() < 0.5e-3
        deg = math.degrees(phi)
        if any(r.start_deg + 0.3 < deg < r.end_deg - 0.3 for r in domains):
            flank = fs[len(fs) // 2:]                                    # the right flank
            assert _seg_distance(flank, local_cs).min() < 1.2e-3, deg
            touched += 1
    assert touched > 10                     # the domains lie in the swept range


def test_section_agrees_with_a_ten_times_finer_motion(coned):
    """The open end's tooth (the CS tip land cuts a step tens of micrometres wide into its
    flanks there) at every level of its own against the same levels generated from the motion
    sampled ten times finer (0.02 deg): within 0.3 um on both flanks, and never more than
    0.05 um fuller (the refined minimum's parabola is kept from overshooting where the bound
    jumps beside it: unlimited, it cut 8 um too deep just above the step)."""
    from hdcad.solver.section_teeth import ToothGenerator
    d, s, sol = coned.design, coned.sections[-1], coned.solution
    top = coned.features[1]                                     # the step's top level
    assert (s.design[top] - s.right[top]) * s.radii[top] > 0.02
    fine = ToothGenerator(sol.profile, sol.cs_outline, d.z2, phi_step_deg=0.02)
    exact = fine.at_levels(s.radii).section(section_kinematics(d, s.scale))
    fuller = np.concatenate([s.right - exact.right, exact.left - s.left]) * np.tile(s.radii, 2)
    assert fuller.max() < 0.05e-3 and -fuller.min() < 0.3e-3


def test_refined_minimum_of_a_parabola_and_beside_a_jump():
    """A parabola's samples give its vertex exactly; beside a jump (a sample far above the
    others) the refined minimum drops no further than the rise to the other neighbour."""
    from hdcad.solver.section_teeth import refined_min
    x = np.arange(-3.0, 4.0)
    parabola = 2.0 * (x - 0.3) ** 2 + 1.0
    jump = np.array([9.0, 9.0, 9.0, 10.0, 0.0, 0.1, 0.3])
    got = refined_min(np.column_stack([parabola, jump]))
    assert got[0] == pytest.approx(1.0, abs=1e-12)
    assert -0.1 <= got[1] <= 0.0


# --- the 3-D check from volumes -----------------------------------------------------------------
SMALL = {"gear": {"z_flex": 60, "z_circ": 62}, "flexspline": {"style": "cup"}}


@pytest.fixture(scope="module")
def small():
    return design_from_dict(SMALL)


def test_3d_check_clear_with_per_section_teeth_and_interfering_without(small):
    """The cup with per-section teeth is clear at every section, with a margin: its deepest
    overlap below 0.3 um (0.38 um while the chord across the tip land's ledge cut into the CS's
    sweep; 0.19 um now); the same cup with prismatic teeth interferes, deepest at the open end
    (the check can fail)."""
    from hdcad.checks import check_3d
    coned = check_3d(hdcad.solve(small), 6, slices=4)
    assert coned.modified and not coned.interfering and coned.max_depth < 0.3e-3
    assert len(coned.sections) == 5 and coned.depth.shape == (6, 5)
    prism = check_3d(hdcad.solve(small.with_values({"flexspline.face_teeth": "prismatic"})), 6, slices=4)
    assert not prism.modified and prism.interfering
    assert prism.depth[:, -1].max() > 10e-3 > prism.depth[:, 2].max()
    assert prism.max_overlap_volume > 0 and prism.to_dict()["max_overlap_depth_mm"] == prism.max_depth


def test_volume_check_agrees_with_2d_slices(small):
    """Prismatic teeth, no tilt: the 3-D overlap volume (manifold3d, meshes through 9 sections)
    equals the integral along the face of the fast path's 2-D overlap areas (check_slices: the
    deformed polygons of hdcad.checks.plane at each section's deformation), trapezoidal in z."""
    from hdcad.checks.solid import check_slices
    from hdcad.checks.volume import VolumeChecker
    sol = hdcad.solve(small.with_values({"flexspline.face_teeth": "prismatic"}))
    slices = check_slices(sol, 1, slices=8)                 # tooth 0 at the major axis
    ch = VolumeChecker(coned_teeth(sol.design, 9, "bearing-centre"), modified=False, tilt=False)
    pos = ch.position(0.0)
    z = np.array([level for level, _ in slices])
    areas = np.array([r.positions[0].overlap_area for _, r in slices])
    assert np.allclose(z, ch.z)
    assert areas[-1] > areas[0] > 1e3 * areas[4]          # both ends interfere, the middle barely
    integral = float(np.sum(0.5 * (areas[1:] + areas[:-1]) * np.diff(z)))
    # the areas are not linear between sections (a ruled mesh's overlap is): a few %
    assert pos.overlap_volume == pytest.approx(integral, rel=0.05)
    assert sum(pos.tooth_volume.values()) == pytest.approx(pos.overlap_volume, rel=1e-6)
    assert [r.interfering for _, r in slices][-1] and pos.section_depth[-1] > 10e-3


def test_build_meshes_the_per_section_teeth(small, tmp_path):
    """``hdcad build`` of a cup with per-section teeth: a watertight flexspline mesh whose slices
    near the open end and at the middle enclose the areas of those sections' tooth rings
    (shoelace of the plan's mesh outlines, and of its full outlines within the perimeter times
    the chordal tolerance), the open end's smaller (its teeth are cut)."""
    import trimesh

    from hdcad.cad import mesh as M
    from hdcad.geometry.coned import coned_geometry
    from hdcad.geometry.parts import part_geometry
    sol = hdcad.solve(small)
    g, plan = coned_geometry(sol, part_geometry(sol))
    fs = M.meshes(g, coned=plan)["flexspline"]
    M.write_stl(fs, tmp_path / "fs.stl")
    assert trimesh.load(str(tmp_path / "fs.stl")).is_watertight

    def shoelace(p):
        return 0.5 * abs(np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1)))

    areas = []
    for i in (plan.sections // 2, plan.sections - 1):
        z = float(plan.z[i]) - (1e-4 if i == plan.sections - 1 else 0.0)
        outer = max((np.asarray(p) for p in fs.slice(z).to_polygons()), key=shoelace)
        areas.append(shoelace(outer))
        assert areas[-1] == pytest.approx(shoelace(plan.mesh_rings()[i]), rel=2e-5)
        ring = plan.ring(i)
        perimeter = np.hypot(*(ring - np.roll(ring, 1, axis=0)).T).sum()
        tol = small.export.chordal_tolerance * perimeter
        assert abs(shoelace(ring) - shoelace(plan.mesh_rings()[i])) < tol
    tooth = (areas[0] - areas[1]) / plan.teeth
    assert tooth > 0.5 * 30e-3 * (sol.profile.tip_radius - sol.profile.root_radius)   # cut > 15 um deep


def test_a_coning_table_survives_the_design_file_round_trip(tmp_path):
    """A design that gives its own coning law writes it to TOML and reads it back unchanged (the
    optimiser's and the workbench's design files carry it)."""
    rows = [[0.0, 0.55], [8.5, 1.0], [20.0, 1.25]]   # (the file keeps it as given; no check here)
    d = default_design().with_values({"flexspline.coning_table": rows})
    (tmp_path / "d.toml").write_text(d.to_toml())
    back = load_design(tmp_path / "d.toml")
    assert back.flexspline.coning_table == tuple(tuple(r) for r in rows)


def test_print_compensation_on_per_section_teeth_is_refused(tmp_path):
    """Per-section teeth follow the exact section profiles, so a print compensation cannot be
    applied to them: `hdcad build` says so in one line naming the key, exit 2, nothing written."""
    exe = Path(sys.executable).with_name("hdcad")
    design = tmp_path / "d.toml"
    design.write_text('[flexspline]\nstyle = "cup"\n[print]\nxy_compensation = 0.1\n')
    out = tmp_path / "out"
    r = subprocess.run([str(exe), "build", str(design), "-o", str(out), "--format", "stl"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().count("\n") == 0 and "print.xy_compensation" in r.stderr
    assert not out.exists() or not any(p.suffix == ".stl" for p in out.iterdir())


def test_feature_levels_put_each_feature_at_one_index_in_every_section():
    """Per-section levels (issue 11, the coned STEP): a flat whose apex moves linearly along the
    face and occurs in only part of it (group 0: the CS tip land, a ledge) gets the same level
    indices in every section, a level 0.2 um below and 0.02 um above the apex (and three more
    3.3, 6.7 and 10 um above that, on the cut flank) where it occurs and the same line
    continued where it does not; two apexes 0.4 um apart get a level 0.4 um above each; a fixed
    radius is a level of every section, except that one the flat crosses gives way to it; the
    levels rise and stay between the first and last base level."""
    from hdcad.solver.section_levels import FLAT_LEVEL_MM, LEDGE_TOP_MM, feature_levels
    base = np.linspace(39.55, 40.3, 241)
    z = np.linspace(52.0, 64.0, 7)
    apex = np.full((z.size, 4), np.nan)
    occurs = z >= 58.0
    apex[occurs, 0] = 39.6749 - 0.0086 * (z[occurs] - 58.0)          # one group: a flat
    apex[:, 2:] = [40.2, 40.2004]                                     # two traces' apexes
    levels, features = feature_levels(base, apex, z, fixed=[39.65, 39.99])
    assert len(features) == 5 and levels.shape[0] == z.size
    assert np.all(np.diff(levels, axis=1) > 0)
    assert np.all(levels[:, 0] == base[0]) and np.all(levels[:, -1] == base[-1])
    lo, hi = levels[:, features[0]], levels[:, features[1]]
    line = 39.6749 - 0.0086 * (z - 58.0)                              # continued below 58 mm
    assert lo == pytest.approx(line - FLAT_LEVEL_MM, abs=1e-9)
    assert hi == pytest.approx(line + LEDGE_TOP_MM, abs=1e-9)
    # the traces' levels: evenly from 0.2 um below the lower apex to 0.4 um above the upper
    for row in levels[:, features[2:]]:
        assert row == pytest.approx([40.1998, 40.2003, 40.2008], abs=1e-9)
    for k in (1, 2, 3):
        above = np.isclose(levels, (hi + k * 0.01 / 3)[:, None], rtol=0, atol=1e-9)
        assert np.all(above.sum(axis=1) == 1)
    fixed = np.flatnonzero(np.isclose(levels[0], 39.99, atol=1e-12))
    assert fixed.size == 1 and np.all(levels[:, fixed[0]] == 39.99)
    # the flat crosses 39.65 at z = 60.9 mm: beyond it the fixed level lies 0.2 um below the flat's
    crossed = np.flatnonzero(np.isclose(levels[0], 39.65, atol=1e-12))
    assert crossed.size == 1
    assert levels[:, crossed[0]] == pytest.approx(np.minimum(39.65, lo - FLAT_LEVEL_MM), abs=1e-12)
    assert np.count_nonzero(levels[:, crossed[0]] < 39.65) == 2         # z = 62, 64 mm
    # no section is sparser than the base levels between the features
    assert np.diff(levels, axis=1).max() <= np.diff(base).max() + 1e-12
