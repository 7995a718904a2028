"""Interference over the deformed assembly (manifold3d): it must be able to fail."""

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("manifold3d", reason="install the CAD extras: pip install -e '.[cad]'")

import hdcad
from hdcad.interference import DEPTH_TOL_MM, Checker2D, check_2d, fs_thickness_coeff
from hdcad.outlines import deformed_teeth
from hdcad.solver import build_kinematics

D = hdcad.default_design()


@pytest.fixture(scope="module")
def default_solution():
    return hdcad.solve(D)


def test_default_design_is_clear_with_teeth_in_contact(default_solution):
    sol = default_solution
    res = check_2d(sol, 32)
    assert not res.interfering
    assert res.max_depth < 0.1 * DEPTH_TOL_MM          # only polygon chord error remains
    tic = np.array([p.teeth_in_contact for p in res.positions])
    assert abs(tic.mean() - sol.teeth_in_contact) <= 1.0
    lo, hi = sol.teeth_in_contact_range
    assert lo - 1 <= tic.min() and tic.max() <= hi + 1


def test_contacts_where_the_domains_say(default_solution):
    sol = default_solution
    pos = Checker2D(sol).position(0.0)
    doms = [(d.phi_start_deg, d.phi_end_deg) for d in sol.domains]
    for phi, clr in zip(pos.tooth_phi_deg, pos.clearance):
        phi = (phi + 90) % 180 - 90                         # both waves
        inside = any(a + 0.3 <= phi <= b - 0.3 for a, b in doms)
        if inside:
            assert clr < 2e-5, phi
        elif not any(a - 3 <= phi <= b + 3 for a, b in doms):
            assert clr > 1e-4, phi


def test_involute_circular_spline_interferes():
    d = D.with_values({"circular_spline.profile": "involute"})
    sol = hdcad.solve(d)
    res = check_2d(sol, 16)
    assert res.interfering and res.max_depth > 5 * DEPTH_TOL_MM
    # the involute space is as wide as the DCA tooth (plus 0.04 m): no cheat by backlash
    assert fs_thickness_coeff(sol) == pytest.approx(1.18, abs=1e-9)


def test_w0_raised_20_percent_interferes(default_solution):
    kin = build_kinematics(D.with_values({"wave_generator.w0_coeff": 1.2}))
    res = check_2d(default_solution, 16, kinematics=kin)
    assert res.interfering and res.max_depth > 10 * DEPTH_TOL_MM
    # the overlap sits on the teeth near the major axis
    worst = max(res.positions, key=lambda p: p.max_depth)
    k = int(np.argmax(worst.tooth_depth))
    phi = (worst.tooth_phi_deg[k] + 90) % 180 - 90
    assert abs(phi) < 30


def test_overlap_area_two_routes(default_solution):
    """Overlap area from manifold3d against a shoelace-and-sampling estimate for one tooth."""
    kin = build_kinematics(D.with_values({"wave_generator.w0_coeff": 1.2}))
    pos = Checker2D(default_solution, kin).position(0.0)
    k = int(np.argmax(pos.tooth_overlap))
    tooth = deformed_teeth(default_solution, 0.0, kin)[k]
    from hdcad.interference import cs_outline_pitch
    cs = cs_outline_pitch(default_solution)
    z2 = D.z2
    # Monte-Carlo-free estimate: fine grid over the tooth's bounding box, point-in-polygon
    from matplotlib.path import Path as MPath
    lo, hi = tooth.min(axis=0), tooth.max(axis=0)
    n = 1200
    xs, ys = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    in_tooth = MPath(tooth).contains_points(pts)
    ang = np.arctan2(pts[:, 0], pts[:, 1])
    pitch = 2 * math.pi / z2
    rel = (ang + pitch / 2) % pitch - pitch / 2
    r = np.hypot(*pts.T)
    cs_ang = np.arctan2(cs[:, 0], cs[:, 1])
    in_cs = r > np.interp(rel, cs_ang, np.hypot(*cs.T))
    cell = (hi[0] - lo[0]) / (n - 1) * (hi[1] - lo[1]) / (n - 1)
    grid_area = np.count_nonzero(in_tooth & in_cs) * cell
    assert pos.tooth_overlap[k] == pytest.approx(grid_area, rel=0.03)


def test_check_command_exit_codes(tmp_path):
    exe = Path(sys.executable).with_name("hdcad")
    out = tmp_path / "ok"
    proc = subprocess.run([str(exe), "check", "-n", "8", "-q", "-o", str(out)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "check.json").read_text())
    assert data["interfering"] is False and len(data["positions"]) == 8
    assert len(data["positions"][0]["teeth"]) == D.z1
    assert (out / "check.png").read_bytes()[:4] == b"\x89PNG"
    bad = tmp_path / "bad"
    proc = subprocess.run([str(exe), "check", "-n", "4", "-q", "--w0-coeff", "1.2", "-o", str(bad)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1
    assert json.loads((bad / "check.json").read_text())["interfering"] is True
    proc = subprocess.run([str(exe), "check", "-n", "0", "-o", str(tmp_path / "no")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "positions" in proc.stderr
    assert not (tmp_path / "no").exists()
