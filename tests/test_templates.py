"""Every template is a valid design whose deformed assembly is clear of interference."""

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("manifold3d", reason="install the CAD extras: pip install -e '.[cad]'")

import hdcad
from hdcad.checks import check_2d
from hdcad.design.templates import list_templates, template_path
from hdcad.geometry.parts import part_geometry

NAMES = [n for n, _ in list_templates()]


def test_catalogue_is_complete():
    for size in (14, 20, 32):
        for ratio in (50, 100, 160):
            for style in ("cup", "hat"):
                assert f"size{size}-ratio{ratio}-{style}" in NAMES
    printable = [n for n in NAMES if n.startswith("printable")]
    assert len(printable) >= 3 and any("nema17" in n for n in printable)


@pytest.mark.parametrize("name", NAMES)
def test_template_is_clear(name):
    design = hdcad.load_design(template_path(name))
    sol = hdcad.solve(design)
    g = part_geometry(sol)
    assert not check_2d(sol, 8).interfering
    if name.startswith("size"):
        size = int(name[4:6])
        ratio = int(name.split("ratio")[1].split("-")[0])
        assert 2 * design.pitch_radius == pytest.approx(size * 2.54, rel=0.05)
        assert design.ratio == ratio
        assert g.flexspline.style == name.rsplit("-", 1)[1]
    if name.startswith("printable"):
        assert design["flexspline.style"] == "ring"
        assert 0.8 <= design.module <= 1.5 and 30 <= design.ratio <= 50
        assert design["print.xy_compensation"] > 0 and design["print.tip_clearance"] > 0
    if "nema17" in name:
        assert design["wave_generator.bore_diameter"] == 5.0 and design["wave_generator.bore_flat"] > 0


def test_kit_templates_write_out_the_printer_bed():
    """The kit templates hold the printer's bed (``[kit]``, where a maker gives their own), at the
    220 x 220 x 250 mm the kits were laid out for."""
    kits = [n for n in NAMES if n.startswith("kit-")]
    assert kits
    for name in kits:
        text = template_path(name).read_text()
        assert "\n[kit]\nbed_x = 220.0\nbed_y = 220.0\nbed_height = 250.0\n" in text, name
        assert hdcad.load_design(template_path(name)).kit.bed == (220.0, 220.0, 250.0)


def test_templates_command_and_build_by_name(tmp_path):
    exe = Path(sys.executable).with_name("hdcad")
    proc = subprocess.run([str(exe), "templates"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert len(proc.stdout.strip().splitlines()) == len(NAMES)
    out = tmp_path / "o"
    proc = subprocess.run([str(exe), "build", "--template", "printable-nema17-ratio40", "-o", str(out),
                           "--format", "stl,dxf", "--no-plots"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert (out / "flexspline.stl").exists() and (out / "outlines.dxf").exists()
    proc = subprocess.run([str(exe), "build", "--template", "nope", "-o", str(tmp_path / "x")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "no template named" in proc.stderr
