"""Frames of a run for drawing: live plot trackers and movies.

- :class:`NetworkPlotTracker` draws N(x, Θ), Θ̄(x) with the line of SI eq. 22,
  and ∫∫N(t) through py-pde's :class:`~pde.trackers.PlotTracker`, so it can
  show them live, update an image file or write a movie.
- :class:`TubePlotTracker` draws the vesicle density with the wall, the front
  and flux arrows the same way.
- :func:`write_actin_movie` and :func:`write_vesicle_movie` turn stored frames
  into GIFs.

Each is a tracker in the tracker list, beside the recording trackers of
:mod:`pollenpde.physics.trackers`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pde.tools.plotting import plot_on_figure
from pde.trackers.trackers import PlotTracker

from ..physics.actin import mean_orientation
from ..physics.trackers import NetworkTracker
from .figures import (
    density_image,
    flux_arrows,
    on_branch,
    plot_network_state,
    plot_network_total,
    plot_orientation,
    plot_vesicles,
)


class NetworkView:
    """One frame of an actin run for drawing: the state and ∫∫N(t) so far."""

    def __init__(self, state, t: float, times, network_total):
        self.state, self.time = state, t
        self.times, self.network_total = times, network_total

    @plot_on_figure(update_method="_update_plot")
    def plot(self, fig, **kwargs):
        """Draw N(x, Θ), Θ̄(x) with the line of SI eq. 22, and ∫∫N(t); returns the
        artists that :meth:`_update_plot` changes."""

        fig.set_size_inches(14, 4)
        fig.set_layout_engine("constrained")
        left, middle, right = fig.subplots(1, 3)
        plot_network_state(self.state, ax=left, title=self._title())
        plot_orientation(self.state.grid, mean_orientation(self.state), ax=middle)
        plot_network_total(self.times, self.network_total, ax=right)
        return left.images[0], middle.lines[0], right.lines[0]  # (the data, drawn first)

    def _update_plot(self, reference):
        """Show this frame in the artists of an earlier frame's plot, without redrawing
        the axes (py-pde's update protocol)."""
        image, orientation, total = reference
        density = self.state[0].data.T
        image.set_data(density)
        image.set_clim(density.min(), density.max())
        image.axes.set_title(self._title())
        orientation.set_ydata(on_branch(mean_orientation(self.state)))
        total.set_data(self.times, self.network_total)
        total.axes.relim()
        total.axes.autoscale_view()

    def _title(self) -> str:
        return f"N(x, Θ) at t = {self.time:g}"


class NetworkPlotTracker(PlotTracker):
    """Draws the actin run live (or to a file or movie) with py-pde's PlotTracker.

    Example:
        >>> history = NetworkTracker(1.0)
        >>> live = NetworkPlotTracker(history, 10.0, output_file="actin.png")
        >>> eq.solve(state, t_range=600, dt=0.01, tracker=[history, live])
    """

    def __init__(self, history: NetworkTracker, interrupts=10.0, **kwargs):
        """
        Args:
            history: The :class:`NetworkTracker` of the same run, whose ∫∫N(t)
                is drawn (list it before this tracker).
            interrupts: When to draw.
            **kwargs: Passed to :class:`~pde.trackers.PlotTracker` (`show`,
                `output_file`, `movie`, `max_fps`, ...).
        """
        kwargs.setdefault("title", "actin network, t = {time:g}")
        super().__init__(interrupts, **kwargs)
        self.history = history

    def _transform(self, field, t: float) -> NetworkView:  # type: ignore[override]
        """The frame to draw: the state with the recorded ∫∫N(t)."""
        return NetworkView(field, t, self.history.times, self.history.network_total)


class TubeView:
    """One frame of a vesicle run for drawing."""

    def __init__(self, model, state, t: float):
        self.model, self.state, self.time = model, state, t

    @plot_on_figure(update_method="_update_plot")
    def plot(self, fig, **kwargs):
        """Draw the vesicle density with the wall, the fringe front and flux arrows;
        returns the artists that :meth:`_update_plot` changes."""

        fig.set_size_inches(5, 8)
        fig.set_layout_engine("constrained")
        ax = fig.subplots()
        plot_vesicles(self.model, self.state, ax=ax, title=f"t = {self.time:g} s")
        return ax.images[0], ax.collections[-1]  # (the density, and the arrows drawn last)

    def _update_plot(self, reference):
        """Show this frame in the artists of an earlier frame's plot (py-pde's update
        protocol)."""
        image, arrows = reference
        density, _ = density_image(self.model, self.state)
        image.set_data(density.T)
        image.set_clim(0, np.nanmax(density))
        arrows.set_UVC(*flux_arrows(self.model, self.state)[2:])
        image.axes.set_title(f"t = {self.time:g} s")


class TubePlotTracker(PlotTracker):
    """Draws a vesicle run live (or to a file or movie) with py-pde's PlotTracker."""

    def __init__(self, model, interrupts=10.0, **kwargs):
        """
        Args:
            model: The :class:`~pollenpde.physics.vesicles.VesicleTransportPDE` of the run.
            interrupts: When to draw (s).
            **kwargs: Passed to :class:`~pde.trackers.PlotTracker`.
        """
        kwargs.setdefault("title", "vesicles, t = {time:g} s")
        super().__init__(interrupts, **kwargs)
        self.model = model

    def _transform(self, field, t: float) -> TubeView:  # type: ignore[override]
        """The frame to draw."""
        return TubeView(self.model, field, t)


def write_movie(views, path, size, fps: int = 10):
    """Draw the views on one figure, as an animated GIF.

    The first view is drawn (``plot(fig=...)``) and laid out; each later one puts its
    data into the same artists (``_update_plot``) and is drawn once: 0.13 s a frame
    of an actin movie against 0.27 s for drawing and laying out each anew.
    """
    import matplotlib.pyplot as plt
    from matplotlib.animation import PillowWriter

    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"movie must be a .gif file (no ffmpeg needed), got {path.name}")
    fig = plt.figure(figsize=size, layout="constrained")
    writer = PillowWriter(fps=fps)
    reference = None
    with writer.saving(fig, str(path), dpi=80):
        for view in views:
            if reference is None:
                reference = view.plot(fig=fig, action="none")
            else:
                view._update_plot(reference)
            writer.grab_frame()
            fig.set_layout_engine(None)  # (keep the first frame's layout, draw once)
    plt.close(fig)
    return path


def write_actin_movie(storage, history, path, fps: int = 10):
    """The stored frames of an actin run as a GIF (N(x, Θ), Θ̄(x), ∫∫N(t)).

    Args:
        storage: The run's frames.
        history: Its :class:`~pollenpde.physics.trackers.NetworkTracker`.
        path: Output file; must end in ``.gif``.
        fps: Frames per second.
    """

    views = (
        NetworkView(field, t, history.times[: k + 1], history.network_total[: k + 1])
        for k, (t, field) in enumerate(storage.items())
    )
    return write_movie(views, path, (14, 4), fps)


def write_vesicle_movie(model, storage, path, fps: int = 10):
    """The stored frames of a vesicle run as a GIF."""

    views = (TubeView(model, field, t) for t, field in storage.items())
    return write_movie(views, path, (5, 8), fps)
