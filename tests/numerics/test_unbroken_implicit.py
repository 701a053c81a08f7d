"""Tests of the implicit method of lines that keeps its history across records (issue 38):
its records are one solve_ivp's, it restarts only when a tracker changes the state, and it
refuses what it cannot do."""

import numpy as np
import pde
import pytest
from pde.trackers.base import TrackerBase
from scipy import integrate

from pollenpde.numerics.unbroken_implicit import UnbrokenImplicitSolver

#: A stiff, nonlinear test: ∂c/∂t = ∇²c − c³ on 32 cells (its fastest mode decays at ~4000/s).
EQUATION = pde.PDE({"c": "laplace(c) - c**3"}, bc="auto_periodic_neumann")
GRID = pde.CartesianGrid([(0, 1)], 32)


def _start() -> pde.ScalarField:
    return pde.ScalarField.from_expression(GRID, "cos(pi * x) + 0.5")


class _Recorder(TrackerBase):
    """Keeps the state at its interrupts; `kick` multiplies it by 0.9 at the record at 1.0."""

    def __init__(self, interrupts, kick=False):
        super().__init__(interrupts=interrupts)
        self.times, self.states, self.kick = [], [], kick

    def handle(self, field, t):
        self.times.append(t)
        self.states.append(field.data.copy())
        if self.kick and abs(t - 1.0) < 1e-12:
            field.data *= 0.9


def _run(kick=False, t_end=2.0):
    recorder = _Recorder(0.25, kick)
    EQUATION.solve(_start(), t_range=t_end, tracker=[recorder], solver=UnbrokenImplicitSolver,
                   t_bound=t_end, method="BDF", rtol=1e-8, atol=1e-8, backend="numpy")  # fmt: skip
    return recorder, EQUATION.diagnostics["solver"]


def test_its_records_are_one_solve_ivps_dense_output():
    """The records of an interrupted run are those of one unbroken solve_ivp to round-off,
    with one start of the method."""
    recorder, info = _run()
    rates = EQUATION.make_pde_rhs(_start(), backend="numpy")
    unbroken = integrate.solve_ivp(lambda t, y: rates(y, t), (0.0, 2.0), _start().data,
                                   method="BDF", t_eval=recorder.times, rtol=1e-8,
                                   atol=1e-8)  # fmt: skip
    np.testing.assert_allclose(np.array(recorder.states), unbroken.y.T, rtol=1e-12, atol=1e-14)
    assert info["restarts"] == 1 and info["steps"] == unbroken.nfev


def test_a_state_changed_at_a_record_restarts_the_method_there():
    """A tracker that changes the state at t = 1 (a kick) starts the method anew from the
    kicked state: the records after it are a fresh run's from there."""
    recorder, info = _run(kick=True)
    assert info["restarts"] == 2
    rates = EQUATION.make_pde_rhs(_start(), backend="numpy")
    kicked = 0.9 * recorder.states[recorder.times.index(1.0)]
    later = [t for t in recorder.times if t > 1.0]
    fresh = integrate.solve_ivp(lambda t, y: rates(y, t), (1.0, 2.0), kicked, method="BDF",
                                t_eval=later, rtol=1e-8, atol=1e-8)  # fmt: skip
    np.testing.assert_allclose(np.array(recorder.states[-len(later) :]), fresh.y.T, rtol=1e-12)


def test_it_refuses_an_explicit_method_and_a_time_past_its_end():
    with pytest.raises(ValueError, match="BDF, Radau or LSODA"):
        UnbrokenImplicitSolver(EQUATION, t_bound=1.0, method="RK45")
    with pytest.raises(ValueError, match="beyond the integrator's end"):
        EQUATION.solve(_start(), t_range=2.0, tracker=None, solver=UnbrokenImplicitSolver,
                       t_bound=1.0, backend="numpy")  # fmt: skip
