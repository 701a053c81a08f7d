"""Figures of the model, in the layout of the paper's figures.

Each ``plot_*`` function draws into a matplotlib axes (a new figure when none
is given) and returns the axes; the ``save_*`` and ``write_*`` functions lay out
and write whole figures for the jobs. Nothing here computes physics:
pass the results of the physics modules.
"""

from __future__ import annotations

import numpy as np

from ..physics.actin import fastest_mode, growth_rate
from ..physics.vesicles import flux as vesicle_flux


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    return ax


def plot_wall_shape(shape, deposition=None, ax=None, shank_length=None):
    """Outline of the tube tip, both halves of the meridian (main Fig. 2A).

    Args:
        shape: A :class:`~pollenpde.physics.wall.WallShape`.
        deposition: Optional R(s) in µm/min to colour the dome with.
        ax: Axes to draw into.
        shank_length: Length of shank drawn below the dome in µm (default a).
    """
    ax = _axes(ax)
    shank = shape.radius if shank_length is None else shank_length
    z_end = shape.z[-1] - shank
    for sign in (-1, 1):
        if deposition is None:
            ax.plot(sign * shape.r, shape.z, color="k")
        else:
            points = ax.scatter(
                sign * shape.r, shape.z, c=deposition, s=6, cmap="viridis", zorder=3
            )
        ax.plot([sign * shape.radius] * 2, [shape.z[-1], z_end], color="k")
    if deposition is not None:
        ax.figure.colorbar(points, ax=ax, label="deposition rate R (µm/min)")
    ax.axhline(shape.z[-1], color="0.6", ls=":", lw=1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("z (µm)")
    ax.set_title("cell wall of the tip")
    return ax


def plot_wall_curvatures(shape, ax=None):
    """Curvatures κs, κθ (µm⁻¹) and the flow coupling ν along the arc length."""
    ax = _axes(ax)
    ax.plot(shape.s, shape.kappa_s, label=r"$\kappa_s$")
    ax.plot(shape.s, shape.kappa_theta, label=r"$\kappa_\theta$")
    ax.set_xlabel("arc length s from the pole (µm)")
    ax.set_ylabel(r"curvature (µm$^{-1}$)")
    twin = ax.twinx()
    twin.plot(shape.s, shape.nu, color="C2", ls="--", label=r"$\nu$")
    twin.set_ylabel(r"flow coupling $\nu$")
    twin.set_ylim(0, 0.55)
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], loc="center left")
    return ax


def plot_measured_outline(shape, ax=None):
    """A measured outline's points over its fit and the shape re-solved from its ν.

    Args:
        shape: A :class:`~pollenpde.physics.wall.MeasuredShape`.
    """
    ax = _axes(ax)
    fit, points = shape.outline, shape.outline.points
    again = shape.re_solved_outline()
    for sign in (-1, 1):
        ax.plot(sign * fit.r, fit.z, color="C0", lw=2.5, alpha=0.5,
                label="smoothing fit" if sign > 0 else None)  # fmt: skip
        ax.plot(sign * again[:, 0], again[:, 1], color="k", lw=1,
                label="re-solved from ν(s)" if sign > 0 else None)  # fmt: skip
    ax.plot(points[0], points[1], ".", color="C3", ms=3, label="measured (symmetrised)")
    ax.axhline(shape.z[-1], color="0.6", ls=":", lw=1, label="equator")
    distance, fraction = shape.residual()
    ax.set_title(f"largest distance {distance:.3g} µm = {fraction:.2%} of a", fontsize=9)
    ax.set_aspect("equal")
    ax.set_xlabel("r (µm)")
    ax.set_ylabel("z (µm)")
    ax.legend(fontsize=8, loc="lower center")
    return ax


def plot_measured_nu(shape, ax=None):
    """ν(s) of a measured outline with its uncertainty band (±2 standard deviations),
    and the end of the dome that the points do not resolve from the shank."""
    ax = _axes(ax)
    ax.axvspan(shape.arc_length - shape.outline.unresolved, shape.arc_length, color="0.85",
               label="unresolved from the shank")  # fmt: skip
    band = 2 * shape.nu_band
    ax.fill_between(shape.s, shape.nu - band, shape.nu + band, color="C2", alpha=0.3,
                    label="± 2 s.d. (resampled residuals)")  # fmt: skip
    ax.plot(shape.s, shape.nu, color="C2", label=r"$\nu = (1 - \kappa_s/\kappa_\theta)/2$")
    ax.plot(shape.s, shape.nu_profile(shape.s / shape.arc_length), "k--", lw=1,
            label="ν(u) passed to the forward solve")  # fmt: skip
    ax.set_ylim(-0.05, 0.6)
    ax.set_xlabel("arc length s from the pole (µm)")
    ax.set_ylabel(r"flow coupling $\nu$")
    ax.legend(fontsize=8)
    return ax


