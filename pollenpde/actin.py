r"""Actin network and free filaments over position and orientation.

This is part 2 of the model (SI eqs. 18–22 of Kroeger et al., Biophys. J.
2009). Network filaments :math:`N(x, \Theta, t)` and free filaments
:math:`F(x, \Theta, t)` live on :math:`x \in [0, L]` (tube axis to cortex) and
on the angle :math:`\Theta \in [-\pi, \pi)` of the barbed ends to the x axis:

.. math::
    \partial_t N &= \beta_1 F (K * F) + \beta_2 N (K * F) - \gamma N \\
    \partial_t F &= -\beta_1 F (K * N) - \beta_2 F (K * F) + \gamma N
        + \mu_1 \partial_\Theta^2 F + \mu_2 \partial_x^2 F

with the binding kernel (SI eqs. 19–21)

.. math::
    (K * F)(x, \Theta) = \int_{-\pi}^{\pi}\!\int_0^L K_1(x - x')\,
        K_2(\Theta - \Theta')\, F(x', \Theta')\, dx'\, d\Theta', \qquad
    K_1(x) = e^{-(x/w)^2}, \quad
    K_2(\Delta) = k_2 \;\text{ for } w_{lo} \le |\Delta| < w_{hi}, \text{ else } 0,

linear (no wrap) in x, periodic in Θ with Θ − Θ′ wrapped to (−π, π]. F has no
flux through x = 0 (the axis) and x = L (the cortex). With β1 = β2 and a
symmetric kernel, ∫∫(N + F) is conserved exactly.

**Window edges.** On the grid the kernel is sampled at the differences of
cell centres, Δ = mΔΘ. A difference exactly on an edge counts as inside at the
lower edge and outside at the upper one, so the default window (0, π/2)
includes parallel filaments (m = 0) and, on a grid whose ΔΘ divides π/2,
excludes the perpendicular ones. Grids with `num_theta` not a multiple of 4
put no cell on the π/2 edge.

Lengths are in the SI's own units (the kernel width is 20), times in the
model's time units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
from pde import CartesianGrid, FieldCollection, PDEBase, ScalarField
from scipy import special

from ._validation import check_count, check_non_negative, check_positive
from .parameters import check_memory, parameter, positive, validate

#: Rates (β1, β2, γ, μ1, μ2) of the SI (text after eq. 18).
SI_RATES = (0.5, 0.5, 0.1, 1.0, 0.5)
#: Width of the spatial kernel K1(x) = exp(−(x/w)²) (SI eq. 21).
KERNEL_WIDTH = 20.0
#: Value k2 of the angular kernel K2 on its window (SI eq. 20).
KERNEL_STRENGTH = 0.4
#: The SI's fringe time t_i in time steps, read off its Fig. 1C.
SI_FRINGE_STEPS = 10000


def actin_grid(length: float, num_x: int, num_theta: int) -> CartesianGrid:
    """Grid over x ∈ [0, L] and Θ ∈ [−π, π), periodic in Θ only, cell-centred.

    Args:
        length: Distance L from the tube axis to the cortex (SI units).
        num_x: Number of cells along x (≥ 3).
        num_theta: Number of cells along Θ (≥ 4).
    """
    check_positive("length", length)
    check_count("num_x", num_x, 3)
    check_count("num_theta", num_theta, 4)
    return CartesianGrid(
        [(0.0, length), (-np.pi, np.pi)], [num_x, num_theta], periodic=[False, True]
    )


def _check_grid(grid) -> None:
    """Raise ValueError unless `grid` is laid out like :func:`actin_grid`."""
    ok = (
        isinstance(grid, CartesianGrid)
        and grid.dim == 2
        and tuple(grid.periodic) == (False, True)
        and np.allclose(grid.axes_bounds[1], (-np.pi, np.pi))
    )
    if not ok:
        raise ValueError(
            "the actin state must live on a grid made by actin_grid(): a 2-D "
            "CartesianGrid over x in [0, L] and Θ in [-π, π), periodic in Θ only"
        )


def wrap_angle(angle):
    """Wrap angles to (−π, π]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


def angular_kernel(delta, strength: float = KERNEL_STRENGTH, window=(0.0, np.pi / 2)):
    """K2(Δ) = strength for w_lo ≤ ∣Δ∣ < w_hi (Δ wrapped to (−π, π]), else 0."""
    magnitude = np.abs(wrap_angle(delta))
    low, high = window
    # grid offsets that sit on an edge up to round-off follow the edge rule
    tol = 1e-12
    return np.where((magnitude >= low - tol) & (magnitude < high - tol), strength, 0.0)


