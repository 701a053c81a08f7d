"""Tests of the actin network model (docs/model.md, part 2)."""

import math

import numpy as np
import pde
import pytest

from pollenpde import actin
from pollenpde.actin import (
    ActinNetworkPDE,
    ActinParameters,
    actin_grid,
    detect_fringe_time,
    fit_orientation_line,
    fit_orientation_sigmoid,
    initial_actin_state,
    mean_orientation,
)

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
    # the compiled path: box sums in Θ, then one BLAS product in x
    buffer = np.empty((9, 36))
    _, fast = actin._convolve_pair(
        data, data, kernel.spatial_matrix, kernel.offset_ranges, kernel.angular_weight, buffer
    )
    assert np.max(np.abs(fast - direct)) <= 1e-10 * np.max(np.abs(direct))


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
        state, t_range=steps * 0.01, dt=0.01, solver="euler", adaptive=False,
        backend="numba", tracker=None,
    )  # fmt: skip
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