def plot_dispersion(mass, params=None, ax=None, modes=5, q_max=0.4):
    """Growth rate σ(q, m) of the homogeneous actin state against q, one line per m.

    Args:
        mass: N0 + F0 of the homogeneous state.
        params: The :class:`~pollenpde.physics.actin.ActinParameters` (default: the SI's).
        modes: Angular modes m = 0 … modes − 1 to draw.
        q_max: Largest wavenumber (1/length).
    """

    ax = _axes(ax)
    q = np.linspace(0.0, q_max, 201)
    for m in range(modes):
        ax.plot(q, growth_rate(q, m, mass, params), label=f"m = {m}")
    best_q, best_m, sigma = fastest_mode(mass, params)
    ax.plot(best_q, sigma, "k*", ms=10,
            label=f"fastest: q = {best_q:.3f}, m = {best_m}, 1/σ = {1 / sigma:.0f}")  # fmt: skip
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("wavenumber q along x (1/length)")
    ax.set_ylabel("growth rate σ (1/time)")
    ax.legend(fontsize=8)
    return ax


def plot_wall_stresses(shape, pressure, thickness, ax=None):
    """Wall stresses σs, σθ and σe (MPa) along the arc length."""
    ax = _axes(ax)
    sigma_s, sigma_theta = shape.stresses(pressure, thickness)
    ax.plot(shape.s, sigma_s, label=r"$\sigma_s$")
    ax.plot(shape.s, sigma_theta, label=r"$\sigma_\theta$")
    ax.plot(shape.s, shape.effective_stress(pressure, thickness), label=r"$\sigma_e$")
    ax.set_xlabel("arc length s from the pole (µm)")
    ax.set_ylabel("stress (MPa)")
    ax.legend()
    return ax


def plot_deposition(shape, deposition, mean_rate=None, ax=None):
    """Deposition rate R(s) along the arc length (main Fig. 2B).

    Args:
        shape: The wall shape.
        deposition: R(s) in µm/min.
        mean_rate: Dome average R̄ in µm/min, drawn as a line.
    """
    ax = _axes(ax)
    ax.plot(shape.s, deposition, color="C3")
    if mean_rate is not None:
        ax.axhline(mean_rate, color="0.5", ls="--", label=f"dome average {mean_rate:.4f}")
        ax.legend()
    ax.set_xlabel("arc length s from the pole (µm)")
    ax.set_ylabel("deposition rate R (µm/min)")
    ax.set_ylim(bottom=0)
    return ax


def plot_fringe_front(front, ax=None, others=(), inset=True):
    """The fringe front, mirrored about the axis, with its capillary tail (main Fig. 2C).

    Args:
        front: A :class:`~pollenpde.physics.fringe.FringeFront`.
        ax: Axes to draw into.
        others: (label, front) pairs drawn for comparison as dashed lines.
        inset: Whether to add an inset that zooms onto the rounded tail.
    """
    ax = _axes(ax)
    x = np.concatenate([-front.x[::-1], front.x])
    y = np.concatenate([front.y[::-1], front.y])
    ax.plot(x, y, color="k", label="front")
    for label, other in others:
        xo = np.concatenate([-other.x[::-1], other.x])
        ax.plot(xo, np.concatenate([other.y[::-1], other.y]), ls="--", label=label)
    ax.fill_between(x, y, 0, color="gold", alpha=0.3, label="clear zone")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y (µm)")
    ax.set_aspect("equal")
    lowest = min([front.depth] + [other.depth for _, other in others])
    ax.set_ylim(-1.8 * lowest, 0.5)
    ax.legend(loc="lower left", fontsize="small")
    if inset:
        zoom = ax.inset_axes([0.66, 0.03, 0.32, 0.42])
        zoom.plot(x, y, color="k")
        mask = np.abs(front.x) <= front.x_join
        xt = np.concatenate([-front.x[mask][::-1], front.x[mask]])
        zoom.plot(xt, front(xt), color="C1", lw=2, label="capillary circle")
        span = 2 * front.capillary_length
        zoom.set_xlim(-span, span)
        zoom.set_ylim(-front.depth - 0.3 * span, -front.depth + 1.5 * span)
        zoom.set_aspect("equal")
        zoom.tick_params(labelsize="x-small")
        zoom.set_title("tail", fontsize="small")
    return ax


