"""A py-pde tracker that records the vesicle budget of a run while it runs (it draws
nothing).

The trackers that draw live are in :mod:`pollenpde.presentation.views`.
"""

from __future__ import annotations

from pde.trackers.base import TrackerBase

from .analysis import balance


class TubeTracker(TrackerBase):
    """Records the vesicle budget of a run over time.

    `times` holds the recorded times (s) and `data` a list per budget entry
    (``inflow``, ``outflow``, ``secretion``, ``delivered``, ``retrieved``,
    ``residual``, ``content``, ``clear_zone_content``, ...), see
    :func:`~pollenpde.physics.vesicles.analysis.balance`.
    """

    def __init__(self, model, interrupts=10.0):
        """
        Args:
            model: The :class:`~pollenpde.physics.vesicles.VesicleTransportPDE` of the run.
            interrupts: When to record (a number is the interval in s).
        """
        super().__init__(interrupts=interrupts)
        self.model = model
        self.times: list[float] = []
        self.data: dict[str, list[float]] = {}

    def handle(self, field, t: float) -> None:
        """Record the budget of the density `field` at time t."""
        self.times.append(float(t))
        for key, value in balance(self.model, field).items():
            self.data.setdefault(key, []).append(value)
