"""Where does the tip pulse? (part 8)
===================================

Part 6's tip under the fresh law (fresh wall hardening at k, on an apical fusion zone of
width w) is a saddle without a regulator, at every w and k of the left map (λ₁ ∝ k: the
law's symmetry). A lumped calcium that sets the exocytosis stabilises it in a window of
its gain χ, only for a calcium faster than about 5 s, and just past the window's Hopf point
(χ = 7.40 at τ_C = 2 s, on 100 nodes) the tip pulses with a period of about 200 s: the
middle map, and on the right v_g(t) and the calcium of the pulsing tip (χ = 7.9, τ_C =
2 s: a limit cycle of ±2 %). Run time: about 40–75 s.
"""

import dataclasses

import matplotlib.pyplot as plt
import numpy as np

from pollenpde import TipInTime, TipParameters, VesicleParameters, WallParameters, solve_tip
from pollenpde.physics.tip.dynamics import WallLaw
from pollenpde.physics.tip.dynamics_parameters import DynamicsParameters
from pollenpde.physics.tip.growing import grow_tip, growing_summary, steady_tip_in_time
from pollenpde.physics.tip.regulator import Regulator, hopf_point, stability_map
from pollenpde.presentation.dynamics_figures import plot_stability_map

FRESH = TipParameters(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)
VESICLES = VesicleParameters(spacing=0.4)
NODES = 100


def steady_tip(parameters):
    """Part 6's tip of `parameters` on the meridian's grid, and its steady state."""
    solution = solve_tip(WallParameters(), VESICLES, parameters)
    tip = TipInTime(WallLaw.of(solution.mechanics), solution.delivery.deposition,
                    solution.delivery.wall_end, nodes=NODES)  # fmt: skip
    state, steady = tip.steady_state(tip.state_of(solution.mechanics))
    return solution, steady, state


# the fresh law without a regulator, over the fusion zone's width w and k
widths, rates = [1.0, 1.5, 2.0], [0.04, 0.08, 0.16]  # µm, 1/s (wider: no tube)
saddle = np.empty((len(rates), len(widths)), dtype=complex)
for i, rate in enumerate(rates):
    for j, width in enumerate(widths):
        setting = dataclasses.replace(FRESH, fusion_width=width, hardening_rate=rate)
        _, steady, state = steady_tip(setting)
        saddle[i, j] = steady.leading_eigenvalue(state)
print("the fresh tip's rightmost eigenvalue (1/s), rows k, columns w:")
print(np.round(saddle.real, 5))

# calcium that sets the exocytosis, over its gain χ and its relaxation τ_C
solution, steady, state = steady_tip(FRESH)
gains, times = [3.0, 5.0, 7.0, 10.0, 20.0], [1.0, 2.0, 4.0, 7.0, 11.0]  # χ; τ_C in s
regulated = stability_map(steady, state, Regulator("calcium-exocytosis"), gains, times)
gain, crossing = hopf_point(steady, state, Regulator("calcium-exocytosis", relaxation_time=2.0),
                            5.0, 10.0, 16, along="gain")  # fmt: skip
print(f"Hopf point at χ = {gain:.3f} (τ_C = 2 s), period {2 * np.pi / abs(crossing.imag):.0f} s")

# the pulsing tip in time, past the Hopf point
dynamics = DynamicsParameters(
    nodes=NODES, t_end=4000.0, interval=10.0, regulator="calcium-exocytosis", gain=7.9,
    relaxation_time=2.0, perturbation="calcium-step", perturbation_size=0.05,
)  # fmt: skip
run = grow_tip(steady_tip_in_time(solution, dynamics), dynamics)
values, _ = growing_summary(run, dynamics)
print(f"χ = 7.9: {values['outcome']}, period {values['period_s']} s, "
      f"v_g max/min {values['growth_ratio_max_min']:.3f}")  # fmt: skip

fig, axes = plt.subplots(1, 3, figsize=(15, 4.2), layout="constrained")
plot_stability_map(saddle, widths, rates, axes[0])
axes[0].set_xlabel("fusion zone's width w (µm)")
axes[0].set_ylabel("k (1/s)")
axes[0].set_title("the fresh law alone: Re λ₁ > 0, a saddle")
plot_stability_map(regulated, gains, times, axes[1])
axes[1].set_title("calcium setting the exocytosis: Re λ₁")
record = run.record
axes[2].plot(record.times, 60 * np.asarray(record.growth_rate), color="C0")
axes[2].set_xlabel("time (s)")
axes[2].set_ylabel("v_g (µm/min)", color="C0")
twin = axes[2].twinx()
twin.plot(record.times, record.calcium, color="C2", lw=0.8)
twin.set_ylabel("calcium c", color="C2")
axes[2].set_title("the pulsing tip, χ = 7.9, τ_C = 2 s")
fig.savefig("tip_pulsing.png", dpi=110)
