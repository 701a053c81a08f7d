"""Figures of the tip in time (part 8): the spectrum of a steady tip, the stability map
of a regulated one, a run's time course and its shapes. Each draws into axes (new ones
when none are given) and returns them; the physics comes in as arrays or as a run's
record (:mod:`pollenpde.physics.tip.dynamics`, :mod:`pollenpde.physics.tip.regulator`,
:class:`~pollenpde.physics.tip.time_run.TipTracker`)."""

from __future__ import annotations

import numpy as np

from .figures import _axes, save_figure
from .growth_figures import plot_kymograph


def plot_spectrum(eigenvalues: dict, ax=None, shown: int = 12):
    """The `shown` rightmost eigenvalues (1/s) of each steady tip of `eigenvalues`
    (label → array) in the complex plane, the imaginary axis dashed."""
    ax = _axes(ax)
    for index, (label, values) in enumerate(eigenvalues.items()):
        rightmost = np.asarray(values)[np.argsort(-np.real(values))][:shown]
        ax.plot(rightmost.real, rightmost.imag, "o", ms=4, color=f"C{index}", label=label)
    ax.axvline(0.0, color="0.5", ls="--", lw=1)
    ax.set_xlabel("Re λ (1/s)")
    ax.set_ylabel("Im λ (1/s)")
    ax.legend(fontsize=7)
    return ax


def plot_stability_map(values: np.ndarray, gains, relaxation_times, ax=None):
    """Re λ₁ (1/s) of a regulated tip over the regulator's gain χ (columns of `values`)
    and τ_C (rows), the line Re λ₁ = 0 drawn, and the points whose λ₁ is complex ringed
    and labelled with the period 2π/Im λ₁ (s)."""
    ax = _axes(ax)
    gains, times = np.asarray(gains), np.asarray(relaxation_times)
    real = np.real(values)
    limit = np.abs(real).max()
    mesh = ax.pcolormesh(gains, times, real, shading="nearest", cmap="RdBu_r",
                         vmin=-limit, vmax=limit)  # fmt: skip
    if real.min() < 0 < real.max():
        ax.contour(gains, times, real, levels=[0.0], colors="k", linewidths=1)
    for i, time in enumerate(times):
        for j, gain in enumerate(gains):
            if abs(values[i, j].imag) > 0:
                ax.plot(gain, time, "o", mfc="none", mec="k", ms=8)
                period = 2 * np.pi / abs(values[i, j].imag)
                ax.annotate(f"{period:.0f} s", (gain, time), fontsize=6, ha="center",
                            va="bottom", xytext=(0, 5), textcoords="offset points")  # fmt: skip
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("gain χ")
    ax.set_ylabel("τ_C (s)")
    ax.figure.colorbar(mesh, ax=ax, label="Re λ₁ (1/s)")
    return ax


def plot_time_course(record, axes=None):
    """The tip in time's growth rate v_g (µm/min), its pole's thickness τ₀ (µm) and, if it
    is regulated, its calcium c, against time (s) (a
    :class:`~pollenpde.physics.tip.time_run.TipTracker`)."""
    rows = 3 if record.calcium else 2
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(rows, 1, figsize=(6, 2 + 1.6 * rows), sharex=True,
                               layout="constrained")  # fmt: skip
    times = np.asarray(record.times)
    axes[0].plot(times, 60 * np.asarray(record.growth_rate), color="C0")
    axes[0].set_ylabel("v_g (µm/min)")
    axes[1].plot(times, record.pole_thickness, color="C1")
    axes[1].set_ylabel("τ₀ at the pole (µm)")
    if record.calcium:
        axes[2].plot(times, record.calcium, color="C2")
        axes[2].set_ylabel("calcium c = C/K_C")
    axes[-1].set_xlabel("time (s)")
    return axes


def plot_shapes(record, period: float | None = None, ax=None, shown: int = 8):
    """The meridians (µm) of `shown` records in the lab (the far shank at rest, the pole
    at z_p(t)), coloured by time: over the run's last `period` (s), or over the whole
    run; mirrored about the axis."""
    import matplotlib as mpl

    ax = _axes(ax)
    times, advance = np.asarray(record.times), record.advance
    first = times[-1] - period if period else times[0]
    picks = np.unique(np.searchsorted(times, np.linspace(first, times[-1], shown)))
    picks = picks[picks < len(times)]
    colours = mpl.colormaps["viridis"](np.linspace(0, 1, len(picks)))
    for colour, k in zip(colours, picks):
        r, z = record.outlines[k]
        ax.plot(np.concatenate([-r[::-1], r]), advance[k] + np.concatenate([z[::-1], z]),
                color=colour, lw=1, label=f"t = {times[k]:.0f} s")  # fmt: skip
    ax.set_aspect("equal")
    ax.set_xlabel("r (µm)")
    ax.set_ylabel("z in the lab (µm)")
    ax.set_title("one cycle" if period else "the run", fontsize=9)
    ax.legend(fontsize=6, loc="lower right")
    return ax


def save_time_course(out, record) -> str:
    """Save :func:`plot_time_course` of `record` as ``grow_time_course.png`` in the folder
    `out`; its file name."""
    import matplotlib.pyplot as plt

    figure = plot_time_course(record)[0].figure
    figure.savefig(out / "grow_time_course.png", dpi=120)
    plt.close(figure)
    return "grow_time_course.png"


def save_grow_figures(out, record, spectrum, period=None, analysis=None) -> list[str]:
    """Save a run's figures in the folder `out`: its time course, its steady tip's
    `spectrum` (1/s), its shapes (over one `period`, s, if it oscillates) and, given the
    growth analysis of its microscope record, that kymograph; their file names."""
    names = [
        save_time_course(out, record),
        save_figure(out / "grow_spectrum.png", plot_spectrum, {"the steady tip": spectrum},
                    size=(5, 4)),
        save_figure(out / "grow_shapes.png", plot_shapes, record, period, size=(5, 6)),
    ]  # fmt: skip
    if analysis is not None:
        names.append(save_figure(out / "grow_kymograph.png", plot_kymograph, analysis,
                                 size=(6, 5)))  # fmt: skip
    return names
