r"""A lumped apical calcium that regulates the tip in time (MODEL.md part 8; Kroeger,
Geitmann & Grant 2008): growth opens stretch-activated channels, and calcium hardens the
wall or sets the exocytosis.

With c = C/K_C the calcium in units of its half-saturation, and the influx J₀ = 0,

.. math::
    \frac{dc}{dt} = \frac{2\,S\!\left((\dot\epsilon_A/\dot\epsilon^* - 1)/\delta\right)
        - c}{\tau_C}, \qquad S(x) = \frac{1}{1 + e^{-x}},

so that at the steady tip's areal strain rate of the pole, ε̇_A = ε̇*, the calcium is
c* = 1 = K_C (where its effect is most sensitive). Its effect is

.. math::
    h(c) = \frac{1 + \chi\,c/(1 + c)}{1 + \chi/2}, \qquad h(1) = 1:

under ``"calcium-hardening"`` the fresh law's k = k₀ h(c) (calcium cross-links the
de-esterified pectin), under ``"calcium-exocytosis"`` the deposition R(s) h(c). The
steady tip of part 6 is then the regulated one's, with c = 1, and the regulator acts on
its perturbations only: its gain is χ/δ.

Units: s; c is dimensionless.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import linalg

from ...core.checks import check_choice, check_positive
from .compiled_dynamics import calcium_effect, calcium_rate
from .dynamics import TipInTime, differenced, rightmost_first
from .dynamics_parameters import REGULATORS, DynamicsParameters


@dataclass(frozen=True)
class Regulator:
    """The calcium regulator (module docstring).

    Attributes:
        kind: One of :data:`REGULATORS`.
        gain: χ, the largest relative change of k (or of R) that calcium makes; > −1.
        relaxation_time: τ_C in s (4–11 s: the lag of intracellular calcium behind growth,
            Messerli et al. 2000; the influx lags by ≈ 11 s).
        switch_width: δ, the width of the channels' switch as a part of ε̇*.
    """

    kind: str = "calcium-hardening"
    gain: float = 3.0
    relaxation_time: float = 7.0
    switch_width: float = 0.1

    def __post_init__(self):
        check_choice("kind", self.kind, REGULATORS)
        check_positive("relaxation_time", self.relaxation_time)
        check_positive("switch_width", self.switch_width)
        if not self.gain > -1:
            raise ValueError(f"gain must be > -1 (k or R stays positive), got {self.gain}")

    @classmethod
    def of(cls, dynamics: DynamicsParameters) -> Regulator | None:
        """The regulator that ``[dynamics]`` sets, or None."""
        if dynamics.regulator == "none":
            return None
        return cls(dynamics.regulator, dynamics.gain, dynamics.relaxation_time,
                   dynamics.switch_width)  # fmt: skip

    def effect(self, calcium):
        """h(c): the factor on k or on R, 1 at c = 1 (of a number or an array)."""
        return calcium_effect.py_func(calcium, self.gain)

    def calcium_rate(self, calcium, strain_rate, reference: float):
        """dc/dt in 1/s at the pole's areal strain rate `strain_rate` (1/s), the steady
        tip's being `reference` (numbers, or arrays of one per state)."""
        return calcium_rate.py_func(
            calcium, strain_rate, reference, self.switch_width, self.relaxation_time
        )


