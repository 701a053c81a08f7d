"""The vesicle model's time run with py-pde (explicit or backward Euler) towards its
steady state, health-checked and interruptible as the actin model's is
(:mod:`~pollenpde.physics.actin.simulation`); a negative density names the supply.
"""

from __future__ import annotations

from pde.trackers import SteadyStateTracker

from ...numerics.health import HealthTracker
from ...numerics.time_run import frame_interrupts, solve_euler

#: The likely cause of a negative vesicle density within the stable time step.
OVERDRAWN = (
    "the prescribed secretion takes more vesicles than the supply brings; raise "
    "inflow_density or the diffusivity, or use secretion = 'first-order'"
)


def simulate_vesicles(model, trackers=(), *, tolerance=1e-9, progress=True, start=None, dt=None):
    """Step the vesicle density towards the steady state with py-pde.

    Backward Euler with adaptive steps (``time_stepping = "implicit"``, the
    default, :class:`~pollenpde.numerics.backward_euler.BackwardEulerSolver`,
    which chooses its steps from each frame's state), or explicit Euler with
    the step ``time_step_fraction`` × the stability limit or `dt`
    (``"explicit"``), from a tube filled at ρ_s
    (or from `start` = (t, state) of a resumed run),
    until the parameters' ``t_end`` or until py-pde's SteadyStateTracker finds
    the state steady: ∣dρ/dt∣ ≤ tolerance (1 + ρ) everywhere (per second),
    evaluated with the model's right-hand side at every frame, so that a
    resumed run stops where the uninterrupted one does. The default tube
    reaches that after about 3400 s (2-D) or 17 000 s (3-D).

    Returns:
        (final state, info) with the seconds spent compiling and stepping, the
        number of steps and the final time.

    Raises:
        RunInterrupted: after SIGINT, at the next frame (every ``interval`` s).
        UnstableRunError: if the density turns NaN, infinite or negative.
    """
    params = model.params
    stable = model.stable_time_step()
    dt = model.time_step() if dt is None else dt
    t_start, state = (0.0, model.initial_state()) if start is None else start
    rate = model.make_pde_rhs(state, backend="numpy")
    steady = SteadyStateTracker(frame_interrupts(params.interval, start), atol=tolerance,
                                rtol=tolerance, evolution_rate=rate)  # fmt: skip
    health = HealthTracker(frame_interrupts(params.interval, start), dt=dt, stable_dt=stable,
                           otherwise=OVERDRAWN)  # fmt: skip
    return solve_euler(
        model, state, (t_start, params.t_end), dt, [health, *trackers, steady],
        params.interval, start, progress, implicit=params.time_stepping == "implicit",
    )  # fmt: skip
