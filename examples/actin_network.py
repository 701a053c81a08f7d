"""The actin network forming the fringe (SI Fig. 1), with a live plot
==================================================================

Runs the actin model with the default parameters, records ∫∫N and Θ̄(x) with
a NetworkTracker, updates `actin_live.png` while it runs (set show=True for a
window), and fits SI eq. 22 to Θ̄(x) at the fringe time t_i.
"""

import numpy as np

from pollenpde import (
    ActinParameters,
    NetworkPlotTracker,
    NetworkTracker,
    fit_orientation_line,
    simulate_actin,
)

params = ActinParameters(length=40.0, num_x=40, num_theta=30, dt=0.01, t_end=600.0)
history = NetworkTracker(params.interval)
live = NetworkPlotTracker(history, 50.0, output_file="actin_live.png", show=False)
final, timing = simulate_actin(params, [history, live])

fringe = history.fringe
x = final.grid.axes_coords[0]
line = fit_orientation_line(x, history.orientation[fringe.index])
print(f"t_i = {fringe.time:g} ({fringe.steps(params.dt)} steps)")
slope = line.slope * params.length / np.pi
print(f"slope · L/π = {slope:.2f} (eq. 22: -1), R² = {line.r_squared:.2f}")
print(f"compiled in {timing['compilation']:.1f} s, stepped in {timing['stepping']:.1f} s")
