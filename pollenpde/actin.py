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
symmetric kernel, ∫∫(N + F) is conserved exactly. ``boundary_x="periodic"``
instead makes x periodic too, with K1 periodised (a circular convolution): the
domain of the linear stability analysis (:func:`growth_rate`).

**The x pass.** K1 sampled on the grid is numerically of low rank (its
eigenvalues fall like a Gaussian: rank 14 of 128 at L = 40 and w = 20, 25 at
L = 100). The compiled right-hand side uses its truncated eigendecomposition
K1 ≈ U Vᵀ (eigenvalues below 10⁻¹⁵ of the largest dropped): it projects onto
the r factors, runs the box sums in Θ on those r rows, and expands back. Those
are two small products, run with one BLAS thread (threadpoolctl, in
:func:`~pollenpde.simulation.simulate_actin` and the sweep's workers), so
OpenBLAS's own threads cannot collapse them on a busy machine.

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

import contextlib
import math
import warnings
from dataclasses import dataclass

import numba
import numpy as np
from pde import CartesianGrid, FieldCollection, PDEBase, ScalarField
from scipy import special

from ._validation import check_choice, check_count, check_non_negative, check_positive
from .parameters import check_memory, parameter, positive, validate

#: Rates (β1, β2, γ, μ1, μ2) of the SI (text after eq. 18).
SI_RATES = (0.5, 0.5, 0.1, 1.0, 0.5)
#: Width of the spatial kernel K1(x) = exp(−(x/w)²) (SI eq. 21).
KERNEL_WIDTH = 20.0
#: Value k2 of the angular kernel K2 on its window (SI eq. 20).
KERNEL_STRENGTH = 0.4
#: The SI's fringe time t_i in time steps, read off its Fig. 1C.
SI_FRINGE_STEPS = 10000
#: Default mean ξ̄ of the initial noise: with L = 40 it meets 5 of the SI's 8
#: statements, the most any setting of examples/actin_claims.toml meets
#: (docs/model.md, part 2).
NOISE_MEAN = 0.02
#: Boundary conditions along x: the SI's bounded domain, or periodic.
BOUNDARIES_X = ("no-flux", "periodic")
#: Eigenvalues of the K1 matrix below this fraction of the largest are
#: dropped from its factorisation (a few ulp: round-off level).
LOW_RANK_TOLERANCE = 1e-15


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
        spatial_matrix: (num_x, num_x) array K1(x_i − x_i′) Δx (periodised,
            Σ_n K1(x_i − x_i′ + nL) Δx, on a periodic x axis).
        spatial_factors: (left, right), each (num_x, r): spatial_matrix ≈
            left @ right.T, its eigendecomposition truncated at
            :data:`LOW_RANK_TOLERANCE`; r is ``spatial_rank``.
        angular_matrix: (num_theta, num_theta) circulant array K2(Θ_j − Θ_j′) ΔΘ.
        offset_ranges: (2, 2) int array; K2(mΔΘ) = strength exactly for the
            offsets m in the two inclusive ranges (empty ranges have hi < lo).
        angular_weight: strength ΔΘ.
    """

    def __init__(self, grid, width: float, strength: float, window, periodic: bool = False):
        _check_grid(grid)
        x, theta = grid.axes_coords
        dx, dtheta = grid.discretization
        self.grid = grid
        self.width, self.strength, self.window = width, strength, tuple(window)
        self.periodic = periodic
        self.spatial_matrix = np.ascontiguousarray(self._k1(x[:, None] - x[None, :]) * dx)
        self.spatial_factors = self._factorise(self.spatial_matrix)
        self.spatial_rank = self.spatial_factors[0].shape[1]
        self.angular_matrix = (
            angular_kernel(theta[:, None] - theta[None, :], strength, window) * dtheta
        )
        num = len(theta)
        inside = angular_kernel(np.arange(num) * dtheta, strength, window) > 0
        self.offset_ranges = self._ranges(inside)
        self.angular_weight = strength * dtheta

    def _k1(self, difference):
        """K1 of the differences x − x′; periodised (its images within 8 widths) if periodic."""
        if not self.periodic:
            return spatial_kernel(difference, self.width)
        length = self.grid.axes_bounds[0][1] - self.grid.axes_bounds[0][0]
        count = math.ceil(8 * self.width / length)
        return sum(
            spatial_kernel(difference + n * length, self.width) for n in range(-count, count + 1)
        )

    @staticmethod
    def _factorise(matrix) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) with matrix ≈ left @ right.T from its eigenvalues above tolerance."""
        values, vectors = np.linalg.eigh(matrix)
        keep = np.abs(values) > LOW_RANK_TOLERANCE * np.abs(values).max()
        right = np.ascontiguousarray(vectors[:, keep])
        return np.ascontiguousarray(right * values[keep]), right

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
                    self._k1(xi - x)[:, None]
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
def _convolve_pair(network, free, left, right, ranges, weight):
    """K∗N and K∗F as an (nx, 2nθ) array [KN | KF].

    K∗F = K1 F K2ᵀ ≈ left (rightᵀ F) K2ᵀ: the x pass projects onto the r
    factors first (one small product), the box sums in Θ run on r rows instead
    of nx, and a second small product expands back. Run it with one BLAS
    thread (:func:`~pollenpde.simulation.simulate_actin` does).
    """
    num = network.shape[1]
    reduced = np.dot(right.T, np.concatenate((network, free), axis=1))
    boxed = np.empty_like(reduced)
    _box_sum(reduced[:, :num], ranges, weight, boxed[:, :num])
    _box_sum(reduced[:, num:], ranges, weight, boxed[:, num:])
    return np.dot(left, boxed)


@numba.njit(cache=True, fastmath=True)
def _actin_rate(state, factors, ranges, weight, rates, inv_dx2, inv_dtheta2, periodic_x, out):
    """Right-hand side of SI eq. 18 into `out`; `state` and `out` are (2, nx, nθ).

    `factors` is the kernel's (left, right); `periodic_x` wraps the x Laplacian
    (else no flux: the ghost cell equals the boundary cell). Θ is periodic;
    its two edge columns are done apart from the rest, so that the inner loop
    has no branches.
    """
    network, free = state[0], state[1]
    num_x, num = network.shape
    both = _convolve_pair(network, free, factors[0], factors[1], ranges, weight)
    for i in range(num_x):
        i_low = i - 1 if i > 0 else (num_x - 1 if periodic_x else 0)
        i_high = i + 1 if i < num_x - 1 else (0 if periodic_x else num_x - 1)
        rows = (network[i], free[i], free[i_low], free[i_high], both[i, :num], both[i, num:])
        _cell(rows, 0, num - 1, 1, rates, inv_dx2, inv_dtheta2, out[0, i], out[1, i])
        for j in range(1, num - 1):
            _cell(rows, j, j - 1, j + 1, rates, inv_dx2, inv_dtheta2, out[0, i], out[1, i])
        _cell(rows, num - 1, num - 2, 0, rates, inv_dx2, inv_dtheta2, out[0, i], out[1, i])


@numba.njit(cache=True, fastmath=True, inline="always")
def _cell(rows, j, j_low, j_high, rates, inv_dx2, inv_dtheta2, out_network, out_free):
    """Eq. 18 at one cell j of a row; `rows` = (N, F, F below, F above, K∗N, K∗F)."""
    network, free, below, above, kn, kf = rows
    beta1, beta2, gamma, mu1, mu2 = rates[0], rates[1], rates[2], rates[3], rates[4]
    n, f = network[j], free[j]
    laplace_theta = (free[j_low] - 2 * f + free[j_high]) * inv_dtheta2
    laplace_x = (below[j] - 2 * f + above[j]) * inv_dx2
    out_network[j] = beta1 * f * kf[j] + beta2 * n * kf[j] - gamma * n
    out_free[j] = (
        -beta1 * f * kn[j] - beta2 * f * kf[j] + gamma * n + mu1 * laplace_theta + mu2 * laplace_x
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
        boundary_x: str = BOUNDARIES_X[0],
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
            boundary_x: ``"no-flux"`` (the SI's bounded domain, K1 not
                wrapped) or ``"periodic"`` (x periodic, K1 periodised).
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
        self.boundary_x = check_choice("boundary_x", boundary_x, BOUNDARIES_X)
        self._kernels: dict = {}

    def kernel(self, grid) -> BindingKernel:
        """The binding kernel on `grid`, made once per grid."""
        key = (tuple(grid.axes_bounds), tuple(grid.shape))
        if key not in self._kernels:
            self._kernels[key] = BindingKernel(
                grid, self.kernel_width, self.kernel_strength, self.window,
                periodic=self.boundary_x == "periodic",
            )  # fmt: skip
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
        if self.boundary_x == "periodic":
            padded = np.pad(free, ((1, 1), (0, 0)), mode="wrap")
        else:  # no flux: the ghost cell equals the boundary cell
            padded = np.pad(free, ((1, 1), (0, 0)), mode="edge")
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
        grid or process compiles only this thin wrapper. Its two small
        products call BLAS; run it with one BLAS thread, as
        :func:`~pollenpde.simulation.simulate_actin` does.
        """
        self._check_state(state)
        kernel = self.kernel(state.grid)
        factors, ranges, weight = (
            kernel.spatial_factors,
            kernel.offset_ranges,
            kernel.angular_weight,
        )
        rates = np.array(self.rates)
        dx, dtheta = state.grid.discretization
        inv_dx2, inv_dtheta2 = 1 / dx**2, 1 / dtheta**2
        periodic_x = self.boundary_x == "periodic"

        def evolution_rate(state_data, t=0):
            out = np.empty_like(state_data)
            _actin_rate(
                state_data, factors, ranges, weight, rates, inv_dx2, inv_dtheta2, periodic_x, out
            )
            return out

        return evolution_rate


def initial_actin_state(
    grid, noise_mean: float = NOISE_MEAN, rng: np.random.Generator | None = None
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
    boundary_x: str = parameter(
        BOUNDARIES_X[0],
        "Boundary along x: the SI's bounded domain, or periodic (K1 periodised)",
        source="SI (no-flux); periodic for the linear stability analysis",
        choices=BOUNDARIES_X,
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
        NOISE_MEAN, "Mean ξ̄ of the uniform noise of the initial state", unit="–",
        source="choice: the most SI statements (5 of 8; examples/actin_claims.toml)",
    )  # fmt: skip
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
            boundary_x=self.boundary_x,
        )  # fmt: skip

    def make_grid(self) -> CartesianGrid:
        """The grid of this simulation."""
        return actin_grid(self.length, self.num_x, self.num_theta)

    def make_initial_state(self) -> FieldCollection:
        """The SI's initial state on this grid, with the seeded noise."""
        rng = np.random.default_rng(self.seed)
        return initial_actin_state(self.make_grid(), self.noise_mean, rng=rng)


def orientation_fits(history, storage) -> dict:
    """The fits of Θ̄(x) at t_i (SI eq. 22 and its alternative), by name.

    ``"line"``; ``"weighted line"``, each x weighted by the network density
    ∫N dΘ there; and ``"sigmoid"`` unless curve_fit finds no optimum.

    Args:
        history: The run's :class:`~pollenpde.trackers.NetworkTracker`.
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
        history: Its :class:`~pollenpde.trackers.NetworkTracker`.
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


# --- linear stability of the homogeneous state ---------------------------------


def kernel_transform(q, m, params: ActinParameters | None = None):
    r"""K̂(q, m) = K̂1(q) K̂2(m): the continuous Fourier transform of the kernel.

    .. math::
        \hat K_1(q) = w\sqrt{\pi}\, e^{-(wq)^2/4}, \qquad
        \hat K_2(m) = 2 k_2 \frac{\sin(m w_{hi}) - \sin(m w_{lo})}{m}
        \quad (2 k_2 (w_{hi} - w_{lo}) \text{ at } m = 0)

    Args:
        q: Wavenumbers along x (1/length).
        m: Angular mode numbers (integers).
        params: The :class:`ActinParameters` (default: the SI's).
    """
    params = ActinParameters() if params is None else params
    q, m = np.asarray(q, dtype=float), np.asarray(m, dtype=float)
    width, strength = params.kernel_width, params.kernel_strength
    low, high = params.window_low, params.window_high
    spatial = width * math.sqrt(math.pi) * np.exp(-((width * q) ** 2) / 4)
    with np.errstate(invalid="ignore", divide="ignore"):
        angular = np.where(
            m == 0, 2 * strength * (high - low),
            2 * strength * (np.sin(m * high) - np.sin(m * low)) / np.where(m == 0, 1, m),
        )  # fmt: skip
    return spatial * angular


def homogeneous_state(mass: float, params: ActinParameters | None = None) -> tuple[float, float]:
    r"""The homogeneous steady state (N0, F0) of eq. 18 with N0 + F0 = `mass`.

    With K∗F0 = K̄ F0 (K̄ = K̂(0, 0)), ∂t N = 0 reads
    β1 K̄ F0² + β2 K̄ N0 F0 = γ N0, and ∂t F = 0 is the same equation when
    β1 = β2 = β (the case in which mass is conserved). Then it is linear in F0:

    .. math::
        F_0 = \frac{\gamma M}{\beta \bar K M + \gamma}, \qquad N_0 = M - F_0 .

    Args:
        mass: M = N0 + F0 per unit length and angle.
        params: The :class:`ActinParameters` (default: the SI's).

    Raises:
        ValueError: if β1 ≠ β2 (no homogeneous state of fixed mass is steady
            for both fields) or the mass is not positive.
    """
    params = ActinParameters() if params is None else params
    check_positive("mass", mass)
    if params.beta1 != params.beta2:
        raise ValueError(
            f"a homogeneous steady state of given mass needs beta1 == beta2, got "
            f"{params.beta1} and {params.beta2}"
        )
    k_bar = float(kernel_transform(0.0, 0, params))
    rate = params.beta1 * k_bar * mass + params.gamma
    free = params.gamma * mass / rate if rate > 0 else mass
    return mass - free, free


def stability_matrix(q, m, mass: float, params: ActinParameters | None = None) -> np.ndarray:
    r"""The 2 × 2 matrix of eq. 18 linearised about :func:`homogeneous_state`.

    For perturbations (n, f) e^{σt + i(qx + mΘ)}, with K̂ = K̂(q, m) and
    K̄ = K̂(0, 0), σ is an eigenvalue of

    .. math::
        J = \begin{pmatrix}
            \beta_2 \bar K F_0 - \gamma &
            \beta_1 F_0 (\hat K + \bar K) + \beta_2 N_0 \hat K \\
            \gamma - \beta_1 F_0 \hat K &
            -\beta_1 \bar K N_0 - \beta_2 F_0 (\hat K + \bar K) - \mu_1 m^2 - \mu_2 q^2
        \end{pmatrix}.

    Its columns sum to zero at q = m = 0: the mass mode is neutral.

    Returns:
        Array of shape (..., 2, 2) over the broadcast shape of q and m.
    """
    params = ActinParameters() if params is None else params
    network, free = homogeneous_state(mass, params)
    b1, b2, gamma = params.beta1, params.beta2, params.gamma
    k_hat = kernel_transform(q, m, params)
    k_bar = float(kernel_transform(0.0, 0, params))
    q, m = np.broadcast_arrays(np.asarray(q, dtype=float), np.asarray(m, dtype=float))
    matrix = np.empty((*q.shape, 2, 2))
    matrix[..., 0, 0] = b2 * k_bar * free - gamma
    matrix[..., 0, 1] = b1 * free * (k_hat + k_bar) + b2 * network * k_hat
    matrix[..., 1, 0] = gamma - b1 * free * k_hat
    matrix[..., 1, 1] = (
        -b1 * k_bar * network - b2 * free * (k_hat + k_bar) - params.mu1 * m**2 - params.mu2 * q**2
    )
    return matrix


def growth_rate(q, m, mass: float, params: ActinParameters | None = None):
    """σ(q, m): the largest real part of the eigenvalues of :func:`stability_matrix` (1/time).

    Positive σ: the mode grows from the homogeneous state; it takes about
    ln(1/ξ̄)/σ for noise of amplitude ξ̄ to reach order one.
    """
    return np.linalg.eigvals(stability_matrix(q, m, mass, params)).real.max(axis=-1)


def fastest_mode(mass: float, params: ActinParameters | None = None, periodic_length=None):
    """(q, m, σ) of the fastest-growing mode; q on the periodic domain's 2πk/L if given.

    Scans q in [0, 1] (1/length) and the angular modes 0 … 12.
    """
    params = ActinParameters() if params is None else params
    if periodic_length is None:
        q = np.linspace(0.0, 1.0, 401)
    else:
        q = 2 * np.pi * np.arange(0, int(periodic_length / (2 * np.pi)) + 1) / periodic_length
    m = np.arange(0, 13)
    sigma = growth_rate(q[:, None], m[None, :], mass, params)
    i, j = np.unravel_index(np.argmax(sigma), sigma.shape)
    return float(q[i]), int(m[j]), float(sigma[i, j])