class RegulatedTip:
    """The tip in time with its calcium: the state is the wall's (:class:`TipInTime`) and
    then c.

    Args:
        tip: The tip in time.
        regulator: The calcium regulator (``"calcium-hardening"`` needs the fresh law).
        reference_strain_rate: ε̇*, the steady tip's areal strain rate at the pole (1/s).
    """

    def __init__(self, tip: TipInTime, regulator: Regulator, reference_strain_rate: float):
        if regulator.kind == "none":
            raise ValueError("a regulated tip needs a regulator: kind = 'none' is the tip itself")
        if regulator.kind == "calcium-hardening" and not tip.law.fresh:
            raise ValueError(
                "calcium-hardening changes the fresh law's hardening rate k: the secretion "
                "law has none (use calcium-exocytosis, or the fresh law)"
            )
        self.tip, self.regulator = tip, regulator
        self.reference = check_positive("reference_strain_rate", reference_strain_rate)

    @classmethod
    def at_steady(cls, tip: TipInTime, state: np.ndarray, regulator: Regulator):
        """(the regulated tip whose steady state is the steady `state` of `tip`, with c = 1,
        and that state)."""
        moving = tip.kinematics(state)
        areal = moving["meridional_strain_rate"][0] + moving["hoop_strain_rate"][0]
        return cls(tip, regulator, float(areal)), np.append(state, 1.0)

    def wall(self, calcium) -> TipInTime:
        """The tip in time at the calcium `calcium`: its k or its R scaled by h(c) (at each
        calcium of an array, for a stack of states)."""
        factor, tip = self.regulator.effect(calcium), self.tip
        if np.ndim(factor):
            factor = factor[..., None]  # (one factor per state of the stack)
        if self.regulator.kind == "calcium-hardening":
            hardening = tip.law.hardening_rate * factor
            return tip.with_law(dataclasses.replace(tip.law, hardening_rate=hardening))
        scaled = tip.with_law(tip.law)
        scaled.deposition = tip.deposition * factor
        return scaled

    def rates(self, state: np.ndarray) -> np.ndarray:
        """d(wall state, c)/dt, of a state or of each of a stack."""
        calcium = state[..., -1]
        wall = self.wall(calcium)
        moving = wall.kinematics(state[..., :-1])
        areal = moving["meridional_strain_rate"][..., 0] + moving["hoop_strain_rate"][..., 0]
        rate = self.regulator.calcium_rate(calcium, areal, self.reference)
        return np.concatenate([wall.rates_of(moving), np.asarray(rate)[..., None]], axis=-1)

    def jacobian(self, state: np.ndarray) -> np.ndarray:
        """∂(rates)/∂(state) by forward differences (dense, 1/s)."""
        return differenced(self.rates, state, stacked=True)

    def spectrum(self, state: np.ndarray) -> np.ndarray:
        """The eigenvalues (1/s) of the linearised rates at `state`, rightmost first."""
        return rightmost_first(self.jacobian(state))

    def leading_eigenvalue(self, state: np.ndarray) -> complex:
        """The rightmost eigenvalue (1/s) of the linearised rates at `state`."""
        return complex(self.spectrum(state)[0])


def stability_map(
    tip: TipInTime, state: np.ndarray, regulator: Regulator, gains, relaxation_times
) -> np.ndarray:
    """The rightmost eigenvalue (1/s) of the regulated steady tip (:class:`RegulatedTip`
    at the steady `state` of `tip`) at each τ_C of `relaxation_times` (rows) and χ of
    `gains` (columns): where a complex pair crosses the axis lies a Hopf point."""
    values = np.empty((len(relaxation_times), len(gains)), dtype=complex)
    for i, time in enumerate(relaxation_times):
        for j, gain in enumerate(gains):
            setting = dataclasses.replace(regulator, gain=gain, relaxation_time=time)
            regulated, start = RegulatedTip.at_steady(tip, state, setting)
            values[i, j] = regulated.leading_eigenvalue(start)
    return values


