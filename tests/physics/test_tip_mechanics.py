"""The self-consistent tip whose shape the wall's mechanics builds (parts 5 and 6)."""

import dataclasses
import math
import warnings

import numpy as np
import pytest
from scipy import integrate

from pollenpde import VesicleParameters, WallParameters
from pollenpde.physics.tip import (
    ShapeStep,
    TipParameters,
    WallLawWarning,
    WallThicknessWarning,
    solve_tip,
    tip_summary,
    tip_transport,
    wall_deposition,
)
from pollenpde.physics.vesicles import FusionZone
from pollenpde.physics.wall import NoTipError

COARSE = VesicleParameters(spacing=0.4)
WALL = WallParameters()


@pytest.fixture(scope="module")
def default_tip():
    """The mechanical tip at the defaults (its radius predicted) on the 0.4 µm grid."""
    solution = solve_tip(WALL, COARSE, TipParameters())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no WallLawWarning, nothing else
        values, _ = tip_summary(solution)
    return solution, values


def test_the_loop_at_the_defaults_reaches_a_physical_fixed_point(default_tip):
    solution, values = default_tip
    assert solution.changes[-1] <= 1e-6
    assert solution.iterations <= 8  # measured: 4
    assert values["wall_physical"] and values["smallest_strain_rate"] > -1e-12
    assert values["radius_mode"] == "predicted"
    # the shape the mechanics builds is the SI's within 10 % (measured: 3.3 %, 3.4 %, 0.3 %)
    for key in ("apex_curvature_times_radius", "length_99_over_radius", "radius"):
        assert values[key] == pytest.approx(values[f"{key}_reference"], rel=0.1)
    assert values["distance_from_reference"] < 0.01
    # one more turn of the loop leaves the dome where it is
    step = ShapeStep(WALL, tip_transport(COARSE), TipParameters(), solution.reference)
    again = step.build(solution.shape)[1]
    assert step.change(step.encode(solution.shape), step.encode(again)) < 1e-5


def test_the_loop_s_wall_holds_the_pole_identity_and_mass_balance(default_tip):
    """κ₀ = (1 − ν) p Φ(0)/R(0) to 1e-6, and ∫R dA over the whole wall = 2π a τ∞ v_g."""
    solution, values = default_tip
    tip = solution.mechanics
    identity = (1 - tip.nu[0]) * tip.pressure * tip.fluidity[0] / tip.deposition[0]
    assert tip.kappa_s[0] == pytest.approx(identity, rel=1e-6)
    deposition, end = wall_deposition(solution.delivery, TipParameters())
    s = np.linspace(0.0, end, 4001)
    rate = deposition(s)
    r = np.interp(s, tip.s, tip.r, right=tip.radius)
    total = integrate.simpson(2 * math.pi * r * rate, x=s)
    assert total == pytest.approx(2 * math.pi * tip.radius * tip.mass_flux, rel=1e-5)
    assert values["fusion_faces_over_wall"] == pytest.approx(1.0, abs=0.02)
    assert 0 < values["growth_rate_per_min"] < values["growth_rate_si_per_min"]
    assert values["max_volume_fraction"] < 0.64


def test_the_held_radius_solves_for_the_fluidity_width(default_tip):
    """Held at a = 5.65 µm, w_Φ is solved (4.11 µm); the predicted radius at that w_Φ
    is 5.65 µm again: the two modes are one tip."""
    held = solve_tip(WALL, COARSE, TipParameters(radius_mode="held"))
    values, _ = tip_summary(held)
    assert held.mechanics.radius == pytest.approx(WALL.radius, rel=1e-8)  # (w_Φ's tube)
    assert values["radius_mode"] == "held" and values["wall_physical"]
    width = values["fluidity_width"]
    assert 3.5 < width < 4.5
    predicted = solve_tip(WALL, COARSE, TipParameters(fluidity_width=width))
    assert predicted.mechanics.radius == pytest.approx(WALL.radius, rel=1e-5)
    # a narrower zone predicts a narrower tube: a ≈ 1.37 w_Φ
    assert default_tip[0].mechanics.radius / 4.1 == pytest.approx(WALL.radius / width, rel=0.02)


def test_a_zone_lives_on_the_whole_wall_under_the_mechanics():
    """The dome zone ends at S_z with a Gaussian fall of width w; the Gaussians run on past
    the dome; on the dome only (orthogonal step) k = 0 beyond S."""
    s = np.array([0.0, 5.0, 10.0, 12.0, 14.0])
    dome = FusionZone(fusion_zone="dome", fusion_width=2.0, fusion_rate=1.0)
    np.testing.assert_allclose(dome.velocity(s, 10.0, whole_wall=True),
                               [1, 1, 1, math.exp(-0.5), math.exp(-2)])  # fmt: skip
    np.testing.assert_allclose(dome.velocity(s, 10.0), [1, 1, 1, 0, 0])
    apex = FusionZone(fusion_zone="apex", fusion_width=4.0, fusion_rate=1.0)
    np.testing.assert_allclose(apex.velocity(s, 10.0, whole_wall=True), np.exp(-0.5 * (s / 4) ** 2))
    assert apex.velocity(s, 10.0)[-1] == 0


