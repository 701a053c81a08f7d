"""Benchmark of the vesicle model: direct steady solve against py-pde time stepping.

Run as ``python benchmarks/vesicles.py [--quick]``. For the default 2-D tube at
the spacings 0.2, 0.1 and 0.05 µm it prints the time of the direct sparse
solve, the time py-pde's explicit stepping (with a SteadyStateTracker) takes to
reach the same steady state, and their ratio. Stepping to steady state takes
about 3400 s of model time at every spacing; where running it fully would take
minutes (0.05 µm, and 0.1 µm with --quick), the stepping time is the measured
cost of 2000 steps times the number of steps needed, marked "extrapolated".
Then the cost of one time step per cell against a bare numpy five-point
stencil on the same grid.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from pollenpde.simulation import simulate_vesicles
from pollenpde.vesicles import build_vesicle_model

MODEL_TIME_TO_STEADY = 3400.0  # s, measured at 0.2 and 0.1 µm


def direct_solve_time(model, repeat=3):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        steady = model.steady_state()
        best = min(best, time.perf_counter() - start)
    return best, steady


def stepping_time(model, steady, full: bool):
    """Seconds of py-pde stepping to the steady state (measured or extrapolated)."""
    if full:
        final, info = simulate_vesicles(model, progress=False)
        mask = model.domain_mask
        error = np.linalg.norm(final.data[mask] - steady.data[mask]) / np.linalg.norm(
            steady.data[mask]
        )
        return info["stepping"], f"measured, L2 error {error:.0e}"
    dt = model.params.time_step_fraction * model.stable_time_step()
    steps = 2000
    model.solve(model.initial_state(), t_range=steps * dt, dt=dt, solver="euler",
                adaptive=False, backend="numba", tracker=None)  # fmt: skip
    per_step = model.diagnostics["controller"]["profiler"]["solver"] / steps
    needed = MODEL_TIME_TO_STEADY / dt
    return per_step * needed, f"extrapolated ({needed:.2g} steps)"


def step_cost_per_cell(model):
    """ns per cell of one compiled right-hand side, and of a bare numpy stencil."""
    state = model.steady_state()
    rhs = model.make_pde_rhs(state, backend="numba")
    data = state.data
    rhs(data, 0.0)
    cells = model.domain_mask.sum()
    calls = 200
    start = time.perf_counter()
    for _ in range(calls):
        rhs(data, 0.0)
    compiled = (time.perf_counter() - start) / calls / cells * 1e9

    def stencil(c):  # bare diffusion on the whole grid, no advection, masks or boundaries
        out = np.empty_like(c)
        out[1:-1, 1:-1] = (
            c[2:, 1:-1] + c[:-2, 1:-1] + c[1:-1, 2:] + c[1:-1, :-2] - 4 * c[1:-1, 1:-1]
        )
        return out

    stencil(data)
    start = time.perf_counter()
    for _ in range(calls):
        stencil(data)
    bare = (time.perf_counter() - start) / calls / data.size * 1e9
    return compiled, bare


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fully step only at 0.2 µm")
    args = parser.parse_args()
    print(f"{'spacing':>8} {'cells':>8} {'direct (s)':>11} {'stepping (s)':>13} "
          f"{'ratio':>8}  stepping")  # fmt: skip
    models = {}
    for spacing in (0.2, 0.1, 0.05):
        model = build_vesicle_model(spacing=spacing)
        models[spacing] = model
        direct, steady = direct_solve_time(model)
        full = spacing == 0.2 or (spacing == 0.1 and not args.quick)
        stepping, how = stepping_time(model, steady, full)
        print(f"{spacing:>8} {model.domain_mask.sum():>8} {direct:>11.3f} {stepping:>13.1f} "
              f"{stepping / direct:>8.0f}  {how}")  # fmt: skip
    print("\none time step, ns per cell (ratio: model / bare numpy stencil)")
    for spacing, model in models.items():
        compiled, bare = step_cost_per_cell(model)
        print(f"{spacing:>8} model {compiled:>7.1f}   bare stencil {bare:>7.1f}   "
              f"ratio {compiled / bare:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
