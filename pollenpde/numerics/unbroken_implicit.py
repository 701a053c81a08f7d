"""An implicit method of lines that keeps its history across a run's records.

py-pde's ``solver="scipy"`` calls :func:`scipy.integrate.solve_ivp` anew between two
records: an implicit multistep method (BDF) then restarts at order 1 with a small step
at every record, and refactors its Jacobian at each change of step. For an autonomous
PDE whose right-hand side does not change at the records, :class:`UnbrokenImplicitSolver`
keeps one :class:`scipy.integrate.BDF` (or ``Radau``, ``LSODA``) stepping through the
whole run with its error control, and hands py-pde the state at each record from the
method's dense output over the step that contains it. Its records are the unbroken
integration's; a run resumed from a stored record starts the method anew there, so it
agrees with the unbroken run to the tolerance, not to round-off.

The stepper restarts the method whenever the state it is given is not the one it
handed out (a tracker changed it), so that it never continues a history that is not
the state's.
"""

from __future__ import annotations

import numpy as np
from pde.solvers.scipy import ScipySolver, ScipySolverError
from scipy import integrate


class UnbrokenImplicitSolver(ScipySolver):
    """py-pde's scipy solver with one implicit integrator for the whole run (module
    docstring); use it as ``eq.solve(..., solver=UnbrokenImplicitSolver, t_bound=t_end,
    method="BDF", jac=..., rtol=..., atol=...)``.

    Args:
        pde: The py-pde PDE (autonomous: its rates do not change at the records).
        backend: py-pde's backend of the rates.
        t_bound: The run's end (the integrator never steps past it).
        method: ``"BDF"``, ``"Radau"`` or ``"LSODA"`` (:mod:`scipy.integrate`'s classes).
        **kwargs: The integrator's arguments (``rtol``, ``atol``, ``jac``, ``first_step``).
    """

    name = "pollenpde_unbroken_implicit"

    def __init__(self, pde, *, t_bound: float, method: str = "BDF", backend="auto", **kwargs):
        if method not in ("BDF", "Radau", "LSODA"):
            raise ValueError(f"method must be BDF, Radau or LSODA, not {method!r}")
        super().__init__(pde, backend=backend, **kwargs)
        self.t_bound, self.method = float(t_bound), getattr(integrate, method)

    def make_stepper(self, state, dt=None):
        """The stepper that advances `state` from t_start to t_end (≤ `t_bound`): the
        integrator's steps until one passes t_end, and the state there from its dense
        output."""
        shape = state.data.shape
        self.info.update(dt=dt, steps=0, stochastic=False, restarts=0)
        rates = self._flat_rates(state)
        run: dict = {"integrator": None, "handed": None, "evaluations": 0}

        def stepper(state, t_start: float, t_end: float) -> float:
            if t_end > self.t_bound * (1 + 1e-12):
                raise ValueError(f"t = {t_end:g} beyond the integrator's end {self.t_bound:g}")
            values = np.ravel(state.data)
            if not _continues(run["handed"], t_start, values):
                if run["integrator"] is not None:
                    run["evaluations"] += run["integrator"].nfev
                first = {} if dt is None else {"first_step": min(t_end - t_start, dt)}
                run["integrator"] = self.method(
                    rates, t_start, values.copy(), self.t_bound, **first, **self.solver_params
                )
                self.info["restarts"] += 1
            integrator = run["integrator"]
            while integrator.t < t_end and integrator.status == "running":
                message = integrator.step()
                if integrator.status == "failed":
                    raise ScipySolverError(message)
            self.info["steps"] = run["evaluations"] + integrator.nfev  # (as py-pde's: nfev)
            if integrator.t == t_end:
                handed = integrator.y.copy()
            else:
                handed = integrator.dense_output()(min(t_end, integrator.t))
            state.data[...] = handed.reshape(shape)
            run["handed"] = (t_end, handed)
            return t_end

        return stepper

    def _flat_rates(self, state):
        """The PDE's rates on the flat data (py-pde's backend), refusing NaN."""
        shape = state.data.shape
        self._select_backend(state)
        rhs = self.backend.make_pde_rhs(self.pde, state)

        def rates(t: float, flat: np.ndarray) -> np.ndarray:
            native = rhs(self.backend.numpy_to_native(flat.reshape(shape)), t)
            values = np.broadcast_to(self.backend.native_to_numpy(native), shape).ravel()
            if np.isnan(values).any():
                raise RuntimeError("Encountered Not-A-Number (NaN) in evolution")
            return values

        return rates


def _continues(handed, t_start: float, values: np.ndarray) -> bool:
    """Whether a stepper call at (t_start, values) continues the state last handed out."""
    return handed is not None and handed[0] == t_start and np.array_equal(handed[1], values)
