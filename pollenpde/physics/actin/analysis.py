r"""What an actin run shows: the mean orientation Θ̄(x), its fits, the fringe time t_i.

Θ̄(x) is the argument of the first circular moment of N over Θ
(:func:`mean_orientation`); SI eq. 22 is the line Θ = −πx/L − π/2 fitted to it
(:func:`fit_orientation_line`). The fringe time t_i is the steepest rise of
∫∫N after the binding transient (:func:`detect_fringe_time`).
:func:`run_summary` gives the numbers of a recorded run. Lengths and times
in the SI's model units, angles in rad.
"""

from __future__ import annotations

import contextlib
import warnings
from dataclasses import dataclass

import numpy as np
from pde import FieldCollection
from scipy import special

from ...core.checks import check_positive
from ..constants import SI_FRINGE_STEPS
from .model import wrap_angle
from .parameters import ActinParameters


def _network_data(state) -> np.ndarray:
    return state[0].data if isinstance(state, FieldCollection) else np.asarray(state)


def mean_orientation(state, grid=None) -> np.ndarray:
    r"""Mean orientation Θ̄(x) of the network, in rad, unwrapped along x.

    The circular mean :math:`\arg \int N e^{i\Theta} d\Theta` at each x (the
    SI's :math:`(1/C)\int \Theta N d\Theta` ignores periodicity), unwrapped so
    that neighbouring values differ by less than π.

    Args:
        state: The actin state, or the array N(x, Θ) together with `grid`.
        grid: The grid when `state` is an array.
    """
    grid = state.grid if grid is None else grid
    theta = grid.axes_coords[1]
    moment = _network_data(state) @ np.exp(1j * theta)
    return np.unwrap(np.angle(moment))


def nematic_order(state, grid=None) -> float:
    r"""Nematic order ∣⟨e^{2iΘ}⟩∣ of the network, weighted by N (0 to 1)."""
    grid = state.grid if grid is None else grid
    network = _network_data(state)
    theta = grid.axes_coords[1]
    return float(abs(np.sum(network * np.exp(2j * theta))) / np.sum(network))


def network_fraction(state) -> float:
    """Fraction ∫∫N / ∫∫(N + F) of filaments bound to the network."""
    total_n, total_f = state[0].integral, state[1].integral
    return float(total_n / (total_n + total_f))


def density_profile(state) -> np.ndarray:
    """Network density ∫N dΘ at each x (filaments per length)."""
    dtheta = state.grid.discretization[1]
    return state[0].data.sum(axis=1) * dtheta


@dataclass(frozen=True)
class LineFit:
    """Least-squares line Θ̄(x) = slope x + intercept, with its R²."""

    slope: float
    intercept: float
    r_squared: float

    def __call__(self, x):
        return self.slope * np.asarray(x) + self.intercept


def fit_orientation_line(x, theta, weights=None) -> LineFit:
    """Fit Θ̄(x) = slope x + intercept by least squares (compare SI eq. 22).

    Args:
        x, theta: Positions and mean orientations (rad).
        weights: Optional weight of each position, e.g. the network density
            ∫N dΘ there (:func:`density_profile`), so that positions holding
            almost no network count for little; None weighs them equally.

    Returns:
        :class:`LineFit` with slope (rad per length), intercept (rad) and the
        (weighted) R².
    """
    x, theta = np.asarray(x, dtype=float), np.asarray(theta, dtype=float)
    weights = np.ones_like(x) if weights is None else np.asarray(weights, dtype=float)
    slope, intercept = np.polyfit(x, theta, 1, w=np.sqrt(weights))
    r_squared = _r_squared(theta, slope * x + intercept, weights)
    return LineFit(float(slope), float(intercept), r_squared)


