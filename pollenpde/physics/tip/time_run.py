"""The tip in time as a py-pde PDE (part 8): the state is a :class:`~pde.FieldCollection`
of φ, τ (and m, and a regulator's calcium c as a uniform field) on a grid whose cells are
centred on L ξ_j, the nodes s_j of :class:`~pollenpde.physics.tip.dynamics.TipInTime` on
its even coordinate (φ(0) stays 0), solved by an implicit method of lines: scipy's BDF
with error control and the rates' Jacobian, one integrator through the run
(:class:`~pollenpde.numerics.unbroken_implicit.UnbrokenImplicitSolver`), or py-pde's
``solver="scipy"`` started anew at each record where the records re-solve R(s).

Units: µm, s.
"""

from __future__ import annotations

import warnings

import numpy as np
from pde import CartesianGrid, FieldCollection, PDEBase, ScalarField
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import ConstantInterrupts
from scipy import integrate
from threadpoolctl import threadpool_limits

from ...core.checks import check_positive
from ...numerics.time_run import PausingTracker, frame_interrupts, solve_tracked
from ...numerics.unbroken_implicit import UnbrokenImplicitSolver
from ..wall.deposition import NoTipError
from .compiled_dynamics import rates_function, regulation_code
from .dome_transport import DomeTransport
from .dynamics import TipInTime, differenced
from .regulator import RegulatedTip
from .remeshing import GridFollower, carried_state


class RemeshWarning(UserWarning):
    """The grid that follows the tip could not be used (the run keeps its nodes)."""


