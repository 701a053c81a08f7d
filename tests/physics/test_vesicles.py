"""Tests of the tube geometry and the vesicle transport (docs/model.md, part 4)."""

import numpy as np
import pde
import pytest

from pollenpde import (
    VesicleParameters,
    balance,
    build_vesicle_model,
    pattern_difference,
    solve_wall_shape,
)
from pollenpde import flux as vesicle_flux
from pollenpde.numerics.compiled_euler import CompiledEulerSolver
from pollenpde.physics.tube import TubeGeometry


@pytest.fixture(scope="module")
def coarse():
    """The default 2-D model on a coarse grid and its direct steady state."""
    model = build_vesicle_model(VesicleParameters(spacing=0.4))
    return model, model.steady_state()


def test_regions_partition_the_domain(coarse):
    model, _ = coarse
    regions = model.regions
    total = sum(region.astype(int) for region in regions.values())
    np.testing.assert_array_equal(total, model.domain_mask.astype(int))
    _x, y = np.meshgrid(*model.grid.axes_coords, indexing="ij")
    clear = regions["clear_zone"]
    assert np.all(y[clear] > -model.geometry.fringe_distance - model.geometry.front.depth - 0.5)
    # no motors in the clear zone, beyond the smoothing δ above the front
    deep = clear & (model.raster.height > 4 * model.params.smoothing)
    assert np.abs(model.velocity[:, deep]).max() < 1e-3 * model.params.forward_speed
    below = model.regions["shank"]
    assert np.abs(model.velocity[1, below]).max() > 0.9 * model.params.forward_speed


def test_wall_faces_cover_the_dome():
    """The staircase wall carries the dome's length (2-D) and area (3-D) within 0.5 %."""
    for geometry, spacing in (("cartesian", 0.2), ("axisymmetric", 0.2), ("axisymmetric", 0.1)):
        model = build_vesicle_model(VesicleParameters(geometry=geometry, spacing=spacing))
        raster = model.raster
        effective = np.sum((raster.wall.area * raster.wall_projection)[raster.on_dome])
        exact = 2 * model.wall.arc_length if geometry == "cartesian" else model.wall.dome_area
        assert effective == pytest.approx(exact, rel=5e-3)


@pytest.mark.slow
def test_time_stepping_converges_to_direct_steady_state(coarse):
    model, steady = coarse
    h = min(model.grid.discretization)
    dt = 0.9 / (4 * model.params.diffusivity / h**2 + 2 * np.abs(model.velocity).max() / h)
    result = model.solve(
        model.initial_state(), t_range=6000, dt=dt, solver=CompiledEulerSolver,
        tracker=[pde.SteadyStateTracker(interrupts=10, atol=1e-9, rtol=1e-9)],
    )  # fmt: skip
    mask = model.domain_mask
    error = np.linalg.norm(result.data[mask] - steady.data[mask]) / np.linalg.norm(
        steady.data[mask]
    )
    assert error <= 1e-4


@pytest.mark.parametrize("geometry", ["cartesian", "axisymmetric"])
@pytest.mark.parametrize("secretion", ["prescribed", "first-order"])
def test_global_balance_closes(geometry, secretion, rng):
    model = build_vesicle_model(
        VesicleParameters(geometry=geometry, spacing=0.4, secretion=secretion)
    )
    for state in (
        model.steady_state(),
        pde.ScalarField(model.grid, rng.uniform(0, 50, model.grid.shape) * model.domain_mask),
    ):
        budget = balance(model, state)
        scale = budget["inflow"] + budget["outflow"] + budget["secretion"]
        assert abs(budget["residual"]) <= 1e-12 * scale
    steady = balance(model, model.steady_state())
    assert abs(steady["rate_of_content"]) <= 1e-9 * steady["inflow"]
    assert steady["inflow"] == pytest.approx(steady["outflow"] + steady["secretion"], rel=1e-9)


def test_axisymmetric_secretion_is_the_dome_integral():
    """Total secretion = ∫R dA / V_ves (the SI's N_V), to the staircase's accuracy."""
    model = build_vesicle_model(VesicleParameters(geometry="axisymmetric", spacing=0.1))
    budget = balance(model, model.steady_state())
    expected = model.wall.integrate(model.deposition_rate) / model.params.vesicle_volume
    assert budget["secretion"] == pytest.approx(expected, rel=5e-3)
    assert expected == pytest.approx(3939 / 60 * model.wall.dome_area / 415, rel=1e-6)