def plot_network_state(state, ax=None, title=None):
    """Network density N(x, Θ) as an image (SI Fig. 1A).

    Args:
        state: Actin state (FieldCollection of N and F).
        ax: Axes to draw into.
        title: Title of the panel.
    """
    ax = _axes(ax)
    (x0, x1), (t0, t1) = state.grid.axes_bounds
    image = ax.imshow(
        state[0].data.T, origin="lower", aspect="auto", extent=(x0, x1, t0, t1), cmap="magma"
    )
    ax.figure.colorbar(image, ax=ax, label="N")
    ax.set_xlabel("x (axis → cortex)")
    ax.set_ylabel("Θ (rad)")
    ax.set_yticks([-np.pi, -np.pi / 2, 0, np.pi / 2, np.pi], ["−π", "−π/2", "0", "π/2", "π"])
    if title:
        ax.set_title(title)
    return ax


def plot_orientation(grid, theta, fits=(), ax=None, title=None):
    """Mean orientation Θ̄(x) with the line of SI eq. 22 and its mirror (SI Fig. 1B).

    Args:
        grid: The actin grid.
        theta: Θ̄(x) in rad, unwrapped along x.
        fits: (label, fit) pairs to draw, e.g. a :class:`~pollenpde.physics.actin.LineFit`.
        ax: Axes to draw into.
        title: Title of the panel.
    """
    ax = _axes(ax)
    x = grid.axes_coords[0]
    length = grid.axes_bounds[0][1]
    shift = theta[0] - on_branch(theta)[0]
    ax.plot(x, theta - shift, "o", ms=3, label="Θ̄(x) simulated")
    for label, fit in fits:
        ax.plot(x, fit(x) - shift, "-", label=label)
    ax.plot(x, -np.pi / length * x - np.pi / 2, "k--", lw=1, label="eq. 22: −πx/L − π/2")
    ax.plot(x, np.pi / length * x - np.pi / 2, "k:", lw=1, label="mirror: +πx/L − π/2")
    ax.set_xlabel("x (axis → cortex)")
    ax.set_ylabel("Θ̄ (rad)")
    ax.legend(fontsize="x-small")
    if title:
        ax.set_title(title)
    return ax


def on_branch(theta):
    """Θ̄(x) shifted by a multiple of 2π onto the branch of eq. 22 (Θ̄(0) near −π/2)."""
    return theta - 2 * np.pi * np.round((theta[0] + np.pi / 2) / (2 * np.pi))


def plot_network_total(times, network_total, fringe=None, ax=None):
    """Total network population ∫∫N over time with the fringe time t_i (SI Fig. 1C).

    Args:
        times: Recorded times.
        network_total: ∫∫N at those times.
        fringe: Optional :class:`~pollenpde.physics.actin.FringeTime` to mark.
        ax: Axes to draw into.
    """
    ax = _axes(ax)
    ax.plot(times, network_total, color="C0")
    if fringe is not None:
        ax.axvline(fringe.time, color="C3", ls="--", label=f"t_i = {fringe.time:g}")
        ax.axvspan(times[0], fringe.transient_end, color="0.9", label="binding transient")
        ax.legend(fontsize="small", loc="lower right")
        # zoom onto the slow phase; the inset shows the whole curve
        slow = np.asarray(network_total)[np.asarray(times) >= fringe.transient_end]
        margin = 0.1 * (slow.max() - slow.min())
        ax.set_ylim(slow.min() - margin, slow.max() + margin)
        whole = ax.inset_axes([0.55, 0.3, 0.4, 0.3])
        whole.plot(times, network_total, color="C0")
        whole.axvline(fringe.time, color="C3", ls="--")
        whole.tick_params(labelsize="x-small")
        whole.set_title("whole run", fontsize="x-small")
    ax.set_xlabel("t")
    ax.set_ylabel("∫∫N dx dΘ")
    return ax