def hopf_point(
    tip: TipInTime, state: np.ndarray, regulator: Regulator, low: float, high: float,
    bisections: int = 30, along: str = "relaxation_time",
) -> tuple[float, complex]:  # fmt: skip
    """The value of the regulator's parameter `along` (``"relaxation_time"``, τ_C in s, or
    ``"gain"``, χ) between `low` and `high` at which the regulated steady tip's rightmost
    eigenvalue crosses the imaginary axis, by bisection, and that eigenvalue (its
    2π/Im λ the period at onset).

    Raises:
        ValueError: if the rightmost eigenvalue's real part has one sign at both ends, or
            is real where it crosses (no Hopf point: a real eigenvalue crosses).
    """
    name = {"relaxation_time": "τ_C", "gain": "χ"}[along]

    def leading(value):
        setting = dataclasses.replace(regulator, **{along: value})
        regulated, start = RegulatedTip.at_steady(tip, state, setting)
        return regulated.leading_eigenvalue(start)

    below, above = leading(low), leading(high)
    if (below.real < 0) == (above.real < 0):
        raise ValueError(
            f"the rightmost eigenvalue's real part has one sign from {name} = {low:g} "
            f"({below.real:.3g} 1/s) to {high:g} ({above.real:.3g} 1/s): no crossing"
        )
    for _ in range(bisections):
        middle = 0.5 * (low + high)
        value = leading(middle)
        if (value.real < 0) == (below.real < 0):
            low, below = middle, value
        else:
            high, above = middle, value
    crossing = above if abs(above.real) < abs(below.real) else below
    if crossing.imag == 0:
        raise ValueError(
            f"a real eigenvalue crosses the axis at {name} = {high:.4g}: no Hopf point"
        )
    return 0.5 * (low + high), crossing


def onset_phases(
    regulated: RegulatedTip, state: np.ndarray, jacobian: np.ndarray | None = None
) -> dict:
    """The phases of the regulated tip's leading oscillation at `state` (its steady state
    near a Hopf point): of its eigenvector, each quantity q = Re(q̂ e^{iωt}) lags the growth
    rate by Δt = −arg(q̂/v̂_g)/ω, taken in (−T/2, T/2]. The oscillation is that of the
    rates' `jacobian` at `state` (default: the regulated tip's own; with the transport
    re-solved on the dome, the one that counts R's response to it).

    Returns:
        dict with ``period`` (2π/ω, s), ``growth_rate_of_eigenvalue`` (Re λ, 1/s), and the
        lags behind v_g (s) of ``calcium``, of the pole's ``areal_strain_rate`` and of its
        ``pole_thickness`` (a negative lag leads).

    Raises:
        ValueError: if the leading eigenvalue is real (no oscillation).
    """
    values, vectors = linalg.eig(regulated.jacobian(state) if jacobian is None else jacobian)
    lead = int(np.argmax(values.real))
    value, vector = values[lead], vectors[:, lead]
    if value.imag == 0:
        raise ValueError(f"the leading eigenvalue {value.real:.3g} 1/s is real: no oscillation")
    omega = abs(value.imag)
    vector = vector if value.imag > 0 else vector.conj()  # (the e^{+iωt} branch)

    def along(quantity):  # the complex amplitude of a scalar of the state along the mode
        step = 1e-6 / np.abs(vector).max() * np.abs(state).max()
        return (quantity(state + step * vector.real) - quantity(state)) / step + 1j * (
            quantity(state + step * vector.imag) - quantity(state)
        ) / step

    def pole_areal(x):
        moving = regulated.wall(x[-1]).kinematics(x[:-1])
        return moving["meridional_strain_rate"][0] + moving["hoop_strain_rate"][0]

    growth = along(lambda x: regulated.wall(x[-1]).kinematics(x[:-1])["growth_rate"])
    tau_index = regulated.tip.nodes  # (τ at the pole follows φ's N entries)
    amplitudes = {
        "calcium": vector[-1], "areal_strain_rate": along(pole_areal),
        "pole_thickness": vector[tau_index],
    }  # fmt: skip
    period = 2 * np.pi / omega
    lags = {
        name: float((-np.angle(amplitude / growth) / omega + period / 2) % period - period / 2)
        for name, amplitude in amplitudes.items()
    }
    return dict(period=period, growth_rate_of_eigenvalue=float(value.real), **lags)