def test_first_order_law_stays_non_negative():
    heavy = dict(spacing=0.4, mean_fusion_rate_per_min=50.0)  # 2000× the SI's secretion
    with pytest.raises(ValueError, match="first-order"):
        build_vesicle_model(VesicleParameters(**heavy)).steady_state()
    model = build_vesicle_model(VesicleParameters(secretion="first-order", **heavy))
    steady = model.steady_state()
    assert steady.data[model.domain_mask].min() >= 0
    assert balance(model, steady)["secretion"] > 0


def test_mirror_symmetry(coarse):
    model, steady = coarse
    np.testing.assert_allclose(steady.data, steady.data[::-1], rtol=1e-9, atol=1e-9)
    flux = vesicle_flux(model, steady).data
    np.testing.assert_allclose(flux[0], -flux[0][::-1], atol=1e-8)
    np.testing.assert_allclose(flux[1], flux[1][::-1], atol=1e-8)


def test_flux_of_a_uniform_density_is_advective():
    model = build_vesicle_model(VesicleParameters(spacing=0.4, diffusivity=1.0))
    state = pde.ScalarField(model.grid, 3.0 * model.domain_mask)
    flux = vesicle_flux(model, state).data
    interior = model.domain_mask & (model.regions["shank"])
    x, y = np.meshgrid(*model.grid.axes_coords, indexing="ij")
    away = interior & (y < -25) & (y > -35) & (np.abs(x) < model.wall.radius - 1)
    np.testing.assert_allclose(flux[:, away], 3.0 * model.velocity[:, away], atol=0.05)


@pytest.mark.slow
def test_grid_refinement_converges():
    """The content converges under refinement, and the hybrid fluxes' grid error is
    well below upwind's (measured from 0.2 to 0.1 µm: 1.2e-3 against 3.1e-3; the
    staircase wall keeps both from a clean order)."""
    change = {}
    for advection in ("upwind", "hybrid"):
        contents = []
        for spacing in (0.4, 0.2, 0.1):
            model = build_vesicle_model(VesicleParameters(spacing=spacing, advection=advection))
            contents.append(balance(model, model.steady_state())["content"])
        steps = np.abs(np.diff(contents)) / contents[-1]
        assert steps[1] < 5e-3
        change[advection] = steps[1]
    assert change["hybrid"] < change["upwind"] / 2


@pytest.mark.slow
def test_the_default_tube_is_open_and_converged_under_refinement():
    """The 3-D tube at its defaults delivers about 10 × its secretion, stays below packing
    and changes by < 5 % from 0.2 to 0.1 µm (measured 10.00 and 9.69, φ_max 0.52 and 0.52).
    With upwind fluxes and D = 0.25 µm²/s (the calibration before) the tube delivered
    10 × at 0.2 µm only by upwind's numerical diffusion and jammed at 0.1 µm (1.27 ×)."""
    found = []
    for spacing in (0.2, 0.1):
        model = build_vesicle_model(VesicleParameters(geometry="axisymmetric", spacing=spacing))
        steady = model.steady_state()
        budget = balance(model, steady)
        found.append(budget["delivered"] / budget["secretion"])
        assert steady.data.max() * model.params.vesicle_volume < 0.6
    assert found[0] == pytest.approx(10, rel=1e-3)
    assert abs(found[1] / found[0] - 1) < 0.05
    old = VesicleParameters(geometry="axisymmetric", spacing=0.1, advection="upwind",
                            diffusivity=0.25, inflow_density=36.15)  # fmt: skip
    model = build_vesicle_model(old)
    budget = balance(model, model.steady_state())
    assert budget["delivered"] / budget["secretion"] < 2


def test_arrest_is_compared_with_normal_growth(coarse):
    model, steady = coarse
    arrest = build_vesicle_model(VesicleParameters(spacing=0.4, scenario="arrest"))
    arrested = arrest.steady_state()
    assert balance(arrest, arrested)["secretion"] == 0
    difference = pattern_difference(model, steady, arrest, arrested)
    # measured with crowding at the calibrated supply: neither pattern changes much (the
    # SI's claim); flux angle 0.012 rad, density L2 0.16 (the linear model at ρ_s = 20: 0.37)
    assert difference["flux_angle"] < 0.05
    assert difference["density_l2"] < 0.2
    linear = dict(spacing=0.4, max_volume_fraction=None, inflow_density=20.0)
    normal, arrest = (
        build_vesicle_model(VesicleParameters(**linear)),
        build_vesicle_model(VesicleParameters(**linear, scenario="arrest")),
    )
    old = pattern_difference(normal, normal.steady_state(), arrest, arrest.steady_state())
    assert 0.2 < old["density_l2"] < 0.5
    same = pattern_difference(model, steady, model, steady)
    assert same["density_l2"] == 0 and same["flux_angle"] == pytest.approx(0, abs=1e-6)


