"""Tests of the explicit-Euler solver with cached compiled kernels (issue 21)."""

import subprocess
import sys

import numpy as np
import pytest

from pollenpde import ActinParameters, VesicleParameters, build_vesicle_model
from pollenpde.numerics.compiled_euler import CompiledEulerSolver
from pollenpde.physics.actin.model import build_actin_model, build_initial_state


def _solve(pde, state, t_range, dt, **method):
    """The final state of a run and its (steps, final time)."""
    final = pde.solve(state.copy(), t_range=t_range, dt=dt, tracker=None, **method)
    return final, (pde.diagnostics["solver"]["steps"], pde.diagnostics["controller"]["t_final"])


@pytest.mark.slow
@pytest.mark.parametrize("model", ["actin", "vesicles"])
def test_the_kernel_steps_as_py_pde_does(model):
    """Same steps, same end time, and the same state to round-off (the kernel's update
    may fuse a multiply and an add)."""
    if model == "actin":
        params = ActinParameters(num_x=24, num_theta=32, t_end=20.0, interval=5.0)
        pde, state, dt = build_actin_model(params), build_initial_state(params), params.dt
    else:
        pde = build_vesicle_model(VesicleParameters(spacing=0.8, time_run=False))
        state, dt = pde.initial_state(), pde.time_step()
    t_range = (0.0, 400 * dt + dt / 3)
    theirs, their_steps = _solve(pde, state, t_range, dt, solver="euler", adaptive=False,
                                 backend="numba")  # fmt: skip
    ours, our_steps = _solve(pde, state, t_range, dt, solver=CompiledEulerSolver)
    assert our_steps == their_steps
    assert our_steps[0] == 401  # (py-pde steps on until t ≥ t_end)
    np.testing.assert_allclose(ours.data, theirs.data, rtol=1e-10, atol=1e-12)
    assert not np.array_equal(ours.data, state.data)


@pytest.mark.slow
def test_the_kernel_is_compiled_once_per_machine(tmp_path):
    """A second process loads the actin kernel from numba's cache instead of compiling it."""
    code = (
        "from pollenpde import ActinParameters\n"
        "from pollenpde.physics.actin.model import _actin_euler\n"
        "from pollenpde.physics.actin.simulation import simulate_actin\n"
        "simulate_actin(ActinParameters(num_x=12, num_theta=16, t_end=1.0, interval=1.0),"
        " progress=False)\n"
        "print(sum(_actin_euler.stats.cache_hits.values()),"
        " sum(_actin_euler.stats.cache_misses.values()))\n"
    )
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                           check=True).stdout.split() for _ in range(2)]  # fmt: skip
    hits, misses = map(int, runs[1])
    assert (hits, misses) == (1, 0), runs


def test_the_solver_needs_a_time_step():
    pde = build_vesicle_model(VesicleParameters(spacing=0.8, time_run=False))
    with pytest.raises(ValueError, match="needs a time step"):
        CompiledEulerSolver(pde).make_stepper(pde.initial_state(), None)
