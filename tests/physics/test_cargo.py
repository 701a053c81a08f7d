"""Tests of vesicles bound to the actin and free in the cytoplasm on a tube of part 4
(``[vesicles] binding = "actin"``, pollenpde.physics.vesicles.cargo, part 9): its two exact
limits on the real tube, under either secretion law and on either flow, its budget, its
time run, the cargo's velocity, and what it refuses."""

import dataclasses

import numpy as np
import pytest

from pollenpde import VesicleParameters, VesicleRun, build_vesicle_model, simulate_vesicles
from pollenpde.physics.constants import PACKING_LIMIT
from pollenpde.physics.vesicles import JAMMED, balance, flux, streaming
from pollenpde.physics.vesicles.cargo import CargoTransportPDE
from pollenpde.runs.observations import SupplyWarning, calibrated_supply

#: A coarse 3-D tube.
TUBE = VesicleParameters(geometry="axisymmetric", spacing=0.5)


def _pair(**changes):
    """The single population's model and steady state, and the cargo's of the same tube."""
    params = dataclasses.replace(TUBE, **changes)
    single = build_vesicle_model(params)
    cargo = build_vesicle_model(dataclasses.replace(params, binding="actin"))
    assert isinstance(cargo, CargoTransportPDE)
    return (single, single.steady_state()), (cargo, cargo.steady_state())


@pytest.mark.parametrize("secretion", ["prescribed", "first-order"])
def test_without_binding_the_cargo_rides_the_computed_flow(secretion):
    """k_on = 0: all the cargo is free and its steady state is part 7's vesicles on the
    computed flow, to 1e-10, with the same fountain and budget."""
    (single, steady), (cargo, state) = _pair(
        flow="computed", secretion=secretion, binding_rate=0.0, unbinding_rate=0.5
    )
    _same_transport(single, steady, cargo, state, population=1)
    assert cargo.bound_fraction(state) < 1e-10


@pytest.mark.parametrize("secretion", ["prescribed", "first-order"])
def test_without_unbinding_the_cargo_rides_the_motors(secretion):
    """k_off = 0: all the cargo is bound and its steady state is part 4's transport on
    the motors' field, to 1e-10."""
    (single, steady), (cargo, state) = _pair(
        secretion=secretion, binding_rate=0.5, unbinding_rate=0.0
    )
    _same_transport(single, steady, cargo, state, population=0)
    assert cargo.bound_fraction(state) > 1 - 1e-10


def _same_transport(single, steady, cargo, state, population: int) -> None:
    """The cargo's `population` is the single model's steady state to 1e-10 and the
    other is empty; the fountain and the budget are the single model's (the corridor
    exactly, fluxes and speeds to 1e-8)."""
    scale = steady.data.max()
    assert np.abs(state[population].data - steady.data).max() < 1e-10 * scale
    assert np.abs(state[1 - population].data).max() < 1e-10 * scale
    ours, theirs = streaming(cargo, state), streaming(single, steady)
    assert ours["corridor_width"] == theirs["corridor_width"] > 0
    for key in ("cortex_flux", "axis_flux", "backward_speed", "forward_speed"):
        assert ours[key] == pytest.approx(theirs[key], rel=1e-8)
    ours, theirs = balance(cargo, state), balance(single, steady)
    for key in ("inflow", "outflow", "secretion", "delivered", "content"):
        assert ours[key] == pytest.approx(theirs[key], rel=1e-8)


@pytest.fixture(scope="module")
def shared():
    """Bound and free cargo at the defaults' rates on the computed flow, first-order law."""
    params = dataclasses.replace(TUBE, flow="computed", secretion="first-order", binding="actin")
    model = build_vesicle_model(params)
    return model, model.steady_state()


def test_bound_and_free_cargo_share_the_tube(shared):
    """k_on = k_off = 0.5 1/s: both populations are there, the binding falls off into the
    clear zone with the filaments' weight (below half of k_on everywhere there, 1e-3 of it
    beyond a few smoothing lengths), and the cargo stays below packing."""
    model, state = shared
    assert 0.05 < model.bound_fraction(state) < 0.95
    binding = model.raster.to_grid(model.cargo.binding)
    clear = model.regions["clear_zone"]
    assert binding[clear].max() <= 0.25 and np.median(binding[clear]) < 5e-4
    assert binding[model.regions["shank"]].min() == pytest.approx(0.5, rel=1e-6)
    total = model.density(state).data[model.domain_mask]
    assert total.min() >= 0 and total.max() <= model.params.capacity


