"""Tests of the cell-wall shape (docs/model.md, part 1)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pollenpde import WallParameters, mean_fusion_rate, solve_wall_shape
from pollenpde.physics.constants import APEX_AREA
from pollenpde.physics.wall.shape import NU_PROFILES, nu_profile


def _agree(a, b):
    """Max difference of r and z between two shapes, relative to the radius."""
    s = np.linspace(0, a.arc_length, 301)
    return (
        max(
            np.max(np.abs(np.interp(s, a.s, qa) - np.interp(s, b.s, qb)))
            for qa, qb in ((a.r, b.r), (a.z, b.z))
        )
        / a.radius
    )


@pytest.mark.parametrize("nu", sorted(NU_PROFILES))
def test_methods_agree(nu):
    shooting = solve_wall_shape(nu, 4.0)
    iteration = solve_wall_shape(nu, 4.0, method="iteration")
    assert np.allclose(shooting.s, iteration.s, rtol=1e-6)
    assert _agree(shooting, iteration) <= 1e-6
    assert iteration.solver_residual < 1e-12
    assert iteration.iterations > 1


@pytest.mark.parametrize("method", ["shooting", "iteration"])
def test_hemisphere_is_exact(method):
    a = 3.0
    shape = solve_wall_shape(lambda u: 0 * u, a, method=method)
    assert shape.arc_length == pytest.approx(np.pi * a / 2, rel=1e-9)
    np.testing.assert_allclose(shape.r, a * np.sin(shape.s / a), atol=1e-9 * a)
    np.testing.assert_allclose(shape.z, -a * (1 - np.cos(shape.s / a)), atol=1e-9 * a)
    np.testing.assert_allclose(shape.kappa_s, 1 / a, rtol=1e-8)
    assert shape.dome_area == pytest.approx(2 * np.pi * a**2, rel=1e-8)


@pytest.mark.parametrize("method", ["shooting", "iteration"])
def test_end_conditions(method):
    shape = solve_wall_shape(method=method)
    assert shape.phi[0] == 0
    assert shape.phi[-1] == pytest.approx(np.pi / 2, abs=1e-9)
    assert shape.r[-1] == pytest.approx(shape.radius)
    # equal curvatures at the pole, no meridional curvature at the equator
    assert shape.kappa_s[0] == pytest.approx(shape.kappa_theta[0], rel=1e-12)
    assert shape.kappa_s[-1] == pytest.approx(0, abs=1e-12)
    assert shape.kappa_theta[-1] == pytest.approx(1 / shape.radius, rel=1e-8)


def test_default_dome_area_is_the_si_value():
    params = WallParameters()
    shape = solve_wall_shape(params.nu, params.radius)
    assert shape.dome_area == pytest.approx(APEX_AREA, rel=0.02)


@pytest.mark.parametrize("nu", ["linear", "sine", "hemisphere"])
def test_deposition_integral(nu):
    """The dome integral of R is the shank's new wall volume, 2π a τ v_g."""
    shape = solve_wall_shape(nu, 5.0, num_points=801)
    growth_rate, thickness = 0.12, 0.3
    deposition = shape.deposition_rate(growth_rate, thickness)
    expected = 2 * np.pi * shape.radius * thickness * growth_rate
    assert shape.integrate(deposition) == pytest.approx(expected, rel=1e-8)


def test_calibrated_deposition_average():
    shape = solve_wall_shape()
    mean_rate = mean_fusion_rate() / 60
    deposition = shape.calibrated_deposition_rate(mean_rate)
    assert shape.integrate(deposition) / shape.dome_area == pytest.approx(mean_rate, rel=1e-8)
    # equal to the eq. 17 rate for the matching product τ v_g
    tau_vg = mean_rate * shape.dome_area / (2 * np.pi * shape.radius)
    np.testing.assert_allclose(deposition, shape.deposition_rate(tau_vg, 1.0), rtol=1e-12)


def test_stresses_at_pole_and_equator():
    pressure, thickness = 0.3, 0.15
    shape = solve_wall_shape(radius=6.0)
    sigma_s, sigma_theta = shape.stresses(pressure, thickness)
    assert sigma_s[0] == pytest.approx(sigma_theta[0], rel=1e-12)
    laplace = pressure * shape.radius / thickness
    assert sigma_theta[-1] == pytest.approx(laplace, rel=1e-8)
    assert sigma_theta[-1] == pytest.approx(2 * sigma_s[-1], rel=1e-8)
    # σe² = ν(σθ − σs)² + (1 − ν)(σθ² + σs²): √2 σs at the pole (ν = 0, σθ = σs)
    # and √3 σs at the equator (ν = ½, σθ = 2σs)
    sigma_e = shape.effective_stress(pressure, thickness)
    assert sigma_e[0] == pytest.approx(np.sqrt(2) * sigma_s[0], rel=1e-12)
    assert sigma_e[-1] == pytest.approx(np.sqrt(3) * sigma_s[-1], rel=1e-8)


