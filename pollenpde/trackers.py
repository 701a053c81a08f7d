"""py-pde trackers that record and draw the model while it runs.

- :class:`NetworkTracker` records the actin network's totals and mean
  orientation and finds the fringe time t_i.
- :class:`NetworkPlotTracker` draws N(x, Θ), Θ̄(x) with the line of SI eq. 22,
  and ∫∫N(t) through py-pde's :class:`~pde.trackers.PlotTracker`, so it can
  show them live, update an image file or write a movie.
"""

from __future__ import annotations

import numpy as np
from pde.trackers.base import TrackerBase
from pde.trackers.trackers import PlotTracker
from pde.tools.plotting import plot_on_figure

from . import actin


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
        """The fringe time t_i, the steepest rise of ∫∫N (see :func:`~pollenpde.actin.detect_fringe_time`)."""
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

    def _transform(self, field, t: float) -> NetworkView:
        """The frame to draw: the state with the recorded ∫∫N(t)."""
        return NetworkView(field, t, self.history.times, self.history.network_total)