def _r_squared(data, model, weights=None) -> float:
    """Coefficient of determination 1 − Σw(data − model)² / Σw(data − mean_w)²."""
    weights = np.ones_like(data) if weights is None else weights
    mean = np.sum(weights * data) / np.sum(weights)
    total = np.sum(weights * (data - mean) ** 2)
    return float(1 - np.sum(weights * (data - model) ** 2) / total) if total > 0 else 0.0


@dataclass(frozen=True)
class SigmoidFit:
    """Θ̄(x) = start + turn / (1 + exp(−(x − center)/width)), with its R²."""

    start: float
    turn: float
    center: float
    width: float
    r_squared: float

    def __call__(self, x):
        return self.start + self.turn * special.expit((np.asarray(x) - self.center) / self.width)


def fit_orientation_sigmoid(x, theta) -> SigmoidFit:
    """Fit a sigmoid to Θ̄(x) (the SI's alternative to eq. 22)."""
    from scipy.optimize import OptimizeWarning, curve_fit

    x, theta = np.asarray(x, dtype=float), np.asarray(theta, dtype=float)

    def model(x, start, turn, center, width):
        return start + turn * special.expit((x - center) / width)

    span = x[-1] - x[0]
    guess = (theta[0], theta[-1] - theta[0], x[0] + span / 2, span / 10)
    with warnings.catch_warnings():  # a step gives no covariance; we use none
        warnings.simplefilter("ignore", OptimizeWarning)
        params, _ = curve_fit(model, x, theta, p0=guess, maxfev=20_000)
    start, turn, center, width = (float(p) for p in params)
    return SigmoidFit(start, turn, center, abs(width), _r_squared(theta, model(x, *params)))


@dataclass(frozen=True)
class FringeTime:
    """When the network forms the fringe: the steepest rise of ∫∫N.

    Attributes:
        index: Index of t_i in the recorded time series.
        time: The fringe time t_i (model time units).
        transient_end: Time at which the first binding transient ended (the
            first local minimum of d∫∫N/dt); t_i is searched after it.
        rate: d∫∫N/dt at t_i.
    """

    index: int
    time: float
    transient_end: float
    rate: float

    def steps(self, dt: float) -> int:
        """t_i in units of the time step Δt (the SI quotes t_i = 10000 Δt)."""
        return round(self.time / check_positive("dt", dt))


def detect_fringe_time(times, network_total) -> FringeTime:
    r"""Find the fringe time t_i from a recorded series of ∫∫N.

    The network first binds the free filaments in a fast transient (the
    network fraction rises from about 0.76 to 0.96 within a few time units);
    this is not the SI's "sudden increase". The transient ends where the rate
    d∫∫N/dt (central differences) has its first local minimum; t_i is where the
    rate is largest after that, in the slow phase in which the network
    re-orients.

    Args:
        times: Recorded times, increasing (at least 5 of them).
        network_total: ∫∫N at those times.

    Raises:
        ValueError: if the series is too short or never rises again.
    """
    times = np.asarray(times, dtype=float)
    totals = np.asarray(network_total, dtype=float)
    if times.size < 5 or times.shape != totals.shape:
        raise ValueError("need at least 5 recorded times with one ∫N value each")
    rate = np.gradient(totals, times)
    minima = np.flatnonzero((rate[1:-1] < rate[:-2]) & (rate[1:-1] < rate[2:])) + 1
    if minima.size == 0:
        raise ValueError(
            "∫N never rises again after the binding transient: run longer, "
            f"recorded times end at t = {times[-1]:g}"
        )
    start = minima[0]
    index = start + int(np.argmax(rate[start:]))
    return FringeTime(int(index), float(times[index]), float(times[start]), float(rate[index]))


