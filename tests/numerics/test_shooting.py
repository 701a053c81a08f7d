"""Tests of the shots' RK4 and their Newton match (pollenpde.numerics.shooting)."""

import math

import numba
import numpy as np
import pytest

from pollenpde.numerics.shooting import (
    ShotsDidNotMeet,
    ShotsLeftTheDomain,
    fixed_step_rk4,
    newton_match,
)


@numba.njit
def _growth(y, k, c):
    """dy/ds = c(s) y of a 2-tuple, c sampled at half steps."""
    return (c[k] * y[0], c[k] * y[1])


@numba.njit
def _along_pair(y, h, a):
    return (y[0] + h * a[0], y[1] + h * a[1])


@numba.njit
def _growth_array(y, k, c):
    return c[k] * y


@numba.njit
def _along_array(y, h, a):
    return y + h * a


_pair_step = fixed_step_rk4(_growth, _along_pair)
_array_step = fixed_step_rk4(_growth_array, _along_array)


def _shoot(step, y, steps, h, first=0, d=1):
    """`steps` RK4 steps of dy/ds = s y by h, from sample `first`, c(s) = s at half steps."""
    c = 0.5 * h * np.arange(2 * steps + 1) * d
    for n in range(steps):
        y = step(y, first + 2 * d * n, d, h, (c,))
    return y, c


def test_rk4_over_sampled_coefficients_converges_at_fourth_order():
    """dy/ds = s y, y(0) = 1: y(1) = e^{1/2}. Halving h divides the error by 2⁴ (within
    5 %), so the stages read the half-step samples, never a coefficient frozen over a
    step (which would be first order)."""
    errors = []
    for steps in (20, 40, 80):
        y, _ = _shoot(_pair_step, (1.0, 2.0), steps, 1.0 / steps)
        assert y[1] == pytest.approx(2 * y[0], rel=1e-15)
        errors.append(abs(y[0] - math.exp(0.5)))
    assert errors[0] / errors[1] == pytest.approx(16, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(16, rel=0.05)
    assert errors[2] < 1e-8


def test_a_tuple_and_an_array_state_step_alike_and_a_backward_shot_returns():
    """The same step for a tuple state (nothing allocated) and an array state, to the bit;
    shooting back from s = 1 (d = −1, h < 0) over the same samples returns to y(0) = 1 to
    the method's error."""
    forward, c = _shoot(_pair_step, (1.0, 1.0), 20, 0.05)
    array, _ = _shoot(_array_step, np.ones(2), 20, 0.05)
    assert tuple(array) == forward
    y = forward
    for n in range(20):
        y = _pair_step(y, len(c) - 1 - 2 * n, -1, -0.05, (c,))
    assert y[0] == pytest.approx(1.0, abs=1e-6)


#: The far end of the sine's problem, and where its shots meet.
FAR, MEET = math.pi / 3, math.pi / 6


def _shots_of_the_sine(x):
    """y'' = −y shot from y(0) = 0 with slope a, and from y(π/3) = 1 with slope b, to π/6."""
    a, b = x
    forward = np.array([a * math.sin(MEET), a * math.cos(MEET)])
    backward = np.array([math.cos(MEET - FAR) + b * math.sin(MEET - FAR),
                         -math.sin(MEET - FAR) + b * math.cos(MEET - FAR)])  # fmt: skip
    return forward, backward


def test_the_shots_of_a_linear_problem_meet_at_its_solution():
    """y = sin s / sin(π/3): slope 1/sin(π/3) at the pole, cot(π/3) at the far end. Newton's
    differences are exact for a linear mismatch to about 1e-9, so a few points match it
    to round-off."""
    calls = []

    def mismatch(x, base):
        calls.append(base if base is None else base[0])
        forward, backward = _shots_of_the_sine(x)
        return forward - backward, (forward, backward)

    x, shots, size, steps = newton_match(mismatch, [0.3, 0.2], tolerance=1e-14, max_steps=10)
    np.testing.assert_allclose(x, [1 / math.sin(FAR), 1 / math.tan(FAR)], rtol=1e-13)
    assert size < 1e-14 and steps <= 4
    np.testing.assert_allclose(shots[0], [math.sin(MEET), math.cos(MEET)] / np.sin(FAR),
                               rtol=1e-13)  # fmt: skip
    # a Newton point, then each Jacobian column told which unknown it shifted
    assert calls == [None, 0, 1] * (steps - 1) + [None]


def test_a_shot_that_leaves_the_domain_or_never_meets_is_told_apart():
    def left(x, base):
        return np.array([math.nan, 0.0]), None

    with pytest.raises(ShotsLeftTheDomain):
        newton_match(left, [1.0, 1.0], tolerance=1e-10, max_steps=5)

    def never(x, base):  # x² + 1 has no real root
        return np.array([x[0] ** 2 + 1.0]), None

    with pytest.raises(ShotsDidNotMeet, match="did not meet in 7 Newton steps") as failed:
        newton_match(never, [0.5], tolerance=1e-10, max_steps=7)
    assert failed.value.mismatch >= 1.0

    def flat(x, base):  # the second component moves with neither unknown
        return np.array([x[0] + x[1], 1.0]), None

    with pytest.raises(ShotsDidNotMeet, match="Jacobian is singular") as failed:
        newton_match(flat, [0.5, 0.5], tolerance=1e-10, max_steps=7)
    assert failed.value.mismatch == 1.0

    def refused(x):
        if x[0] < 0:
            raise ValueError("x left its domain")

    with pytest.raises(ValueError, match="left its domain"):
        newton_match(lambda x, base: (np.array([x[0] + 2.0]), None), [1.0], tolerance=1e-10,
                     max_steps=5, accept=refused)  # fmt: skip
