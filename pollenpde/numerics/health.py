"""The health check of a time run: stop when the state leaves its physical range.

:class:`HealthTracker` extends py-pde's
:class:`~pde.trackers.ConsistencyTracker`, which stops a run whose state is
not finite, by a check for negative densities. Instead of py-pde's quiet stop
it raises :class:`UnstableRunError`, whose message names the time, the step
and the likely cause that the numbers support: a time step above the
explicit-Euler stability limit, or else stiff reaction terms.

This module imports nothing else from :mod:`pollenpde` but the failure type of its
error (:mod:`pollenpde.core.failures`).
"""

from __future__ import annotations

import numpy as np
from pde.trackers import ConsistencyTracker

from ..core.failures import Failure

#: The likely cause of a broken state when the time step is within its limit.
STIFF = "stiff reaction terms, which outgrow the time step; reduce dt or the rates"


class UnstableRunError(Failure, RuntimeError):
    """A run stopped because its state became NaN, infinite or negative."""

    reason = "unstable"


class HealthTracker(ConsistencyTracker):
    """Stops a run whose state has NaN or Inf, or a negative density.

    A density counts as negative below −1e-9 of the largest magnitude in the
    state (round-off of a conservative scheme stays far below that).
    """

    name = "health"

    def __init__(self, interrupts=1.0, *, dt: float, stable_dt: float, otherwise: str = STIFF):
        """
        Args:
            interrupts: When to check (a number is the interval in model time).
            dt: The run's time step (model time).
            stable_dt: The explicit-Euler stability limit of the run's
                transport terms (model time; ``math.inf`` without them).
            otherwise: The likely cause when dt is within its limit.
        """
        super().__init__(interrupts=interrupts)
        self.dt, self.stable_dt, self.otherwise = dt, stable_dt, otherwise

    def handle(self, field, t: float) -> None:
        """Check the state `field` at time t; raise UnstableRunError if it is broken."""
        try:
            super().handle(field, t)
        except StopIteration:
            problem = "NaN" if np.isnan(field.data).any() else "infinite values"
        else:
            lowest = field.data.min()
            if lowest >= -1e-9 * max(np.abs(field.data).max(), 1e-300):
                return
            problem = f"a negative density ({lowest:.3g})"
        raise UnstableRunError(
            f"the run stopped: the state has {problem} at t = {t:g}, step "
            f"{round(t / self.dt)}. {self.likely_cause()}"
        )

    def likely_cause(self) -> str:
        """What the numbers point to: the time step above its limit, or stiff reactions."""
        if self.dt > self.stable_dt:
            return (
                f"Likely cause: the time step dt = {self.dt:g} is above the stability "
                f"limit {self.stable_dt:.3g} of the transport terms; use dt <= "
                f"{self.stable_dt:.3g}"
            )
        return (
            f"The time step dt = {self.dt:g} is within the stability limit "
            f"{self.stable_dt:.3g} of the transport terms. Likely cause: {self.otherwise}"
        )