def orientation_fits(history, storage) -> dict:
    """The fits of Θ̄(x) at t_i (SI eq. 22 and its alternative), by name.

    ``"line"``; ``"weighted line"``, each x weighted by the network density
    ∫N dΘ there; and ``"sigmoid"`` unless curve_fit finds no optimum.

    Args:
        history: The run's :class:`~pollenpde.physics.actin.trackers.NetworkTracker`.
        storage: Its frames (the same times as `history`).
    """
    index = history.fringe.index
    x = storage[0].grid.axes_coords[0]
    theta = history.orientation[index]
    density = density_profile(storage[index])
    fits: dict[str, LineFit | SigmoidFit] = {
        "line": fit_orientation_line(x, theta),
        "weighted line": fit_orientation_line(x, theta, weights=density),
    }
    with contextlib.suppress(RuntimeError):  # curve_fit found no optimum: no sigmoid
        fits["sigmoid"] = fit_orientation_sigmoid(x, theta)
    return fits


def run_summary(params: ActinParameters, history, storage, fits: dict) -> tuple[dict, dict]:
    """The numbers of a recorded actin run (SI Fig. 1), with units.

    Args:
        params: The run's parameters.
        history: Its :class:`~pollenpde.physics.actin.trackers.NetworkTracker`.
        storage: Its frames (the same times as `history`).
        fits: Its :func:`orientation_fits`.

    Returns:
        (values, units)
    """
    if len(history.times) != len(storage):
        raise ValueError("the history and the storage must hold the same frames")
    fringe_time = history.fringe
    index = fringe_time.index
    line, weighted = fits["line"], fits["weighted line"]
    sigmoid = fits.get("sigmoid")
    sigmoid_values = (float("nan"),) * 2 if sigmoid is None else (sigmoid.r_squared, sigmoid.width)
    density = density_profile(storage[index])
    times = np.asarray(history.times)
    rate = np.gradient(np.asarray(history.network_total), times)
    slow = np.median(np.abs(rate[times > fringe_time.transient_end]))
    late = wrap_angle(history.orientation[-1])
    values = {
        "length": params.length,
        "fringe_time": fringe_time.time,
        "fringe_step": fringe_time.steps(params.dt),
        "transient_end": fringe_time.transient_end,
        "fringe_rise": float(fringe_time.rate / slow) if slow > 0 else float("inf"),
        "slope": line.slope,
        "intercept": line.intercept,
        "r_squared": line.r_squared,
        "slope_over_pi_per_length": line.slope * params.length / np.pi,
        "weighted_slope_over_pi_per_length": weighted.slope * params.length / np.pi,
        "weighted_r_squared": weighted.r_squared,
        "sigmoid_r_squared": sigmoid_values[0],
        "sigmoid_width": sigmoid_values[1],
        "network_fraction_initial": history.network_fraction[0],
        "network_fraction_at_fringe": history.network_fraction[index],
        "network_fraction_final": history.network_fraction[-1],
        "density_variation_at_fringe": float(density.std() / density.mean()),
        "nematic_order_at_fringe": history.order[index],
        "late_orientation_axis": float(late[0]),
        "late_orientation_cortex": float(late[-1]),
        "mass_drift": history.mass_drift,
        "t_end": history.times[-1],
    }
    units = {
        "length": "SI length units", "fringe_time": "model time",
        "fringe_step": f"Δt (SI: {SI_FRINGE_STEPS})", "transient_end": "model time",
        "fringe_rise": "d∫∫N/dt at t_i / its median after the transient",
        "slope": "rad per length", "intercept": "rad (eq. 22: −π/2)",
        "slope_over_pi_per_length": "eq. 22: −1, mirror: +1",
        "weighted_slope_over_pi_per_length": "the same, positions weighted by ∫N dΘ",
        "weighted_r_squared": "R² weighted by ∫N dΘ at t_i",
        "density_variation_at_fringe": "std/mean of ∫N dΘ along x",
        "late_orientation_axis": "rad (bundles: −π/2)",
        "late_orientation_cortex": "rad (bundles: +π/2)",
        "mass_drift": "|Δ∫∫(N+F)| / ∫∫(N+F)", "t_end": "model time",
    }  # fmt: skip
    return values, units
