"""The self-consistent tip: the wall grows where the vesicles fuse (part 5)
========================================================================

Closes the loop dome → transport → fusion → deposition → dome for a uniform
fusion zone and for an annulus 4 µm behind the pole, on a coarse grid (0.4 µm),
and sets both outlines beside the SI's dome. The annulus builds the flatter tip:
κ₀a = π a² R(0)/∫R dA is the pole's share of the deposition.
"""

import matplotlib.pyplot as plt

from pollenpde import (
    TipParameters,
    VesicleParameters,
    WallParameters,
    plot_tip_outline,
    solve_tip,
)

wall, transport = WallParameters(), VesicleParameters(spacing=0.4)  # µm
zones = {
    "uniform dome": TipParameters(fusion_zone="dome"),
    "annulus, s₀ = 4 µm, w = 4 µm": TipParameters(
        fusion_zone="annulus", fusion_position=4.0, fusion_width=4.0
    ),
}
fig, axes = plt.subplots(1, 2, figsize=(9, 5), layout="constrained")
for ax, (name, tip) in zip(axes, zones.items()):
    solution = solve_tip(wall, transport, tip)
    shape = solution.shape
    print(f"{name}: {solution.iterations} transport solves, v_g = "
          f"{60 * solution.growth_rate:.3f} µm/min, κ₀a = {shape.kappa_s[0] * shape.radius:.3f}, "
          f"dome length / a = {shape.length / shape.radius:.3f}")  # fmt: skip
    plot_tip_outline(solution, ax=ax)
    ax.set_title(name)
fig.savefig("self_consistent_tip.png", dpi=120)
