"""Figures of the computed streaming (part 7): the stream lines over the speed, and u_z
across the shank against the developed profile and volumetric STICS. The physics comes
in as a :class:`~pollenpde.physics.streaming.flow.CytoplasmicFlow`."""

from __future__ import annotations

import numpy as np

from ..runs.observations import CORRIDOR_WIDTH
from .figures import _axes, save_figure

#: Depth (µm below the pole) the stream-line figure shows.
SHOWN_DEPTH = 25.0


def plot_streamlines(flow, ax=None, levels: int = 12):
    """Stream lines (contours of ψ, `levels` of each sign) over the speed ∣u∣, both halves
    of the section (ψ odd in x in 2-D, the same on both sides of the axis in 3-D)."""
    from matplotlib.tri import Triangulation

    ax = _axes(ax)
    points, triangles, psi, speed = flow.on_vertices()
    top = np.abs(psi).max()
    steps = np.arange(1, levels + 1) / (levels + 1)  # not ψ = 0, the wall and the axis
    contours = top * np.concatenate([-steps[::-1], steps]) if top > 0 else None
    shading = None
    for side in (1.0, -1.0):
        mesh = Triangulation(side * points[0], points[1], triangles.T)
        shading = ax.tripcolor(mesh, speed, shading="gouraud", cmap="viridis",
                               vmin=0, vmax=speed.max(), rasterized=True)  # fmt: skip
        if contours is not None:
            ax.tricontour(mesh, side * psi if flow.planar else psi, levels=contours,
                          colors="white", linewidths=0.6, linestyles="solid")  # fmt: skip
    wall = flow.geometry.wall
    for side in (1.0, -1.0):
        ax.plot(side * wall.r, wall.z, color="k", lw=1)
    ax.figure.colorbar(shading, ax=ax, label="speed |u| (µm/s)")
    ax.set_ylim(-SHOWN_DEPTH, 0.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y (µm), 0 at the pole")
    ax.set_title(f"computed streaming, {flow.layout.bundles}")
    return ax


def plot_shank_profile(flow, ax=None):
    """u_z across the shank's mid-section, the developed profile, and the vSTICS corridor."""
    ax = _axes(ax)
    lateral, speed = flow.section(flow.geometry.shank_middle)
    r, developed = flow.developed()
    ax.plot(lateral, speed, color="C0", label=f"computed, y = {flow.geometry.shank_middle:.3g} µm")
    ax.plot(r, developed, color="C1", ls="--", label="developed shank (closed form)")
    observed, low, high = CORRIDOR_WIDTH
    ax.axvspan(0, low / 2, color="C2", alpha=0.25, label=f"vSTICS corridor {low:g}–{high:g} µm")
    ax.axvspan(low / 2, high / 2, color="C2", alpha=0.12)
    ax.plot([0, observed / 2], [-flow.backward_speed] * 2, color="C2", lw=2,
            label=f"vSTICS backward speed {flow.backward_speed:g} µm/s")  # fmt: skip
    ax.axhline(0, color="0.5", lw=0.6)
    ax.set_xlabel("distance from the axis (µm)")
    ax.set_ylabel("u_z (µm/s), forward > 0")
    ax.legend(fontsize=8)
    return ax


def save_flow_figures(out, flow) -> list[str]:
    """``flow_streamlines.png`` and ``flow_shank_profile.png`` in `out`; their names."""
    return [
        save_figure(out / "flow_streamlines.png", plot_streamlines, flow, size=(6, 8)),
        save_figure(out / "flow_shank_profile.png", plot_shank_profile, flow, size=(6, 4.5)),
    ]
