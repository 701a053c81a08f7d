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
:func:`~pollenpde.physics.actin.simulation.simulate_actin` and the sweep's workers), so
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

import math

import numba
import numpy as np
from pde import CartesianGrid, FieldCollection, PDEBase, ScalarField

from ...core.checks import check_choice, check_count, check_non_negative, check_positive
from ..constants import KERNEL_STRENGTH, KERNEL_WIDTH, SI_RATES
from .parameters import BOUNDARIES_X, NOISE_MEAN, ActinParameters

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
    thread (:func:`~pollenpde.physics.actin.simulation.simulate_actin` does).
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


@numba.njit(cache=True, fastmath=True)
def _actin_euler(
    state, steps, dt, factors, ranges, weight, rates, inv_dx2, inv_dtheta2, periodic_x
):
    """`steps` explicit-Euler steps N, F ← N, F + dt ∂ₜ(N, F) of SI eq. 18 on `state` (in
    place); the other arguments are those of :func:`_actin_rate`."""
    rate = np.empty_like(state)
    flat_state, flat_rate = state.reshape(-1), rate.reshape(-1)
    for _ in range(steps):
        _actin_rate(state, factors, ranges, weight, rates, inv_dx2, inv_dtheta2, periodic_x, rate)
        for index in range(flat_state.size):
            flat_state[index] += dt * flat_rate[index]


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
            window: Bounds (w_lo, w_hi) of ∣Θ − Θ′∣ in rad where K2 = k2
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
        :func:`~pollenpde.physics.actin.simulation.simulate_actin` does.
        """
        arguments = self._kernel_arguments(state)

        def evolution_rate(state_data, t=0):
            out = np.empty_like(state_data)
            _actin_rate(state_data, *arguments, out)  # type: ignore[call-arg]  # (numba stub)
            return out

        return evolution_rate

    def euler_kernel(self, state: FieldCollection):
        """The cached explicit-Euler kernel of SI eq. 18 and its arguments, for
        :class:`~pollenpde.numerics.compiled_euler.CompiledEulerSolver`: compiled once per
        machine, whatever the grid and the parameters."""
        return _actin_euler, self._kernel_arguments(state)

    def _kernel_arguments(self, state: FieldCollection) -> tuple:
        """(factors, ranges, weight, rates, 1/Δx², 1/ΔΘ², periodic x) of the kernels."""
        self._check_state(state)
        kernel = self.kernel(state.grid)
        factors = kernel.spatial_factors
        dx, dtheta = state.grid.discretization
        periodic_x = self.boundary_x == "periodic"
        return (factors, kernel.offset_ranges, kernel.angular_weight, np.array(self.rates),
                1 / dx**2, 1 / dtheta**2, periodic_x)  # fmt: skip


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


def build_actin_model(params: ActinParameters) -> ActinNetworkPDE:
    """The :class:`ActinNetworkPDE` of the ``[actin]`` parameters."""
    return ActinNetworkPDE(
        params.beta1, params.beta2, params.gamma, params.mu1, params.mu2,
        kernel_width=params.kernel_width,
        kernel_strength=params.kernel_strength,
        window=(params.window_low, params.window_high),
        boundary_x=params.boundary_x,
    )  # fmt: skip


def build_actin_grid(params: ActinParameters) -> CartesianGrid:
    """The (x, Θ) grid of the ``[actin]`` parameters."""
    return actin_grid(params.length, params.num_x, params.num_theta)


def build_initial_state(params: ActinParameters) -> FieldCollection:
    """The SI's initial state on the grid of the ``[actin]`` parameters, with their
    seeded noise."""
    rng = np.random.default_rng(params.seed)
    return initial_actin_state(build_actin_grid(params), params.noise_mean, rng=rng)