class DynamicTipPDE(PDEBase):
    """The tip in time, regulated or not, as a py-pde PDE (module docstring).

    Args:
        tip: The tip in time.
        regulated: Its calcium regulator (:class:`~pollenpde.physics.tip.regulator.
            RegulatedTip` of `tip`), or None.
        transport: The transport re-solved on the moving dome at every record
            (:class:`~pollenpde.physics.tip.dome_transport.DomeTransport`; the rates then
            run on the numpy backend, whose R(s) the records set), or None: `tip`'s R(s)
            is carried with the pole.
    """

    check_implementation = False

    def __init__(self, tip: TipInTime, regulated: RegulatedTip | None = None,
                 transport: DomeTransport | None = None):  # fmt: skip
        super().__init__()
        if regulated is not None and regulated.tip is not tip:
            raise ValueError("the regulated tip must regulate this PDE's tip")
        self.tip, self.regulated, self.transport = tip, regulated, transport
        half = 0.5 * tip.length * tip.step  # (the cells centred on L ξ_j)
        self.grid = CartesianGrid([(-half, tip.length + half)], tip.nodes + 1)

    def state_of(self, vector: np.ndarray) -> FieldCollection:
        """The state vector (the wall's, then c if regulated) as fields."""
        wall = vector[:-1] if self.regulated else vector
        fields = [ScalarField(self.grid, values) for values in self.tip.split(wall)]
        labels: list[str | None] = [*("phi", "thickness", "fresh")[: self.tip.fields]]
        if self.regulated:
            fields.append(ScalarField(self.grid, vector[-1]))
            labels.append("calcium")
        return FieldCollection(fields, labels=labels)

    def vector_of(self, state: FieldCollection) -> np.ndarray:
        """The fields' state vector (φ without the pole's 0; c from the first cell; a
        stored state's nodes left out)."""
        count = self.tip.fields
        parts = [state[0].data[1:], *(field.data for field in state[1:count])]
        if self.regulated:
            parts.append(state[count].data[:1])
        return np.concatenate(parts)

    def wall(self, vector: np.ndarray) -> tuple[TipInTime, np.ndarray]:
        """(the tip at the state's calcium, the wall's state vector)."""
        if self.regulated is None:
            return self.tip, vector
        return self.regulated.wall(vector[-1]), vector[:-1]

    def at_record(self, vector: np.ndarray) -> None:
        """Re-solve the transport on the dome of the state vector (if it is re-solved):
        the tip's R(s) until the next record.

        Raises:
            ~pollenpde.physics.wall.deposition.NoTipError: if the transport fails there.
        """
        if self.transport is not None:
            wall = vector[:-1] if self.regulated else vector
            self.tip.deposition = self.transport.deposition(self.tip, wall)

    def on_nodes(self, arc_length: np.ndarray, vector: np.ndarray) -> DynamicTipPDE:
        """This PDE on other nodes s_j (µm, :meth:`~pollenpde.physics.tip.dynamics.
        TipInTime.on_nodes`), whose state vector is `vector` there: its deposition carried
        with the pole, or re-solved on that state's dome."""
        return self._with(self.tip.on_nodes(arc_length), vector)

    def _with(self, tip: TipInTime, vector: np.ndarray) -> DynamicTipPDE:
        """This PDE's regulator and transport about another `tip`, at the state `vector`."""
        regulated = None
        if self.regulated is not None:
            regulated = RegulatedTip(tip, self.regulated.regulator, self.regulated.reference)
        pde = DynamicTipPDE(tip, regulated, self.transport)
        pde.at_record(vector)
        return pde

    def remeshed(self, follower: GridFollower, vector: np.ndarray):
        """(this PDE on the nodes that follow its tip, the state vector carried onto them)
        where a remesh is due at `vector` (:mod:`~pollenpde.physics.tip.remeshing`), else
        None (also, with a :class:`RemeshWarning`, where those nodes are too uneven for
        a smooth grid)."""
        tip, wall = self.wall(vector)
        nodes = follower.due(tip, wall)
        if nodes is None:
            return None
        try:
            tip = self.tip.on_nodes(nodes)
        except ValueError as err:  # (a grid the spline cannot map: keep the nodes)
            warnings.warn(f"the run keeps its nodes: {err}", RemeshWarning, stacklevel=2)
            return None
        moved = np.concatenate([carried_state(self.tip, tip, wall), vector[len(wall) :]])
        return self._with(tip, moved), moved

    def for_stored(self, state: FieldCollection) -> DynamicTipPDE:
        """This PDE on the nodes of a stored `state` (:meth:`stored`; itself where they are
        its own, or the state has none)."""
        if "arc_length" not in state.labels:
            return self
        nodes = state["arc_length"].data
        if np.array_equal(nodes, self.tip.s):
            return self
        return self.on_nodes(nodes, self.vector_of(state))

    def stored(self, state: FieldCollection, t: float = 0) -> FieldCollection:
        """The state as a storage keeps it: its fields and the nodes s_j (µm) they are at
        (``arc_length``), which a remeshed run changes."""
        nodes = ScalarField(self.grid, self.tip.s, label="arc_length")
        return FieldCollection(
            [*state, nodes], labels=[*state.labels, "arc_length"], copy_fields=True
        )  # (not the run's fields: they stay its state's)

    def rates(self, vector: np.ndarray) -> np.ndarray:
        """d(state vector)/dt."""
        return (self.regulated or self.tip).rates(vector)

    def evolution_rate(self, state: FieldCollection, t: float = 0) -> FieldCollection:  # type: ignore[override]
        """The rates of the fields (numpy: the reference; :meth:`make_evolution_rate` is
        the compiled one)."""
        return self.state_of(self.rates(self.vector_of(state)))

    def make_evolution_rate(self, state: FieldCollection, backend):
        """The rates of the fields for py-pde's numba backend (the compiled kernel,
        :func:`~pollenpde.physics.tip.compiled_dynamics.rates_function`: the balances
        differenced, or the rings' finite volumes)."""
        tip, law = self.tip, self.tip.law
        calcium, kind = (0.0,) * 4, None
        if self.regulated:
            regulator = self.regulated.regulator
            calcium = (regulator.gain, regulator.relaxation_time, regulator.switch_width,
                       self.regulated.reference)  # fmt: skip
            kind = regulator.kind
        constants = (law.pressure, law.nu, law.fresh_fluidity, law.hardening_rate, *calcium)
        fluidity = np.zeros(0) if law.fresh else tip.zone_fluidity()
        grid = np.concatenate([[tip.step, tip.s[1]], tip.metric])
        rings = np.zeros((7, 0)) if tip.volumes is None else tip.volumes.packed()
        return rates_function(tip.deposition, fluidity, tip._cumulative, grid, constants,
                              regulation_code(kind), rings)  # fmt: skip

    def flat_jacobian(self, state_flat: np.ndarray) -> np.ndarray:
        """The rates' Jacobian on the fields' flat data, for :func:`scipy.integrate.solve_ivp`:
        the pole's φ a fixed 0, the calcium's other cells copies of its first."""
        size = self.tip.nodes + 1
        keep = np.ones(len(state_flat), dtype=bool)
        keep[0] = False
        if self.regulated:
            keep[-size + 1 :] = False
        matrix = np.zeros((len(state_flat), len(state_flat)))
        inner = differenced(self.rates, state_flat[keep], stacked=True)
        matrix[np.ix_(keep, keep)] = inner
        if self.regulated:
            matrix[-size + 1 :, keep] = inner[-1]
        return matrix