def test_flow_rule_matches_kinematics():
    """Lockhart's flow rule (SI eqs. 2, 3) gives the strain-rate ratio κs/κθ."""
    shape = solve_wall_shape()
    sigma_s, sigma_theta = shape.stresses(0.2, 0.2)
    nu = shape.nu
    eps_s, eps_theta = shape.strain_rates(0.1)
    ratio_flow = (sigma_s - nu * sigma_theta) / (sigma_theta - nu * sigma_s)
    np.testing.assert_allclose(eps_s[:-1] / eps_theta[:-1], ratio_flow[:-1], rtol=1e-10)


def test_extensibility_reproduces_strain_rate():
    pressure, thickness, growth_rate, yield_stress = 0.2, 0.2, 0.1, 0.5
    shape = solve_wall_shape()
    phi = shape.extensibility(pressure, thickness, growth_rate, yield_stress)
    sigma_s, sigma_theta = shape.stresses(pressure, thickness)
    sigma_e = shape.effective_stress(pressure, thickness)
    norm = shape.flow_norm(pressure, thickness)
    eps_theta = phi * (sigma_e - yield_stress) * (sigma_theta - shape.nu * sigma_s) / norm
    np.testing.assert_allclose(eps_theta, shape.strain_rates(growth_rate)[1], rtol=1e-12)
    with pytest.raises(ValueError, match="yield_stress"):
        shape.extensibility(pressure, thickness, growth_rate, yield_stress=1e3)


def test_mean_fusion_rate():
    assert mean_fusion_rate() == pytest.approx(3939 * 0.0026 / 415, rel=1e-14)
    assert mean_fusion_rate() == pytest.approx(0.02468, abs=1e-5)
    assert mean_fusion_rate() == pytest.approx(0.0244, rel=0.015)  # the SI's print
    with pytest.raises(ValueError, match="apex_area"):
        mean_fusion_rate(apex_area=-1)


@pytest.mark.parametrize(
    "nu, match",
    [
        (lambda u: 0.4 * u + 0.1, r"nu\(0\)"),
        (lambda u: 0.3 * u, r"nu\(1\)"),
        (lambda u: u, r"\[0, 1/2\]"),
        (lambda u: 0.5 * u - 0.2 * np.sin(np.pi * u), r"\[0, 1/2\]"),
        ("cubic", "nu must be one of"),
        (3, "profile name or a callable"),
    ],
)
def test_bad_nu_profiles(nu, match):
    with pytest.raises(ValueError, match=match):
        solve_wall_shape(nu)


def test_bad_parameters():
    with pytest.raises(ValueError, match="radius"):
        solve_wall_shape(radius=-2)
    with pytest.raises(ValueError, match="method"):
        solve_wall_shape(method="euler")
    with pytest.raises(ValueError, match="num_points"):
        solve_wall_shape(num_points=3)
    with pytest.raises(ValueError, match="pressure"):
        WallParameters(pressure=0)
    with pytest.raises(ValueError, match="thickness"):
        solve_wall_shape().stresses(0.2, -1)
    assert nu_profile("linear")(np.array([1.0])) == pytest.approx(0.5)


@st.composite
def monotone_nu(draw):
    """ν(u) = ½ Σ w_k u^p_k, a random monotone profile with ν(0) = 0, ν(1) = ½."""
    count = draw(st.integers(1, 3))
    weights = np.array(draw(st.lists(st.floats(0.05, 1), min_size=count, max_size=count)))
    powers = np.array(draw(st.lists(st.floats(1, 4), min_size=count, max_size=count)))
    weights /= weights.sum()
    return lambda u: 0.5 * np.sum(weights * np.asarray(u)[..., None] ** powers, axis=-1)


@settings(max_examples=15, deadline=None)
@given(nu=monotone_nu(), radius=st.floats(2.0, 15.0))
def test_random_monotone_profiles(nu, radius):
    shooting = solve_wall_shape(nu, radius, num_points=201)
    iteration = solve_wall_shape(nu, radius, method="iteration", num_points=201)
    for shape in (shooting, iteration):
        assert shape.phi[-1] == pytest.approx(math.pi / 2, abs=1e-9)
        assert np.all(shape.kappa_s[:-1] > 0)
        assert np.all(shape.kappa_theta > 0)
        assert shape.kappa_s[-1] == pytest.approx(0, abs=1e-12)
    assert _agree(shooting, iteration) <= 1e-6
