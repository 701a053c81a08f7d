"""Tests of the transport as a compiled stencil on the grid's cell array (issue 21)."""

import numpy as np
import pde
import pytest

from pollenpde import VesicleParameters, build_vesicle_model
from pollenpde.numerics.finite_volume import ADVECTION_SCHEMES
from pollenpde.numerics.grid_stencil import stencil_euler


def _model(geometry, crowded, advection="hybrid"):
    fraction = {} if crowded else {"max_volume_fraction": "none", "inflow_density": 20.0}
    params = VesicleParameters(geometry=geometry, spacing=0.8, advection=advection, **fraction)
    return build_vesicle_model(params)


def _random_state(model, rng):
    top = model.params.capacity if model.crowding is not None else 40.0
    return pde.ScalarField(model.grid, rng.uniform(0, top, model.grid.shape) * model.domain_mask)


@pytest.mark.parametrize("advection", ADVECTION_SCHEMES)
@pytest.mark.parametrize("crowded", [True, False])
@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_the_compiled_rate_is_the_sparse_transport(geometry, crowded, advection, rng):
    """py-pde's compiled right-hand side equals the numpy sparse one to round-off, and is
    zero outside the domain."""
    model = _model(geometry, crowded, advection)
    state = _random_state(model, rng)
    compiled = model.make_pde_rhs(state, backend="numba")(state.data, 0.0)
    numpy_rate = model.evolution_rate(state).data
    np.testing.assert_allclose(compiled, numpy_rate, rtol=1e-12, atol=1e-12 * abs(numpy_rate).max())
    assert np.all(compiled[~model.domain_mask] == 0)


@pytest.mark.parametrize("steps", [1, 2, 5])
def test_euler_steps_are_numpy_euler_steps(steps, rng):
    """An odd or even number of kernel steps gives the numpy steps ρ ← ρ + dt f(ρ)."""
    model = _model("axisymmetric", crowded=True)
    state, dt = _random_state(model, rng), model.time_step()
    expected = state.copy()
    for _ in range(steps):
        expected.data += dt * model.evolution_rate(expected).data
    data = np.ascontiguousarray(state.data)
    kernel, arguments = model.euler_kernel(state)
    assert kernel is stencil_euler
    kernel(data, steps, dt, *arguments)
    np.testing.assert_allclose(data, expected.data, rtol=1e-12, atol=1e-12 * abs(data).max())
    assert np.all(data[~model.domain_mask] == 0)
