"""Tests of the fringe front and its capillary tail (docs/model.md, part 3)."""

import numpy as np
import pytest

from pollenpde import (
    FringeParameters,
    fringe_front,
    linear_orientation,
    sigmoid_orientation,
    surface_tension,
)
from pollenpde.physics.fringe import cone_branch, front_slope


def closed_form(x, length):
    """f(x) = (2L/π) ln sin(πx/2L), the front of the linear profile for ρ = 1."""
    return 2 * length / np.pi * np.log(np.sin(np.pi * x / (2 * length)))


@pytest.mark.parametrize("length", [3.0, 5.65, 20.0])
def test_linear_front_matches_closed_form(length):
    front = fringe_front("linear", length, capillary_length=0.2 * length)
    outside = front.x >= front.x_join
    np.testing.assert_allclose(
        front.y[outside], closed_form(front.x[outside], length), rtol=0, atol=1e-10 * length
    )
    assert front.y[-1] == 0
    assert np.all(front.y <= 0)


def test_closed_form_needs_no_tail_to_hold():
    """Far from the axis the front does not depend on the capillary length."""
    a = fringe_front("linear", 5.0, capillary_length=0.5)
    b = fringe_front("linear", 5.0, capillary_length=2.0)
    x = np.linspace(2.5, 5.0, 11)
    np.testing.assert_allclose(a(x), b(x), atol=1e-10)


@pytest.mark.parametrize("orientation", ["linear", "sigmoid"])
def test_tail_joins_with_equal_value_and_slope(orientation):
    front = fringe_front(orientation, 5.65, capillary_length=1.5)
    lc, xj, yc = front.capillary_length, front.x_join, front.tail_center
    assert 0 < xj < lc
    # value: the circle at x* is the front's first point
    circle_value = yc - np.sqrt(lc**2 - xj**2)
    outside = front.x >= xj
    assert front.y[outside][0] == pytest.approx(circle_value, abs=1e-12)
    # slope: the circle's slope equals the front law's slope at x*
    theta = linear_orientation if orientation == "linear" else None
    theta_xj = linear_orientation(xj, 5.65) if theta else sigmoid_orientation(xj, 5.65, 0.565)
    assert xj / np.sqrt(lc**2 - xj**2) == pytest.approx(front_slope(theta_xj), rel=1e-9)
    # the curve is continuous with continuous slope through x*
    h = 1e-4
    left, at, right = front(np.array([xj - h, xj, xj + h]))
    assert left == pytest.approx(yc - np.sqrt(lc**2 - (xj - h) ** 2), abs=1e-12)
    assert (at - left) / h == pytest.approx((right - at) / h, rel=1e-2)
    # the bottom of the tail is the circle's lowest point
    assert front.depth == pytest.approx(lc - yc, rel=1e-12)


def test_sigmoid_gives_a_sharper_front():
    linear = fringe_front("linear", 5.65)
    depths = [fringe_front("sigmoid", 5.65, sigmoid_width=w).depth for w in (2.0, 1.0, 0.5)]
    assert linear.depth < depths[0] < depths[1] < depths[2]
    # a very wide sigmoid is the linear profile
    wide = fringe_front("sigmoid", 5.65, sigmoid_width=500.0)
    assert wide.depth == pytest.approx(linear.depth, rel=1e-4)


def test_profiles():
    x = np.array([0.0, 2.5, 5.0])
    np.testing.assert_allclose(linear_orientation(x, 5.0), [-np.pi / 2, -np.pi, -1.5 * np.pi])
    sig = sigmoid_orientation(x, 5.0, 0.3)
    np.testing.assert_allclose(sig, [-np.pi / 2, -np.pi, -1.5 * np.pi], atol=1e-12)
    assert np.all(np.diff(sigmoid_orientation(np.linspace(0, 5, 50), 5.0, 0.3)) < 0)


def test_front_slope_general_speed_ratio():
    theta = np.linspace(-3.0, -1.8, 7)  # cos Θ < 0 throughout
    for rho in (0.3, 0.8, 1.0):
        expected = (np.sin(theta) - rho) / np.cos(theta)
        np.testing.assert_allclose(front_slope(theta, rho), expected, rtol=1e-12)


