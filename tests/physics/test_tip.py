"""The self-consistent tip (part 5): the fixed point dome → transport → R(s) → dome."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

from pollenpde import (
    VesicleParameters,
    VesicleTransportPDE,
    WallParameters,
    build_vesicle_model,
    solve_wall_shape,
)
from pollenpde.physics.tip import (
    TipNotConverged,
    TipParameters,
    WallLawWarning,
    deliver,
    dome_of_angles,
    meridian_distance,
    solve_tip,
    tip_summary,
    tip_transport,
)
from pollenpde.physics.tip.step import grown_dome, shape_change
from pollenpde.physics.vesicles import FusionZone, balance
from pollenpde.physics.wall import NoTipError

COARSE = VesicleParameters(spacing=0.4)


ORTHOGONAL = TipParameters(shape_builder="orthogonal")


@pytest.fixture(scope="module")
def dome_tip():
    """The orthogonal tip (part 5's step) of the default (dome) fusion zone on the 0.4 µm
    grid."""
    wall = WallParameters()
    return solve_tip(wall, COARSE, ORTHOGONAL), wall


def test_the_fixed_point_is_reached_and_builds_itself(dome_tip):
    solution, wall = dome_tip
    assert solution.changes[-1] < 1e-6
    assert solution.iterations <= 10  # Anderson, memory 2, β = 1: 7 (β = ½: 14)
    a = wall.radius
    # one more turn of the loop leaves the dome where it is
    again = grown_dome(solution.delivery, a)
    assert shape_change(solution.shape, again) < 1e-5
    with pytest.warns(WallLawWarning, match="outside"):  # ν → −14 at the equator
        values, _ = tip_summary(solution)
    assert values["nu_range"][0] < 0 and values["nu_range"][1] == pytest.approx(0, abs=1e-6)
    # the deposition the transport delivers is the one the dome needs (mass balance
    # across every parallel circle)
    assert values["deposition_mismatch"] < 1e-4
    assert values["max_volume_fraction"] < 0.64
    assert 0 < values["growth_rate_per_min"] < 7.0  # below the SI's tube: τ = 0.2 µm
    assert values["apex_curvature_times_radius"] > 0  # a convex apex
    # a uniform fusion zone builds a flatter dome than the SI's sine ν
    assert values["dome_length_over_radius"] < values["dome_length_over_radius_reference"]
    assert values["apex_curvature_times_radius"] < values["apex_curvature_times_radius_reference"]
    assert values["distance_from_reference"] == pytest.approx(
        meridian_distance(solution.reference, solution.shape)
    )


def test_growth_rate_is_the_delivered_volume_over_the_shank_section(dome_tip):
    """v_g = V_ves ∫ k ρ_w dA / (2π a τ) is the volume the grid's faces deliver over the
    shank's section to 2 %, and the transport's budget closes."""
    solution, wall = dome_tip
    delivery, shape = solution.delivery, solution.shape
    section = 2 * math.pi * shape.radius * wall.thickness
    delivered = delivery.model.params.vesicle_volume * delivery.face_flux.sum() / section
    assert solution.growth_rate == pytest.approx(delivered, rel=0.02)
    flux = delivery.fusion_velocity(shape.s) * delivery.density(shape.s)
    budget = balance(delivery.model, delivery.state)
    assert budget["secretion"] == pytest.approx(delivery.face_flux.sum(), rel=1e-12)
    assert budget["secretion"] == pytest.approx(shape.integrate(flux), rel=0.02)
    assert abs(budget["residual"]) < 1e-8 * budget["inflow"]


def test_fusion_law_with_the_first_order_rate_is_the_first_order_law():
    """k(s) ρ with k = R/(V_ves ρ_s) is the first-order law: for a uniform R, a dome zone
    of the first-order law's k gives its operator and steady state to round-off."""
    params = VesicleParameters(spacing=0.4, geometry="axisymmetric", secretion="first-order")
    built = build_vesicle_model(params)
    uniform = np.full_like(built.wall.s, 4e-4)  # R in µm/s
    first = VesicleTransportPDE(built.params, built.geometry, built.raster, built.orientation,
                                uniform)  # fmt: skip
    on_dome = first.raster.on_dome
    area = first.raster.wall_projection * first.raster.wall.area
    k = first.operator.wall_rate.sum(axis=1).A.ravel()[on_dome] / area[on_dome]
    assert np.ptp(k) < 1e-12 * k.mean()  # uniform: R/(V_ves ρ_s), scaled to the staircase (0.4 %)
    assert k.mean() == pytest.approx(4e-4 / (params.vesicle_volume * built.params.supply),
                                     rel=1e-2)  # fmt: skip
    zone = FusionZone(fusion_zone="dome", fusion_rate=float(k.mean()))

    def velocity(s):
        return zone.velocity(s, built.wall.arc_length)

    fusion = VesicleTransportPDE(dataclasses.replace(built.params, secretion="fusion"),
                                 built.geometry, built.raster, built.orientation, uniform,
                                 velocity)  # fmt: skip
    np.testing.assert_allclose(fusion.operator.wall_rate.toarray(),
                               first.operator.wall_rate.toarray(), rtol=1e-12)  # fmt: skip
    np.testing.assert_allclose(fusion.steady_state().data, first.steady_state().data,
                               rtol=1e-9, atol=1e-12)  # fmt: skip


def test_tips_that_do_not_exist_are_told_apart_from_a_solver_that_failed():
    """By the error's type, and by its reason (which a sweep's table records)."""
    wall = WallParameters()
    far = TipParameters(fusion_zone="annulus", fusion_position=12.0, fusion_width=0.5)
    with pytest.raises(NoTipError, match="no convex apex") as failed:
        solve_tip(wall, COARSE, far)
    assert failed.value.reason == "no convex apex"
    with pytest.raises(NoTipError, match="no convex apex") as failed:
        solve_tip(wall, COARSE, dataclasses.replace(far, shape_builder="orthogonal"))
    assert failed.value.reason == "no convex apex"
    with pytest.raises(TipNotConverged, match="did not converge in 2 transport solves") as failed:
        solve_tip(wall, COARSE, TipParameters(max_iterations=2))
    assert failed.value.reason == "did not converge"
    with pytest.raises(ValueError, match="needs the crowded transport"):
        tip_transport(VesicleParameters(max_volume_fraction=None))
    long_dome = solve_wall_shape("sine", 1.5)  # S ≈ 2.5 a: 3.3 µm long, too short to fail
    stretched = dome_of_angles(long_dome.phi, 5.65)  # 12 µm long at a = 5.65 µm
    short_tube = tip_transport(VesicleParameters(spacing=0.4, shank_length=15.0,
                                                 band_width=3.0))  # fmt: skip
    with pytest.raises(NoTipError, match="no closure") as failed:
        deliver(stretched, short_tube, TipParameters())
    assert failed.value.reason == "no closure"


def test_dome_of_angles_is_the_solved_dome():
    shape = solve_wall_shape("sine", num_points=801)
    again = dome_of_angles(shape.phi, shape.radius)
    assert shape_change(shape, again) < 1e-8
    np.testing.assert_allclose(again.kappa_s[1:-1], shape.kappa_s[1:-1], rtol=1e-3, atol=1e-4)


@pytest.mark.slow
def test_the_fixed_point_converges_under_refinement():
    """0.4 → 0.2 → 0.1 µm at the defaults: v_g and κ₀a change by < 1 % between the two
    finest grids (measured 0.58 % and 0.02 %; 0.1 → 0.05 µm: 0.04 % and 0.003 %). With
    upwind fluxes v_g changes by 1.9 % (first order, docs/model.md, part 5)."""
    wall, tip = WallParameters(), ORTHOGONAL
    found = []
    for spacing in (0.4, 0.2, 0.1):
        solution = solve_tip(wall, VesicleParameters(spacing=spacing), tip)
        with warnings.catch_warnings():  # (ν leaves [0, ½] here too: tested above)
            warnings.simplefilter("ignore", WallLawWarning)
            values, _ = tip_summary(solution)
        found.append([values[key] for key in
                      ("apex_curvature_times_radius", "dome_length_over_radius",
                       "growth_rate_per_min")])  # fmt: skip
    (_, _, v4), (k2, l2, v2), (k1, l1, v1) = found
    assert abs(k1 / k2 - 1) < 1e-2 and abs(v1 / v2 - 1) < 1e-2
    assert abs(l1 / l2 - 1) < 1e-2
    assert abs(v1 / v2 - 1) < abs(v2 / v4 - 1)  # converging


def test_on_the_computed_flow_the_tip_moves_its_wall_at_its_own_growth_rate():
    """The mechanical tip on bound and free cargo riding the computed flow: its flow's wall
    moves in the tip frame at the tip's own v_g (the previous dome's, equal at the fixed
    point to 1e-4), not at [wall]'s 7 µm/min; the largest volume fraction is the total
    cargo's."""
    transport = VesicleParameters(spacing=0.4, mesh_size=0.8, flow="computed", binding="actin")
    solution = solve_tip(WallParameters(), transport, TipParameters())
    flow = solution.delivery.model.flow
    assert flow.wall_speed == pytest.approx(solution.growth_rate, rel=1e-4)
    assert solution.growth_rate * 60 < 0.5 * WallParameters().growth_rate_per_min
    values, _ = tip_summary(solution)
    model, state = solution.delivery.model, solution.delivery.state
    total = (state[0].data + state[1].data).max() * model.params.vesicle_volume
    assert values["max_volume_fraction"] == pytest.approx(total, rel=1e-12)
    assert total > max(field.data.max() for field in state) * model.params.vesicle_volume