def test_delivery_exceeds_secretion(coarse):
    model, steady = coarse
    budget = balance(model, steady)
    assert budget["delivered"] > budget["secretion"] > 0
    assert budget["retrieved"] > 0
    # in the steady state the net flux into the clear zone leaves through its wall
    net = budget["delivered"] - budget["retrieved"]
    assert net == pytest.approx(budget["secretion_clear_zone"], rel=1e-9)
    assert 0 < budget["secretion_clear_zone"] < budget["secretion"]


def test_bad_input():
    with pytest.raises(ValueError, match="scenario"):
        build_vesicle_model(VesicleParameters(scenario="drought"))
    with pytest.raises(ValueError, match="geometry"):
        build_vesicle_model(VesicleParameters(geometry="spherical"))
    with pytest.raises(ValueError, match="diffusivity"):
        VesicleParameters(diffusivity=-1)
    with pytest.raises(ValueError, match="secretion"):
        VesicleParameters(secretion="zero")
    model = build_vesicle_model(VesicleParameters(spacing=0.4))
    with pytest.raises(ValueError, match="fringe's reach"):
        TubeGeometry(model.wall, model.geometry.front, fringe_distance=50.0)
    with pytest.raises(ValueError, match="y = -fringe_distance"):  # a front of another width
        TubeGeometry(model.wall, model.geometry.front, fringe_distance=10.0)
    with pytest.raises(ValueError, match="secretion = 'fusion' needs a fusion zone"):
        build_vesicle_model(VesicleParameters(spacing=0.4, secretion="fusion"))


def test_front_behind_a_short_dome_meets_the_shank():
    """d_F beyond the dome's length: the front spans the whole tube (L = a), and the
    clear zone holds the dome and the shank above the front."""
    wall = solve_wall_shape("hemisphere", 4.0)  # length 4 µm
    params = VesicleParameters(spacing=0.4, fringe_distance=6.0, size_scaling="none")
    model = build_vesicle_model(params, wall=wall)
    assert model.geometry.front.length == pytest.approx(4.0, rel=1e-12)
    lateral, axial = np.meshgrid(*model.grid.axes_coords, indexing="ij")
    clear = model.regions["clear_zone"]
    assert clear[(np.abs(lateral) < 3.5) & (axial > -5.5) & model.domain_mask].all()
    assert not clear[axial < -6.0 - model.geometry.front.depth].any()


@pytest.mark.slow
def test_exponential_fitting_converges_faster():
    """Scharfetter–Gummel fluxes: same budget identities, far smaller grid error."""
    change = {}
    for advection in ("upwind", "exponential"):
        contents = []
        for spacing in (0.2, 0.1):
            model = build_vesicle_model(
                VesicleParameters(
                    spacing=spacing,
                    advection=advection,
                    max_volume_fraction=None,
                    inflow_density=20.0,
                )
            )
            steady = model.steady_state()
            budget = balance(model, steady)
            assert abs(budget["residual"]) <= 1e-12 * budget["inflow"]
            assert steady.data[model.domain_mask].min() > 0
            contents.append(budget["content"])
        change[advection] = abs(contents[1] - contents[0]) / contents[1]
    # measured: upwind 2.6e-3, exponential 6e-5 from 0.2 to 0.1 µm
    assert change["exponential"] < change["upwind"] / 10


def test_bernoulli_weight():
    from pollenpde.numerics.finite_volume import bernoulli as _bernoulli

    x = np.array([-800.0, -5.0, -1e-9, 0.0, 1e-9, 5.0, 800.0])
    expected = [800.0, -5 / np.expm1(-5.0), 1.0, 1.0, 1.0, 5 / np.expm1(5.0), 0.0]
    np.testing.assert_allclose(_bernoulli(x), expected, rtol=1e-9, atol=1e-300)
    # B(−x) − B(x) = x: the drift part of the flux is exactly u A ρ for a uniform ρ
    np.testing.assert_allclose(_bernoulli(-x[1:-1]) - _bernoulli(x[1:-1]), x[1:-1], atol=1e-12)
