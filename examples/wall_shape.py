"""Shape of the pollen-tube tip and where the wall grows (main Figs. 2A, 2B)
=========================================================================

Solves the dome for the default flow-coupling profile, checks the two solution
methods against each other and draws the outline and the deposition rate R(s),
calibrated to the SI's mean fusion rate.
"""

import matplotlib.pyplot as plt
import numpy as np

from pollenpde import mean_fusion_rate, plot_deposition, plot_wall_shape, solve_wall_shape

shape = solve_wall_shape("sine", radius=5.65)  # µm
check = solve_wall_shape("sine", radius=5.65, method="iteration")
print(f"dome area {shape.dome_area:.1f} µm² (SI: 415), arc length {shape.arc_length:.2f} µm")
print(f"methods differ by {np.max(np.abs(shape.r - check.r)):.1e} µm in r")

mean_rate = mean_fusion_rate()  # µm/min
deposition = shape.calibrated_deposition_rate(mean_rate / 60) * 60  # µm/min

fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
plot_wall_shape(shape, deposition, ax=left)
plot_deposition(shape, deposition, mean_rate, ax=right)
fig.savefig("wall_shape.png", dpi=120)