class TipTracker(TrackerBase):
    """Records the tip in time (it draws nothing): `times` (s), `growth_rate` (µm/s),
    `pole_thickness` (µm), `radius` (a = r at the cut, µm), `apex_curvature` (1/µm),
    `calcium` (c, if regulated), each record's meridian in the pole's frame, `outlines`
    ((r, z) in µm) with its `thickness` τ (µm) at the tip's nodes, and the errors of its
    `budgets` (:meth:`~pollenpde.physics.tip.dynamics.TipInTime.budget_errors`)."""

    def __init__(self, pde: DynamicTipPDE, interrupts=10.0):
        super().__init__(interrupts=interrupts)
        self.pde = pde
        self.times: list[float] = []
        self.growth_rate: list[float] = []
        self.pole_thickness: list[float] = []
        self.radius: list[float] = []
        self.apex_curvature: list[float] = []
        self.calcium: list[float] = []
        self.outlines: list[tuple[np.ndarray, np.ndarray]] = []
        self.thickness: list[np.ndarray] = []
        self.budgets: list[tuple[float, float | None]] = []
        #: The solver's seconds compiling and stepping, and its right-hand sides, once a
        #: run ends (:func:`~pollenpde.numerics.time_run.solve_tracked`); empty before.
        self.timing: dict = {}
        #: When the transport could not be re-solved on the dome (s), else None.
        self.failed_at: float | None = None
        #: When the run remeshed (s; :mod:`~pollenpde.physics.tip.remeshing`).
        self.remeshes: list[float] = []

    def stored(self, state: FieldCollection, t: float = 0) -> FieldCollection:
        """The state with the nodes of the PDE that runs it (:meth:`DynamicTipPDE.stored`):
        a storage tracker's transformation."""
        return self.pde.stored(state, t)

    def budget_error(self, fresh: bool = False) -> float | None:
        """The largest budget error of the wall (or, if `fresh`, of the fresh material)
        over the records (:meth:`~pollenpde.physics.tip.dynamics.TipInTime.budget_errors`),
        or None (none recorded, or no fresh material)."""
        errors = [row[1 if fresh else 0] for row in self.budgets]
        known = [error for error in errors if error is not None]
        return float(max(known)) if known else None

    @property
    def advance(self) -> np.ndarray:
        """z_p(t) = ∫₀ᵗ v_g dt′ at the records (µm; Simpson's rule): how far the pole has
        moved in the lab (the far shank at rest)."""
        return integrate.cumulative_simpson(self.growth_rate, x=self.times, initial=0.0)

    def handle(self, field, t: float) -> None:
        """Record the tip of the state `field` at time t (under the R(s) that holds from
        t: re-solved on its dome first, if the transport is)."""
        vector = self.pde.vector_of(field)
        try:
            self.pde.at_record(vector)
        except NoTipError:
            self.failed_at = float(t)
            raise
        tip, wall = self.pde.wall(vector)
        moving = tip.kinematics(wall)
        self.times.append(float(t))
        self.growth_rate.append(moving["growth_rate"])
        self.pole_thickness.append(float(moving["thickness"][0]))
        self.radius.append(float(moving["r"][-1]))
        self.apex_curvature.append(float(moving["kappa_s"][0]))
        self.outlines.append((moving["r"], moving["z"]))
        self.thickness.append(moving["thickness"])
        self.budgets.append(tip.budget_errors(moving))
        if self.pde.regulated:
            self.calcium.append(float(vector[-1]))


class RemeshTracker(PausingTracker):
    """Pauses the run at a record before its last, `end` (s), where its grid should
    follow the tip (:meth:`DynamicTipPDE.remeshed`); `remeshed` is then (the PDE on the
    new nodes, the state carried onto them)."""

    def __init__(self, pde: DynamicTipPDE, follower: GridFollower, interrupts, end: float):
        super().__init__(interrupts=interrupts)
        self.pde, self.follower, self.end = pde, follower, end
        self.remeshed: tuple[DynamicTipPDE, np.ndarray] | None = None

    def handle(self, field, t: float) -> None:
        """Pause the run if the state at t is due a remesh (and t is not its end)."""
        if t >= self.end:
            return
        self.remeshed = self.pde.remeshed(self.follower, self.pde.vector_of(field))
        if self.remeshed is not None:
            self.pause(t)


