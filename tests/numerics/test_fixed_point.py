"""Anderson acceleration against plain and damped Picard iteration."""

import numpy as np
import pytest

from pollenpde.numerics.fixed_point import anderson


def oscillating(x):
    """G(x) = −0.95 x + 1 per component, slightly coupled: Picard alternates about the
    fixed point and contracts only by 0.95 per step."""
    return -0.95 * x + 1.0 + 0.01 * x[::-1]


def test_anderson_converges_where_picard_oscillates():
    start = np.array([3.0, -2.0, 0.5])
    picard = anderson(oscillating, start, tolerance=1e-10, max_iterations=40, memory=0,
                      mixing=1.0)  # fmt: skip
    assert not picard.converged and picard.changes[-1] > 0.1 * picard.changes[0]
    accelerated = anderson(oscillating, start, tolerance=1e-10, max_iterations=40)
    assert accelerated.converged and accelerated.iterations <= 10
    fixed = np.linalg.solve(np.eye(3) + 0.95 * np.eye(3) - 0.01 * np.eye(3)[::-1], np.ones(3))
    np.testing.assert_allclose(accelerated.x, fixed, atol=1e-9)


def test_damped_picard_is_memory_zero():
    """memory = 0, mixing β: x ← x + β (G(x) − x); half-damping halves the error of
    G(x) = −x + 2 in one step exactly, to the fixed point 1."""
    result = anderson(lambda x: -x + 2.0, np.array([5.0]), tolerance=1e-12,
                      max_iterations=3, memory=0, mixing=0.5)  # fmt: skip
    assert result.converged and result.iterations == 2
    assert result.x == pytest.approx([1.0])


def test_changes_are_recorded_and_reported():
    seen = []
    result = anderson(lambda x: 0.5 * x, np.array([1.0]), tolerance=1e-3, max_iterations=50,
                      on_step=lambda i, c: seen.append((i, c)))  # fmt: skip
    assert [c for _, c in seen] == result.changes
    assert [i for i, _ in seen] == list(range(1, result.iterations + 1))
