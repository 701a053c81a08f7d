r"""Explicit Euler with a stepping loop compiled once per machine, as a py-pde solver.

py-pde's explicit solver on the numba backend compiles its stepping loop as a
closure around the PDE's right-hand side, so numba's cache never holds it and
every run, even the second one in the same process, compiles it again (2.8–3.4 s
for the actin model). Here the loop is the PDE's own module-level
``@numba.njit(cache=True)`` kernel, which takes its arrays and parameters as
arguments: it is compiled once and loaded from numba's cache afterwards, for any
grid and any parameters.

The PDE provides ``euler_kernel(state)`` → ``(kernel, arguments)``: ``kernel(data,
steps, dt, *arguments)`` performs `steps` steps ρ ← ρ + dt f(ρ) on the state's
data in place. The steps are py-pde's fixed-step schedule (the number of steps of
dt that ends closest to each t_end the trackers ask for), so storage, trackers,
Ctrl-C handling and resumed runs behave as with py-pde's own Euler solver.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from pde.solvers.base import SolverBase


class CompiledEulerSolver(SolverBase):
    """Explicit Euler with the PDE's cached stepping kernel (module docstring); use it as
    ``eq.solve(..., solver=CompiledEulerSolver, dt=dt)``."""

    name = "pollenpde_compiled_euler"

    def __init__(self, pde, *, backend="numba"):
        """
        Args:
            pde: The py-pde PDE (with ``euler_kernel(state)``).
            backend: Ignored (the kernel is numba).
        """
        super().__init__(pde, backend="numpy")

    def make_stepper(self, state, dt=None):
        """The stepper that advances `state` from t_start to t_end in steps of `dt`.

        The kernel is called once with no steps first, so that loading or compiling it
        is counted by py-pde's profiler as compilation (``info["load_time"]`` in s).
        """
        if dt is None:
            raise ValueError("the compiled Euler solver needs a time step dt")
        dt = float(dt)
        model: Any = self.pde  # a PDE with euler_kernel (module docstring)
        kernel, arguments = model.euler_kernel(state)
        self.info.update(dt=dt, steps=0, dt_adaptive=False, stochastic=False)
        start = time.perf_counter()
        kernel(np.ascontiguousarray(state.data), 0, dt, *arguments)
        self.info["load_time"] = time.perf_counter() - start

        def stepper(state, t_start: float, t_end: float) -> float:
            steps = max(1, round((t_end - t_start) / dt))
            # (a field's data is a view that skips its ghost cells: not contiguous)
            data = np.ascontiguousarray(state.data)
            kernel(data, steps, dt, *arguments)
            state.data[...] = data
            self.info["steps"] += steps
            return t_start + (steps - 1) * dt + dt  # (py-pde's fixed stepper's end time)

        return stepper
