"""Tests of vesicle crowding: the exclusion flux, its steady state and its bounds (issue 9)."""

import dataclasses
import warnings

import numpy as np
import pytest
from scipy.sparse import linalg as sparse_linalg

from pollenpde import (
    VesicleParameters,
    WallParameters,
    balance,
    build_vesicle_model,
    simulate_vesicles,
)
from pollenpde.numerics import finite_volume
from pollenpde.numerics.finite_volume import (
    ADVECTION_SCHEMES,
    CrowdedTransport,
    advective_coefficients,
    solve_crowded,
)
from pollenpde.physics.constants import APEX_AREA, VESICLES_PER_MIN
from pollenpde.physics.vesicles import model as vesicle_model
from pollenpde.physics.vesicles.model import PackingWarning

CASES = [
    ("cartesian", None, "hybrid"), ("cartesian", 1.0, "upwind"), ("cartesian", None, "exponential"),
    ("axisymmetric", None, "hybrid"), ("axisymmetric", 1.0, "upwind"),
    ("axisymmetric", None, "exponential"),
]  # fmt: skip


@pytest.fixture(scope="module", params=CASES, ids=lambda case: "-".join(map(str, case)))
def crowded(request):
    """A coarse crowded model and its steady state: both geometries, every advection
    scheme, at the geometry's D and at D = 1 µm²/s."""
    geometry, diffusivity, advection = request.param
    params = VesicleParameters(
        geometry=geometry, spacing=0.4, diffusivity=diffusivity, advection=advection
    )
    model = build_vesicle_model(params)
    return model, model.steady_state()


def test_steady_state_is_stationary_under_the_evolution_rate(crowded):
    model, steady = crowded
    assert model.stationarity(steady) <= 1e-8
    assert model.steady_info["residual"] <= 1e-8 and model.steady_info["iterations"] > 0


def test_density_stays_between_zero_and_packing(crowded):
    model, steady = crowded
    values = steady.data[model.domain_mask]
    assert values.min() >= 0
    assert values.max() <= model.params.capacity
    assert values.max() * model.params.vesicle_volume <= model.params.max_volume_fraction


def test_global_balance_closes_to_round_off(crowded):
    model, steady = crowded
    budget = balance(model, steady)
    scale = budget["inflow"] + budget["outflow"] + budget["secretion"]
    assert abs(budget["residual"]) <= 1e-12 * scale
    assert abs(budget["rate_of_content"]) <= 1e-8 * scale
    assert budget["delivered"] - budget["retrieved"] == pytest.approx(
        budget["secretion_clear_zone"], rel=1e-6
    )


def test_mirror_symmetry():
    model = build_vesicle_model(VesicleParameters(spacing=0.4))
    steady = model.steady_state()
    np.testing.assert_allclose(steady.data, steady.data[::-1], rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("advection", ADVECTION_SCHEMES)
def test_jacobian_matches_finite_differences(rng, advection, assert_jacobian):
    params = VesicleParameters(geometry="axisymmetric", spacing=0.5, advection=advection)
    model = build_vesicle_model(params)
    crowding = model.crowding
    values = rng.uniform(0.1, 0.9, len(model.raster.cell_volume)) * crowding.capacity
    assert_jacobian(crowding, values)


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_time_stepping_reaches_the_crowded_steady_state(geometry):
    model = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.5, interval=100.0))
    steady = model.steady_state()
    final, info = simulate_vesicles(model, progress=False, tolerance=1e-10)
    mask = model.domain_mask
    error = np.linalg.norm(final.data[mask] - steady.data[mask]) / np.linalg.norm(steady.data[mask])
    assert error <= 1e-4
    assert info["t_final"] < model.params.t_end  # stopped by the steady-state tracker


