"""Growth arrest (SI Fig. 2): no secretion, the fringe keeps its shape
===================================================================

Compares the steady vesicle pattern of normal growth with that of a tube
whose growth and secretion stopped (R = 0), as Vidali et al. did with actin
inhibitors, and draws both side by side.
"""

import matplotlib.pyplot as plt

from pollenpde import VesicleParameters, build_vesicle_model, pattern_difference, plot_vesicles

normal = build_vesicle_model(VesicleParameters(spacing=0.2))
arrest = build_vesicle_model(VesicleParameters(spacing=0.2, scenario="arrest"))
growing, arrested = normal.steady_state(), arrest.steady_state()

difference = pattern_difference(normal, growing, arrest, arrested)
print(f"density (normalised) differs by {difference['density_l2']:.0%} (relative L2)")
print(f"flux direction differs by {difference['flux_angle']:.3f} rad on average")

fig, axes = plt.subplots(1, 2, figsize=(10, 8), layout="constrained")
top = max(growing.data.max(), arrested.data.max())
plot_vesicles(normal, growing, ax=axes[0], title="normal growth", vmax=top)
plot_vesicles(arrest, arrested, ax=axes[1], title="growth arrest", vmax=top)
for ax in axes:
    ax.set_ylim(-25, 0.5)
fig.savefig("growth_arrest.png", dpi=100)
