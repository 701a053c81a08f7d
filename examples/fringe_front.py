"""The inverted cone of the clear zone (main Fig. 2C with its inset)
=================================================================

Computes the fringe front for the linear orientation profile of SI eq. 22 and
for a sigmoid one, with the capillary tail of the SI's L_c = 1.5 µm.
"""

import matplotlib.pyplot as plt

from pollenpde import fringe_front, plot_fringe_front, surface_tension

half_width = 5.65  # µm, axis to cortex
linear = fringe_front("linear", half_width, capillary_length=1.5)
sigmoid = fringe_front("sigmoid", half_width, sigmoid_width=0.565)
print(f"cone depth: linear {linear.depth:.2f} µm, sigmoid {sigmoid.depth:.2f} µm")
print(f"tail joins at x = {linear.x_join:.2f} µm; surface tension {surface_tension():.2e} J/m²")

fig, ax = plt.subplots(figsize=(6, 5), layout="constrained")
plot_fringe_front(linear, ax=ax, others=[("sigmoid Θ(x)", sigmoid)])
fig.savefig("fringe_front.png", dpi=120)