@threadpool_limits.wrap(limits=1, user_api="blas")  # (2.4x faster on 2 cores than two)
def solve_in_time(
    tip: TipInTime, start: np.ndarray, t_end: float, interval: float, tolerance: float = 1e-8,
    regulated: RegulatedTip | None = None, trackers=(), record: TipTracker | None = None,
    t_start: float | None = None, progress: bool = False,
    transport: DomeTransport | None = None, follower: GridFollower | None = None,
) -> tuple[np.ndarray, TipTracker]:  # fmt: skip
    """Evolve `tip` (with its calcium if `regulated`) from the state vector `start` (at 0,
    or at `t_start` for a resumed run) to `t_end` (s) by the implicit method of lines
    (BDF with the rates' Jacobian, one integrator through the run, or anew at each
    record with the `transport`; relative and absolute error `tolerance`; one BLAS
    thread: its dense LU factors are small), recording every `interval` s into `record`
    (default: a new :class:`TipTracker`; its `pde` is the one that runs) and any other
    py-pde `trackers` (which may end the run, or store it), with a progress bar if
    `progress`. The rates are the compiled kernel's (py-pde's numba backend; the Jacobian
    is the numpy reference's, differenced on a stack of states at once), or, with the
    `transport` re-solved on the moving dome at the records (:class:`DynamicTipPDE`),
    the numpy reference's, which read the R(s) the records set.

    With a `follower`, the run remeshes at the records (and where it resumes) where the
    grid has fallen behind the tip's features (:mod:`~pollenpde.physics.tip.remeshing`): it
    continues from that record on the new nodes, with a new integrator, and
    ``record.remeshes`` holds when.

    Returns:
        (the state vector at the end, the :class:`TipTracker`).

    Raises:
        RunInterrupted: after SIGINT, at the next frame (once the trackers have it).
    """
    check_positive("t_end", t_end)
    check_positive("interval", interval)
    resumed = None if t_start is None else (t_start, None)
    pde = DynamicTipPDE(tip, regulated, transport)
    tracker = record or TipTracker(pde, interrupts=frame_interrupts(interval, resumed))
    vector, time, timing = np.asarray(start, dtype=float), t_start or 0.0, dict[str, float]()
    # (a resumed run remeshes at its start where the unbroken one did, after that frame)
    remeshed = None if follower is None or t_start is None else pde.remeshed(follower, vector)
    while True:
        if remeshed is not None:
            pde, vector = remeshed
            tracker.remeshes.append(time)
        tracker.pde = pde
        pausing = []
        if follower is not None:
            last = t_end - 0.5 * interval  # (no remesh at the last record)
            pausing = [RemeshTracker(pde, follower, frame_interrupts(interval, resumed), last)]
        final, part = _solved(pde, vector, (time, t_end), [tracker, *trackers, *pausing],
                              interval, resumed, progress, tolerance)  # fmt: skip
        vector, time = pde.vector_of(final), part.pop("t_final")
        timing = {key: timing.get(key, 0) + value for key, value in part.items()}
        if not pausing or pausing[0].paused_at is None:
            tracker.timing = {**timing, "t_final": time}
            return vector, tracker
        remeshed, resumed = pausing[0].remeshed, (time, None)
        for each in [tracker, *trackers]:  # (paused at a record: each goes on after it)
            if isinstance(each.interrupt, ConstantInterrupts):
                each.interrupt = frame_interrupts(each.interrupt.dt, resumed)


def _solved(pde: DynamicTipPDE, vector, t_range, trackers, interval, resumed, progress,
            tolerance):  # fmt: skip
    """One call of the run of `pde` from the state `vector` over `t_range` (s)
    (:func:`solve_in_time`): (the final FieldCollection, the diagnostics)."""
    method = dict(method="BDF", jac=lambda _t, y: pde.flat_jacobian(y), rtol=tolerance,
                  atol=tolerance)  # fmt: skip
    if pde.transport is None:  # (rates that the records do not change: one BDF for the run)
        method.update(solver=UnbrokenImplicitSolver, t_bound=t_range[1], backend="numba")
    else:  # (R(s) set at each record: BDF anew from each)
        method.update(solver="scipy", backend="numpy")
    return solve_tracked(pde, pde.state_of(vector), t_range, trackers, interval, resumed,
                         progress, method)  # fmt: skip