def test_the_cargo_budget_closes(shared):
    """inflow − outflow − secretion = d/dt of the content, to round-off of the inflow,
    for both populations together (binding moves cargo, it makes none)."""
    budget = balance(*shared)
    assert abs(budget["residual"]) < 1e-9 * budget["inflow"]
    assert abs(budget["rate_of_content"]) < 1e-9 * budget["inflow"]


def test_the_cargo_velocity_is_the_density_weighted_mean(shared):
    """v̄ = (ρ_b v_b + ρ_f v_f)/ρ in every cell, with the motors' and the flow's fields;
    and the cargo's flux is ρ v̄ up to diffusion, so that where the cargo is uniform along
    the shank the two agree in sign."""
    model, state = shared
    velocity = model.cargo_velocity(state).data[:2]
    bound, free = state[0].data, state[1].data
    inside = model.domain_mask
    with np.errstate(invalid="ignore"):  # (0/0 outside the tube)
        expected = (bound * model.motor_velocity + free * model.velocity) / (bound + free)
    np.testing.assert_allclose(velocity[:, inside], expected[:, inside], rtol=1e-12, atol=1e-15)
    assert np.all(velocity[:, ~inside] == 0)
    row = np.argmin(np.abs(model.grid.axes_coords[1] - model.geometry.shank_middle))
    axial = flux(model, state).data[1][:, row][inside[:, row]]
    carried = (model.density(state).data * velocity[1])[:, row][inside[:, row]]
    assert np.mean(np.sign(axial) == np.sign(carried)) > 0.9


def test_a_time_run_reaches_the_cargo_steady_state(shared):
    """Backward Euler on the (ρ_b, ρ_f) collection from the filled tube reaches the steady
    solve's state (1e-4)."""
    model, state = shared
    params = dataclasses.replace(model.params, t_end=40000.0, interval=2000.0)
    model = build_vesicle_model(params)
    final, _ = simulate_vesicles(model, progress=False)
    difference = model.domain_values(final) - model.domain_values(state)
    assert np.linalg.norm(difference) < 1e-4 * np.linalg.norm(model.domain_values(state))


@pytest.mark.parametrize(
    "changes, message",
    [(dict(binding_rate=0.0, unbinding_rate=0.0), "cannot both be 0"),
     (dict(max_volume_fraction=None), "exclude each other"),
     (dict(time_stepping="explicit"), "implicitly")],
)  # fmt: skip
def test_what_cannot_bind_is_refused(changes, message):
    with pytest.raises(ValueError, match=message):
        VesicleParameters(binding="actin", **changes)


@pytest.mark.slow
@pytest.mark.parametrize("core, jams", [(2.0, True), (2.7, False)])
def test_bound_cargo_jams_a_core_too_narrow_to_bring_it_back(core, jams):
    """Bound cargo (k_on/k_off = 10) goes forward in the cortex at v_f and back in the
    core at v_b, so the core must hold v_b r_c² ≳ v_f (a² − r_c²): r_c ≳ 2.59 µm at
    0.8 and 3 µm/s. Below it the tube jams at packing and no supply tried delivers even
    twice its secretion; above it the tube delivers most of the 10 ×."""
    params = VesicleParameters(geometry="axisymmetric", spacing=0.4, mesh_size=0.6,
                               flow="computed", binding="actin", binding_rate=5.0,
                               core_radius=core)  # fmt: skip
    radius = build_vesicle_model(params).wall.radius
    threshold = radius * np.sqrt(0.8 / (0.8 + 3.0))
    assert (core < threshold) == jams
    with pytest.warns(SupplyWarning):
        calibration = calibrated_supply(VesicleRun(vesicles=params))
    model = calibration.run.make_model()
    largest = model.density(model.steady_state()).data.max() * params.vesicle_volume
    assert (largest > JAMMED * PACKING_LIMIT) == jams
    assert (calibration.ratio < 2) == jams and (calibration.ratio > 8) != jams
