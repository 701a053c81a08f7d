"""The tip in time from part 6's steady tip (part 8): its spectrum, a run from a
perturbation, what becomes of it (steady, oscillating, departing, burst or arrest), and
its numbers (:func:`grow_tip`, :func:`growing_summary`).

Units: µm, s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from pde.solvers.scipy import ScipySolverError
from pde.trackers.base import FinishedSimulation, TrackerBase

from ...numerics.time_run import finish_storage, frame_interrupts
from ..wall.deposition import NoTipError
from .dome_transport import DomeTransport
from .dynamics import TipInTime, WallLaw, rightmost_first
from .dynamics_parameters import DynamicsParameters
from .regulator import RegulatedTip, Regulator, onset_phases
from .remeshing import GridFollower
from .solve import TipSolution
from .time_run import DynamicTipPDE, TipTracker, solve_in_time

#: A pole thinner than this part of its steady thickness has burst.
BURST_THICKNESS = 0.05
#: A growth rate below this part of the steady one has arrested.
ARREST_GROWTH = 0.05
#: Relative amplitude of v_g above which a run that crosses its mean 4 times oscillates.
OSCILLATION_AMPLITUDE = 1e-3
#: An oscillation whose swing of v_g falls below this part of its third quarter's over the
#: run's last quarter is dying out: damped, not a pulse the run sustains.
DAMPED_SWING = 0.5
#: A run whose v_g varies by less than this part over its last quarter (and does not
#: oscillate) has settled (under the secretion law perhaps at another v_g: its thickness
#: scale is neutral).
STEADY_GROWTH = 1e-3


class FateTracker(TrackerBase):
    """Ends a run whose pole has burst (τ₀ below :data:`BURST_THICKNESS` of the steady) or
    whose growth has arrested (v_g below :data:`ARREST_GROWTH` of the steady); `outcome`
    and `time` say which and when (None: neither). It reads the run's `record` (a
    :class:`~pollenpde.physics.tip.time_run.TipTracker` with the same interrupts, listed
    before it), so the tip is evaluated once a frame."""

    def __init__(self, record: TipTracker, thickness: float, growth_rate: float, interrupts):
        super().__init__(interrupts=interrupts)
        self.record, self.thickness, self.growth_rate = record, thickness, growth_rate  # µm, µm/s
        self.outcome: str | None = None
        self.time: float | None = None

    def handle(self, field, t: float) -> None:
        """Stop the run if the tip recorded at t has burst or arrested."""
        if self.record.pole_thickness[-1] < BURST_THICKNESS * self.thickness:
            self.outcome, self.time = "burst", float(t)
        elif self.record.growth_rate[-1] < ARREST_GROWTH * self.growth_rate:
            self.outcome, self.time = "arrest", float(t)
        else:
            return
        raise FinishedSimulation(f"the tip's {self.outcome} at t = {t:g} s")


@dataclass(frozen=True)
class SteadyTip:
    """Part 6's tip on the grid of the tip in time, and the run it starts
    (:func:`steady_tip_in_time`).

    Attributes:
        steady: The steady state vector (with c = 1 if regulated).
        tip: The tip in time whose steady state it is.
        regulated: Its regulator, or None.
        spectrum: The eigenvalues of the linearised rates at the steady state (1/s,
            rightmost first; the regulator's among them).
        leading_eigenvalue: The rightmost (1/s; the secretion law's neutral thickness
            scale left out).
        phases: The leading oscillation's phases at the steady state
            (:func:`~pollenpde.physics.tip.regulator.onset_phases`), or None.
        start: The perturbed state the run starts from.
        run: The PDE that runs (the tip as perturbed: a turgor step changes its law).
        pole_thickness: τ₀ of the steady state (µm).
        growth_rate: v_g of the steady state (µm/s).
    """

    steady: np.ndarray
    tip: TipInTime
    regulated: RegulatedTip | None
    spectrum: np.ndarray
    leading_eigenvalue: complex
    phases: dict | None
    start: np.ndarray
    run: DynamicTipPDE
    pole_thickness: float
    growth_rate: float


def steady_tip_in_time(
    solution: TipSolution, dynamics: DynamicsParameters, transport: DomeTransport | None = None
) -> SteadyTip:
    """Part 6's tip (`solution`, its wall the mechanics') on the grid of the tip in time,
    its spectrum, and the perturbed start of its run (as `dynamics` says, with its
    regulator if it has one). With ``deposition = "transport"``, the `transport` re-solved
    on the moving dome: the steady tip is then the one under the R(s) its own dome gets
    (:meth:`~pollenpde.physics.tip.dome_transport.DomeTransport.steady_state`), and the
    spectrum and the onset's phases count R's response to the dome.

    Raises:
        ValueError: for a tip the orthogonal step built (it has no mechanics to evolve),
            a regulator its law does not have, or a transport missing or not asked for.
    """
    if solution.mechanics is None:
        raise ValueError(
            "the tip in time evolves the wall's mechanics: set [tip] shape_builder = 'mechanics'"
        )
    if (transport is not None) != (dynamics.deposition == "transport"):
        raise ValueError(
            f"[dynamics] deposition = {dynamics.deposition!r} "
            f"{'needs' if transport is None else 'takes no'} transport re-solved on the dome"
        )
    shape = solution.mechanics
    delivery = solution.delivery
    grid = TipInTime(WallLaw.of(shape), delivery.deposition, delivery.wall_end, dynamics.nodes,
                     dynamics.pole_spacing, dynamics.balances)  # fmt: skip
    state, tip = grid.steady_state(grid.state_of(shape))
    if transport is not None:
        state, tip = transport.steady_state(tip, state)
    regulator = Regulator.of(dynamics)
    regulated, steady = None, state
    if regulator is not None:
        regulated, steady = RegulatedTip.at_steady(tip, state, regulator)
    jacobian = (regulated or tip).jacobian(steady)
    if transport is not None:
        jacobian[: len(state), : len(state)] += transport.coupling(tip, state)
    spectrum = rightmost_first(jacobian)
    leading = complex(spectrum[0]) if regulated else tip.leading_eigenvalue(state, jacobian)
    phases = onset_phases(regulated, steady, jacobian) if regulated and leading.imag else None
    start, run_tip, run_regulated = _perturbed(tip, regulated, steady, dynamics)
    if transport is not None:  # (the run's R(s) is re-solved: the steady tip keeps its own)
        run_tip = run_tip.with_law(run_tip.law)
        if run_regulated is not None:
            run_regulated = RegulatedTip(run_tip, run_regulated.regulator, run_regulated.reference)
    moving = tip.kinematics(state)
    return SteadyTip(steady, tip, regulated, spectrum, leading, phases, start,
                     DynamicTipPDE(run_tip, run_regulated, transport),
                     float(moving["thickness"][0]), moving["growth_rate"])  # fmt: skip


@dataclass(frozen=True)
class GrowingTip:
    """A run of the tip in time (:func:`grow_tip`).

    Attributes:
        setting: The steady tip it started from, perturbed (:class:`SteadyTip`).
        record: The :class:`~pollenpde.physics.tip.time_run.TipTracker` of the run.
        outcome: ``"steady"``, ``"oscillating"``, ``"damped"``, ``"departing"``, ``"burst"``,
            ``"arrest"`` or ``"no tip"``.
        outcome_time: When a burst, an arrest or a failed transport ended the run (s),
            else None.
    """

    setting: SteadyTip
    record: TipTracker
    outcome: str
    outcome_time: float | None = None

    @property
    def ending(self) -> tuple[str | None, float | None]:
        """(outcome, time) of a run that a burst, an arrest or a failed transport ended,
        else (None, None)."""
        return (self.outcome, self.outcome_time) if self.outcome_time is not None else (None, None)

    @classmethod
    def of_frames(cls, setting: SteadyTip, frames, ended: tuple = (None, None)) -> GrowingTip:
        """The run of `setting` recorded from stored `frames` (a py-pde storage of its
        states: all of a resumed run's, not only those since it resumed), its course
        judged on them unless it `ended` = (outcome, time) as a burst or an arrest."""
        record = TipTracker(setting.run)
        for time, field in frames.items():
            pde = record.pde.for_stored(field)
            if pde is not record.pde and record.times:  # (remeshed after the last record)
                record.remeshes.append(record.times[-1])
            record.pde = pde
            record.handle(field, time)
        outcome = ended[0] or _course(record, setting.growth_rate)
        return cls(setting, record, outcome, ended[1])


def grow_tip(
    setting: SteadyTip, dynamics: DynamicsParameters, trackers=(), start=None,
    progress: bool = False, storage=None,
) -> GrowingTip:  # fmt: skip
    """Run the tip in time of `setting` to `dynamics`' t_end, recorded by py-pde
    `trackers` too, and into the py-pde `storage` with each frame's nodes
    (:meth:`~pollenpde.physics.tip.time_run.DynamicTipPDE.stored`), from its perturbed
    start or from the stored frame `start` = (t, state) of a resumed run (on that frame's
    nodes). It remeshes where its features leave the grid behind
    (:mod:`~pollenpde.physics.tip.remeshing`, ``remesh_tolerance``). A burst or an
    arrest ends the run as its outcome (:class:`FateTracker`), and so does a dome that
    the re-solved transport cannot serve (``"no tip"``: jammed, or outgrowing the
    modelled tube).

    Raises:
        RunInterrupted: after SIGINT, at the next frame.
    """
    pde = setting.run if start is None else setting.run.for_stored(start[1])
    t_start = None if start is None else float(start[0])
    begin = setting.start if start is None else pde.vector_of(start[1])
    record = TipTracker(pde, interrupts=frame_interrupts(dynamics.interval, start))
    fate = FateTracker(record, setting.pole_thickness, setting.growth_rate,
                       frame_interrupts(dynamics.interval, start))  # fmt: skip
    if storage is not None:
        stored = storage.tracker(frame_interrupts(dynamics.interval, start),
                                 transformation=record.stored)  # fmt: skip
        trackers = [*trackers, stored]
    if t_start is not None:  # (the stored frame it resumes from, recorded again)
        record.handle(start[1], t_start)
    if t_start is None or t_start < dynamics.t_end - 0.5 * dynamics.interval:
        try:
            solve_in_time(pde.tip, begin, dynamics.t_end, dynamics.interval,
                          dynamics.tolerance, pde.regulated, [fate, *trackers], record,
                          t_start, progress, pde.transport,
                          _follower(setting, dynamics))  # fmt: skip
        except ScipySolverError:  # the steps shrank to nothing between two records: it ran away
            finish_storage(trackers)  # (an outcome: a resumed run would run away again)
            thinner = record.pole_thickness[-1] < setting.pole_thickness
            fate.outcome, fate.time = ("burst" if thinner else "arrest"), record.times[-1]
        except NoTipError:  # (the record at which it failed is not stored)
            finish_storage(trackers)
            fate.outcome, fate.time = "no tip", record.failed_at
    else:  # (resumed at its end)
        finish_storage(trackers)
    outcome = fate.outcome or _course(record, setting.growth_rate)
    return GrowingTip(setting, record, outcome, fate.time)


def _follower(setting: SteadyTip, dynamics: DynamicsParameters) -> GridFollower | None:
    """The grid that follows the run's tip from its steady one (``remesh_tolerance`` > 0),
    or None: the run keeps its nodes."""
    if dynamics.remesh_tolerance == 0:
        return None
    wall = setting.steady[:-1] if setting.regulated else setting.steady
    return GridFollower(setting.tip, wall, dynamics.remesh_tolerance)


def _perturbed(tip: TipInTime, regulated, steady: np.ndarray, dynamics: DynamicsParameters):
    """(the start, the tip and the regulated tip that run) of `dynamics`' perturbation."""
    size, start = dynamics.perturbation_size, steady.copy()
    if dynamics.perturbation == "exocytosis-pulse":  # τ + size × R × interval
        count = tip.nodes  # (τ follows φ's N entries)
        start[count : 2 * count + 1] += size * tip.deposition * dynamics.interval
    elif dynamics.perturbation == "calcium-step":
        start[-1] += size
    elif dynamics.perturbation == "turgor-step":
        law = dataclasses.replace(tip.law, pressure=tip.law.pressure * (1 + size))
        tip = tip.with_law(law)
        if regulated is not None:
            regulated = RegulatedTip(tip, regulated.regulator, regulated.reference)
    return start, tip, regulated


def _course(record, growth_rate: float) -> str:
    """What a run that neither burst nor arrested did: oscillate (v_g crosses its mean
    over the run's second half 4 times or more, by more than
    :data:`OSCILLATION_AMPLITUDE` of the steady v_g), and keep oscillating or die out
    (``"damped"``: its swing over the last quarter below :data:`DAMPED_SWING` of the
    third's), settle (v_g varies by less than :data:`STEADY_GROWTH` over the last
    quarter), or depart. `record` has the records' ``growth_rate`` (µm/s)."""
    rates = np.array(record.growth_rate) / growth_rate
    half, quarter = len(rates) // 2, 3 * len(rates) // 4
    second, third, last = rates[half:], rates[half:quarter], rates[quarter:]
    crossings = np.count_nonzero(np.diff(np.sign(second - second.mean())))
    if crossings >= 4 and np.ptp(second) > OSCILLATION_AMPLITUDE:
        return "damped" if np.ptp(last) < DAMPED_SWING * np.ptp(third) else "oscillating"
    return "steady" if np.ptp(last) < STEADY_GROWTH * np.abs(last).max() else "departing"


def growing_summary(growing: GrowingTip, dynamics: DynamicsParameters) -> tuple[dict, dict]:
    """The numbers of a run of the tip in time, with units (the keys of the dynamic-tip
    issue; every parameter is in the run's definition, beside them in the summary)."""
    record, leading = growing.record, growing.setting.leading_eigenvalue
    fresh = growing.setting.tip.law.fresh
    times, rates = np.array(record.times), np.array(record.growth_rate)
    radius = float(record.radius[0])
    period = _period(times, rates) if growing.outcome == "oscillating" else None
    mean = (
        float(np.trapezoid(rates, times) / (times[-1] - times[0])) if len(times) > 1 else rates[0]
    )
    phases = _run_lags(record, period) if period else growing.setting.phases or {}
    values = {
        "outcome": growing.outcome,
        "outcome_time_s": growing.outcome_time,
        "oscillating": growing.outcome == "oscillating",
        "period_s": period,
        "mean_growth_rate_per_min": 60 * mean,
        "growth_ratio_max_min": float(rates.max() / rates.min()) if rates.min() > 0 else None,
        "advance_per_cycle_um": None if period is None else mean * period,
        "advance_per_cycle_over_radius": None if period is None else mean * period / radius,
        "calcium_lag_s": phases.get("calcium"),
        "pole_thickness_lead_s": None if not phases else -phases["pole_thickness"],
        "leading_eigenvalue_real": leading.real,
        "leading_eigenvalue_imag": abs(leading.imag),
        "hopf_period_s": 2 * np.pi / abs(leading.imag) if leading.imag else None,
        "wall_budget_error": record.budget_error(),
        "fresh_budget_error": record.budget_error(fresh=True) if fresh else None,
        "remeshes": len(record.remeshes),
        "hardening_rate": growing.setting.tip.law.hardening_rate or None,
        "regulator": dynamics.regulator,
        "deposition": dynamics.deposition,
        "perturbation": dynamics.perturbation,
        "time_compilation": record.timing.get("compilation"),
        "time_stepping": record.timing.get("stepping"),
    }
    units = {
        "outcome": "steady, oscillating, damped (an oscillation dying out), departing, "
        "burst, arrest or no tip",
        "outcome_time_s": "s (when a burst, an arrest or a failed transport ended the run)",
        "oscillating": "v_g crosses its mean ≥ 4 times in the run's second half, its swing "
        "not halving from the third quarter to the last",
        "period_s": "s (the peak of v_g's periodogram over the run's second half)",
        "mean_growth_rate_per_min": "µm/min (v̄ over the run)",
        "growth_ratio_max_min": "max v_g / min v_g",
        "advance_per_cycle_um": "µm (λ = v̄ T)",
        "advance_per_cycle_over_radius": "λ / a",
        "calcium_lag_s": "s (> 0: calcium behind growth; of the run if it oscillates, else "
        "of the leading pair's eigenvector)",
        "pole_thickness_lead_s": "s (> 0: the pole's thickness ahead of growth; as the calcium's)",
        "leading_eigenvalue_real": "1/s (the steady tip's rightmost)",
        "leading_eigenvalue_imag": "1/s",
        "hopf_period_s": "s (2π/Im λ₁, where λ₁ is complex)",
        "wall_budget_error": "max over the records of |d/dt ∫τ dA − ∫R dA + the cut's "
        "outflow| / ∫R dA (differenced balances: the grid's error; the rings' finite "
        "volumes, balances = 'conservative': round-off)",
        "fresh_budget_error": "the same of the fresh material ∫m dA, its hardening a sink",
        "remeshes": "records at which the run moved its nodes to follow the tip "
        "([dynamics] remesh_tolerance; 0 never does)",
        "hardening_rate": "1/s (k of the fresh law)",
        "regulator": "[dynamics] regulator (its parameters: the definition's)",
        "deposition": "[dynamics] deposition: carried with the pole, or the transport "
        "re-solved on the dome at every record",
        "perturbation": "[dynamics] perturbation (its size: the definition's)",
        "time_compilation": "s (the rates' wrapper compiled by numba; this run's part)",
        "time_stepping": "s (the implicit steps; this run's part)",
    }
    return values, units


def _period(times: np.ndarray, rates: np.ndarray) -> float | None:
    """The period (s) of v_g's strongest oscillation over the run's second half: the peak
    of its periodogram (the records are evenly spaced; zero-padded :data:`PADDING` times,
    the peak refined by a parabola through its three bins), or None for a run too short
    to hold two periods of it."""
    half = len(times) // 2
    values = rates[half:] - rates[half:].mean()
    step = float(np.median(np.diff(times)))
    size = PADDING * len(values)
    power = np.abs(np.fft.rfft(values, size)) ** 2
    peak = 1 + int(np.argmax(power[1:-1]))
    period = size * step / (peak + _vertex(*np.log(power[peak - 1 : peak + 2] + 1e-300)))
    return float(period) if 2 * period <= times[-1] - times[half] else None


def _run_lags(record: TipTracker, period: float) -> dict:
    """The lags (s) behind v_g of the calcium (if regulated) and of the pole's thickness
    over an oscillating run's second half (:func:`_lag`), as
    :func:`~pollenpde.physics.tip.regulator.onset_phases` names them."""
    times, rates = np.array(record.times), np.array(record.growth_rate)
    lags = {"pole_thickness": _lag(times, rates, np.array(record.pole_thickness), period)}
    if record.calcium:
        lags["calcium"] = _lag(times, rates, np.array(record.calcium), period)
    return lags


def _lag(times: np.ndarray, reference: np.ndarray, other: np.ndarray, period: float) -> float:
    """How long `other` lags `reference` (s; < 0: it leads) over the second half of the
    evenly spaced `times`: the peak of their cross-correlation within half a `period`,
    refined by a parabola through its three samples."""
    half = len(times) // 2
    a, b = reference[half:] - reference[half:].mean(), other[half:] - other[half:].mean()
    step = float(np.median(np.diff(times)))
    reach = max(1, int(0.5 * period / step))
    shifts = range(-reach, reach + 1)
    size = len(a)
    correlation = np.array([
        np.dot(a[max(0, -k) : size - max(0, k)], b[max(0, k) : size - max(0, -k)])
        for k in shifts
    ])  # fmt: skip
    peak = int(np.clip(np.argmax(correlation), 1, len(shifts) - 2))
    return float((shifts[peak] + _vertex(*correlation[peak - 1 : peak + 2])) * step)


def _vertex(low: float, middle: float, high: float) -> float:
    """Where the parabola through three equally spaced samples, the middle one the
    largest, peaks, in samples from the middle (0 where they make no peak)."""
    curvature = low - 2 * middle + high
    return 0.5 * (low - high) / curvature if curvature < 0 else 0.0


#: Zero-padding of v_g's periodogram (:func:`_period`).
PADDING = 16
