"""The tip that the wall's mechanics builds (part 6, pollenpde.physics.wall.mechanics)."""

import functools

import numpy as np
import pytest
from scipy import integrate

from pollenpde import WallParameters
from pollenpde.physics.tip import meridian_distance
from pollenpde.physics.wall import mechanics, shots
from pollenpde.physics.wall.mechanics import NoTubeError, shape_from_mechanics
from pollenpde.physics.wall.shots import MechanicsResolution

WIDTH = 2.0  # µm, the Gaussian's w
PEAK = 1e-4  # µm/s, R(0)


def gaussian(s):
    return PEAK * np.exp(-0.5 * (np.asarray(s) / WIDTH) ** 2)


@functools.cache
def gaussian_tip(**options):
    return shape_from_mechanics(gaussian, arc_length=20 * WIDTH, **options)


def test_a_gaussian_secretion_builds_a_physical_tube():
    """ν = ½, σy = 0, Φ ∝ R: a/w, κ₀a and τ(0)/τ∞ within 0.5 % of part 6's prototype
    (1.664, 1.156, 1.18). Its L99/a, 1.25, was measured with the radius at which its forward
    shot left the tube (1.6642 w); with the tube's radius, 1.6673 w, it is 1.278."""
    tip = gaussian_tip()
    a = tip.radius
    assert a / WIDTH == pytest.approx(1.664, rel=5e-3)
    assert tip.kappa_s[0] * a == pytest.approx(1.156, rel=5e-3)
    assert tip.thickness[0] / tip.shank_thickness == pytest.approx(1.18, rel=5e-3)
    measured = (a / WIDTH, tip.kappa_s[0] * a, tip.length_99 / a, tip.length_999 / a)
    np.testing.assert_allclose(measured, (1.66730, 1.15759, 1.27817, 1.67785), rtol=1e-4)
    prototype_radius = 1.6642 * WIDTH  # part 6's L99 is this radius's
    assert -np.interp(0.99 * prototype_radius, tip.r, tip.z) / prototype_radius == pytest.approx(
        1.247, abs=1e-3
    )
    assert tip.physical
    assert tip.meridional_strain_rate.min() >= -1e-12 * tip.meridional_strain_rate.max()
    assert tip.hoop_strain_rate.min() > 0
    assert tip.eigenvalue == pytest.approx(1.3885853, rel=1e-6)  # Π (solve_bvp: 1.38858529)


def test_the_pole_identity_and_mass_balance():
    """κ₀ = (1 − ν) p Φ(0)/R(0), κ₀ read off the meridian (sin φ/r extrapolated to the pole);
    r τ W = ∫₀ˢ r R ds along the dome, and 2π a τ∞ v_g = ∫ R dA over the whole wall."""
    tip = gaussian_tip()
    identity = (1 - tip.nu[0]) * tip.pressure * tip.fluidity[0] / tip.deposition[0]
    assert tip.kappa_theta[0] == pytest.approx(identity, rel=1e-6)
    assert tip.kappa_s[0] == pytest.approx(identity, rel=1e-6)
    flux = tip.r * tip.thickness * tip.speed
    deposited = integrate.cumulative_simpson(tip.r * tip.deposition, x=tip.s, initial=0.0)
    assert np.abs(flux - deposited).max() < 1e-8 * tip.radius * tip.mass_flux
    beyond, _ = integrate.quad(gaussian, tip.arc_length, 20 * WIDTH, epsabs=0, epsrel=1e-12)
    total = deposited[-1] + tip.radius * beyond  # (r within 1e-4 a of a beyond the dome)
    assert total == pytest.approx(tip.radius * tip.mass_flux, rel=1e-6)


@pytest.mark.slow
def test_the_orthogonal_limit_gives_back_the_si_dome():
    """Part 1's sine ν(s), the Φ(s) its dome needs (ε̇θ/(σθ − νσs)) and R = τ v_g cos φ
    (κs + κθ): the mechanics builds that dome (to 1e-4 a), with τ constant and
    W = v_g sin φ (orthogonal growth)."""
    wall = WallParameters()
    si = wall.make_shape()
    pressure, thickness, growth = wall.pressure, wall.thickness, wall.growth_rate
    sigma_s, sigma_t = si.stresses(pressure, thickness)
    with np.errstate(invalid="ignore", divide="ignore"):
        needed = si.strain_rates(growth)[1] / (sigma_t - si.nu * sigma_s)
    needed = np.maximum(np.nan_to_num(needed), 0.0)
    rate = np.maximum(si.deposition_rate(growth, thickness), 0.0)
    tip = shape_from_mechanics(
        (si.s, rate), pressure=pressure, thickness=thickness,
        nu=lambda s: np.interp(s, si.s, si.nu, right=0.5),
        fluidity_profile=lambda s: np.interp(s, si.s, needed, right=0.0) / needed[0],
    )  # fmt: skip
    assert meridian_distance(tip, si) < 1e-4
    assert tip.radius == pytest.approx(si.radius, rel=1e-4)
    assert tip.fluidity[0] == pytest.approx(needed[0], rel=1e-4)
    np.testing.assert_allclose(tip.thickness, thickness, rtol=1e-4)
    assert tip.growth_rate == pytest.approx(growth, rel=1e-4)
    np.testing.assert_allclose(tip.speed, growth * np.sin(tip.phi), atol=1e-5 * growth)


