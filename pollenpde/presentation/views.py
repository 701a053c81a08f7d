"""Frames of a run for drawing: live plot trackers and movies.

- :class:`NetworkPlotTracker` draws N(x, Θ), Θ̄(x) with the line of SI eq. 22,
  and ∫∫N(t) through py-pde's :class:`~pde.trackers.PlotTracker`, so it can
  show them live, update an image file or write a movie.
- :class:`TubePlotTracker` draws the vesicle density with the wall, the front
  and flux arrows the same way.
- :func:`write_actin_movie`, :func:`write_vesicle_movie` and :func:`write_tip_movie`
  turn stored frames into GIFs, on the scales of the whole run
  (:class:`MovieScales`), so that the frames compare.

Each is a tracker in the tracker list, beside the recording trackers of
:mod:`pollenpde.physics.actin.trackers`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator
from pathlib import Path

import numpy as np
from pde.tools.plotting import plot_on_figure
from pde.trackers.trackers import PlotTracker

from ..physics.actin import mean_orientation
from ..physics.actin.trackers import NetworkTracker
from .figures import (
    density_image,
    flux_arrows,
    on_branch,
    plot_network_state,
    plot_network_total,
    plot_orientation,
    plot_vesicles,
)


@dataclasses.dataclass(frozen=True)
class MovieScales:
    """What every frame of a movie keeps, so that the frames compare: the colour range
    of the density (of the tip in time: of its wall's thickness, µm); for actin, the
    ranges of Θ̄(x) (rad) and of ∫∫N(t) (time, and its range); for vesicles, the ∣J∣^½
    of the longest flux arrow (:func:`~pollenpde.presentation.figures.plot_vesicles`);
    for the tip in time, the times and the range of v_g (`totals`, µm/min)."""

    density: tuple[float, float]
    longest_arrow: float | None = None
    orientations: tuple[float, float] | None = None
    times: tuple[float, float] | None = None
    totals: tuple[float, float] | None = None


class NetworkView:
    """One frame of an actin run for drawing: the state and ∫∫N(t) so far.

    With `scales` (a movie's), every frame keeps them; without, each frame's
    colour scale and ∫∫N axes fit its own data (a live plot).
    """

    def __init__(self, state, t: float, times, network_total, scales: MovieScales | None = None):
        self.state, self.time = state, t
        self.times, self.network_total = times, network_total
        self.scales = scales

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
        if self.scales is not None:
            left.images[0].set_clim(*self.scales.density)
            middle.set_ylim(self.scales.orientations)
            right.set_xlim(self.scales.times)
            right.set_ylim(self.scales.totals)
        return left.images[0], middle.lines[0], right.lines[0]  # (the data, drawn first)

    def _update_plot(self, reference):
        """Show this frame in the artists of an earlier frame's plot, without redrawing
        the axes (py-pde's update protocol)."""
        image, orientation, total = reference
        density = self.state[0].data.T
        image.set_data(density)
        image.axes.set_title(self._title())
        orientation.set_ydata(on_branch(mean_orientation(self.state)))
        total.set_data(self.times, self.network_total)
        if self.scales is None:
            image.set_clim(density.min(), density.max())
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
    """One frame of a vesicle run for drawing; with `scales` (a movie's), every frame
    keeps its colour range and arrow length, without it each frame's colours go
    from 0 to its own maximum and matplotlib scales its arrows."""

    def __init__(self, model, state, t: float, scales: MovieScales | None = None):
        self.model, self.state, self.time = model, state, t
        self.scales = scales

    @plot_on_figure(update_method="_update_plot")
    def plot(self, fig, **kwargs):
        """Draw the vesicle density with the wall, the fringe front and flux arrows;
        returns the artists that :meth:`_update_plot` changes."""

        fig.set_size_inches(5, 8)
        fig.set_layout_engine("constrained")
        ax = fig.subplots()
        top = longest = None
        if self.scales is not None:
            top, longest = self.scales.density[1], self.scales.longest_arrow
        plot_vesicles(self.model, self.state, ax=ax, title=f"t = {self.time:g} s", vmax=top,
                      longest_arrow=longest)  # fmt: skip
        return ax.images[0], ax.collections[-1]  # (the density, and the arrows drawn last)

    def _update_plot(self, reference):
        """Show this frame in the artists of an earlier frame's plot (py-pde's update
        protocol)."""
        image, arrows = reference
        density, _ = density_image(self.model, self.state)
        image.set_data(density.T)
        if self.scales is None:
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


def movie_frames(views: Iterable, size: tuple[float, float], dpi: int = 80) -> Iterator:
    """The views drawn on one figure, as RGBA arrays (height × width × 4, uint8).

    The first view is drawn and laid out once. Only the artists that change, the
    data and whatever its axes draw above them (:func:`_moving_artists`), are
    drawn for each frame, onto a copy of the rest (blitting); the views must keep
    their scales (:class:`MovieScales`), since ticks and colour bars stay as drawn.
    0.015 s a frame of the default actin movie, against 0.072–0.080 s drawing each
    whole in the same artists (``benchmarks/time_to_result.py``).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    views = iter(views)
    first = next(views, None)
    if first is None:
        raise ValueError("a movie needs at least one frame")
    if first.scales is None:  # (its ticks and colour bar would stay those of frame 1)
        raise ValueError("a movie's views need the scales of the whole run (MovieScales)")
    fig = Figure(figsize=size, dpi=dpi, layout="constrained")  # (off pyplot, any backend)
    canvas = FigureCanvasAgg(fig)
    reference = first.plot(fig=fig, action="none")
    moving = _moving_artists(reference)
    for artist in moving:
        artist.set_animated(True)
    canvas.draw()  # (everything else, laid out)
    fig.set_layout_engine(None)
    background = canvas.copy_from_bbox(fig.bbox)
    yield _blit(canvas, background, moving)
    for view in views:
        view._update_plot(reference)
        yield _blit(canvas, background, moving)


def _moving_artists(reference) -> list:
    """The artists a movie draws for each frame: those of `reference` and, in their axes,
    every artist drawn above the lowest of them (lines, arrows, spines, legend, title),
    in drawing order; the axes' background, ticks and labels are drawn once."""
    from matplotlib.axis import Axis

    moving = []
    for ax in dict.fromkeys(artist.axes for artist in reference):
        lowest = min(artist.get_zorder() for artist in reference if artist.axes is ax)
        above = [artist for artist in ax.get_children()
                 if artist.get_zorder() >= lowest and artist is not ax.patch
                 and not isinstance(artist, Axis)]  # fmt: skip
        moving += sorted(above, key=lambda artist: artist.get_zorder())
    return moving


def _blit(canvas, background, moving):
    """The figure with `moving` drawn onto `background`, as an RGBA array (a copy)."""
    canvas.restore_region(background)
    for artist in moving:
        canvas.figure.draw_artist(artist)
    return np.array(canvas.buffer_rgba())


def write_movie(views: Iterable, path, size: tuple[float, float], fps: int = 10) -> Path:
    """The views as an animated GIF (:func:`movie_frames`; each frame quantised to its
    own palette of 256 colours, as matplotlib's PillowWriter does)."""
    from PIL import Image

    path = Path(path)
    if path.suffix.lower() != ".gif":
        raise ValueError(f"movie must be a .gif file (no ffmpeg needed), got {path.name}")
    frames = [
        Image.fromarray(rgba[..., :3]).quantize(method=Image.Quantize.FASTOCTREE)
        for rgba in movie_frames(views, size)
    ]
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=1000 // fps, loop=0)
    return path


def write_actin_movie(storage, history, path, fps: int = 10):
    """The stored frames of an actin run as a GIF (:func:`actin_movie_views`).

    Args:
        storage: The run's frames.
        history: Its :class:`~pollenpde.physics.actin.trackers.NetworkTracker`.
        path: Output file; must end in ``.gif``.
        fps: Frames per second.
    """
    return write_movie(actin_movie_views(storage, history), path, (14, 4), fps)


def actin_movie_views(storage, history) -> list[NetworkView]:
    """The frames of an actin movie (N(x, Θ), Θ̄(x), ∫∫N(t)) on the run's scales: N
    from its least to its largest value over all frames, Θ̄ over its range in all
    frames, ∫∫N(t) over the whole run."""
    frames = list(storage.items())  # (read once)
    network = np.array([field[0].data for _, field in frames])
    theta = np.array([on_branch(mean_orientation(field)) for _, field in frames])
    scales = MovieScales(
        density=(network.min(), network.max()),
        orientations=_padded(theta),
        times=(history.times[0], history.times[-1]),
        totals=_padded(np.asarray(history.network_total)),
    )
    return [
        NetworkView(field, t, history.times[: k + 1], history.network_total[: k + 1], scales)
        for k, (t, field) in enumerate(frames)
    ]


def _padded(values) -> tuple[float, float]:
    """The range of `values`, widened on each side by 5 % of it (by 1 if all are equal)."""
    low, high = float(np.min(values)), float(np.max(values))
    margin = 0.05 * (high - low) or 1.0
    return low - margin, high + margin


def write_vesicle_movie(model, storage, path, fps: int = 10):
    """The stored frames of a vesicle run as a GIF (:func:`vesicle_movie_views`)."""
    return write_movie(vesicle_movie_views(model, storage), path, (5, 8), fps)


def vesicle_movie_views(model, storage) -> list[TubeView]:
    """The frames of a vesicle movie on the run's scales: colours from 0 to the largest
    density in the tube over all frames, the longest flux arrow of all frames one
    arrow spacing long."""
    frames = list(storage.items())  # (read once)
    largest = max(np.max(model.density(field).data[model.domain_mask]) for _, field in frames)
    longest = max(np.max(np.hypot(*flux_arrows(model, field)[2:])) for _, field in frames)
    scales = MovieScales(density=(0.0, largest), longest_arrow=longest or None)  # (no flux: 0)
    return [TubeView(model, field, t, scales) for t, field in frames]


class TipView:
    """One record of the tip in time for drawing, on a movie's `scales`: its meridian in
    the pole's frame coloured by the wall's thickness τ (µm), and v_g(t) (µm/min) up to
    it (a :class:`~pollenpde.physics.tip.time_run.TipTracker`'s record k)."""

    def __init__(self, record, k: int, scales: MovieScales):
        self.record, self.k, self.scales = record, k, scales
        self.time = record.times[k]

    def _segments(self):
        """The meridian's segments (both halves) and their thicknesses."""
        r, z = self.record.outlines[self.k]
        tau = self.record.thickness[self.k]
        points = np.column_stack([np.concatenate([-r[::-1], r]), np.concatenate([z[::-1], z])])
        middles = np.concatenate([tau[::-1], tau])
        return np.stack([points[:-1], points[1:]], axis=1), 0.5 * (middles[:-1] + middles[1:])

    @plot_on_figure(update_method="_update_plot")
    def plot(self, fig, **kwargs):
        """Draw the meridian and v_g(t); returns the artists :meth:`_update_plot` changes."""
        from matplotlib.collections import LineCollection

        fig.set_size_inches(9, 4.5)
        fig.set_layout_engine("constrained")
        shape, course = fig.subplots(1, 2, width_ratios=(1, 1.6))
        segments, tau = self._segments()
        wall = LineCollection(segments, array=tau, cmap="viridis", linewidths=3)
        wall.set_clim(*self.scales.density)
        shape.add_collection(wall)
        radius = max(np.abs(self.record.outlines[0][0]).max(), 1e-9)
        shape.set_xlim(-1.3 * radius, 1.3 * radius)
        shape.set_ylim(-3 * radius, 0.5 * radius)
        shape.set_aspect("equal")
        shape.set_xlabel("r (µm)")
        shape.set_ylabel("z from the pole (µm)")
        fig.colorbar(wall, ax=shape, label="τ (µm)")
        times, rates = np.asarray(self.record.times), 60 * np.asarray(self.record.growth_rate)
        (line,) = course.plot(times[: self.k + 1], rates[: self.k + 1], color="C0")
        course.set_xlim(self.scales.times)
        course.set_ylim(self.scales.totals)
        course.set_xlabel("time (s)")
        course.set_ylabel("v_g (µm/min)")
        course.set_title(f"t = {self.time:g} s")
        return wall, line

    def _update_plot(self, reference):
        """Show this record in the artists of an earlier one's plot (py-pde's protocol)."""
        wall, line = reference
        segments, tau = self._segments()
        wall.set_segments(segments)
        wall.set_array(tau)
        times, rates = np.asarray(self.record.times), 60 * np.asarray(self.record.growth_rate)
        line.set_data(times[: self.k + 1], rates[: self.k + 1])
        line.axes.set_title(f"t = {self.time:g} s")


def write_tip_movie(record, path, fps: int = 10):
    """The records of a run of the tip in time as a GIF (:func:`tip_movie_views`)."""
    return write_movie(tip_movie_views(record), path, (9, 4.5), fps)


def tip_movie_views(record) -> list[TipView]:
    """The frames of a movie of the tip in time on the run's scales: τ's colours over its
    range in all records, v_g(t) over the whole run."""
    thickness = np.concatenate(record.thickness)
    scales = MovieScales(
        density=(float(thickness.min()), float(thickness.max())),
        times=(record.times[0], record.times[-1]),
        totals=_padded(60 * np.asarray(record.growth_rate)),
    )
    return [TipView(record, k, scales) for k in range(len(record.times))]
