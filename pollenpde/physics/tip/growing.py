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

from .dynamics import TipInTime, WallLaw
from .dynamics_parameters import DynamicsParameters
from .regulator import RegulatedTip, Regulator, onset_phases
from .solve import TipSolution
from .time_run import DynamicTipPDE, TipTracker, solve_in_time

#: A pole thinner than this part of its steady thickness has burst.
BURST_THICKNESS = 0.05
#: A growth rate below this part of the steady one has arrested.
ARREST_GROWTH = 0.05
#: Relative amplitude of v_g above which a run that crosses its mean 4 times oscillates.
OSCILLATION_AMPLITUDE = 1e-3
#: A run whose v_g varies by less than this part over its last quarter (and does not
#: oscillate) has settled (under the secretion law perhaps at another v_g: its thickness
#: scale is neutral).
STEADY_GROWTH = 1e-3


class FateTracker(TrackerBase):
    """Ends a run whose pole has burst (τ₀ below :data:`BURST_THICKNESS` of the steady) or
    whose growth has arrested (v_g below :data:`ARREST_GROWTH` of the steady); `outcome`
    and `time` say which and when (None: neither)."""

    def __init__(self, pde: DynamicTipPDE, thickness: float, growth_rate: float, interrupts):
        super().__init__(interrupts=interrupts)
        self.pde, self.thickness, self.growth_rate = pde, thickness, growth_rate  # (µm, µm/s)
        self.outcome: str | None = None
        self.time: float | None = None

    def handle(self, field, t: float) -> None:
        """Stop the run if the tip of `field` has burst or arrested."""
        tip, wall = self.pde.wall(self.pde.vector_of(field))
        moving = tip.kinematics(wall)
        if moving["thickness"][0] < BURST_THICKNESS * self.thickness:
            self.outcome, self.time = "burst", float(t)
        elif moving["growth_rate"] < ARREST_GROWTH * self.growth_rate:
            self.outcome, self.time = "arrest", float(t)
        else:
            return
        raise FinishedSimulation(f"the tip's {self.outcome} at t = {t:g} s")


@dataclass(frozen=True)
class GrowingTip:
    """A run of the tip in time (:func:`grow_tip`).

    Attributes:
        steady: The steady state vector (with c = 1 if regulated).
        tip: The tip in time whose steady state it is.
        regulated: Its regulator, or None.
        leading_eigenvalue: The rightmost eigenvalue at the steady state (1/s; the
            secretion law's neutral thickness scale left out).
        record: The :class:`~pollenpde.physics.tip.time_run.TipTracker` of the run.
        outcome: ``"steady"``, ``"oscillating"``, ``"departing"``, ``"burst"`` or
            ``"arrest"``.
        outcome_time: When a burst or an arrest ended the run (s), else None.
        phases: The leading oscillation's phases at the steady state
            (:func:`~pollenpde.physics.tip.regulator.onset_phases`), or None.
    """

    steady: np.ndarray
    tip: TipInTime
    regulated: RegulatedTip | None
    leading_eigenvalue: complex
    record: TipTracker
    outcome: str
    outcome_time: float | None
    phases: dict | None


def grow_tip(solution: TipSolution, dynamics: DynamicsParameters) -> GrowingTip:
    """Part 6's tip (`solution`, its wall the mechanics') in time, perturbed as `dynamics`
    says, with its regulator if it has one.

    Raises:
        ValueError: for a tip the orthogonal step built (it has no mechanics to evolve),
            or a regulator its law does not have.
    """
    if solution.mechanics is None:
        raise ValueError(
            "the tip in time evolves the wall's mechanics: set [tip] shape_builder = 'mechanics'"
        )
    shape = solution.mechanics
    delivery = solution.delivery
    grid = TipInTime(WallLaw.of(shape), delivery.deposition, delivery.wall_end, dynamics.nodes)
    state, tip = grid.steady_state(grid.state_of(shape))
    regulator = Regulator.of(dynamics)
    regulated, steady = None, state
    if regulator is not None:
        regulated, steady = RegulatedTip.at_steady(tip, state, regulator)
    leading = regulated.leading_eigenvalue(steady) if regulated else tip.leading_eigenvalue(state)
    phases = onset_phases(regulated, steady) if regulated and leading.imag else None
    start, run_tip, run_regulated = _perturbed(tip, regulated, steady, dynamics)
    moving = tip.kinematics(state)
    pde = DynamicTipPDE(run_tip, run_regulated)
    pole, growth = float(moving["thickness"][0]), moving["growth_rate"]
    fate = FateTracker(pde, pole, growth, dynamics.interval)
    record = TipTracker(pde, interrupts=dynamics.interval)
    try:
        solve_in_time(run_tip, start, dynamics.t_end, dynamics.interval, dynamics.tolerance,
                      run_regulated, [fate], record)  # fmt: skip
    except ScipySolverError:  # the steps shrank to nothing between two records: it ran away
        thinner = record.pole_thickness[-1] < pole
        fate.outcome, fate.time = ("burst" if thinner else "arrest"), record.times[-1]
    outcome = fate.outcome or _course(record, growth)
    return GrowingTip(steady, tip, regulated, leading, record, outcome, fate.time, phases)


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