def test_large_packing_limit_is_the_linear_solve():
    model = build_vesicle_model(VesicleParameters(spacing=0.4, max_volume_fraction=None))
    operator = model.operator
    linear = sparse_linalg.spsolve(operator.matrix.tocsc(), -operator.source)
    loose = CrowdedTransport.build(operator, 1e16)
    start = model.raster.to_domain(model.initial_state().data)
    solution = solve_crowded(loose, start)
    np.testing.assert_allclose(solution.values, linear, rtol=1e-8)
    np.testing.assert_allclose(loose.rate(linear), operator.rate(linear), atol=1e-9)


def test_linear_model_warns_above_packing():
    """The 3-D tube at v_b = 0.8 µm/s fills its clear zone past packing without crowding."""
    linear = VesicleParameters(
        geometry="axisymmetric",
        spacing=0.4,
        max_volume_fraction=None,
        inflow_density=20.0,
        backward_speed=0.8,
    )
    model = build_vesicle_model(linear)
    with pytest.warns(PackingWarning, match="above random close packing"):
        steady = model.steady_state()
    assert steady.data.max() * model.params.vesicle_volume > 0.64
    crowded = build_vesicle_model(VesicleParameters(geometry="axisymmetric", spacing=0.4))
    with warnings.catch_warnings():
        warnings.simplefilter("error", PackingWarning)
        crowded.steady_state()


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_secretion_is_normalised_exactly(geometry):
    """N_V × dome area / S_A at the SI's rate, to round-off, on the staircase wall."""
    model = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.2))
    secretion = balance(model, model.initial_state())["secretion"]
    assert secretion == pytest.approx(model.total_secretion_capacity(), rel=1e-12)
    if geometry == "axisymmetric":
        expected = VESICLES_PER_MIN / 60 * model.wall.dome_area / APEX_AREA
        assert secretion == pytest.approx(expected, rel=1e-9)


def test_supply_below_the_secretion_is_a_clear_error():
    model = build_vesicle_model(VesicleParameters(spacing=0.4, inflow_density=5.0))
    with pytest.raises(ValueError, match="prescribed secretion takes more vesicles"):
        model.steady_state()


@pytest.mark.parametrize("supply, feasible", [(21.36, False), (21.45, True)])
def test_giving_up_blocked_steps_finds_the_edge_of_the_feasible_supplies(
    monkeypatch, supply, feasible
):
    """The 2-D tube at 0.4 µm feeds its secretion from ρ_s = 21.40 vesicles/µm³ up
    (bisected to 0.05 %, measured): 0.2 % either side, the solver that gives up a step
    whose Newton steps keep asking for ρ < 0 decides as the one that spends all eight
    factorisations on it."""
    model = build_vesicle_model(VesicleParameters(spacing=0.4, inflow_density=supply))
    decisions = []
    for blocked in (finite_volume.BLOCKED_ITERATIONS, 10**9):
        monkeypatch.setattr(finite_volume, "BLOCKED_ITERATIONS", blocked)
        try:
            model.steady_state()
            decisions.append(True)
        except ValueError as err:
            assert "prescribed secretion takes more vesicles" in str(err)
            decisions.append(False)
    assert decisions == [feasible, feasible]


