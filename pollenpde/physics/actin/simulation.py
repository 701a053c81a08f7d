"""The actin model's time run with py-pde (explicit Euler), health-checked and
interruptible.

The run gets a :class:`~pollenpde.numerics.health.HealthTracker` (NaN, Inf or a
negative density stop it with a message that names the likely cause) and the
interrupt handling of :func:`~pollenpde.numerics.time_run.solve_euler`: Ctrl-C
(SIGINT) ends the run at its next frame, after that frame is stored, and raises
:class:`~pollenpde.numerics.time_run.RunInterrupted`.
"""

from __future__ import annotations

from threadpoolctl import threadpool_limits

from ...numerics.health import HealthTracker
from ...numerics.time_run import frame_interrupts, solve_euler
from .model import build_actin_model, build_initial_state


@threadpool_limits.wrap(limits=1, user_api="blas")
def simulate_actin(params, trackers=(), *, progress: bool = True, start=None):
    """Run the actin model (SI eq. 18) from its initial state or from `start`.

    It runs with one BLAS thread: the right-hand side's two small products
    (:func:`~pollenpde.physics.actin.model._convolve_pair`) gain nothing from more, and
    OpenBLAS's own threads collapsed the old dense product to 0.30 of its idle
    rate under two busy processes.

    Args:
        params: The :class:`~pollenpde.physics.actin.ActinParameters` (dt, t_end, interval).
        trackers: Extra py-pde trackers (e.g. a
            :class:`~pollenpde.physics.actin.trackers.NetworkTracker` and a storage tracker).
        progress: Whether to show a progress bar.
        start: (t, state) to continue from (a resumed run), or None for the
            SI's initial state at t = 0.

    Returns:
        (final state, info) with the seconds spent compiling (``"compilation"``)
        and stepping (``"stepping"``), the number of steps and the final time.

    Raises:
        RunInterrupted: after SIGINT, at the next frame (every `interval`).
        UnstableRunError: if the state turns NaN, infinite or negative.
    """
    t_start, state = (0.0, build_initial_state(params)) if start is None else start
    health = HealthTracker(
        frame_interrupts(params.interval, start), dt=params.dt, stable_dt=params.stable_time_step()
    )
    return solve_euler(
        build_actin_model(params), state, (t_start, params.t_end), params.dt, [health, *trackers],
        params.interval, start, progress,
    )  # fmt: skip