def test_front_of_a_slower_tube():
    """A profile never parallel to the front has a steady front for any ρ ≤ 1."""
    length = 4.0

    def theta(x):  # from −π/2 at the axis to −π + 0.3 at the cortex
        return -np.pi / 2 - (np.pi / 2 - 0.3) * np.asarray(x) / length

    front = fringe_front(theta, length, speed_ratio=0.6, capillary_length=1.0)
    assert front.y[-1] == 0
    x = front.x[front.x >= front.x_join]
    slope = np.gradient(front(x), x)
    expected = (np.sin(theta(x)) - 0.6) / np.cos(theta(x))
    np.testing.assert_allclose(slope[5:-5], expected[5:-5], rtol=2e-3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(speed_ratio=0.8), "no steady front"),
        (dict(speed_ratio=1.3), "speed_ratio"),
        (dict(speed_ratio=-1), "speed_ratio"),
        (dict(capillary_length=6.0), "capillary_length must be smaller"),
        (dict(length=-1.0), "length"),
        (dict(orientation=lambda x: 0 * x + 0.3), "no capillary tail"),
        (dict(orientation="spiral"), "orientation must be one of"),
    ],
)
def test_no_steady_front_is_an_error(kwargs, match):
    kwargs = {"orientation": "linear", "length": 5.0} | kwargs
    with pytest.raises(ValueError, match=match):
        fringe_front(kwargs.pop("orientation"), kwargs.pop("length"), **kwargs)


def test_a_pole_inside_the_capillary_tail_is_covered_by_it():
    """Θ crossing −π/2 (cos Θ = 0, sin Θ = −1 ≠ ρ) within L_c: the tail joins past it.

    This is the line fitted to the default actin run's Θ̄(x) at t_i, on the cone's
    branch (slope +1.52 π/L, intercept −2.39 rad, reflected): it crosses −π/2 at
    0.97 µm of the 5.65 µm half-width.
    """

    def fitted(x):
        return -0.7487 - 1.5239 * np.pi * np.asarray(x) / 5.65

    pole = (-np.pi / 2 + 0.7487) / (-1.5239 * np.pi / 5.65)
    front = fringe_front(fitted, 5.65)
    assert pole < front.x_join < front.capillary_length
    outside = front.x[front.x >= front.x_join]
    slope = np.gradient(front(outside), outside)
    expected = (np.sin(fitted(outside)) - 1) / np.cos(fitted(outside))
    np.testing.assert_allclose(slope[5:-5], expected[5:-5], rtol=2e-3)
    with pytest.raises(ValueError, match=r"no steady front.*at x = 0\.97"):
        fringe_front(fitted, 5.65, capillary_length=0.9)  # the pole now lies on the front


def test_eq22_front_is_unchanged_by_the_pole_search():
    """Without poles the join is searched from the axis, as before: the SI's numbers."""
    front = fringe_front("linear", 5.65)
    assert front.x_join == pytest.approx(1.3894667138069727, rel=1e-12)
    assert front.depth == pytest.approx(4.4459707638214905, rel=1e-12)


def test_parameters_validate():
    assert FringeParameters().capillary_length == 1.5
    with pytest.raises(ValueError, match="capillary_length"):
        FringeParameters(length=1.0)
    with pytest.raises(ValueError, match="temperature"):
        FringeParameters(temperature=-3)


def test_cone_branch_maps_the_mirror_profile():
    x = np.linspace(0, 5, 21)
    mirror = np.pi / 5 * x - np.pi / 2  # the mirror solution of the actin model
    np.testing.assert_allclose(cone_branch(mirror), linear_orientation(x, 5), atol=1e-12)
    shifted = linear_orientation(x, 5) + 2 * np.pi
    np.testing.assert_allclose(cone_branch(shifted), linear_orientation(x, 5), atol=1e-12)


def test_surface_tension():
    # L_c G k_B T with G in molecules per m³
    expected = 1.5e-6 * (10e-6 * 1e3 * 6.02214076e23) * 1.380649e-23 * 298
    assert surface_tension() == pytest.approx(expected, rel=1e-12)
    assert surface_tension() == pytest.approx(4e-5, rel=0.1)  # the SI's estimate
    assert surface_tension(temperature=596) == pytest.approx(2 * surface_tension())
    with pytest.raises(ValueError, match="actin_concentration"):
        surface_tension(actin_concentration=0)
