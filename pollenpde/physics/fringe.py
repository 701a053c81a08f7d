r"""Leading edge of the actin fringe: the inverted cone of the clear zone.

This is part 3 of the model (main-text eq. 3, reconstructed, and SI eqs.
22–24 of Kroeger et al., Biophys. J. 2009). The front is a curve
:math:`y = f(x)` for :math:`0 \le x \le L`, from the tube axis (x = 0) to the
cortex (x = L), with y along the growth direction. It advances by
polymerisation along the filaments, whose barbed ends point along
:math:`\mathbf u = (\cos\Theta(x), \sin\Theta(x))`, at the normal speed
:math:`v_{MF}\,\mathbf n\cdot\mathbf u`. Steady translation with the tube at
speed :math:`v_p` requires, with :math:`\rho = v_p / v_{MF}`,

.. math::
    f'(x) = \frac{\sin\Theta(x) - \rho}{\cos\Theta(x)}, \qquad f(L) = 0 .

For the linear profile :math:`\Theta = -\pi x/L - \pi/2` (SI eq. 22) and
:math:`\rho = 1` this is :math:`f = (2L/\pi)\ln\sin(\pi x / 2L)`, which falls
away without limit at the axis. Surface tension rounds that tail (SI eqs.
23, 24): for :math:`x \le x^*` the front is the circle
:math:`y = y_c - \sqrt{L_c^2 - x^2}` of the capillary length :math:`L_c`,
joined to :math:`f` with equal value and slope at :math:`x^*`.

The inverted cone needs barbed ends that turn through −π between the axis
(Θ = −π/2) and the cortex (Θ = −3π/2 ≡ π/2). An orientation profile on the
mirror branch (Θ rising from −π/2 to +π/2, equally valid for the actin model,
whose initial state is symmetric under Θ → π − Θ) is mapped onto this branch
by :func:`cone_branch`.

Units: lengths in µm, angles in rad.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import constants, interpolate, optimize

from ..core.checks import check_choice, check_count, check_positive
from ..core.parameters import parameter, positive, validate
from .constants import (
    ACTIN_CONCENTRATION,
    CAPILLARY_LENGTH,
    SI_SURFACE_TENSION,
    TEMPERATURE,
)
from .wall.shape import DEFAULT_RADIUS, NUM_POINTS


def linear_orientation(x, length: float):
    r"""Linear orientation profile of SI eq. 22, Θ(x) = −(π/L) x − π/2, in rad.

    Args:
        x: Distance from the tube axis in µm (array-like).
        length: Half-width L of the fringe (axis to cortex) in µm.
    """
    check_positive("length", length)
    return -np.pi / length * np.asarray(x, dtype=float) - np.pi / 2


def sigmoid_orientation(x, length: float, width: float):
    r"""Sigmoid orientation profile with the end values of the linear one, in rad.

    .. math::
        \Theta(x) = -\frac{\pi}{2} - \pi\,
            \frac{\sigma(x) - \sigma(0)}{\sigma(L) - \sigma(0)}, \qquad
        \sigma(x) = \frac{1}{1 + e^{-(x - L/2)/w}}

    Args:
        x: Distance from the tube axis in µm (array-like).
        length: Half-width L of the fringe in µm.
        width: Width w of the turn in µm; w → ∞ gives the linear profile.
    """
    check_positive("length", length)
    check_positive("width", width)

    def logistic(y):
        return 0.5 * (1 + np.tanh(0.5 * (y - length / 2) / width))

    x = np.asarray(x, dtype=float)
    fraction = (logistic(x) - logistic(0.0)) / (logistic(length) - logistic(0.0))
    return -np.pi / 2 - np.pi * fraction


def _check_front_parameters(length, speed_ratio, capillary_length):
    """Validate L > L_c > 0 and 0 < ρ ≤ 1; return them as floats."""
    length = check_positive("length", length)
    speed_ratio = check_positive("speed_ratio", speed_ratio)
    capillary_length = check_positive("capillary_length", capillary_length)
    if speed_ratio > 1:
        raise ValueError(
            f"speed_ratio = v_p / v_MF must be in (0, 1], got {speed_ratio}: a tube "
            "faster than polymerisation leaves no steady front"
        )
    if capillary_length >= length:
        raise ValueError(
            f"capillary_length must be smaller than the fringe half-width "
            f"length = {length} µm, got {capillary_length} µm"
        )
    return length, speed_ratio, capillary_length


#: Built-in orientation profiles by name.
ORIENTATIONS = ("linear", "sigmoid")


@dataclass(frozen=True)
class FringeParameters:
    """Parameters of the fringe front (part 3); see :mod:`pollenpde.core.parameters`."""

    length: float = parameter(
        DEFAULT_RADIUS,
        "Half-width L of the fringe, axis to cortex",
        unit="µm",
        source="choice: the default tube radius",
        low=0.1,
        high=1000.0,
    )
    orientation: str = parameter(
        "linear",
        "Filament orientation Θ(x) across the fringe",
        source="SI eq. 22",
        choices=ORIENTATIONS,
    )
    sigmoid_width: float = positive(
        0.565, "Width w of the sigmoid turn", unit="µm", source="choice: L/10"
    )
    speed_ratio: float = parameter(
        1.0,
        "ρ = v_p / v_MF, tube speed over polymerisation speed",
        source="SI (the tail advances with the tube)",
        low=0.0,
        low_open=True,
        high=1.0,
    )
    capillary_length: float = positive(
        CAPILLARY_LENGTH, "Capillary length L_c of the tail, < L", unit="µm", source="SI"
    )
    actin_concentration: float = parameter(
        ACTIN_CONCENTRATION,
        "G-actin concentration G (cells: up to a few hundred)",
        unit="µM",
        source="SI",
        low=0.0,
        low_open=True,
        high=1000.0,
    )
    temperature: float = parameter(
        TEMPERATURE,
        "Temperature T (a living cell: 0–50 °C)",
        unit="K",
        source="choice",
        low=273.0,
        high=323.0,
    )
    num_points: int = parameter(
        NUM_POINTS, "Points of the front outside the tail", unit="points", source="choice",
        low=11, high=10**6,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)
        _check_front_parameters(self.length, self.speed_ratio, self.capillary_length)


def orientation_profile(
    orientation: str | Callable, length: float, sigmoid_width: float | None = None
) -> Callable:
    """Return the orientation Θ(x) in rad for a profile name or a callable.

    Args:
        orientation: ``"linear"`` (SI eq. 22), ``"sigmoid"`` or a vectorised
            callable Θ(x) of the distance from the axis in µm.
        length: Half-width L of the fringe in µm.
        sigmoid_width: Width of the sigmoid profile in µm (default L/10).
    """
    if callable(orientation):
        return orientation
    check_choice("orientation", orientation, ORIENTATIONS)
    if orientation == "linear":
        return lambda x: linear_orientation(x, length)
    width = length / 10 if sigmoid_width is None else sigmoid_width
    return lambda x: sigmoid_orientation(x, length, width)


def cone_branch(theta: np.ndarray) -> np.ndarray:
    r"""Map an orientation profile Θ(x) onto the branch of the inverted cone.

    A profile that rises along x (the mirror solution of the actin model) is
    reflected, Θ → π − Θ; then the whole profile is shifted by a multiple of
    2π so that Θ at the axis lies in (−π, 0], next to −π/2.

    Args:
        theta: Orientation Θ in rad at increasing distance from the axis.

    Returns:
        The orientation on the branch that turns from −π/2 through −π.
    """
    theta = np.asarray(theta, dtype=float)
    if theta[-1] > theta[0]:
        theta = np.pi - theta
    shift = 2 * np.pi * np.round((theta[0] + np.pi / 2) / (2 * np.pi))
    return theta - shift


def front_slope(theta, speed_ratio: float = 1.0):
    r"""Slope f′ = (sin Θ − ρ)/cos Θ of a steadily translating front.

    Written as :math:`-\cos\Theta/(1 + \sin\Theta) + (1 - \rho)/\cos\Theta`,
    which is the same number but finite at Θ = π/2 for ρ = 1.

    Args:
        theta: Filament orientation Θ in rad.
        speed_ratio: ρ = v_p / v_MF, tube speed over polymerisation speed.
    """
    theta = np.asarray(theta, dtype=float)
    cos, sin = np.cos(theta), np.sin(theta)
    with np.errstate(divide="ignore"):  # f' = ±inf where Θ = −π/2 (the axis)
        slope = -cos / (1 + sin)
        if speed_ratio != 1:
            slope = slope + (1 - speed_ratio) / cos
    return slope


@dataclass(frozen=True)
class FringeFront:
    """The fringe front y(x) from the tube axis (x = 0) to the cortex (x = L).

    Attributes:
        x: Distance from the axis in µm, increasing from 0 to L.
        y: Position of the front along the growth direction in µm (y ≤ 0,
            y(L) = 0); the capillary circle for x ≤ x_join.
        slope: dy/dx at each point, from the front law (or the circle).
        x_join: Where the capillary circle meets the front, in µm.
        tail_center: Centre y_c of the capillary circle in µm.
        capillary_length: Radius L_c of the capillary circle in µm.
    """

    x: np.ndarray
    y: np.ndarray
    slope: np.ndarray
    x_join: float
    tail_center: float
    capillary_length: float

    @property
    def length(self) -> float:
        """Half-width L of the fringe in µm."""
        return float(self.x[-1])

    @property
    def depth(self) -> float:
        """Depth of the cone, −y at the axis, in µm."""
        return float(-self.y[0])

    def __call__(self, x):
        """Front position y in µm at distance ∣x∣ ≤ L from the axis (µm).

        The capillary circle exactly for ∣x∣ ≤ x_join; beyond, a cubic Hermite
        interpolant of the points and their exact slopes (error of order h⁴
        for point spacing h).
        """
        x = np.abs(np.asarray(x, dtype=float))
        outside = self.x >= self.x_join
        spline = interpolate.CubicHermiteSpline(
            self.x[outside], self.y[outside], self.slope[outside]
        )
        lc = self.capillary_length
        circle = self.tail_center - np.sqrt(np.clip(lc**2 - x**2, 0, None))
        return np.where(x <= self.x_join, circle, spline(np.maximum(x, self.x_join)))


_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(16)


def _integrate_intervals(func, edges):
    """∫ func over each interval [edges[k], edges[k+1]] by 16-point Gauss–Legendre.

    The nodes avoid the interval ends, where the front slope may be 0/0.
    """
    half = 0.5 * np.diff(edges)[:, None]
    nodes = 0.5 * (edges[:-1] + edges[1:])[:, None] + half * _GAUSS_NODES
    return np.sum(half * _GAUSS_WEIGHTS * func(nodes), axis=1)


def _singular_points(theta, length, speed_ratio) -> list[tuple[float, float]]:
    """(x, sin Θ) where cos Θ = 0 inside (0, L] without sin Θ = ρ: there the front would
    have to advance without polymerising, and f′ has a pole."""
    x = np.linspace(0.0, length, 2001)[1:]
    cos = np.cos(theta(x))
    suspects = [float(x[k]) for k in np.flatnonzero(np.abs(cos) < 1e-9)]
    for k in np.flatnonzero(np.sign(cos[:-1]) * np.sign(cos[1:]) < 0):
        suspects.append(optimize.brentq(lambda y: np.cos(theta(y)), x[k], x[k + 1], xtol=1e-14))
    points = [(point, float(np.sin(theta(point)))) for point in sorted(suspects)]
    return [(point, sin) for point, sin in points if abs(sin - speed_ratio) > 1e-6]


def _tail_start(theta, length, speed_ratio, capillary_length) -> float:
    """Where the search for the tail's join begins: 0, or the last pole of f′ within the
    capillary length, which the tail then covers (docs/model.md, part 3).

    Raises:
        ValueError: for a pole at or beyond the capillary length, on the front itself.
    """
    poles = _singular_points(theta, length, speed_ratio)
    for point, sin in poles:
        if point >= capillary_length:
            raise ValueError(
                f"no steady front: the filaments are parallel to the front "
                f"(cos Θ = 0) at x = {point:.4g} µm, where sin Θ = {sin:.4g} differs "
                f"from speed_ratio = {speed_ratio:.4g}; the front would have to "
                f"advance there without polymerising (need speed_ratio = 1 and "
                f"Θ = π/2 at such points, or such a point within the capillary "
                f"length {capillary_length:g} µm, which the tail covers)"
            )
    return poles[-1][0] if poles else 0.0


def fringe_front(
    orientation: str | Callable = "linear",
    length: float = DEFAULT_RADIUS,
    *,
    speed_ratio: float = 1.0,
    capillary_length: float = CAPILLARY_LENGTH,
    num_points: int = NUM_POINTS,
    sigmoid_width: float | None = None,
) -> FringeFront:
    """Compute the steady fringe front with its capillary tail.

    Args:
        orientation: ``"linear"`` (SI eq. 22), ``"sigmoid"``, or a vectorised
            callable Θ(x) in rad of the distance x from the axis in µm. The
            profile must turn from −π/2 at the axis through −π (see
            :func:`cone_branch` for the mirror branch).
        length: Half-width L of the fringe in µm (axis to cortex).
        speed_ratio: ρ = v_p / v_MF, in (0, 1].
        capillary_length: Radius L_c of the rounded tail in µm, < L.
        num_points: Points of the front outside the tail (≥ 11).
        sigmoid_width: Width of the ``"sigmoid"`` profile in µm (default L/10).

    Returns:
        The :class:`FringeFront`.

    Raises:
        ValueError: for invalid parameters, or when no steady front exists
            (filaments parallel to the front where it must advance, or no
            point where the capillary circle can join the front).
    """
    length, speed_ratio, capillary_length = _check_front_parameters(
        length, speed_ratio, capillary_length
    )
    num_points = check_count("num_points", num_points, 11)
    theta = orientation_profile(orientation, length, sigmoid_width)
    start = _tail_start(theta, length, speed_ratio, capillary_length)

    def slope(x):
        return front_slope(theta(x), speed_ratio)

    def circle_slope(x):
        return x / np.sqrt(capillary_length**2 - x**2)

    near = start + 1e-6 * (capillary_length - start)
    far = (1 - 1e-12) * capillary_length
    where = "at the axis" if start == 0 else f"past the pole at x = {start:.4g} µm"
    if not slope(near) > circle_slope(near):
        raise ValueError(
            f"no capillary tail: the front slope {where} is {slope(near):.4g} but must "
            "exceed the circle's (the front must fall towards the axis, Θ near −π/2)"
        )
    x_join = optimize.brentq(
        lambda x: circle_slope(x) - slope(x), near, far, xtol=1e-14, rtol=1e-14
    )

    x_front = np.linspace(x_join, length, num_points)
    pieces = _integrate_intervals(slope, x_front)
    y_front = -np.concatenate([np.cumsum(pieces[::-1])[::-1], [0.0]])
    tail_center = y_front[0] + np.sqrt(capillary_length**2 - x_join**2)
    x_tail = np.linspace(0.0, x_join, max(11, num_points // 10), endpoint=False)
    y_tail = tail_center - np.sqrt(capillary_length**2 - x_tail**2)
    return FringeFront(
        x=np.concatenate([x_tail, x_front]),
        y=np.concatenate([y_tail, y_front]),
        slope=np.concatenate([circle_slope(x_tail), slope(x_front)]),
        x_join=float(x_join),
        tail_center=float(tail_center),
        capillary_length=capillary_length,
    )


def surface_tension(
    capillary_length: float = CAPILLARY_LENGTH,
    actin_concentration: float = ACTIN_CONCENTRATION,
    temperature: float = TEMPERATURE,
) -> float:
    r"""Surface tension γ_s = L_c G k_B T of the fringe (SI, after eq. 23) in J/m².

    Args:
        capillary_length: Capillary length L_c in µm (SI: 1.5 µm).
        actin_concentration: G-actin concentration G in µM (SI: 10 µM).
        temperature: Temperature T in K (default 298 K).

    Returns:
        γ_s in J/m²; the SI's numbers give 3.7e-5, "of the order of 4e-5".
    """
    check_positive("capillary_length", capillary_length)
    check_positive("actin_concentration", actin_concentration)
    check_positive("temperature", temperature)
    molecules_per_m3 = actin_concentration * constants.micro / constants.liter * constants.N_A
    energy = constants.k * temperature
    return capillary_length * constants.micro * molecules_per_m3 * energy


def front_summary(params: FringeParameters, main: FringeFront, others: dict) -> tuple[dict, dict]:
    """The numbers of a fringe front (main Fig. 2C), with units.

    Args:
        params: The front's parameters.
        main: The front.
        others: Fronts of other orientation profiles, by name, for comparison.

    Returns:
        (values, units)
    """
    tension = surface_tension(
        params.capillary_length, params.actin_concentration, params.temperature
    )
    values = {
        "length": main.length,
        "depth": main.depth,
        "x_join": main.x_join,
        "tail_center": main.tail_center,
        **{f"depth_{name}": front.depth for name, front in others.items()},
        "surface_tension": tension,
        "surface_tension_si": SI_SURFACE_TENSION,
    }
    units = dict.fromkeys(values, "µm")
    units.update(surface_tension="J/m²", surface_tension_si="J/m² (order of magnitude)")
    return values, units
