r"""Implicit time runs: backward Euler with adaptive steps, as a py-pde solver.

For a transport dρ/dt = f(ρ) on the domain cells of a raster whose Jacobian
∂f/∂ρ is known (a :class:`~pollenpde.numerics.finite_volume.TransportOperator`
or :class:`~pollenpde.numerics.finite_volume.CrowdedTransport`), each step solves

.. math::
    \rho_{n+1} - \rho_n - h\, f(\rho_{n+1}) = 0

by Newton's method, (I − h J) δ = −g, with one sparse LU per step. The local
error of backward Euler is about (h/2) ∣f(ρ_{n+1}) − f(ρ_n)∣; a step is kept
when that is below ``atol + rtol ∣ρ∣`` in every cell. The steps are the
frame interval / 2^m: at each frame the first from the state alone, then
halved when a step fails and doubled when the error is below 0.2 and the step
lands on the coarser grid. So every frame is a step's end, a run resumed from
a stored frame steps as the uninterrupted one, storage, replay and Ctrl-C
handling are those of any py-pde run, and within a frame the LU of each step
size is reused while Newton's method converges with it. Its steady state is the
fixed point f(ρ) = 0 itself, with no time-step error.

The PDE must have ``transport`` (with ``rate(values)`` and ``jacobian(values)`` of a
state vector) and ``domain_values(state)`` and ``grid_data(values)``, which turn a state
into its vector and back (one or more populations on the domain cells of a raster).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pde.solvers.base import SolverBase

from .finite_volume import implicit_factors

#: Most halvings of the frame interval (2⁻⁴⁰ of it: far below any stable explicit step).
MAX_LEVEL = 40
#: Newton iterations with one LU before it is renewed (and then before the step is halved).
NEWTON_STEPS = 8
#: Newton's residual ∣ρ − ρ_n − h f(ρ)∣ at which a step is solved, relative to max ∣ρ∣.
NEWTON_TOLERANCE = 1e-12


class BackwardEulerSolver(SolverBase):
    """Backward Euler with adaptive steps on a transport with a sparse Jacobian (module
    docstring); use it as ``eq.solve(..., solver=BackwardEulerSolver, backend="numpy")``,
    with no ``dt`` (py-pde fires the trackers within half of a given dt of their times)."""

    name = "pollenpde_backward_euler"

    def __init__(
        self, pde, *, interval: float, backend="numpy", rtol: float = 1e-2, atol: float = 1e-6
    ):
        """
        Args:
            pde: The py-pde PDE (with ``transport``, ``domain_values`` and ``grid_data``).
            interval: The frame interval (model time): every step is interval / 2^m and
                every multiple of it is a step's end.
            backend: Ignored (the steps are numpy and SuperLU).
            rtol, atol: The local error allowed per step, relative and absolute
                (in the state's units).
        """
        super().__init__(pde, backend="numpy")
        self.interval, self.rtol, self.atol = float(interval), rtol, atol

    def make_stepper(self, state, dt=None):
        """The stepper that advances `state` from t_start to t_end.

        It steps on its own grid, interval / 2^m, past t_end if t_end is not on it,
        and returns the state at t_end interpolated linearly between its steps (a
        frame, a multiple of the interval, is always a step's end). The next call
        continues from its own last step, so that how py-pde's trackers cut the run
        (a progress bar fires on wall-clock time) does not change the result.
        """
        model: Any = self.pde  # a PDE with a transport and a state vector (module docstring)
        transport = model.transport
        self.info.update(dt=dt, steps=0, stochastic=False, factorizations=0, rejected=0)
        factors: dict = {}  # step → the LU of I − h J, reused while Newton converges fast
        run: dict = {"returned": None}

        def stepper(state, t_start: float, t_end: float) -> float:
            if run["returned"] is None or not np.isclose(t_start, run["returned"]):
                values = model.domain_values(state)
                run.update(t=t_start, values=values, before=(t_start, values), m=0)
            while run["t"] < t_end - 1e-9 * self.interval:
                self._advance(run, transport, factors)
            (t0, v0), t1 = run["before"], run["t"]
            weight = 1.0 if t1 - t0 <= 0 else (t_end - t0) / (t1 - t0)
            state.data[...] = model.grid_data(v0 + min(weight, 1.0) * (run["values"] - v0))
            run["returned"] = t_end
            return t_end

        return stepper

    def _advance(self, run: dict, transport, factors) -> None:
        """One accepted step of `run` (halving the step until one is)."""
        t, values = run["t"], run["values"]
        frame = t / self.interval
        if abs(frame - round(frame)) < 1e-9:  # at a frame: steps from its state alone
            run["m"] = self._first_level(transport, values, self.interval)
            factors.clear()  # (an LU of an earlier frame would change the digits)
        while True:
            h = self.interval / 2 ** run["m"]
            new, error = self._step(transport, values, h, factors)
            if error <= 1.0:
                break
            self.info["rejected"] += 1
            run["m"] += 2 if np.isinf(error) else 1
            if run["m"] > MAX_LEVEL:
                raise RuntimeError(
                    f"backward Euler needs steps below {h:.3g} s at t = {t:g} s: the "
                    f"transport is not integrable by this solver"
                )
        self.info["steps"] += 1
        run.update(before=(t, values), t=t + h, values=new)
        if error < 0.2 and run["m"] > 0 and _aligned(t + h, 2 * h):
            run["m"] -= 1  # twice the step, on the grid of the larger steps

    def _first_level(self, transport, values, span) -> int:
        """The level m of a frame's first step span / 2^m, from the frame's state alone, so
        that a resumed run steps as the uninterrupted one: where the error estimate of
        backward Euler, (h²/2) ∣J f∣, meets the tolerance."""
        scale = self.atol + self.rtol * np.abs(values)
        curvature = np.max(np.abs(transport.jacobian(values) @ transport.rate(values)) / scale)
        step = span if curvature == 0 else min(span, np.sqrt(2 / curvature))
        return min(max(0, int(np.ceil(np.log2(span / step)))), MAX_LEVEL)

    def _step(self, transport, values, h, factors):
        """One backward-Euler step of `h`: (new values, error in units of the tolerance);
        an error of inf when Newton's method fails or a density turns negative."""
        rate = transport.rate(values)
        new = values + h * rate  # the explicit step starts Newton
        scale = self.atol + self.rtol * np.abs(values)
        for fresh in (False, True):
            key = float(f"{h:.9g}")  # (a step cut to the frame by round-off is the same)
            factor = factors.get(key) if not fresh else None
            if factor is None:
                factor = factors[key] = self._factorize(transport, new, h)
                fresh = True
            result = _newton(transport, values, new, h, factor, scale)
            if result is not None:
                break
            if fresh:
                return values, np.inf
        else:
            return values, np.inf
        new = result
        if np.min(new) < -self.atol:
            return values, np.inf
        error = 0.5 * h * np.max(np.abs(transport.rate(new) - rate) / scale)
        return new, float(error)

    def _factorize(self, transport, values, h):
        self.info["factorizations"] += 1
        return implicit_factors(transport, values, h)  # (as the steady solve's steps)


def _aligned(elapsed: float, step: float) -> bool:
    """Whether `elapsed` is a whole number of `step`s (to round-off)."""
    ratio = elapsed / step
    return abs(ratio - round(ratio)) < 1e-6


def _newton(transport, values, new, h, factor, scale):
    """Newton's iteration on ρ − ρ_n − h f(ρ) = 0 with a given LU: to round-off
    (NEWTON_TOLERANCE × max ∣ρ∣), so that a steady state is steady to the precision of
    its right-hand side, or until it stalls below a thousandth of the step's tolerance.
    None if neither within NEWTON_STEPS (the LU is then too old)."""
    target = NEWTON_TOLERANCE * max(np.max(np.abs(values)), 1e-300)
    last = np.inf
    for _ in range(NEWTON_STEPS):
        residual = new - values - h * transport.rate(new)
        size = np.max(np.abs(residual))
        if size <= target or (size > 0.5 * last and np.max(np.abs(residual) / scale) < 1e-3):
            return new
        new, last = new - factor.solve(residual), size
    return None
