"""The heat maps of a coned flexspline along its face (matplotlib): overlap depth found by the
3-D check, contact and material removed, each section of the face against the tooth's angle
from the major axis (the wave generator's angle relative to the tooth) or against the height
on the tooth."""

from __future__ import annotations

import numpy as np

from hdcad.checks.solid import SolidCheckResult
from hdcad.solver.coning import ConedTeeth
from hdcad.solver.section_teeth import CONTACT_TOL_MM, cut_depths
from hdcad.studies.plots import pyplot

GAP_LIMIT_UM = 10.0          # the contact panel's colour scale ends here


def section_grid(coned: ConedTeeth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The loaded flank's gap to the CS (um) per section and sampled angle: ``(phi_deg,
    z_mm, gap (n_sections, n_phi))`` on the angles all sections share (NaN out of mesh)."""
    lo = max(float(np.degrees(s.phi[0])) for s in coned.sections)
    hi = min(float(np.degrees(s.phi[-1])) for s in coned.sections)
    phi = np.linspace(lo, hi, 400)
    gap = np.array([np.interp(phi, np.degrees(s.phi), np.where(np.isfinite(s.clearance_right),
                                                                s.clearance_right, np.nan))
                    for s in coned.sections]) * 1e3
    return phi, coned.z, gap


def removed_grid(coned: ConedTeeth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Material removed from the loaded flank per section and level: ``(height_mm, z_mm,
    removed_um)``, each ``(n_sections, n_levels)`` (every section has its own levels, the same
    number in all): the height above the section's lowest level, and the distance of the cut
    flank's point to the design flank (:func:`~hdcad.solver.section_teeth.cut_depths`, whose
    largest value over both flanks each section's row reports), 0 where the flank is not cut."""
    profile = coned.solution.profile
    heights = [s.radii - s.radii[0] for s in coned.sections]
    removed = [cut_depths(profile, s.radii, s.right, s.design) * 1e3 for s in coned.sections]
    zs = [np.full(s.radii.shape, s.z) for s in coned.sections]
    return np.array(heights), np.array(zs), np.array(removed)


def plot_coning(result: SolidCheckResult, path, title: str = "") -> None:
    """Three panels along the face: the 3-D check's overlap depth (each overlapping tooth at
    its angle), the loaded flank's contact with the CS, and the material removed."""
    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    ax = axes[0]
    if result.tooth_depth:
        lobe = [((p + 90.0) % 180.0) - 90.0 for p, _ in result.tooth_depth]       # both lobes alike
        phi = np.concatenate([np.full(result.levels_mm.size, p) for p in lobe])
        z = np.tile(result.levels_mm, len(result.tooth_depth))
        dep = np.concatenate([d for _, d in result.tooth_depth]) * 1e3
        keep = dep > 0
        sc = ax.scatter(phi[keep], z[keep], c=dep[keep], s=8, cmap="magma_r")
        fig.colorbar(sc, ax=ax, label="overlap depth (um)")
    verdict = "INTERFERENCE" if result.interfering else "clear"
    ax.set_title(f"3-D check: {verdict}, max {result.max_depth * 1e3:.2f} um")
    ax.set_xlabel("tooth angle from the major axis (deg)")
    ax.set_ylabel("section z from the diaphragm/flange (mm)")
    coned = result.coned
    if coned is not None:
        phi_s, z_s, gap = section_grid(coned)
        im = axes[1].pcolormesh(phi_s, z_s, np.clip(gap, 0.0, GAP_LIMIT_UM), shading="auto",
                                cmap="viridis_r", vmin=0.0, vmax=GAP_LIMIT_UM)
        axes[1].contour(phi_s, z_s, np.nan_to_num(gap, nan=1e9), levels=[CONTACT_TOL_MM * 1e3],
                        colors="w", linewidths=0.8)
        fig.colorbar(im, ax=axes[1], label="loaded flank gap to the CS (um)")
        axes[1].set_title("contact (white line: 1 um)")
        axes[1].set_xlabel("tooth angle from the major axis (deg)")
        h, z_r, removed = removed_grid(coned)
        im = axes[2].pcolormesh(z_r, h, removed, shading="nearest", cmap="inferno")
        fig.colorbar(im, ax=axes[2], label="material removed (um)")
        axes[2].set_title(f"material removed (CS for the {result.cs_section} section)")
        axes[2].set_xlabel("section z from the diaphragm/flange (mm)")
        axes[2].set_ylabel("height above the tooth root (mm)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
