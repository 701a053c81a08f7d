"""py-pde trackers that record and draw the model while it runs.

- :class:`NetworkTracker` records the actin network's totals and mean
  orientation and finds the fringe time t_i.
- :class:`NetworkPlotTracker` draws N(x, Θ), Θ̄(x) with the line of SI eq. 22,
  and ∫∫N(t) through py-pde's :class:`~pde.trackers.PlotTracker`, so it can
  show them live, update an image file or write a movie.
- :class:`TubeTracker` records the vesicle budget of a run and, when asked,
  draws the density with the wall, the front and flux arrows
  (:class:`TubePlotTracker`).
- :class:`InterruptTracker` ends a run at a stored frame after Ctrl-C
  (SIGINT), so that the storage stays consistent and the run can be resumed.
"""

from __future__ import annotations

import numpy as np
from pde.tools.plotting import plot_on_figure
from pde.trackers.base import TrackerBase
from pde.trackers.trackers import PlotTracker

from . import actin
from .vesicles import balance


class NetworkTracker(TrackerBase):
    """Records ∫∫N, ∫∫F, the network fraction, the nematic order and Θ̄(x).

    The data are public lists, so they can be plotted after the run:
    `times`, `network_total`, `free_total`, `network_fraction`, `order` and
    `orientation` (one array Θ̄(x) in rad per recorded time).
    """

    def __init__(self, interrupts=1.0):
        """
        Args:
            interrupts: When to record, as for any py-pde tracker (a number is
                the interval in model time units).
        """
        super().__init__(interrupts=interrupts)
        self.times: list[float] = []
        self.network_total: list[float] = []
        self.free_total: list[float] = []
        self.network_fraction: list[float] = []
        self.order: list[float] = []
        self.orientation: list[np.ndarray] = []

    def handle(self, field, t: float) -> None:
        """Record the totals and the mean orientation of the state `field` at time t."""
        total_n, total_f = field[0].integral, field[1].integral
        self.times.append(float(t))
        self.network_total.append(float(total_n))
        self.free_total.append(float(total_f))
        self.network_fraction.append(float(total_n / (total_n + total_f)))
        self.order.append(actin.nematic_order(field))
        self.orientation.append(actin.mean_orientation(field))

    @property
    def fringe(self) -> actin.FringeTime:
        """The fringe time t_i, the steepest rise of ∫∫N.

        See :func:`~pollenpde.actin.detect_fringe_time`.
        """
        return actin.detect_fringe_time(self.times, self.network_total)

    @property
    def mass_drift(self) -> float:
        """Relative change of ∫∫(N + F) from the first to the last record."""
        totals = np.add(self.network_total, self.free_total)
        return float(abs(totals[-1] - totals[0]) / totals[0])


class NetworkView:
    """One frame of an actin run for drawing: the state and ∫∫N(t) so far."""

    def __init__(self, state, t: float, times, network_total):
        self.state, self.time = state, t
        self.times, self.network_total = times, network_total

    @plot_on_figure
    def plot(self, fig, **kwargs):
        """Draw N(x, Θ), Θ̄(x) with the line of SI eq. 22, and ∫∫N(t)."""
        from . import plotting

        fig.set_size_inches(14, 4)
        fig.set_layout_engine("constrained")
        left, middle, right = fig.subplots(1, 3)
        plotting.plot_network_state(self.state, ax=left, title=f"N(x, Θ) at t = {self.time:g}")
        plotting.plot_orientation(self.state.grid, actin.mean_orientation(self.state), ax=middle)
        plotting.plot_network_total(self.times, self.network_total, ax=right)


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

    @plot_on_figure
    def plot(self, fig, **kwargs):
        """Draw the vesicle density with the wall, the fringe front and flux arrows."""
        from . import plotting

        fig.set_size_inches(5, 8)
        fig.set_layout_engine("constrained")
        ax = fig.subplots()
        plotting.plot_vesicles(self.model, self.state, ax=ax, title=f"t = {self.time:g} s")


class TubePlotTracker(PlotTracker):
    """Draws a vesicle run live (or to a file or movie) with py-pde's PlotTracker."""

    def __init__(self, model, interrupts=10.0, **kwargs):
        """
        Args:
            model: The :class:`~pollenpde.vesicles.VesicleTransportPDE` of the run.
            interrupts: When to draw (s).
            **kwargs: Passed to :class:`~pde.trackers.PlotTracker`.
        """
        kwargs.setdefault("title", "vesicles, t = {time:g} s")
        super().__init__(interrupts, **kwargs)
        self.model = model

    def _transform(self, field, t: float) -> TubeView:  # type: ignore[override]
        """The frame to draw."""
        return TubeView(self.model, field, t)


class TubeTracker(TrackerBase):
    """Records the vesicle budget of a run over time.

    `times` holds the recorded times (s) and `data` a list per budget entry
    (``inflow``, ``outflow``, ``secretion``, ``delivered``, ``retrieved``,
    ``residual``, ``content``, ``clear_zone_content``, ...), see
    :func:`~pollenpde.vesicles.balance`.
    """

    def __init__(self, model, interrupts=10.0, *, live: dict | None = None):
        """
        Args:
            model: The :class:`~pollenpde.vesicles.VesicleTransportPDE` of the run.
            interrupts: When to record (a number is the interval in s).
            live: Options of a :class:`TubePlotTracker` (``show``,
                ``output_file``, ``movie``, ...) to draw the density at the same
                times, or None for no drawing.
        """
        super().__init__(interrupts=interrupts)
        self.model = model
        self.times: list[float] = []
        self.data: dict[str, list[float]] = {}
        self.live = None if live is None else TubePlotTracker(model, interrupts, **live)

    def initialize(self, field, info=None) -> float:
        """Set up the drawing, if asked for, and the first recording time."""
        if self.live is not None:
            self.live.initialize(field, info)
        return super().initialize(field, info)

    def handle(self, field, t: float) -> None:
        """Record the budget of the density `field` at time t (and draw it)."""
        self.times.append(float(t))
        for key, value in balance(self.model, field).items():
            self.data.setdefault(key, []).append(value)
        if self.live is not None:
            self.live.handle(field, t)

    def finalize(self, info=None) -> None:
        """Finish the drawing (write a movie, close the figure)."""
        super().finalize(info)
        if self.live is not None:
            self.live.finalize(info)


class InterruptTracker(TrackerBase):
    """Ends a run at its next stored frame once Ctrl-C (SIGINT) was pressed.

    :func:`~pollenpde.simulation.handle_sigint` turns SIGINT into a request
    (`requested`) instead of a KeyboardInterrupt in the middle of a step or a
    write. List this tracker after the storage tracker, with the same
    interrupts: the frame at the stop is stored first, and `stopped_at` holds
    its time.
    """

    name = "interrupt"

    def __init__(self, interrupts=1.0):
        super().__init__(interrupts=interrupts)
        self.requested = False
        self.stopped_at: float | None = None

    def handle(self, field, t: float) -> None:
        """Stop the run (py-pde's StopIteration) if an interruption was requested."""
        if self.requested:
            self.stopped_at = float(t)
            raise StopIteration("interrupted by SIGINT")