def test_every_scheme_is_consistent_and_monotone(rng):
    """a⁺ − a⁻ = A u (consistency) and D A/h + a± ≥ 0 (monotone) for every scheme; the
    hybrid one is central (a⁺ + a⁻ = 0) where ∣Pe∣ ≤ 2 and just monotone above."""
    flow = rng.normal(0, 3, 2000)  # A u in µm³/s
    conductance = rng.uniform(0.05, 2.0, 2000)  # D A / h
    peclet = flow / conductance
    for advection in ADVECTION_SCHEMES:
        forward, backward = advective_coefficients(advection, flow, conductance, peclet)
        np.testing.assert_allclose(forward - backward, flow, rtol=1e-9, atol=1e-12)
        assert (conductance + forward >= -1e-12).all() and (conductance + backward >= -1e-12).all()
    forward, backward = advective_coefficients("hybrid", flow, conductance, peclet)
    central = np.abs(peclet) <= 2
    np.testing.assert_allclose((forward + backward)[central], 0, atol=1e-12)
    smaller = np.minimum(forward, backward)[~central]
    np.testing.assert_allclose(conductance[~central] + smaller, 0, atol=1e-12)
    with pytest.raises(ValueError, match="advection must be one of"):
        advective_coefficients("central", flow, conductance, peclet)


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_nested_start_reaches_the_same_steady_state(geometry):
    """From the steady state at twice the spacing, Newton converges to the cold start's state."""
    nested = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.2))
    assert nested.domain_mask.sum() > vesicle_model.NESTED_CELLS
    steady = nested.steady_state()
    info = nested.steady_info
    cold = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=0.2))
    reference = cold.steady_state(nested=False)
    assert info["start_spacing"] == pytest.approx(0.4, rel=0.05)
    assert cold.steady_info["start_spacing"] is None
    assert info["factorizations"] < cold.steady_info["factorizations"]
    assert nested.stationarity(steady) <= 1e-8
    mask = nested.domain_mask
    error = np.linalg.norm(steady.data[mask] - reference.data[mask])
    assert error <= 1e-8 * np.linalg.norm(reference.data[mask])


def test_resampling_keeps_linear_fields_and_the_range():
    coarse = build_vesicle_model(VesicleParameters(spacing=0.4)).raster
    fine = build_vesicle_model(VesicleParameters(spacing=0.2)).raster

    def linear(raster):
        lateral, axial = np.meshgrid(*raster.grid.axes_coords, indexing="ij")
        return raster.to_domain(2.0 + 0.3 * lateral - 0.1 * axial)

    values = coarse.resample(linear(coarse), fine)
    assert values.min() >= linear(coarse).min() and values.max() <= linear(coarse).max()
    # bilinear interpolation is exact for a linear field between domain centres
    lateral, axial = np.meshgrid(*fine.grid.axes_coords, indexing="ij")
    deep = fine.to_domain((np.abs(lateral) < 2.0) & (axial < -3.0) & (axial > -15.0))
    assert deep.sum() > 100
    np.testing.assert_allclose(values[deep], linear(fine)[deep], rtol=1e-12)


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
def test_a_start_near_the_steady_state_reaches_the_same_one(geometry):
    """Started from the steady state of a nearby tube (here one whose wall is 2 % wider,
    as the domes of the tip's loop are), Newton converges to the cold start's state in
    fewer factorisations; a start it cannot follow falls back to the cold one."""
    params = VesicleParameters(geometry=geometry, spacing=0.4)
    model = build_vesicle_model(params)
    reference = model.steady_state(nested=False)
    cold = model.steady_info
    wider = build_vesicle_model(params, wall=WallParameters(radius=5.76).make_shape())
    near = (wider, wider.steady_state())
    steady = model.steady_state(near=near)
    assert model.steady_info["factorizations"] < cold["factorizations"]
    mask = model.domain_mask
    error = np.linalg.norm(steady.data[mask] - reference.data[mask])
    assert error <= 1e-8 * np.linalg.norm(reference.data[mask])
    packed = build_vesicle_model(dataclasses.replace(params, inflow_density=5.0))
    with pytest.raises(ValueError, match="prescribed secretion takes more vesicles"):
        packed.steady_state(near=near)  # (infeasible from the near start and from scratch)


def test_a_near_start_that_fails_falls_back_to_the_cold_start(monkeypatch):
    model = build_vesicle_model(VesicleParameters(spacing=0.4))
    reference = model.steady_state(nested=False)
    solved, starts = model._solved_from, []

    def failing_first(crowding, start, step, source):
        starts.append(source)
        if len(starts) == 1:
            raise ValueError("the start was too far")
        return solved(crowding, start, step, source)

    monkeypatch.setattr(model, "_solved_from", failing_first)
    steady = model.steady_state(nested=False, near=(model, reference))
    assert starts == [0.4, None]  # (the near start, then the filled tube)
    np.testing.assert_allclose(steady.data, reference.data, rtol=1e-12)