def _course(record: TipTracker, growth_rate: float) -> str:
    """What a run that neither burst nor arrested did: oscillate (v_g crosses its mean
    over the run's second half 4 times or more, by more than
    :data:`OSCILLATION_AMPLITUDE` of the steady v_g), settle (v_g varies by less than
    :data:`STEADY_GROWTH` over the last quarter), or depart."""
    rates = np.array(record.growth_rate) / growth_rate
    second, last = rates[len(rates) // 2 :], rates[3 * len(rates) // 4 :]
    crossings = np.count_nonzero(np.diff(np.sign(second - second.mean())))
    if crossings >= 4 and np.ptp(second) > OSCILLATION_AMPLITUDE:
        return "oscillating"
    return "steady" if np.ptp(last) < STEADY_GROWTH * np.abs(last).max() else "departing"


def growing_summary(growing: GrowingTip, dynamics: DynamicsParameters) -> tuple[dict, dict]:
    """The numbers of a run of the tip in time, with units (the keys of the dynamic-tip
    issue; every parameter is in the run's definition, beside them in the summary)."""
    record, leading = growing.record, growing.leading_eigenvalue
    times, rates = np.array(record.times), np.array(record.growth_rate)
    radius = float(record.radius[0])
    period = _period(times, rates) if growing.outcome == "oscillating" else None
    mean = (
        float(np.trapezoid(rates, times) / (times[-1] - times[0])) if len(times) > 1 else rates[0]
    )
    phases = growing.phases or {}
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
        "hardening_rate": growing.tip.law.hardening_rate or None,
        "regulator": dynamics.regulator,
        "perturbation": dynamics.perturbation,
    }
    units = {
        "outcome": "steady, oscillating, departing, burst or arrest",
        "outcome_time_s": "s (when a burst or an arrest ended the run)",
        "oscillating": "v_g crosses its mean ≥ 4 times in the run's second half",
        "period_s": "s (from v_g's crossings of its mean)",
        "mean_growth_rate_per_min": "µm/min (v̄ over the run)",
        "growth_ratio_max_min": "max v_g / min v_g",
        "advance_per_cycle_um": "µm (λ = v̄ T)",
        "advance_per_cycle_over_radius": "λ / a",
        "calcium_lag_s": "s (> 0: calcium behind growth; the leading pair's eigenvector)",
        "pole_thickness_lead_s": "s (> 0: the pole's thickness ahead of growth)",
        "leading_eigenvalue_real": "1/s (the steady tip's rightmost)",
        "leading_eigenvalue_imag": "1/s",
        "hopf_period_s": "s (2π/Im λ₁, where λ₁ is complex)",
        "hardening_rate": "1/s (k of the fresh law)",
        "regulator": "[dynamics] regulator (its parameters: the definition's)",
        "perturbation": "[dynamics] perturbation (its size: the definition's)",
    }
    return values, units


def _period(times: np.ndarray, rates: np.ndarray) -> float | None:
    """Twice the mean time between v_g's crossings of its mean over the second half."""
    half = len(times) // 2
    t, v = times[half:], rates[half:] - rates[half:].mean()
    turns = np.flatnonzero(np.diff(np.sign(v)))
    if len(turns) < 2:
        return None
    crossings = t[turns] - v[turns] * np.diff(t)[turns] / np.diff(v)[turns]
    return float(2 * np.mean(np.diff(crossings)))
