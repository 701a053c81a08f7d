"""Tests of the actin network model (docs/model.md, part 2)."""

import math

import numpy as np
import pde
import pytest

from pollenpde import (
    ActinNetworkPDE,
    ActinParameters,
    actin_grid,
    fit_orientation_line,
    initial_actin_state,
    mean_orientation,
)
from pollenpde.numerics.compiled_euler import CompiledEulerSolver
from pollenpde.physics import actin
from pollenpde.physics.actin import model as actin_model
from pollenpde.physics.actin.analysis import detect_fringe_time, fit_orientation_sigmoid
from pollenpde.physics.actin.model import build_actin_grid, build_actin_model

BAND = (math.pi / 2 - 0.4, math.pi / 2)


def random_state(grid, rng):
    data = rng.uniform(0.1, 1.0, (2, *grid.shape))
    return pde.FieldCollection(
        [pde.ScalarField(grid, data[0], label="N"), pde.ScalarField(grid, data[1], label="F")]
    )


def mirror(data):
    """Θ → π − Θ maps cell j to cell (n/2 − 1 − j) mod n on the grid of actin_grid."""
    return np.roll(data[..., ::-1], data.shape[-1] // 2, axis=-1)


def test_grid_layout():
    grid = actin_grid(40.0, 10, 12)
    assert grid.shape == (10, 12)
    assert tuple(grid.periodic) == (False, True)
    x, theta = grid.axes_coords
    assert x[0] == pytest.approx(2.0) and x[-1] == pytest.approx(38.0)  # cell centres
    assert theta[0] == pytest.approx(-np.pi + np.pi / 12)
    with pytest.raises(ValueError, match="num_theta"):
        actin_grid(40.0, 10, 2)


@pytest.mark.parametrize("window", [(0.0, math.pi / 2), BAND])
def test_fast_convolution_matches_double_sum(window, rng):
    grid = actin_grid(30.0, 9, 18)  # ΔΘ = 20°: no cell on a window edge
    kernel = ActinNetworkPDE(window=window).kernel(grid)
    data = rng.uniform(0, 1, grid.shape)
    direct = kernel.convolve_direct(data)
    assert np.max(np.abs(kernel.convolve(data) - direct)) <= 1e-10 * np.max(np.abs(direct))
    # the compiled path: box sums in Θ, then the low-rank product in x
    _, fast = compiled_convolution(kernel, data)
    assert np.max(np.abs(fast - direct)) <= 1e-10 * np.max(np.abs(direct))


def compiled_convolution(kernel, data):
    """(K∗data, K∗data) by the compiled right-hand side's convolution."""
    left, right = kernel.spatial_factors
    both = actin_model._convolve_pair(data, data, left, right, kernel.offset_ranges,
                                kernel.angular_weight)  # fmt: skip
    return both[:, : data.shape[1]], both[:, data.shape[1] :]


@pytest.mark.parametrize("boundary_x", ["no-flux", "periodic"])
@pytest.mark.parametrize("length", [40.0, 100.0])
def test_low_rank_x_pass_agrees_with_the_double_sum(length, boundary_x, rng):
    """The truncated K1 (rank 14 of 128 at L = 40) against the literal double sum, 1e-12."""
    grid = actin_grid(length, 128, 12)
    kernel = ActinNetworkPDE(boundary_x=boundary_x).kernel(grid)
    assert kernel.spatial_rank < 128 / 3
    data = rng.uniform(0, 1, grid.shape)
    direct = kernel.convolve_direct(data)
    _, fast = compiled_convolution(kernel, data)
    assert np.max(np.abs(fast - direct)) <= 1e-12 * np.max(np.abs(direct))
    assert np.max(np.abs(kernel.convolve(data) - direct)) <= 1e-12 * np.max(np.abs(direct))


def test_kernel_window_edges():
    """Lower edge inside, upper edge outside (ΔΘ = 22.5° divides π/2)."""
    grid = actin_grid(10.0, 3, 16)
    kernel = ActinNetworkPDE().kernel(grid)
    assert kernel.offset_ranges.tolist() == [[-3, 3], [1, 0]]  # |m| ΔΘ < π/2, m = 0 included
    band = ActinNetworkPDE(window=(math.pi / 4, math.pi / 2)).kernel(grid)
    assert band.offset_ranges.tolist() == [[-3, -2], [2, 3]]


def test_numba_matches_numpy(rng):
    grid = actin_grid(40.0, 11, 14)
    state = random_state(grid, rng)
    for eq in (ActinNetworkPDE(), ActinNetworkPDE(beta1=0.2, window=BAND)):
        expected = eq.evolution_rate(state).data
        compiled = eq.make_pde_rhs(state, backend="numba")(state.data, 0.0)
        np.testing.assert_allclose(compiled, expected, rtol=1e-12, atol=1e-14)


def test_noise_free_rate_is_mirror_symmetric(rng):
    grid = actin_grid(40.0, 10, 20)
    eq = ActinNetworkPDE()
    bundles = initial_actin_state(grid, noise_mean=1e-300, rng=rng)  # noise below round-off
    rate = eq.evolution_rate(bundles).data
    np.testing.assert_allclose(rate, mirror(rate), atol=1e-13)
    # and the operator commutes with the mirror for any state
    state = random_state(grid, rng)
    mirrored = state.copy()
    mirrored.data[:] = mirror(state.data)
    np.testing.assert_allclose(
        eq.evolution_rate(mirrored).data, mirror(eq.evolution_rate(state).data), atol=1e-13
    )


def _total_after(eq, state, steps):
    result = eq.solve(
        state, t_range=steps * 0.01, dt=0.01, solver=CompiledEulerSolver, tracker=None
    )
    return sum(field.integral for field in result)


def test_mass_conserved_for_equal_rates(rng):
    grid = actin_grid(40.0, 12, 18)
    state = initial_actin_state(grid, rng=rng)
    before = sum(field.integral for field in state)
    after = _total_after(ActinNetworkPDE(), state, 3000)
    assert abs(after - before) <= 1e-10 * before
    # β1 ≠ β2 breaks the conservation visibly
    unequal = _total_after(ActinNetworkPDE(beta1=0.2, beta2=0.5), state, 3000)
    assert abs(unequal - before) > 1e-3 * before


def test_initial_state(rng):
    grid = actin_grid(40.0, 20, 24)
    state = initial_actin_state(grid, noise_mean=0.05, rng=rng)
    assert [f.label for f in state] == ["N", "F"]
    free = state[1].data
    assert free.min() >= 0 and free.max() <= 0.1
    assert free.mean() == pytest.approx(0.05, rel=0.1)
    # the bundles: barbed ends backward at the axis, forward at the cortex
    theta = grid.axes_coords[1]
    assert theta[np.argmax(state[0].data[0])] == pytest.approx(-np.pi / 2, abs=0.3)
    assert theta[np.argmax(state[0].data[-1])] == pytest.approx(np.pi / 2, abs=0.3)
    with pytest.raises(ValueError, match="noise_mean"):
        initial_actin_state(grid, noise_mean=0)


def test_mean_orientation_and_fits():
    grid = actin_grid(40.0, 30, 64)
    x, theta = grid.axes_coords
    truth = -np.pi / 40 * x - np.pi / 2  # eq. 22, running through −π
    network = np.exp(5 * np.cos(theta[None, :] - truth[:, None]))
    measured = mean_orientation(network, grid)
    np.testing.assert_allclose(measured - measured[0] + truth[0], truth, atol=1e-10)
    assert measured[0] == pytest.approx(truth[0], abs=1e-10)
    fit = fit_orientation_line(x, measured)
    assert fit.slope == pytest.approx(-np.pi / 40, rel=1e-9)
    assert fit.intercept == pytest.approx(-np.pi / 2, abs=1e-9)
    assert fit.r_squared == pytest.approx(1.0, abs=1e-12)
    step = -np.pi / 2 - np.pi / (1 + np.exp(-(x - 20) / 2.0))
    sigmoid = fit_orientation_sigmoid(x, step)
    assert sigmoid.center == pytest.approx(20, rel=1e-6)
    assert sigmoid.width == pytest.approx(2.0, rel=1e-6)
    assert sigmoid.r_squared > fit_orientation_line(x, step).r_squared


def test_detect_fringe_time_on_a_known_series():
    times = np.linspace(0, 400, 401)
    # binding transient (fast rise) plus a slow logistic rise centred at t = 250
    totals = 10 * (1 - np.exp(-times)) + 2 / (1 + np.exp(-(times - 250) / 20))
    fringe = detect_fringe_time(times, totals)
    assert fringe.time == pytest.approx(250, abs=1)
    assert 0 < fringe.transient_end < 50
    assert fringe.steps(0.01) == 25000
    with pytest.raises(ValueError, match="never rises again"):
        detect_fringe_time(times, 1 - np.exp(-times))


def test_parameters_validate():
    assert ActinParameters().stable_time_step() > ActinParameters().dt
    with pytest.raises(ValueError, match="stability limit"):
        ActinParameters(dt=0.5)
    with pytest.raises(ValueError, match="window"):
        ActinParameters(window_low=2.0, window_high=1.0)
    with pytest.raises(ValueError, match="beta1"):
        ActinParameters(beta1=-1)
    with pytest.raises(ValueError, match="interval"):
        ActinParameters(interval=1e-4)


def test_state_must_be_on_an_actin_grid():
    grid = pde.CartesianGrid([[0, 1], [0, 1]], [4, 4], periodic=[False, False])
    state = pde.FieldCollection([pde.ScalarField(grid, 1.0), pde.ScalarField(grid, 1.0)])
    with pytest.raises(ValueError, match="actin_grid"):
        ActinNetworkPDE().evolution_rate(state)


def test_kernel_transform_and_homogeneous_state():
    params = actin.ActinParameters()
    k_bar = float(actin.kernel_transform(0.0, 0, params))
    assert k_bar == pytest.approx(20 * math.sqrt(math.pi) * 0.4 * math.pi, rel=1e-12)
    network, free = actin.homogeneous_state(0.1, params)
    assert network + free == pytest.approx(0.1, rel=1e-14)
    # steady: β K̄ F0² + β K̄ N0 F0 = γ N0
    assert 0.5 * k_bar * free * (free + network) == pytest.approx(0.1 * network, rel=1e-12)
    matrix = actin.stability_matrix(0.0, 0, 0.1, params)
    np.testing.assert_allclose(matrix.sum(axis=0), 0.0, atol=1e-15)  # the mass mode is neutral
    with pytest.raises(ValueError, match="beta1 == beta2"):
        actin.homogeneous_state(0.1, actin.ActinParameters(beta1=0.4))


def mode_growth(params, mass, k, m, eps=1e-6, start=20.0, end=60.0):
    """Measured growth rate of one mode of the periodic model from the homogeneous state."""
    eq, grid = build_actin_model(params), build_actin_grid(params)
    network, free = actin.homogeneous_state(mass, params)
    x, theta = np.meshgrid(*grid.axes_coords, indexing="ij")
    q = 2 * np.pi * k / params.length
    phase = np.exp(-1j * (q * x + m * theta))
    state = pde.FieldCollection([
        pde.ScalarField(grid, network + eps * np.cos(q * x + m * theta), label="N"),
        pde.ScalarField(grid, np.full(grid.shape, free), label="F"),
    ])  # fmt: skip
    amplitudes, now = [], 0.0
    for later in (start, end):
        state = eq.solve(state, t_range=(now, later), dt=params.dt, solver=CompiledEulerSolver,
                         tracker=None)  # fmt: skip
        now = later
        amplitudes.append(abs(np.sum((state[0].data - state[0].data.mean()) * phase)))
    return math.log(amplitudes[1] / amplitudes[0]) / (end - start), q


@pytest.mark.parametrize("k, m", [(1, 0), (0, 1), (0, 2)])
def test_growth_rate_matches_the_simulated_growth_of_one_mode(k, m):
    """Unstable (1, 0) and (0, 1), stable (0, 2): within 3 % (measured: ≤ 0.2 %)."""
    params = actin.ActinParameters(boundary_x="periodic", num_x=32, num_theta=62, dt=0.005)
    measured, q = mode_growth(params, 0.1, k, m)
    predicted = float(actin.growth_rate(q, m, 0.1, params))
    assert (predicted > 0) == (m < 2)
    assert measured == pytest.approx(predicted, rel=0.03)


def test_periodic_model_conserves_mass_and_keeps_the_homogeneous_state():
    params = actin.ActinParameters(boundary_x="periodic", num_x=32, num_theta=62, dt=0.005)
    eq, grid = build_actin_model(params), build_actin_grid(params)
    network, free = actin.homogeneous_state(0.1, params)
    state = pde.FieldCollection([pde.ScalarField(grid, network, label="N"),
                                 pde.ScalarField(grid, free, label="F")])  # fmt: skip
    rate = eq.evolution_rate(state)
    assert np.abs(rate[0].data).max() <= 1e-9 * network  # discrete and continuous K̄ agree
    compiled = eq.make_pde_rhs(state, backend="numba")(state.data, 0.0)
    np.testing.assert_allclose(compiled, rate.data, atol=1e-14)


def test_density_weighted_line_fit_ignores_empty_positions():
    x = np.linspace(0, 40, 41)
    theta = -np.pi * x / 40 - np.pi / 2
    theta[:5] += 1.0  # positions that hold almost no network
    weights = np.ones_like(x)
    weights[:5] = 1e-9
    plain = fit_orientation_line(x, theta)
    weighted = fit_orientation_line(x, theta, weights=weights)
    assert plain.r_squared < 0.99
    assert weighted.r_squared == pytest.approx(1.0, abs=1e-8)
    assert weighted.slope == pytest.approx(-np.pi / 40, rel=1e-6)