def test_the_shape_converges_under_refinement():
    """Half the RK4 step changes a and κ₀a by < 1e-6; a far end at Φ/Φ₀ = 1e-4 instead of
    1e-3 by 1e-5 (measured), the first-order error of the slow manifold's start."""
    coarse = gaussian_tip()
    finer = gaussian_tip(resolution=MechanicsResolution(step=0.5 * shots.STEP))
    assert finer.radius == pytest.approx(coarse.radius, rel=1e-6)
    assert finer.kappa_s[0] == pytest.approx(coarse.kappa_s[0], rel=1e-6)
    assert finer.radius != coarse.radius  # (the option reached the shots)
    resolution = MechanicsResolution(step=0.5 * shots.STEP, far_fluidity=1e-4)
    farther = gaussian_tip(resolution=resolution)
    assert farther.radius == pytest.approx(coarse.radius, rel=3e-5)
    assert farther.kappa_s[0] == pytest.approx(coarse.kappa_s[0], rel=3e-5)


def test_a_narrower_fluidity_zone_builds_a_more_tapered_physical_tip():
    """w_Φ = w/2: κ₀a 1.205 (part 6: 1.20), the pole thinner than the shank; the radius
    follows w_Φ. w_Φ = w is the secretion law itself."""
    narrow = gaussian_tip(fluidity_width=0.5 * WIDTH)
    a = narrow.radius
    assert narrow.kappa_s[0] * a == pytest.approx(1.2054, rel=1e-3)
    assert narrow.thickness[0] < narrow.shank_thickness
    assert narrow.physical
    same = gaussian_tip(fluidity_width=WIDTH)
    assert same.radius == pytest.approx(gaussian_tip().radius, rel=1e-5)


@pytest.mark.parametrize(
    "deposition, options, error, match",
    [((np.linspace(0, 20, 50), np.ones(50)), {}, NoTubeError, "must fall to 0.001"),
     ((np.linspace(0, 20, 50), np.linspace(0, 1, 50)), {}, NoTubeError, "no convex apex"),
     (gaussian, {"nu": 0.7}, ValueError, "must lie in"),
     (gaussian, {"fluidity_width": 1.0, "fluidity_profile": np.ones_like}, ValueError,
      "not both"),
     (gaussian, {"law": "fresh", "fluidity": 1e-3}, ValueError, "needs fluidity"),
     (gaussian, {"hardening_rate": 1e-3}, ValueError, "belong to the fresh law"),
     (gaussian, {"law": "chemistry"}, ValueError, "law must be one of")],
)  # fmt: skip
def test_profiles_that_build_no_tube_are_refused(deposition, options, error, match):
    extra = {"arc_length": 20 * WIDTH} if callable(deposition) else {}
    with pytest.raises(error, match=match):
        shape_from_mechanics(deposition, **options, **extra)


def fresh_tip(group=1.4, hardening_rate=1e-3, **options):
    """The fresh law on the Gaussian: Φ₁ from Π₁ = p Φ₁ w / R(0) at p = 0.2 MPa."""
    return shape_from_mechanics(
        gaussian, arc_length=10 * WIDTH, law="fresh", fluidity=group * PEAK / (0.2 * WIDTH),
        hardening_rate=hardening_rate, **options,
    )  # fmt: skip


def test_the_fresh_law_s_hardening_rate_sets_the_growth_rate():
    """(k, W) → (3k, 3W) leaves the shape unchanged: v_g scales with k, to round-off."""
    slow, fast = fresh_tip(hardening_rate=1e-3), fresh_tip(hardening_rate=3e-3)
    assert fast.growth_rate == pytest.approx(3 * slow.growth_rate, rel=1e-9)
    assert fast.shank_thickness == pytest.approx(slow.shank_thickness / 3, rel=1e-9)
    assert np.abs(fast.r - slow.r).max() < 1e-4 * slow.radius
    assert np.abs(fast.z - slow.z).max() < 1e-4 * slow.radius


