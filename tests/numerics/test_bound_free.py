"""Tests of bound and free cargo (pollenpde.numerics.bound_free, MODEL.md part 9): its two
exact limits, its conservation, its Jacobian and the cargo's mean velocity."""

import numpy as np
import pytest

from pollenpde import VesicleParameters, build_vesicle_model
from pollenpde.numerics.bound_free import BoundFreeTransport, cargo_velocity
from pollenpde.numerics.finite_volume import CrowdedTransport, TransportOperator, solve_crowded


@pytest.fixture(scope="module")
def model():
    """A coarse crowded tube whose wall takes up vesicles by the first-order law."""
    params = VesicleParameters(geometry="axisymmetric", spacing=0.5, secretion="first-order")
    return build_vesicle_model(params)


def _operator(model, factor: float, inflow_density: float) -> TransportOperator:
    """The tube's operator with the motors' velocity times `factor` and this inflow
    density (the free cargo's: another field on the same faces)."""
    params, op = model.params, model.operator
    return TransportOperator.assemble(
        model.raster, factor * op.velocity, factor * op.cut_velocity,
        diffusivity=params.diffusivity, advection=params.advection,
        inflow_density=inflow_density, wall_secretion=np.zeros(len(op.wall_fixed)),
        wall_uptake=op.wall_rate.sum(axis=1).A1,
    )  # fmt: skip


def _cargo(model, binding: float, unbinding: float, bound_share: float,
           secretion: float = 0.0) -> BoundFreeTransport:  # fmt: skip
    """Bound cargo on the motors, free cargo on a field of −0.3 times theirs, the inflow
    split `bound_share` : 1 − `bound_share`, and `secretion` vesicles/s prescribed at
    each wall face besides the first-order law."""
    supply = model.params.inflow_density
    cells, faces = len(model.raster.cell_volume), len(model.raster.wall)
    bound = _operator(model, 1.0, bound_share * supply)
    free = _operator(model, -0.3, (1 - bound_share) * supply)
    return BoundFreeTransport(bound, free, np.full(cells, binding), unbinding,
                              model.params.capacity, np.full(faces, secretion))  # fmt: skip


def _steady(cargo: BoundFreeTransport) -> np.ndarray:
    start = np.full(2 * cargo.cells, 0.5 * cargo.bound.source.max() + 1e-3)
    return solve_crowded(cargo, start).values


@pytest.mark.parametrize("population", ["free", "bound"])
def test_each_limit_is_one_populations_crowded_transport(model, population, rng):
    """k_on = 0 with all the inflow free is the free cargo's crowded transport (part 7's
    vesicles that ride the flow), k_off = 0 with all of it bound the bound cargo's (part
    4's), to round-off in the rates and to 1e-10 in the steady state; the other
    population stays empty."""
    free = population == "free"
    cargo = _cargo(model, 0.0 if free else 0.2, 0.05 if free else 0.0, 0.0 if free else 1.0)
    alone = CrowdedTransport.build(cargo.free if free else cargo.bound, cargo.capacity)
    density = rng.uniform(0.1, 0.9, cargo.cells) * cargo.capacity
    empty = np.zeros(cargo.cells)
    state = np.concatenate([empty, density] if free else [density, empty])
    rates = cargo.split(cargo.rate(state))
    own, other = (rates[1], rates[0]) if free else rates
    np.testing.assert_allclose(own, alone.rate(density), rtol=0,
                               atol=1e-13 * np.abs(alone.rate(density)).max())  # fmt: skip
    assert np.all(other == 0)
    steady = cargo.split(_steady(cargo))
    expected = solve_crowded(alone, np.full(cargo.cells, 1e-3)).values
    got, rest = (steady[1], steady[0]) if free else steady
    assert np.abs(got - expected).max() < 1e-10 * expected.max()
    assert np.abs(rest).max() < 1e-10 * expected.max()


def test_cargo_is_conserved_apart_from_the_cut_and_the_wall(model, rng):
    """Σ V dρ/dt over both populations = what enters at the cut − what leaves there −
    what fuses (by both laws), to round-off: binding moves cargo, it makes none."""
    cargo = _cargo(model, 0.3, 0.1, 0.6, secretion=0.01)
    state = rng.uniform(0.05, 0.45, 2 * cargo.cells) * cargo.capacity
    bound, free = cargo.split(cargo.rate(state))
    volume = model.raster.cell_volume
    change = float(volume @ (bound + free))
    entering = sum(float(flow.sum()) for flow in cargo.inflow(state))
    leaving = float(cargo.outflow(state).sum()) + float(cargo.wall_flux(state).sum())
    assert change == pytest.approx(entering - leaving, abs=1e-12 * (entering + leaving))
    exchange = cargo.exchange(state)
    assert float(volume @ exchange) != 0  # (the exchange itself does not vanish)


def test_the_jacobian_is_the_rates_derivative(model, rng, assert_jacobian):
    """With both wall laws: the shared prescribed secretion's S ρ_p/ρ included."""
    cargo = _cargo(model, 0.3, 0.1, 0.6, secretion=0.01)
    state = rng.uniform(0.05, 0.45, 2 * cargo.cells) * cargo.capacity
    assert_jacobian(cargo, state, columns=16)


def test_the_jacobian_at_a_state_is_the_same_after_a_steady_solve(model, rng):
    """Its scattered entries do not go stale: the solve's sparse algebra (which sorts and
    shares the operators' index arrays) leaves the Jacobian of a state unchanged."""
    cargo = _cargo(model, 0.3, 0.1, 0.6, secretion=0.01)
    state = rng.uniform(0.05, 0.45, 2 * cargo.cells) * cargo.capacity
    before = cargo.jacobian(state).toarray()
    _steady(cargo)
    np.testing.assert_array_equal(cargo.jacobian(state).toarray(), before)


def test_the_cargos_velocity_is_the_density_weighted_mean():
    bound, free = np.array([3.0, 0.0, 1.0]), np.array([1.0, 0.0, 3.0])
    motors = np.array([[2.0, 5.0, -1.0], [0.0, 0.0, 4.0]])
    fluid = np.array([[-2.0, 1.0, 1.0], [4.0, 0.0, 0.0]])
    mean = cargo_velocity(bound, free, motors, fluid)
    np.testing.assert_allclose(mean, [[1.0, 0.0, 0.5], [1.0, 0.0, 1.0]])


def test_a_prescribed_secretion_is_shared_by_the_densities(model, rng):
    """Each population gives S ρ_p/ρ of a wall face's prescribed S: together exactly S."""
    cargo = _cargo(model, 0.3, 0.1, 0.6, secretion=0.01)
    state = rng.uniform(0.05, 0.45, 2 * cargo.cells) * cargo.capacity
    bound, free = cargo.shared_secretion(state)
    np.testing.assert_allclose(bound + free, 0.01, rtol=1e-14)
    behind = model.raster.wall.cell
    ratio = cargo.split(state)[0][behind] / cargo.split(state)[1][behind]
    np.testing.assert_allclose(bound / free, ratio, rtol=1e-12)


def test_negative_rates_are_refused(model):
    with pytest.raises(ValueError, match="≥ 0"):
        _cargo(model, -0.1, 0.1, 0.5)
