r"""The force density of myosin walking along the actin (docs/model.md, part 7).

Myosin XI carries its cargo towards the barbed ends of the filaments and drags
the cytoplasm with it. Per unit volume the cytoplasm feels

.. math::
    \mathbf f = f_0\, n(\mathbf x)\, \hat{\mathbf e}(\mathbf x),

with f₀ the force of a full bundle density (calibrated, :mod:`.flow`), n the
bundle density (0–1) and ê the barbed ends' direction:

- **clear zone** (above the fringe front): no bundles, f = 0;
- **fringe band** (within W below the front): n = 1, ê = (sign(x) cos Θ, sin Θ)
  with the band's orientation Θ(∣x∣) (eq. 22, or an actin run's Θ̄);
- **shank**: axial bundles, ê = ±e_z. Cortical bundles point forward with
  n_c = ½(1 + tanh((∣x∣ − (a − w_c))/δ_s)) in a layer of width w_c at the wall;
  central bundles point backward with n_b = ½(1 + tanh((r_c − ∣x∣)/δ_s)) in
  the core of radius r_c (layout ``"cortex+core"``), or are absent
  (``"cortex"``: the minimal layout, whose return flow the pressure drives).
  With w_c = a − r_c (the default) n_c − n_b = tanh((∣x∣ − r_c)/δ_s), the
  prescribed flow's shank.

The zones switch smoothly over δ (``smoothing``), as the prescribed flow does.
Lengths in µm; f/f₀ is dimensionless.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..tube import TubeGeometry

#: Bundle layouts of the shank: cortical and central bundles, or cortical alone.
BUNDLE_LAYOUTS = ("cortex+core", "cortex")


@dataclass(frozen=True)
class BundleLayout:
    """Where the bundles are.

    Attributes:
        bundles: One of :data:`BUNDLE_LAYOUTS`.
        core_radius: r_c of the central bundles in µm.
        cortex_width: w_c of the cortical layer in µm.
        smoothing: δ of the switches at the front and the band's end in µm.
        shank_smoothing: δ_s of the bundles' radial edges in µm.
    """

    bundles: str
    core_radius: float
    cortex_width: float
    smoothing: float
    shank_smoothing: float

    def shank_density(self, radius: float, distance) -> tuple[np.ndarray, np.ndarray]:
        """(n_c, n_b): the cortical and the central bundle density at ∣x∣ = `distance` (µm)
        in a tube of `radius` a (µm)."""
        distance = np.abs(np.asarray(distance, float))
        width = self.shank_smoothing
        cortex = 0.5 * (1 + np.tanh((distance - (radius - self.cortex_width)) / width))
        core = 0.5 * (1 + np.tanh((self.core_radius - distance) / width))
        return cortex, core if self.bundles == "cortex+core" else 0 * core

    def shank_force(self, radius: float, distance) -> np.ndarray:
        """f_z/f₀ = n_c − n_b across the shank."""
        cortex, core = self.shank_density(radius, distance)
        return cortex - core


def actin_force(
    geometry: TubeGeometry, orientation: Callable, layout: BundleLayout, lateral, axial
) -> np.ndarray:
    """f/f₀ = n ê at points (µm), shape (2, …): the lateral and the axial component."""
    lateral, axial = np.broadcast_arrays(np.asarray(lateral, float), np.asarray(axial, float))
    below_front, in_band = geometry.zones(lateral, axial, layout.smoothing)
    theta = orientation(np.minimum(np.abs(lateral), geometry.front.length))
    side = np.where(lateral < 0, -1.0, 1.0)
    shank = layout.shank_force(geometry.radius, lateral)
    return np.stack(
        (
            below_front * in_band * side * np.cos(theta),
            below_front * (in_band * np.sin(theta) + (1 - in_band) * shank),
        )
    )