def plot_vesicles(model, state, ax=None, title=None, arrows=14, vmax=None, longest_arrow=None):
    """Vesicle density with the wall, the fringe front and flux arrows (main Fig. 4).

    Args:
        model: The :class:`~pollenpde.physics.vesicles.VesicleTransportPDE`.
        state: The density (ScalarField, vesicles/µm³).
        ax: Axes to draw into.
        title: Title of the panel.
        arrows: Number of flux arrows across the tube.
        vmax: Upper end of the colour scale (default: the maximum).
        longest_arrow: The ∣J∣^½ (vesicles^½ µm⁻¹ s^-½) drawn one arrow spacing long,
            e.g. a movie's largest over its frames (default: matplotlib scales this
            frame's arrows).
    """
    ax = _axes(ax)
    geometry = model.geometry
    density, extent = density_image(model, state)
    image = ax.imshow(density.T, origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=vmax)
    ax.figure.colorbar(image, ax=ax, label="vesicles / µm³")
    wall = model.wall
    y_wall = np.concatenate([wall.z, [extent[2]]])
    r_wall = np.concatenate([wall.r, [wall.radius]])
    front_x = np.linspace(0, geometry.front.length, 200)
    for side in (-1, 1):
        ax.plot(side * r_wall, y_wall, color="w", lw=1.5)
        ax.plot(side * front_x, geometry.front_position(front_x), color="orange", lw=1.2)
    length = {}
    if longest_arrow is not None:
        spacing = _arrow_step(model.grid, arrows) * model.grid.discretization[0]
        length = dict(angles="xy", scale_units="xy", scale=longest_arrow / spacing)
    ax.quiver(*flux_arrows(model, state, arrows), color="w", alpha=0.8, width=0.004, **length)
    ax.set_aspect("equal")
    ax.set_xlabel("x (µm)")
    ax.set_ylabel("y (µm)")
    if title:
        ax.set_title(title)
    return ax


def density_image(model, state):
    """(ρ on the grid, NaN outside the tube, mirrored to both sides on the axisymmetric
    grid; its extent (x0, x1, y0, y1) in µm) for ``imshow``."""
    (x0, x1), (y0, y1) = model.grid.axes_bounds
    density = np.where(model.domain_mask, model.density(state).data, np.nan)
    if _mirrored(model.grid):
        density, x0 = np.concatenate([density[::-1], density]), -x1
    return density, (x0, x1, y0, y1)


def flux_arrows(model, state, arrows=14):
    """(x, y, u, v) of about `arrows` flux arrows across the tube (µm), of length ∝ ∣J∣^½
    (no arrow where J = 0)."""
    grid = model.grid
    flux = vesicle_flux(model, state).data
    step = _arrow_step(grid, arrows)
    lateral, axial = np.meshgrid(*grid.axes_coords, indexing="ij")
    pick = (slice(step // 2, None, step), slice(step // 2, None, step))
    inside = model.domain_mask[pick]
    jx, jy = flux[0][pick][inside], flux[1][pick][inside]
    px, py = lateral[pick][inside], axial[pick][inside]
    if _mirrored(grid):
        px, py, jx, jy = np.r_[px, -px], np.r_[py, py], np.r_[jx, -jx], np.r_[jy, jy]
    norm = np.hypot(jx, jy)
    scale = np.divide(1, np.sqrt(norm), out=np.zeros_like(norm), where=norm > 0)
    return px, py, jx * scale, jy * scale


def _mirrored(grid) -> bool:
    """Whether the tube is drawn mirrored: the axisymmetric grid holds r ≥ 0 only."""
    return grid.axes_bounds[0][0] >= 0


def _arrow_step(grid, arrows: int) -> int:
    """Cells between two flux arrows, for about `arrows` of them across the tube."""
    return max(1, grid.shape[0] // arrows)


def plot_budget(times, data, ax=None):
    """Vesicle budget over time: inflow, outflow, secretion, delivery, retrieval (1/s)."""
    ax = _axes(ax)
    for key in ("inflow", "outflow", "secretion", "delivered", "retrieved"):
        ax.plot(times, data[key], label=key)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("vesicles / s")
    ax.legend(fontsize="small")
    return ax


def save_figure(path, draw, *args, size=(5.5, 4.5), **kwargs) -> str:
    """Draw one figure with ``draw(*args, ax=ax, **kwargs)``, save it as PNG; its file name."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=size, layout="constrained")
    draw(*args, ax=ax, **kwargs)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path.name


def save_vesicle_panels(path, panels) -> str:
    """Save (model, state, title) panels side by side, cropped to the fringe region."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 8), layout="constrained")
    top = max(model.density(state).data.max() for model, state, _ in panels)
    for ax, (model, state, title) in zip(np.atleast_1d(axes), panels):
        plot_vesicles(model, state, ax=ax, title=title, vmax=top)
        ax.set_ylim(-25, 0.5)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name


def save_actin_states(path, storage, times, indices) -> str:
    """N(x, Θ) at labelled frames side by side (SI Fig. 1A–C); ``indices`` is (label, k) pairs."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(indices), figsize=(14, 4), layout="constrained")
    for ax, (label, k) in zip(axes, indices):
        plot_network_state(storage[k], ax=ax, title=f"{label}: t = {times[k]:g}")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name