def test_the_shank_faces_carry_their_arc_length():
    """Below the dome's end a wall face's s is S + its depth below the end (they were NaN)."""
    from pollenpde import build_vesicle_model

    model = build_vesicle_model(dataclasses.replace(COARSE, geometry="axisymmetric"))
    raster, wall = model.raster, model.wall
    shank = ~raster.on_dome
    depth = wall.z[-1] - raster.wall.axial[shank]
    np.testing.assert_allclose(raster.wall_arc_length[shank], wall.arc_length + depth)
    assert np.all(raster.wall_projection[shank] == 1.0)
    assert np.all(raster.wall_arc_length[raster.on_dome] <= wall.arc_length + 1e-12)


def test_zones_the_mechanics_cannot_build_are_refused():
    with pytest.raises(NoTipError, match="still fuses at the modelled tube's cut") as failed:
        solve_tip(WALL, COARSE, TipParameters(fusion_width=20.0))
    assert failed.value.reason == "zone at the cut"
    far = TipParameters(fusion_zone="annulus", fusion_position=12.0, fusion_width=0.5)
    with pytest.raises(NoTipError, match="no convex apex"):
        solve_tip(WALL, COARSE, far)
    with pytest.raises(ValueError, match="needs fluidity_profile = 'zone'"):
        TipParameters(radius_mode="held", fluidity_profile="deposition")


@pytest.mark.slow
def test_the_mechanical_tip_converges_under_refinement():
    """0.4 → 0.2 → 0.1 µm at the defaults: a, κ₀a and v_g change by < 1 % between the
    two finest grids."""
    found, keys = [], ("radius", "apex_curvature_times_radius", "growth_rate_per_min")
    for spacing in (0.4, 0.2, 0.1):
        solution = solve_tip(WALL, VesicleParameters(spacing=spacing), TipParameters())
        values, _ = tip_summary(solution)
        found.append([values[key] for key in keys])
    coarse, middle, fine = (np.array(row) for row in found)
    assert np.all(np.abs(fine / middle - 1) < 1e-2)
    assert abs(fine[2] / middle[2] - 1) <= abs(middle[2] / coarse[2] - 1) + 1e-3


@pytest.mark.slow
def test_a_mechanical_wall_that_part_1_cannot_build_warns():
    """The annulus at s₀ = 6 µm, w = 4 µm with w_Φ = 4.1 µm and d_F = 8 µm compresses its
    wall somewhere (a strain rate below 0, 0.4 µm grid): the summary warns and flags it."""
    tip = TipParameters(fusion_zone="annulus", fusion_position=6.0, fusion_width=4.0)
    transport = VesicleParameters(spacing=0.4, fringe_distance=8.0)
    solution = solve_tip(WALL, transport, tip)
    with pytest.warns(WallLawWarning, match="not a wall of part 1"):
        values, _ = tip_summary(solution)
    assert not values["wall_physical"] and values["smallest_strain_rate"] < 0


def test_the_fresh_law_holds_its_radius_and_its_hardening_rate_sets_the_growth_rate():
    """Under the fresh law the radius is held (a predicted one is unstable: refused) and Φ₁
    is solved for; v_g ∝ k with the shape and τ∞ v_g unchanged (the transport does not
    see k), and a shank thinner than 0.02 µm warns."""
    with pytest.raises(ValueError, match="unstable fixed point"):
        TipParameters(extensibility_law="fresh", radius_mode="predicted")
    assert (
        TipParameters(extensibility_law="fresh").resolve_radius_mode(measured=False) == "held"
    )  # ("auto")
    zone = dict(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)
    slow = solve_tip(WALL, COARSE, TipParameters(hardening_rate=0.0016, **zone))
    fast = solve_tip(WALL, COARSE, TipParameters(hardening_rate=0.0048, **zone))
    values, _ = tip_summary(slow)
    assert values["extensibility_law"] == "fresh" and values["wall_physical"]
    assert values["radius"] == pytest.approx(WALL.radius, rel=1e-6)  # (the fresh law's 1e-6)
    assert 0.02 < values["shank_thickness"] < 2.0  # measured: 0.224 µm
    assert fast.growth_rate == pytest.approx(3 * slow.growth_rate, rel=1e-9)
    assert fast.thickness == pytest.approx(slow.thickness / 3, rel=1e-9)
    np.testing.assert_allclose(fast.shape.r, slow.shape.r, rtol=0, atol=1e-9 * WALL.radius)
    thin = solve_tip(WALL, COARSE, TipParameters(hardening_rate=0.08, **zone))
    with pytest.warns(WallThicknessWarning, match="implausible"):
        tip_summary(thin)
