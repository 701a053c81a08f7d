"""Tests of the Newton match of two shots (pollenpde.numerics.shooting)."""

import math

import numpy as np
import pytest

from pollenpde.numerics.shooting import ShotsDidNotMeet, ShotsLeftTheDomain, newton_match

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

    def refused(x):
        if x[0] < 0:
            raise ValueError("x left its domain")

    with pytest.raises(ValueError, match="left its domain"):
        newton_match(lambda x, base: (np.array([x[0] + 2.0]), None), [1.0], tolerance=1e-10,
                     max_steps=5, accept=refused)  # fmt: skip
