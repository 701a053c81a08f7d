"""Vesicle flow in the tip (main Fig. 4), stepped in time with a live plot
=======================================================================

Builds the 2-D section of the default tube, steps the density from a tube
filled at the inflow density until it is steady while `vesicle_flow_live.png` is redrawn (set
show=True for a window), and compares with the direct steady state.
"""

import numpy as np

from pollenpde import (
    TubePlotTracker,
    TubeTracker,
    VesicleParameters,
    balance,
    build_vesicle_model,
    simulate_vesicles,
)

model = build_vesicle_model(
    VesicleParameters(geometry="cartesian", spacing=0.3, diffusivity=0.25, forward_speed=0.8)
)
history = TubeTracker(model, 200.0)
live = TubePlotTracker(model, 200.0, output_file="vesicle_flow_live.png", show=False)
final, info = simulate_vesicles(model, [history, live])

steady = model.steady_state()
mask = model.domain_mask
error = np.linalg.norm(final.data[mask] - steady.data[mask]) / np.linalg.norm(steady.data[mask])
budget = balance(model, steady)
print(f"steady after {info['t_final']:.0f} s; differs from the direct solve by {error:.1e}")
print(
    f"delivered {budget['delivered']:.1f}, retrieved {budget['retrieved']:.1f}, "
    f"secreted {budget['secretion']:.2f} vesicles/s per µm of depth"
)
