"""A py-pde tracker that records the actin network while it runs (it draws nothing):
its totals and mean orientation, and the fringe time t_i.

The trackers that draw live are in :mod:`pollenpde.presentation.views`.
"""

from __future__ import annotations

import numpy as np
from pde.trackers.base import TrackerBase

from .analysis import FringeTime, detect_fringe_time, mean_orientation, nematic_order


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
        self.order.append(nematic_order(field))
        self.orientation.append(mean_orientation(field))

    @property
    def fringe(self) -> FringeTime:
        """The fringe time t_i, the steepest rise of ∫∫N.

        See :func:`~pollenpde.detect_fringe_time`.
        """
        return detect_fringe_time(self.times, self.network_total)

    @property
    def mass_drift(self) -> float:
        """Relative change of ∫∫(N + F) from the first to the last record."""
        totals = np.add(self.network_total, self.free_total)
        return float(abs(totals[-1] - totals[0]) / totals[0])
