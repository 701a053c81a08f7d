"""Tests of the Stokes solver's assembly and symmetric factors (numerics/stokes.py)."""

import numpy as np
import pytest
from scipy import sparse
from skfem import Basis, BilinearForm, ElementTriP1, ElementTriP2, ElementVector, MeshTri, asm
from skfem.helpers import ddot, grad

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


@pytest.mark.parametrize("planar", [True, False])
def test_the_forms_assembled_by_component_are_the_vector_forms(planar):
    """The viscous and divergence matrices assembled on each velocity component's scalar
    basis (stokes._assembled) equal the vector forms of the module docstring, assembled
    on the vector basis, to round-off, in both geometries."""
    mesh = MeshTri.init_tensor(np.linspace(0.1, 2.0, 7), np.linspace(-1.0, 0.0, 5))
    velocity = Basis(mesh, ElementVector(ElementTriP2()), intorder=stokes.QUADRATURE_ORDER)
    pressure = Basis(mesh, ElementTriP1(), intorder=stokes.QUADRATURE_ORDER)
    weight = (lambda x: np.ones_like(x[0])) if planar else (lambda x: x[0])

    @BilinearForm
    def viscous(u, v, w):
        return ddot(grad(u), grad(v)) * weight(w.x) + (0.0 if planar else u[0] * v[0] / w.x[0])

    @BilinearForm
    def divergence(u, q, w):
        return ((u.grad[0][0] + u.grad[1][1]) * weight(w.x) + (0.0 if planar else u[0])) * q

    stiffness, constraint = stokes._assembled(velocity, pressure, planar)
    for ours, reference in ((stiffness, asm(viscous, velocity)),
                            (constraint, asm(divergence, velocity, pressure))):  # fmt: skip
        assert ours.shape == reference.shape
        assert abs(ours - reference).max() <= 1e-14 * abs(reference).max()
