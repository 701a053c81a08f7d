"""Figures of a growth record: the kymograph with its detected tip, the growth rate over
time, and the wavelet power of its oscillation with the ridge. The physics comes in as a
:class:`~pollenpde.physics.growth.GrowthAnalysis`."""

from __future__ import annotations

from textwrap import fill

import numpy as np

from .figures import _axes, save_figure


def plot_kymograph(analysis, ax=None):
    """The oriented kymograph (time down, µm across) with the detected tip drawn on it."""
    ax = _axes(ax)
    kymo = analysis.kymograph
    minutes = kymo.frames * kymo.frame_interval / 60
    width = kymo.intensity.shape[1] * kymo.pixel_size
    ax.imshow(kymo.intensity, aspect="auto", cmap="gray", extent=(0, width, minutes, 0))
    time = analysis.rate.time
    ax.plot(analysis.track.position * kymo.pixel_size, time, color="C1", lw=0.8,
            label="detected tip")  # fmt: skip
    dropped = analysis.track.dropped
    if dropped.any():
        ax.plot(analysis.rate.position[dropped], time[dropped], "x", color="C3", ms=4,
                label="dropped frames")  # fmt: skip
    ax.set_xlabel("distance along the midline (µm)")
    ax.set_ylabel("time (min)")
    ax.set_title(kymo.source)
    ax.legend(fontsize=8, loc="lower left")
    return ax


def plot_growth_rate(analysis, ax=None):
    """v_g(t): the raw rate between frames and the smoothed one, with the stops."""
    ax = _axes(ax)
    rate = analysis.rate
    middle = 0.5 * (rate.time[1:] + rate.time[:-1])
    ax.plot(middle, rate.raw, color="0.7", lw=0.7, label="between frames")
    ax.plot(rate.time, rate.smoothed, color="C0", label="smoothed")
    ax.axhline(rate.mean, color="C1", ls="--", lw=1, label=f"mean {rate.mean:.3g} µm/min")
    for start, end in rate.stops:
        ax.axvspan(start, end, color="C3", alpha=0.15)
    ax.set_xlabel("time (min)")
    ax.set_ylabel("growth rate (µm/min)")
    ax.legend(fontsize=8)
    return ax


def plot_wavelet_power(analysis, ax=None):
    """The Morlet wavelet power of the growth rate over time and period, the cone of
    influence hatched, and the ridge."""
    ax = _axes(ax)
    found = analysis.oscillation
    if found is None:
        ax.text(0.5, 0.5, "too few frames for an oscillation", ha="center",
                transform=ax.transAxes)  # fmt: skip
        return ax
    dt = float(analysis.rate.time[1] - analysis.rate.time[0])  # min
    time = (np.arange(found.power.shape[1]) + 0.5) * dt
    ax.pcolormesh(time, found.periods, found.power, shading="auto", cmap="viridis")
    ax.contourf(time, found.periods, found.cone.astype(float), levels=[0.5, 1.5],
                colors="none", hatches=["//"])  # fmt: skip
    ax.plot(time, found.ridge_period, color="w", lw=1, label="ridge")
    if found.oscillating:
        ax.axhline(found.period, color="C1", ls="--", lw=1,
                   label=f"median {found.period:.3g} min")  # fmt: skip
    ax.set_yscale("log")
    ax.set_xlabel("time (min)")
    ax.set_ylabel("period (min)")
    title = "wavelet power (oscillating)"
    if not found.oscillating:
        title = "wavelet power (not oscillating)\n" + fill(found.reason, 70)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
    return ax


def save_growth_figures(out, analysis) -> list[str]:
    """Write the record's figures into the folder `out` (the kymograph's only for a
    kymograph); their file names."""
    names = [
        save_figure(out / "growth_rate.png", plot_growth_rate, analysis, size=(6, 4)),
        save_figure(out / "growth_wavelet.png", plot_wavelet_power, analysis, size=(6, 4)),
    ]
    if analysis.kymograph is not None:
        names.append(save_figure(out / "growth_kymograph.png", plot_kymograph, analysis,
                                 size=(6, 5)))  # fmt: skip
    return names


def save_compared(path, model, lab) -> str:
    """Two growth analyses side by side, the model's record (`model`) and a lab's (`lab`):
    their kymographs with the detected tips over their growth rates; the file's name."""
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), layout="constrained")
    for column, (analysis, label) in enumerate(((model, "the model"), (lab, "the record"))):
        if analysis.kymograph is not None:
            plot_kymograph(analysis, ax=axes[0, column])
        else:
            axes[0, column].set_axis_off()
        plot_growth_rate(analysis, ax=axes[1, column])
        axes[0, column].set_title(f"{label}: {analysis.source}", fontsize=9)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path.name
