"""The wall from a measured tip outline: ν(s), stresses and deposition
=====================================================================

A micrograph gives the outline of a growing tip. This example makes one: the
meridian of the default dome (ν = ½ sin²(πs/2S), a = 5.65 µm) on both
flanks with a shank, sampled at 120 points, with Gaussian scatter of 0.5 % of
the radius. It then recovers the shape from the points alone. The flow
coupling ν(s) comes with its uncertainty band, the outline is compared with
the shape re-solved from that ν, and the stresses and deposition rate follow,
as for a solved shape. Where the dome meets the shank is the one number the
outline pins down poorly, and the shape says by how much (it warns here).
Last, the vesicles flow in the measured tip: the dome, its deposition rate
R(s) and the fringe front d_F behind its pole all come from the outline.
With your own CSV (columns ``r,z`` in µm), run ``pollenpde wall --contour
outline.csv`` and ``pollenpde vesicles --contour outline.csv``.
"""

import matplotlib.pyplot as plt
import numpy as np

from pollenpde import (
    MeasuredContour,
    VesicleParameters,
    VesicleRun,
    balance,
    plot_measured_nu,
    plot_measured_outline,
    plot_vesicles,
    plot_wall_stresses,
    shape_from_contour,
    synthetic_contour,
)

rng = np.random.default_rng(7)
r, z, true = synthetic_contour("sine", num_points=120, noise=0.005, rng=rng)  # µm
measured = shape_from_contour(r, z)

distance, fraction = measured.residual()
print(f"radius a: {measured.radius:.3f} µm (true {true.radius:.3f})")
print(f"arc length S: {measured.arc_length:.2f} µm (true {true.arc_length:.2f}); the last "
      f"{measured.outline.unresolved:.2f} µm of the dome lie within twice the points' "
      f"scatter ({measured.outline.scatter:.3f} µm) of the shank: S is extrapolated "
      f"across them")  # fmt: skip
print(f"the dome meets the shank as a − r ∝ (z − z_e)^{measured.outline.exponent} "
      f"(q = 3 if ν′(S) ≠ 0, 4 if ν′(S) = 0 as for the true profile: noise blurs q)")  # fmt: skip
nu_true = np.interp(measured.s, true.s, true.nu, right=0.5)
print(f"ν: RMS error {np.sqrt(np.mean((measured.nu - nu_true) ** 2)):.3f}, "
      f"band ±{2 * measured.nu_band.mean():.3f} (2 s.d., mean)")  # fmt: skip
print(f"re-solved outline: largest distance {distance:.3f} µm = {fraction:.2%} of a")
sigma_s, _ = measured.stresses(pressure=0.2, thickness=0.2)  # MPa, µm
print(f"meridional stress at the pole: {sigma_s[0]:.2f} MPa")

# the transport in the measured tip (the 2-D section on a coarse grid)
tip = VesicleRun(vesicles=VesicleParameters(spacing=0.4), contour=MeasuredContour(r, z))
model = tip.make_model()
steady = model.steady_state()
budget = balance(model, steady)
print(f"vesicles in the measured tip: delivered {budget['delivered']:.1f}, secreted "
      f"{budget['secretion']:.2f} vesicles/s per µm of depth")  # fmt: skip

fig, axes = plt.subplots(1, 4, figsize=(18, 4.5), layout="constrained")
plot_measured_outline(measured, ax=axes[0])
plot_measured_nu(measured, ax=axes[1])
plot_wall_stresses(measured, 0.2, 0.2, ax=axes[2])
plot_vesicles(model, steady, ax=axes[3], title="vesicles in the measured tip")
fig.savefig("measured_contour.png", dpi=120)
