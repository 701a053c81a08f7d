"""Is the steady tip stable, and what makes it pulse? (part 8)
==============================================================

Part 6's steady tip under the secretion law (the default) and under the fresh law, each
linearised on 100 nodes of its meridian: the default relaxes (its rightmost eigenvalue
is real and negative, besides the neutral thickness scale at 0), the fresh law's is a
saddle. A lumped calcium that hardens the fresh wall stabilises it, and only a calcium
far slower than the measured 4–11 s brings a complex pair across the axis (a Hopf point,
with periods of 450–1000 s). Run time: about 20 s.
"""

import matplotlib.pyplot as plt
import numpy as np

from pollenpde import TipInTime, TipParameters, VesicleParameters, WallParameters, solve_tip
from pollenpde.physics.tip.dynamics import WallLaw
from pollenpde.physics.tip.regulator import Regulator, stability_map
from pollenpde.presentation.dynamics_figures import plot_spectrum, plot_stability_map

laws = {
    "secretion law (default)": TipParameters(),
    "fresh law, apex zone": TipParameters(extensibility_law="fresh", fusion_zone="apex",
                                          fusion_width=2.0),  # µm
}  # fmt: skip
spectra, steady_tips = {}, {}
for name, parameters in laws.items():
    solution = solve_tip(WallParameters(), VesicleParameters(spacing=0.4), parameters)
    tip = TipInTime(WallLaw.of(solution.mechanics), solution.delivery.deposition,
                    solution.delivery.wall_end, nodes=100)  # fmt: skip
    state, steady = tip.steady_state(tip.state_of(solution.mechanics))
    spectra[name] = steady.spectrum(state)
    steady_tips[name] = steady, state
    print(f"{name}: rightmost eigenvalue {steady.leading_eigenvalue(state):.4g} 1/s")

gains, times = [1.0, 3.0, 10.0, 30.0], [7.0, 60.0, 200.0]  # χ; τ_C in s
steady, state = steady_tips["fresh law, apex zone"]
values = stability_map(steady, state, Regulator("calcium-hardening"), gains, times)
fig, axes = plt.subplots(1, 2, figsize=(10, 4), layout="constrained")
plot_spectrum(spectra, axes[0])
axes[0].set_xlim(-0.03, 0.02)
axes[0].set_title("the steady tips' spectra")
plot_stability_map(values, gains, times, axes[1])
axes[1].set_title("fresh law with calcium hardening: Re λ₁")
print("periods at the complex points (s):",
      np.round(2 * np.pi / np.abs(values.imag[values.imag != 0]), 0))  # fmt: skip
fig.savefig("tip_in_time.png", dpi=110)