def spatial_kernel(distance, width: float = KERNEL_WIDTH):
    """K1(x) = exp(−(x/w)²)."""
    return np.exp(-((np.asarray(distance, dtype=float) / width) ** 2))


class BindingKernel:
    """The separable binding kernel K = K1(x) K2(Θ) on one grid.

    Everything that depends only on the grid is made here, once.

    Attributes:
        spatial_matrix: (num_x, num_x) array K1(x_i − x_i′) Δx.
        angular_matrix: (num_theta, num_theta) circulant array K2(Θ_j − Θ_j′) ΔΘ.
        offset_ranges: (2, 2) int array; K2(mΔΘ) = strength exactly for the
            offsets m in the two inclusive ranges (empty ranges have hi < lo).
        angular_weight: strength ΔΘ.
    """

    def __init__(self, grid, width: float, strength: float, window):
        _check_grid(grid)
        x, theta = grid.axes_coords
        dx, dtheta = grid.discretization
        self.grid = grid
        self.width, self.strength, self.window = width, strength, tuple(window)
        self.spatial_matrix = np.ascontiguousarray(
            spatial_kernel(x[:, None] - x[None, :], width) * dx
        )
        self.angular_matrix = (
            angular_kernel(theta[:, None] - theta[None, :], strength, window) * dtheta
        )
        num = len(theta)
        inside = angular_kernel(np.arange(num) * dtheta, strength, window) > 0
        self.offset_ranges = self._ranges(inside)
        self.angular_weight = strength * dtheta

    @staticmethod
    def _ranges(inside):
        """Offsets m ∈ (−n/2, n/2] of the window as at most two contiguous ranges."""
        num = len(inside)
        offsets = np.arange(num)
        offsets = np.where(offsets > num // 2, offsets - num, offsets)
        selected = np.sort(offsets[inside])
        ranges = np.array([[1, 0], [1, 0]], dtype=np.int64)  # empty
        if selected.size:
            breaks = np.flatnonzero(np.diff(selected) > 1)
            pieces = np.split(selected, breaks + 1)
            if len(pieces) > 2:
                raise ValueError("the angular window must be one band of |Θ − Θ′|")
            for k, piece in enumerate(pieces):
                ranges[k] = piece[0], piece[-1]
        return ranges

    def convolve(self, data: np.ndarray) -> np.ndarray:
        """K∗data for data of shape (num_x, num_theta), by two matrix products."""
        return self.spatial_matrix @ data @ self.angular_matrix.T

    def convolve_direct(self, data: np.ndarray) -> np.ndarray:
        r"""K∗data as the literal double sum of SI eq. 19 (slow reference).

        Evaluates K1(x_i − x_i′) K2(Θ_j − Θ_j′) for every pair of cells,
        without using that the kernel is separable.
        """
        x, theta = self.grid.axes_coords
        dx, dtheta = self.grid.discretization
        result = np.empty_like(data, dtype=float)
        for i, xi in enumerate(x):
            for j, tj in enumerate(theta):
                kernel = (
                    spatial_kernel(xi - x, self.width)[:, None]
                    * angular_kernel(tj - theta, self.strength, self.window)[None, :]
                )
                result[i, j] = np.sum(kernel * data) * dx * dtheta
        return result


@numba.njit(cache=True)
def _box_sum(data, ranges, weight, out):
    """out[i, j] = weight Σ_m data[i, (j − m) mod n] over the offset ranges.

    A running window sum along each row: O(n) per row for any window width.
    """
    num_x, num = data.shape
    out[:] = 0.0
    for r in range(ranges.shape[0]):
        low, high = ranges[r, 0], ranges[r, 1]
        if high < low:
            continue  # empty range
        for i in range(num_x):
            row = data[i]
            total = 0.0  # window of j = 0: data[-high .. -low] (periodic)
            for m in range(low, high + 1):
                total += row[(-m) % num]
            out[i, 0] += weight * total
            enter, leave = (1 - low) % num, (-high) % num
            for j in range(1, num):
                # slide: data[j − low] enters, data[j − 1 − high] leaves
                total += row[enter] - row[leave]
                out[i, j] += weight * total
                enter = enter + 1 if enter < num - 1 else 0
                leave = leave + 1 if leave < num - 1 else 0


@numba.njit(cache=True)
def _convolve_pair(network, free, spatial, ranges, weight, buffer):
    """K∗N and K∗F: box sums in Θ, then one BLAS product in x; returns (KN, KF)."""
    num = network.shape[1]
    _box_sum(network, ranges, weight, buffer[:, :num])
    _box_sum(free, ranges, weight, buffer[:, num:])
    both = np.dot(spatial, buffer)
    return both[:, :num], both[:, num:]


@numba.njit(cache=True)
def _actin_rate(state, spatial, ranges, weight, rates, inv_dx2, inv_dtheta2, buffer, out):
    """Right-hand side of SI eq. 18 into `out`; `state` and `out` are (2, nx, nθ)."""
    beta1, beta2, gamma, mu1, mu2 = rates[0], rates[1], rates[2], rates[3], rates[4]
    network, free = state[0], state[1]
    kn, kf = _convolve_pair(network, free, spatial, ranges, weight, buffer)
    num_x, num = network.shape
    for i in range(num_x):
        i_low = i - 1 if i > 0 else 0  # no flux: ghost cell equals the boundary cell
        i_high = i + 1 if i < num_x - 1 else num_x - 1
        for j in range(num):
            j_low = j - 1 if j > 0 else num - 1  # periodic in Θ
            j_high = j + 1 if j < num - 1 else 0
            n, f = network[i, j], free[i, j]
            laplace_theta = (free[i, j_low] - 2 * f + free[i, j_high]) * inv_dtheta2
            laplace_x = (free[i_low, j] - 2 * f + free[i_high, j]) * inv_dx2
            out[0, i, j] = beta1 * f * kf[i, j] + beta2 * n * kf[i, j] - gamma * n
            out[1, i, j] = (
                -beta1 * f * kn[i, j]
                - beta2 * f * kf[i, j]
                + gamma * n
                + mu1 * laplace_theta
                + mu2 * laplace_x
            )


class ActinNetworkPDE(PDEBase):
    r"""Network (N) and free (F) actin filaments with nonlocal binding (SI eq. 18).

    .. math::
        \partial_t N &= \beta_1 F (K * F) + \beta_2 N (K * F) - \gamma N \\
        \partial_t F &= -\beta_1 F (K * N) - \beta_2 F (K * F) + \gamma N
            + \mu_1 \partial_\Theta^2 F + \mu_2 \partial_x^2 F

    :math:`K = K_1(x) K_2(\Theta)` with :math:`K_1 = e^{-(x/w)^2}` and
    :math:`K_2 = k_2` on the angular window (see the module docstring). The state
    is a :class:`~pde.fields.FieldCollection` of the scalar fields ``"N"`` and
    ``"F"`` on a grid from :func:`actin_grid`.
    """

    explicit_time_dependence = False
    check_implementation = True

    def __init__(
        self,
        beta1: float = SI_RATES[0],
        beta2: float = SI_RATES[1],
        gamma: float = SI_RATES[2],
        mu1: float = SI_RATES[3],
        mu2: float = SI_RATES[4],
        kernel_width: float = KERNEL_WIDTH,
        kernel_strength: float = KERNEL_STRENGTH,
        window: tuple[float, float] = (0.0, math.pi / 2),
        *,
        rng: np.random.Generator | None = None,
    ):
        """
        Args:
            beta1: Association rate β1 of free filaments to free filaments
                (SI: 0.5).
            beta2: Association rate β2 of free filaments to the network (SI: 0.5).
            gamma: Dissociation rate γ of network filaments (SI: 0.1).
            mu1: Rotational diffusivity μ1 of free filaments (SI: 1.0).
            mu2: Translational diffusivity μ2 along x (SI: 0.5).
            kernel_width: Width w of K1(x) = exp(−(x/w)²) in length units (SI: 20).
            kernel_strength: Value k2 of K2 on its window (SI: 0.4).
            window: Bounds (w_lo, w_hi) of |Θ − Θ′| in rad where K2 = k2
                (reading of the garbled SI eq. 20: (0, π/2), filaments within
                90° bind), 0 ≤ w_lo < w_hi ≤ π.
            rng: Random generator (unused: the model is deterministic).
        """
        super().__init__(rng=rng)
        names = ("beta1", "beta2", "gamma", "mu1", "mu2")
        values = (beta1, beta2, gamma, mu1, mu2)
        self.rates = tuple(check_non_negative(n, v) for n, v in zip(names, values))
        self.beta1, self.beta2, self.gamma, self.mu1, self.mu2 = self.rates
        self.kernel_width = check_positive("kernel_width", kernel_width)
        self.kernel_strength = check_non_negative("kernel_strength", kernel_strength)
        low, high = (float(w) for w in window)
        if not 0 <= low < high <= math.pi:
            raise ValueError(f"window must satisfy 0 <= w_lo < w_hi <= π, got {window!r}")
        self.window = (low, high)
        self._kernels: dict = {}

    def kernel(self, grid) -> BindingKernel:
        """The binding kernel on `grid`, made once per grid."""
        key = (tuple(grid.axes_bounds), tuple(grid.shape))
        if key not in self._kernels:
            self._kernels[key] = BindingKernel(
                grid, self.kernel_width, self.kernel_strength, self.window
            )
        return self._kernels[key]

    @staticmethod
    def _check_state(state) -> None:
        if not (isinstance(state, FieldCollection) and len(state) == 2):
            raise ValueError('the actin state must be a FieldCollection of fields "N" and "F"')
        _check_grid(state.grid)

    def evolution_rate(self, state: FieldCollection, t: float = 0) -> FieldCollection:  # type: ignore[override]
        """Right-hand side of SI eq. 18 with numpy (the readable reference)."""
        self._check_state(state)
        kernel = self.kernel(state.grid)
        network, free = state[0].data, state[1].data
        kn, kf = kernel.convolve(network), kernel.convolve(free)
        dx, dtheta = state.grid.discretization
        padded = np.pad(free, ((1, 1), (0, 0)), mode="edge")  # no flux in x
        laplace_x = (padded[:-2] - 2 * free + padded[2:]) / dx**2
        laplace_theta = (
            np.roll(free, 1, axis=1) - 2 * free + np.roll(free, -1, axis=1)
        ) / dtheta**2
        rate = state.copy(label="evolution rate")
        rate[0].data = self.beta1 * free * kf + self.beta2 * network * kf - self.gamma * network
        rate[1].data = (
            -self.beta1 * free * kn
            - self.beta2 * free * kf
            + self.gamma * network
            + self.mu1 * laplace_theta
            + self.mu2 * laplace_x
        )
        return rate

    def make_evolution_rate(self, state: FieldCollection, backend):
        """Compiled right-hand side of SI eq. 18 for py-pde's numba backend.

        The kernel's arrays are made once here. The heavy work is in
        module-level numba functions that are cached on disk, so a new
        grid or process compiles only this thin wrapper.
        """
        self._check_state(state)
        kernel = self.kernel(state.grid)
        spatial, ranges, weight = kernel.spatial_matrix, kernel.offset_ranges, kernel.angular_weight
        rates = np.array(self.rates)
        dx, dtheta = state.grid.discretization
        inv_dx2, inv_dtheta2 = 1 / dx**2, 1 / dtheta**2
        num_x, num_theta = state.grid.shape

        def evolution_rate(state_data, t=0):
            buffer = np.empty((num_x, 2 * num_theta))
            out = np.empty_like(state_data)
            _actin_rate(
                state_data, spatial, ranges, weight, rates, inv_dx2, inv_dtheta2, buffer, out
            )
            return out

        return evolution_rate


def initial_actin_state(
    grid, noise_mean: float = 0.05, rng: np.random.Generator | None = None
) -> FieldCollection:
    r"""The SI's initial state: two Gaussian bundles of network filaments plus noise.

    .. math::
        N_0 = e^{-0.1(x^2 + (\Theta + \pi/2)^2)}
            + e^{-0.1((x - L)^2 + (\Theta - \pi/2)^2)} + \xi, \qquad F_0 = \xi

    with the angle differences wrapped to (−π, π] and ξ i.i.d. uniform on
    [0, 2ξ̄] (mean ξ̄), drawn independently for N and F.

    Args:
        grid: A grid from :func:`actin_grid`.
        noise_mean: Mean ξ̄ > 0 of the noise.
        rng: Random generator (default: ``np.random.default_rng()``).
    """
    _check_grid(grid)
    check_positive("noise_mean", noise_mean)
    rng = np.random.default_rng() if rng is None else rng
    x, theta = np.meshgrid(*grid.axes_coords, indexing="ij")
    length = grid.axes_bounds[0][1]
    bundles = np.exp(-0.1 * (x**2 + wrap_angle(theta + np.pi / 2) ** 2)) + np.exp(
        -0.1 * ((x - length) ** 2 + wrap_angle(theta - np.pi / 2) ** 2)
    )
    network = bundles + rng.uniform(0, 2 * noise_mean, grid.shape)
    free = rng.uniform(0, 2 * noise_mean, grid.shape)
    return FieldCollection(
        [ScalarField(grid, network, label="N"), ScalarField(grid, free, label="F")]
    )


# --- analysis ----------------------------------------------------------------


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


def fit_orientation_line(x, theta) -> LineFit:
    """Fit Θ̄(x) = slope x + intercept by least squares (compare SI eq. 22).

    Returns:
        :class:`LineFit` with slope (rad per length), intercept (rad) and R².
    """
    x, theta = np.asarray(x, dtype=float), np.asarray(theta, dtype=float)
    slope, intercept = np.polyfit(x, theta, 1)
    r_squared = _r_squared(theta, slope * x + intercept)
    return LineFit(float(slope), float(intercept), r_squared)


def _r_squared(data, model) -> float:
    """Coefficient of determination 1 − Σ(data − model)² / Σ(data − mean)²."""
    total = np.sum((data - data.mean()) ** 2)
    return float(1 - np.sum((data - model) ** 2) / total) if total > 0 else 0.0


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
    from scipy.optimize import curve_fit

    x, theta = np.asarray(x, dtype=float), np.asarray(theta, dtype=float)

    def model(x, start, turn, center, width):
        return start + turn * special.expit((x - center) / width)

    span = x[-1] - x[0]
    guess = (theta[0], theta[-1] - theta[0], x[0] + span / 2, span / 10)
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


@dataclass(frozen=True)
class ActinParameters:
    """Parameters of an actin simulation (part 2); see :mod:`pollenpde.parameters`.

    Lengths and times are in the SI's model units.
    """

    beta1: float = parameter(
        SI_RATES[0],
        "Association rate β1 of free filaments with free ones",
        unit="1/time",
        source="SI",
        low=0.0,
    )
    beta2: float = parameter(
        SI_RATES[1],
        "Association rate β2 of free filaments with the network",
        unit="1/time",
        source="SI",
        low=0.0,
    )
    gamma: float = parameter(
        SI_RATES[2],
        "Dissociation rate γ of network filaments",
        unit="1/time",
        source="SI",
        low=0.0,
    )
    mu1: float = parameter(
        SI_RATES[3],
        "Rotational diffusivity μ1 of free filaments",
        unit="rad²/time",
        source="SI",
        low=0.0,
    )
    mu2: float = parameter(
        SI_RATES[4],
        "Translational diffusivity μ2 of free filaments along x",
        unit="length²/time",
        source="SI",
        low=0.0,
    )
    kernel_width: float = positive(
        KERNEL_WIDTH, "Width w of K1(x) = exp(−(x/w)²)", unit="length", source="SI"
    )
    kernel_strength: float = parameter(
        KERNEL_STRENGTH, "Value k2 of K2 on its window", source="SI", low=0.0
    )
    window_low: float = parameter(
        0.0,
        "Lower bound w_lo of |Θ − Θ′| where K2 = k2",
        unit="rad",
        source="reading of the garbled SI eq. 20",
        low=0.0,
        high=math.pi,
    )
    window_high: float = parameter(
        math.pi / 2,
        "Upper bound w_hi of |Θ − Θ′| where K2 = k2",
        unit="rad",
        source="reading of the garbled SI eq. 20",
        low=0.0,
        high=math.pi,
    )
    length: float = positive(
        40.0,
        "Distance L from the axis to the cortex",
        unit="length",
        source="choice: see docs/model.md, part 2",
    )
    num_x: int = parameter(40, "Cells along x", unit="cells", source="choice", low=3)
    num_theta: int = parameter(
        30, "Cells along Θ", unit="cells", source="choice: not a multiple of 4", low=4
    )
    noise_mean: float = positive(
        0.05, "Mean ξ̄ of the uniform noise of the initial state", unit="–", source="choice"
    )
    dt: float = positive(
        0.01,
        "Explicit Euler time step Δt",
        unit="time",
        source="choice: below the stability limit 0.022 of the default grid",
    )
    t_end: float = positive(600.0, "Duration of the run", unit="time", source="choice")
    interval: float = positive(2.0, "Time between stored frames", unit="time", source="choice")
    seed: int = parameter(1, "Seed of the noise", source="choice", low=0)  # fmt: skip

    def __post_init__(self):
        validate(self)
        if self.window_low >= self.window_high:
            raise ValueError(
                f"window_low must be smaller than window_high, got {self.window_low} "
                f">= {self.window_high}"
            )
        check_memory("the actin grid", self.memory_estimate())
        if self.interval < self.dt or self.interval > self.t_end:
            raise ValueError(
                f"interval must lie in [dt, t_end] = [{self.dt}, {self.t_end}], got {self.interval}"
            )
        limit = self.stable_time_step()
        if self.dt > limit:
            raise ValueError(
                f"dt = {self.dt} exceeds the explicit-Euler stability limit {limit:.4g} of "
                f"the diffusion terms on this grid; use dt <= {limit:.4g}"
            )

    def stable_time_step(self) -> float:
        """Largest stable explicit-Euler step of the diffusion terms: 1/(2μ1/ΔΘ² + 2μ2/Δx²).

        Infinite without diffusion (μ1 = μ2 = 0).
        """
        dx, dtheta = self.length / self.num_x, 2 * math.pi / self.num_theta
        rate = 2 * self.mu1 / dtheta**2 + 2 * self.mu2 / dx**2
        return math.inf if rate == 0 else 1 / rate

    def memory_estimate(self) -> float:
        """Bytes the run needs: the K1 matrix, the state, its copies and the buffers."""
        return 8.0 * (self.num_x**2 + 12 * self.num_x * self.num_theta)

    def make_pde(self) -> ActinNetworkPDE:
        """The :class:`ActinNetworkPDE` with these parameters."""
        return ActinNetworkPDE(
            self.beta1, self.beta2, self.gamma, self.mu1, self.mu2,
            kernel_width=self.kernel_width,
            kernel_strength=self.kernel_strength,
            window=(self.window_low, self.window_high),
        )  # fmt: skip

    def make_grid(self) -> CartesianGrid:
        """The grid of this simulation."""
        return actin_grid(self.length, self.num_x, self.num_theta)

    def make_initial_state(self) -> FieldCollection:
        """The SI's initial state on this grid, with the seeded noise."""
        rng = np.random.default_rng(self.seed)
        return initial_actin_state(self.make_grid(), self.noise_mean, rng=rng)


def run_summary(params: ActinParameters, history, storage) -> tuple[dict, dict]:
    """The numbers of a recorded actin run (SI Fig. 1), with units.

    Args:
        params: The run's parameters.
        history: Its :class:`~pollenpde.trackers.NetworkTracker`.
        storage: Its frames (the same times as `history`).

    Returns:
        (values, units)
    """
    if len(history.times) != len(storage):
        raise ValueError("the history and the storage must hold the same frames")
    fringe_time = history.fringe
    index = fringe_time.index
    x = storage[0].grid.axes_coords[0]
    theta = history.orientation[index]
    line = fit_orientation_line(x, theta)
    try:
        sigmoid = fit_orientation_sigmoid(x, theta)
        sigmoid_values = (sigmoid.r_squared, sigmoid.width)
    except RuntimeError:  # curve_fit found no optimum
        sigmoid_values = (float("nan"), float("nan"))
    density = density_profile(storage[index])
    late = wrap_angle(history.orientation[-1])
    values = {
        "length": params.length,
        "fringe_time": fringe_time.time,
        "fringe_step": fringe_time.steps(params.dt),
        "transient_end": fringe_time.transient_end,
        "slope": line.slope,
        "intercept": line.intercept,
        "r_squared": line.r_squared,
        "slope_over_pi_per_length": line.slope * params.length / np.pi,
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
        "slope": "rad per length", "intercept": "rad (eq. 22: −π/2)",
        "slope_over_pi_per_length": "eq. 22: −1, mirror: +1",
        "density_variation_at_fringe": "std/mean of ∫N dΘ along x",
        "late_orientation_axis": "rad (bundles: −π/2)",
        "late_orientation_cortex": "rad (bundles: +π/2)",
        "mass_drift": "|Δ∫∫(N+F)| / ∫∫(N+F)", "t_end": "model time",
    }  # fmt: skip
    return values, units
