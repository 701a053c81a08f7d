"""The dome that a deposition profile builds: the inverse of WallShape.deposition_rate."""

import math

import numpy as np
import pytest

from pollenpde import solve_wall_shape
from pollenpde.physics.wall import NoTipError, shape_from_deposition

GROWTH_RATE, THICKNESS = 7 / 60, 0.2  # µm/s, µm


@pytest.mark.parametrize("nu", ["sine", "linear", "quadratic", "hemisphere"])
def test_round_trip_gives_the_shape_back(nu):
    """R(s) of a solved dome builds that dome again: r, z and a to 1e-6 a (asked: 1e-3).

    1601 points, so that Simpson's rule checks the mass balance to 1e-9 (at 401: 1.5e-8).
    """
    shape = solve_wall_shape(nu, num_points=1601)
    deposition = shape.deposition_rate(GROWTH_RATE, THICKNESS)
    grown = shape_from_deposition(
        (shape.s, deposition), growth_rate=GROWTH_RATE, thickness=THICKNESS, num_points=1601
    )
    a = shape.radius
    assert abs(grown.radius - a) < 1e-6 * a
    assert np.abs(grown.r - shape.r).max() < 1e-6 * a
    assert np.abs(grown.z - shape.z).max() < 1e-6 * a
    assert abs(grown.closure - 1) < 1e-7
    # away from the equator, where the deposition no longer fixes it, ν comes back too
    inner = np.cos(shape.phi) > 1e-3
    assert np.abs(grown.nu - shape.nu)[inner].max() < 1e-4
    # mass balance: the radius follows from the total
    total = grown.integrate(grown.deposition)
    assert total == pytest.approx(2 * math.pi * grown.radius * THICKNESS * GROWTH_RATE, rel=1e-8)
    # apex: κ₀ = R(0) / (2 τ v_g)
    kappa0 = deposition[0] / (2 * THICKNESS * GROWTH_RATE)
    assert grown.kappa_theta[0] == pytest.approx(kappa0, rel=1e-7)
    assert grown.kappa_s[0] == pytest.approx(shape.kappa_s[0], rel=1e-4)


def test_a_callable_profile_and_the_hemisphere():
    """R = 2 τ v_g cos(s/a)/a builds the hemisphere of radius a (S = πa/2)."""
    a = 4.0
    grown = shape_from_deposition(
        lambda s: 2 * THICKNESS * GROWTH_RATE * np.cos(s / a) / a,
        growth_rate=GROWTH_RATE, thickness=THICKNESS, arc_length=0.5 * math.pi * a,
    )  # fmt: skip
    assert grown.radius == pytest.approx(a, rel=1e-7)
    np.testing.assert_allclose(np.hypot(grown.r, grown.z + a), a, rtol=1e-7)
    np.testing.assert_allclose(grown.nu[grown.s < 0.95 * grown.arc_length], 0.0, atol=1e-5)


def test_profiles_that_build_no_tip_are_refused():
    shape = solve_wall_shape()
    deposition = shape.deposition_rate(GROWTH_RATE, THICKNESS)
    grow = dict(growth_rate=GROWTH_RATE, thickness=THICKNESS)
    for factor, message in ((0.5, "too small to close the dome"), (2, "sin φ would exceed 1")):
        with pytest.raises(NoTipError, match=message) as failed:
            shape_from_deposition((shape.s, factor * deposition), **grow)
        assert failed.value.reason == "no closure"
    flat = deposition * (shape.s / shape.arc_length)  # R(0) = 0
    with pytest.raises(NoTipError, match="no convex apex"):
        shape_from_deposition((shape.s, flat), **grow)
    with pytest.raises(ValueError, match="finite and >= 0"):
        shape_from_deposition((shape.s, deposition - deposition.max()), **grow)
    with pytest.raises(ValueError, match="arc_length"):
        shape_from_deposition(lambda s: 1 + 0 * s, **grow)
    with pytest.raises(ValueError, match="start at 0"):
        shape_from_deposition((shape.s + 1, deposition), **grow)
