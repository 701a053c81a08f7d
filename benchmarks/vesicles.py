"""Benchmark of the vesicle model: steady solves against py-pde time stepping.

Run as ``python benchmarks/vesicles.py [--quick]``. For the 2-D tube at the
spacings 0.2, 0.1 and 0.05 µm it prints two tables:

- the linear model (no crowding, ρ_s = 20): the direct sparse solve;
- the crowded default model: the steady state by pseudo-transient Newton
  continuation, started from the steady state at twice the spacing on grids
  of more than NESTED_CELLS cells, with the finest grid's Newton iterations
  and LU factorisations (the time includes the coarser grids);

each against the time explicit py-pde stepping (with a SteadyStateTracker)
takes to reach the same steady state, and their ratio. Where stepping fully
would take minutes, its time is the measured cost of 2000 steps times the
number of steps to the model time at which the 0.2 µm run became steady,
marked "extrapolated". Then a row under load (the 0.2 µm crowded solve while
two busy processes run, as a ratio to the idle time measured in the same
run), and the cost of one compiled explicit time step per cell against a step
of a bare numpy five-point stencil on the same grid. --quick extrapolates the linear model's
stepping at 0.1 µm instead of measuring it (minutes).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np
from load import busy

from pollenpde import VesicleParameters, build_vesicle_model, simulate_vesicles
from pollenpde.numerics.compiled_euler import CompiledEulerSolver

LINEAR = dict(max_volume_fraction=None, inflow_density=20.0)


def direct_solve_time(model, repeat=3):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        steady = model.steady_state()
        best = min(best, time.perf_counter() - start)
    return best, steady


def stepping_time(model, steady, full: bool, model_time: float):
    """Seconds of explicit py-pde stepping to the steady state (measured or extrapolated).

    Returns:
        (seconds, how, model time to steady)
    """
    if full:
        explicit = dataclasses.replace(model.params, time_stepping="explicit")
        final, info = simulate_vesicles(build_vesicle_model(explicit), progress=False)
        mask = model.domain_mask
        error = np.linalg.norm(final.data[mask] - steady.data[mask]) / np.linalg.norm(
            steady.data[mask]
        )
        return info["stepping"], f"measured, L2 error {error:.0e}", info["t_final"]
    dt = model.params.time_step_fraction * model.stable_time_step()
    steps = 2000
    model.solve(model.initial_state(), t_range=steps * dt, dt=dt, solver=CompiledEulerSolver,
                tracker=None)  # fmt: skip
    per_step = model.diagnostics["controller"]["profiler"]["solver"] / steps
    needed = model_time / dt
    return per_step * needed, f"extrapolated ({needed:.2g} steps)", model_time


def step_cost_per_cell(model, steps=200):
    """(ns per domain cell of one compiled explicit step, the kernel of explicit time
    runs; ns per grid cell of one step of a bare numpy five-point stencil) on the
    model's grid, from its steady state."""
    state = model.steady_state()
    kernel, arguments = model.euler_kernel(state)
    data, dt = np.ascontiguousarray(state.data), model.time_step()
    kernel(data, 1, dt, *arguments)  # (loaded from numba's cache outside the timing)
    start = time.perf_counter()
    kernel(data, steps, dt, *arguments)
    compiled = (time.perf_counter() - start) / steps / model.domain_mask.sum() * 1e9

    def stencil(c):  # bare diffusion on the whole grid: no advection, masks or boundaries
        out = np.empty_like(c)
        centre = c[1:-1, 1:-1]
        out[1:-1, 1:-1] = c[2:, 1:-1] + c[:-2, 1:-1] + c[1:-1, 2:] + c[1:-1, :-2] - 4 * centre
        return c + dt * out

    stencil(data)
    start = time.perf_counter()
    for _ in range(steps):
        data = stencil(data)
    return compiled, (time.perf_counter() - start) / steps / data.size * 1e9


def table(title, spacings, make, quick_full):
    """One table: steady solve against stepping; returns the models by spacing."""
    print(f"\n{title}")
    print(f"{'spacing':>8} {'cells':>8} {'steady (s)':>11} {'iterations':>10} {'LU':>4} "
          f"{'stepping (s)':>13} {'ratio':>8}  stepping")  # fmt: skip
    models, model_time = {}, None
    for spacing in spacings:
        model = make(spacing)
        models[spacing] = model
        solve, steady = direct_solve_time(model, repeat=3 if spacing > 0.05 else 1)
        full = spacing == 0.2 or (spacing == 0.1 and quick_full)
        stepping, how, measured = stepping_time(model, steady, full, model_time)
        model_time = model_time or measured
        print(f"{spacing:>8} {model.domain_mask.sum():>8} {solve:>11.3f} "
              f"{model.steady_info['iterations']:>10} "
              f"{model.steady_info['factorizations']:>4} {stepping:>13.1f} "
              f"{stepping / solve:>8.0f}  {how}")  # fmt: skip
    return models


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true",
                        help="extrapolate the linear model's stepping at 0.1 µm")  # fmt: skip
    args = parser.parse_args()
    models = table("linear model (no crowding, ρ_s = 20): direct sparse solve", (0.2, 0.1, 0.05),
                   lambda h: build_vesicle_model(VesicleParameters(spacing=h, **LINEAR)),
                   quick_full=not args.quick)  # fmt: skip
    table("crowded default model: pseudo-transient Newton continuation", (0.2, 0.1, 0.05),
          lambda h: build_vesicle_model(VesicleParameters(spacing=h)),
          quick_full=False)  # fmt: skip
    model = build_vesicle_model(VesicleParameters(spacing=0.2))
    idle, _ = direct_solve_time(model)
    load = [busy(4 * idle + 5), busy(4 * idle + 5)]
    loaded, _ = direct_solve_time(model)
    for process in load:
        process.terminate()
    print(f"\nunder load (two busy processes), crowded 0.2 µm: {loaded:.3f} s against "
          f"{idle:.3f} s idle, ratio {loaded / idle:.2f}")  # fmt: skip
    print("\none time step, ns per cell (ratio: model / bare numpy stencil)")
    for spacing, model in models.items():
        compiled, bare = step_cost_per_cell(model)
        print(f"{spacing:>8} model {compiled:>7.1f}   bare stencil {bare:>7.1f}   "
              f"ratio {compiled / bare:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
