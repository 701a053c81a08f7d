"""Tests of the Stokes solver's symmetric factors (numerics/stokes.py)."""

import numpy as np
from scipy import sparse

from pollenpde.numerics import stokes
from pollenpde.numerics.stokes import SymmetricFactors

#: A symmetric matrix whose diagonal pivots (1e-14) would grow the factors in any order.
SMALL_PIVOT = sparse.csc_matrix(np.ones((3, 3)) - (1 - 1e-14) * np.eye(3))


def test_a_small_diagonal_pivot_is_passed_over():
    factors = SymmetricFactors(SMALL_PIVOT)
    right = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(SMALL_PIVOT @ factors.solve(right), right, atol=1e-13)
    assert not factors.pivoted


def test_a_solve_the_diagonal_pivots_spoil_is_factorised_again_with_pivoting(monkeypatch):
    """With every diagonal pivot taken (threshold 0) the solve misses by 5e-2; the check
    finds it and solves again with SuperLU's partial pivoting."""
    monkeypatch.setattr(stokes, "DIAGONAL_PIVOT_THRESHOLD", 0.0)
    factors = SymmetricFactors(SMALL_PIVOT)
    right = np.array([1.0, 2.0, 3.0])
    assert np.abs(SMALL_PIVOT @ factors._lu.solve(right) - right).max() > 1e-3
    np.testing.assert_allclose(SMALL_PIVOT @ factors.solve(right), right, atol=1e-13)
    assert factors.pivoted
