"""The self-consistent tip: the wall grows where the vesicles fuse (parts 5 and 6)
================================================================================

Closes the loop dome → transport → fusion → deposition → dome for the uniform fusion
zone on a coarse grid (0.4 µm), twice: with part 5's orthogonal step, which holds the
radius and the thickness and builds a flat cap (no wall of part 1 builds it: ν falls
far below 0 at the equator), and with the wall's mechanics, whose material flows along
the wall and whose radius is predicted. Both outlines are set beside the SI's dome.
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
walls = {
    "orthogonal step (part 5)": TipParameters(shape_builder="orthogonal"),
    "the wall's mechanics (part 6)": TipParameters(shape_builder="mechanics"),
}
fig, axes = plt.subplots(1, 2, figsize=(9, 5), layout="constrained")
for ax, (name, tip) in zip(axes, walls.items()):
    solution = solve_tip(wall, transport, tip)
    built = solution.shape if solution.mechanics is None else solution.mechanics
    a = built.radius
    print(f"{name}: {solution.iterations} transport solves, a = {a:.3f} µm, v_g = "
          f"{60 * solution.growth_rate:.3f} µm/min, κ₀a = {built.kappa_s[0] * a:.3f}, "
          f"L99/a = {built.axial_length(0.99) / a:.3f}")  # fmt: skip
    plot_tip_outline(solution, ax=ax)
    ax.set_title(name)
fig.savefig("self_consistent_tip.png", dpi=120)