def test_the_fresh_law_builds_a_physical_wall_with_a_thick_pole():
    """Π₁ = 1.4: a physical wall, κ₀a 0.95 (part 6: the fresh law never exceeded 1.07), the
    pole 23 times as thick as the shank (part 6: it thickened the pole); the pole's fresh
    fraction 2/(2 + k/ε̇₀) in the pole identity; mass balance along the dome (to 1e-6: the
    check's own Simpson rule on 401 points of a dome 3 times as long as the Gaussian's)."""
    tip = fresh_tip()
    assert tip.physical
    assert tip.kappa_s[0] * tip.radius == pytest.approx(0.94566, rel=1e-3)
    assert tip.thickness[0] / tip.shank_thickness == pytest.approx(22.96, rel=1e-3)
    fraction = 2 / (2 + 1e-3 / tip.eigenvalue)  # ε̇₀ = eigenvalue
    assert tip.fluidity[0] == pytest.approx(fraction * 1.4 * PEAK / (0.2 * WIDTH), rel=2e-4)
    identity = (1 - tip.nu[0]) * tip.pressure * tip.fluidity[0] / tip.deposition[0]
    assert tip.kappa_s[0] == pytest.approx(identity, rel=1e-4)
    flux = tip.r * tip.thickness * tip.speed
    deposited = integrate.cumulative_simpson(tip.r * tip.deposition, x=tip.s, initial=0.0)
    assert np.abs(flux - deposited).max() < 1e-6 * tip.radius * tip.mass_flux


def test_a_fresh_law_too_stiff_for_the_shots_is_refused():
    """Π₁ = 30 bisects to k/ε̇₀ = 53: beyond 50 the explicit shots are unstable (the fresh
    fraction relaxes at (2 + k/ε̇₀)/s), so it is refused, not returned."""
    with pytest.raises(mechanics.MechanicsNotConverged, match="too stiff for the shots"):
        fresh_tip(group=30.0)


def test_the_fresh_law_converges_in_its_pole_steps_far_end_and_bisections():
    """Its fresh fraction relaxes stiffly at the pole: finer geometric steps (1.005 instead
    of 1.01) and half the uniform steps move a and κ₀a by < 1e-4; so do 25 bisections
    instead of 16 (the far end follows the polished wall's own fresh fraction, not the
    bisected shot's departure) and a far end at 3e-5 instead of 1e-4."""
    base = fresh_tip()
    for name, value in (("fresh_pole_growth", 1.005), ("step", 0.5 * shots.STEP),
                        ("bisections", 25), ("fresh_far_fluidity", 3e-5)):  # fmt: skip
        changed = fresh_tip(resolution=MechanicsResolution(**{name: value}))
        assert changed.radius != base.radius, name  # (the option reached the shots)
        assert changed.radius == pytest.approx(base.radius, rel=1e-4), name
        assert changed.kappa_s[0] == pytest.approx(base.kappa_s[0], rel=1e-4), name


def test_a_yield_stress_enters_the_lockhart_law_and_the_pole_identity():
    """σy = 0.1 σs(0): the strain rates obey ε̇ = Φ (1 − σy/σe)(σ − νσ′) with the
    stresses of the returned wall (to 1e-4 of the largest), the pole identity becomes
    κ₀ = (1 − ν) p Φ(0) (1 − σy/σe(0))/R(0) (to 1e-6), wall mass r τ W = ∫ r R ds still
    holds, and the shape moves continuously from the σy = 0 one (a/w 1.6673 → 1.6848)."""
    base = gaussian_tip()
    pole_stress = base.pressure / (2 * base.thickness[0] * base.kappa_s[0])
    tip = shape_from_mechanics(gaussian, arc_length=20 * WIDTH, yield_stress=0.1 * pole_stress)
    assert tip.physical and tip.yield_stress == pytest.approx(0.1 * pole_stress)
    sigma_s = tip.pressure / (2 * tip.thickness * tip.kappa_theta)
    x = tip.kappa_s / tip.kappa_theta
    sigma_theta = sigma_s * (2 - x)
    nu = tip.nu
    sigma_e = np.sqrt(nu * (sigma_theta - sigma_s) ** 2 + (1 - nu) * (sigma_theta**2 + sigma_s**2))
    factor = 1 - tip.yield_stress / sigma_e
    dome = slice(0, len(tip.s) * 3 // 4)  # (the shank's joint: x, κθ ratios of small numbers)
    largest = tip.hoop_strain_rate.max()
    law = tip.fluidity * factor * (sigma_theta - nu * sigma_s)
    assert np.abs(tip.hoop_strain_rate - law)[dome].max() < 1e-4 * largest
    law = tip.fluidity * factor * (sigma_s - nu * sigma_theta)
    assert np.abs(tip.meridional_strain_rate - law)[dome].max() < 1e-4 * largest
    identity = (1 - nu[0]) * tip.pressure * tip.fluidity[0] * factor[0] / tip.deposition[0]
    assert tip.kappa_s[0] == pytest.approx(identity, rel=1e-6)
    flux = tip.r * tip.thickness * tip.speed
    deposited = integrate.cumulative_simpson(tip.r * tip.deposition, x=tip.s, initial=0.0)
    assert np.abs(flux - deposited).max() < 1e-8 * tip.radius * tip.mass_flux
    assert tip.radius / WIDTH == pytest.approx(1.6848, rel=1e-3)
    assert (
        shape_from_mechanics(gaussian, arc_length=20 * WIDTH, yield_stress=0.0).radius
        == base.radius
    )
    with pytest.raises(NoTubeError, match="the yield stress may stop the wall"):
        shape_from_mechanics(gaussian, arc_length=20 * WIDTH, yield_stress=0.6 * pole_stress)
