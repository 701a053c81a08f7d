r"""Steady Stokes flow in a meridian plane by Taylor–Hood finite elements (scikit-fem).

Solves

.. math::
    -\nabla p + \mu\nabla^2\mathbf u + \mathbf f = 0, \qquad \nabla\cdot\mathbf u = 0

for u = (u_r, u_z) in the (r, z) half-plane r ≥ 0 of an axisymmetric body
without swirl, or for u = (u_x, u_z) in a planar section, with continuous
quadratic velocity and linear pressure on triangles (P2–P1, Taylor–Hood,
inf-sup stable). Axisymmetric, the weak form carries the weight r and the hoop
term u_r v_r / r:

.. math::
    \int \mu\left(\nabla\mathbf u : \nabla\mathbf v + \frac{u_r v_r}{r^2}\right) r
    - p\,\nabla\cdot\mathbf v\; r
    = \int \mathbf f\cdot\mathbf v\; r, \qquad
    \int q\,\nabla\cdot\mathbf u\; r = 0, \qquad
    \nabla\cdot\mathbf u = \partial_r u_r + \frac{u_r}{r} + \partial_z u_z .

Named boundaries fix some velocity components (Dirichlet); on the rest the
natural condition μ ∂_n u − p n = 0 holds for the free components. A boundary
that fixes u_r and leaves u_z free (the axis, or a cut across a developed
tube) thus carries μ ∂_n u_z = p n_z there.

The stream function ψ, u_r = −∂_zψ / w and u_z = ∂_rψ / w (w = r axisymmetric,
1 planar), is recovered from u by the projection
∫ ∇ψ·∇φ / w = ∫ (u_z ∂_rφ − u_r ∂_zφ), ψ = 0 on the boundaries the caller
names (the axis and an impermeable wall). A flow derived from ψ is exactly
divergence-free, and its flux between two points is 2π Δψ (axisymmetric) or
Δψ (planar, per µm of depth).

Units are the caller's; pollenpde uses µm and µm/s with forces per viscosity
(f/μ in 1/(µm s)).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import triangle
from matplotlib.tri import Triangulation
from scipy.sparse import bmat, coo_matrix
from scipy.sparse import linalg as sparse_linalg
from skfem import (
    Basis,
    BilinearForm,
    ElementTriP1,
    ElementTriP2,
    ElementVector,
    LinearForm,
    MeshTri1,
    asm,
)
from skfem.helpers import dot, grad

#: scikit-fem's names of the velocity's components (0: lateral, 1: axial).
COMPONENTS = ("u^1", "u^2")

#: Quadrature order of the assembly: exact for every polynomial integrand (P2 × P2 × r is
#: of degree 5), and accurate for the hoop term u_r v_r / r and the force.
QUADRATURE_ORDER = 6

#: SuperLU's partial pivoting in symmetric mode (:class:`SymmetricFactors`): a diagonal
#: pivot is kept unless it is below this fraction of its column's largest entry.
DIAGONAL_PIVOT_THRESHOLD = 1e-3
#: Largest ‖Ax − b‖/‖b‖ a solve by the symmetric-mode factors may leave before the matrix
#: is factorised again with partial pivoting (measured at 0.3–0.8 µm: 10⁻¹⁴–10⁻¹³).
SOLVE_RESIDUAL = 1e-10


class SymmetricFactors:
    """The sparse LU of a matrix whose pattern and values are symmetric (the Stokes saddle
    point, ψ's Laplacian), in SuperLU's symmetric mode: ordered on A + Aᵀ (minimum degree)
    with diagonal pivots where they are not below :data:`DIAGONAL_PIVOT_THRESHOLD` of
    their column. Measured on the 3-D tube at 0.4 µm (24 032 unknowns): fill 2.72 · 10⁶
    against 5.78 · 10⁶ with the default column ordering, 0.18 s against 0.31 s, residual
    1.3 · 10⁻¹³ against 1.5 · 10⁻¹³ (``benchmarks/flow.py``).

    Every solve is checked: a residual above :data:`SOLVE_RESIDUAL` (a diagonal pivot that
    grew the factors) factorises the matrix again with SuperLU's partial pivoting, once,
    and solves again (``pivoted`` says so).
    """

    def __init__(self, matrix):
        self.matrix = matrix.tocsc()
        self.pivoted = False
        self._lu = sparse_linalg.splu(
            self.matrix, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=DIAGONAL_PIVOT_THRESHOLD,
            options={"SymmetricMode": True},
        )  # fmt: skip

    def solve(self, right: np.ndarray) -> np.ndarray:
        """x with A x = `right`, to :data:`SOLVE_RESIDUAL`."""
        solution = self._lu.solve(right)
        miss = np.linalg.norm(self.matrix @ solution - right)
        if not self.pivoted and miss > SOLVE_RESIDUAL * np.linalg.norm(right):
            self._lu, self.pivoted = sparse_linalg.splu(self.matrix), True
            solution = self._lu.solve(right)
        return solution


class TriangleMesh(MeshTri1):
    """A scikit-fem triangle mesh that locates points with matplotlib's trapezoid map
    (scikit-fem's own finder tries candidate triangles one by one: 2.6 s for the
    cell centres of the default 2-D grid, against 0.1 s)."""

    def element_finder(self, mapping=None):
        finder = self._trifinder

        def find(x, y):
            cells = np.asarray(finder(x, y))
            if np.any(cells < 0):
                raise ValueError("Point is outside of the mesh.")
            return cells

        return find

    @cached_property
    def _trifinder(self):
        """The mesh's trapezoid map, built once (each probe of a basis asks for a finder:
        the nested steady solve and every model on a shared flow probe the same mesh)."""
        return Triangulation(self.p[0], self.p[1], self.t.T).get_trifinder()


@dataclass(frozen=True)
class MeridianMesh:
    """A triangulated meridian domain and its named boundaries.

    Attributes:
        mesh: The scikit-fem triangle mesh (coordinates (r, z) or (x, z)).
        boundaries: Facet indices of each named boundary.
    """

    mesh: TriangleMesh
    boundaries: dict[str, np.ndarray]

    @classmethod
    def triangulate(cls, polygon: dict[str, np.ndarray], size: float) -> MeridianMesh:
        """A quality mesh (no angle below 30°) of the polygon whose sides are `polygon`.

        Args:
            polygon: Named polylines, each of shape (n, 2), in order around the
                domain; each starts where the previous one ends and the last
                ends where the first starts.
            size: Target edge length; triangles have at most the area of an
                equilateral triangle of this side.
        """
        names = list(polygon)
        points, markers = [], []
        for index, name in enumerate(names):
            side = np.asarray(polygon[name], float)
            points.append(side[:-1])
            markers.append(np.full(len(side) - 1, index + 1))
        vertices = np.concatenate(points)
        count = len(vertices)
        segments = np.stack([np.arange(count), (np.arange(count) + 1) % count], axis=1)
        area = np.sqrt(3) / 4 * size**2
        result = triangle.triangulate(
            {"vertices": vertices, "segments": segments,
             "segment_markers": np.concatenate(markers)[:, None]},
            f"pq30a{area:.10f}Q",
        )  # fmt: skip
        mesh = TriangleMesh(
            np.ascontiguousarray(result["vertices"].T), np.ascontiguousarray(result["triangles"].T)
        )
        marked = result["segment_markers"].ravel()
        facets = _facets_of(mesh, result["segments"])
        return cls(mesh, {name: facets[marked == index + 1] for index, name in enumerate(names)})


def _facets_of(mesh: MeshTri1, segments: np.ndarray) -> np.ndarray:
    """The index of the mesh's facet joining each pair of vertices in `segments` (n, 2)."""

    def keys(pairs):  # (an edge's two vertices, smaller first, as one integer)
        pairs = np.sort(np.asarray(pairs, dtype=np.int64), axis=1)
        return pairs[:, 0] * mesh.p.shape[1] + pairs[:, 1]

    known = keys(mesh.facets.T)
    order = np.argsort(known)
    found = order[np.searchsorted(known, keys(segments), sorter=order)]
    if not np.array_equal(known[found], keys(segments)):
        raise ValueError("a boundary segment is not an edge of the mesh")
    return found


def _weight(planar: bool) -> Callable:
    """The weak forms' weight w(x) of one geometry: 1 planar, r axisymmetric."""

    def weight(x):
        return np.ones_like(x[0]) if planar else x[0]

    return weight


def _assembled(velocity: Basis, pressure: Basis, planar: bool):
    """(the viscous matrix, the divergence matrix) of the module docstring's weak form on
    the vector P2 `velocity` and the P1 `pressure` bases, assembled component by
    component: ∫ ∇φ_i·∇φ_j w on each component (and ∫ φ_i φ_j / r on u_r, axisymmetric),
    ∫ (∂_r φ_j w + φ_j [axisymmetric]) q_i and ∫ ∂_z φ_j w q_i, placed at each component's
    dofs: the vector forms' matrices to round-off, in half their time (a vector form
    pairs 12 × 12 local functions, each component's 6 × 6)."""
    weight, scalar = _weight(planar), velocity.split_bases()[0]
    lateral, axial = velocity.split_indices()

    @BilinearForm
    def laplacian(u, v, w):
        return dot(grad(u), grad(v)) * weight(w.x)

    @BilinearForm
    def hoop(u, v, w):
        return u * v / w.x[0]

    @BilinearForm
    def lateral_divergence(u, q, w):
        return (u.grad[0] * weight(w.x) + (0.0 if planar else u)) * q

    @BilinearForm
    def axial_divergence(u, q, w):
        return u.grad[1] * weight(w.x) * q

    size, cells = velocity.N, np.arange(pressure.N)
    scalar_stiffness = asm(laplacian, scalar)
    lateral_stiffness = scalar_stiffness if planar else scalar_stiffness + asm(hoop, scalar)
    stiffness = _placed(lateral_stiffness, lateral, lateral, (size, size)) + _placed(
        scalar_stiffness, axial, axial, (size, size)
    )
    constraint = _placed(asm(lateral_divergence, scalar, pressure), cells, lateral,
                         (pressure.N, size)) + _placed(
        asm(axial_divergence, scalar, pressure), cells, axial, (pressure.N, size)
    )  # fmt: skip
    return stiffness.tocsr(), constraint.tocsr()


def _placed(matrix, rows: np.ndarray, columns: np.ndarray, shape: tuple[int, int]):
    """`matrix` with its rows and columns moved to the indices `rows` and `columns` of a
    sparse matrix of `shape` (COO)."""
    entries = matrix.tocoo()
    return coo_matrix((entries.data, (rows[entries.row], columns[entries.col])), shape=shape)


@dataclass(frozen=True)
class BoundaryVelocity:
    """What one named boundary fixes: the components (0: lateral, 1: axial) and
    their values, a callable of points (2, n) giving (2, n) (None: zero)."""

    components: tuple[int, ...]
    values: Callable | None = None


class StokesOperator:
    """The assembled, factorised Stokes system of one mesh, for many forcings.

    Attributes:
        meridian: The :class:`MeridianMesh`.
        planar: True for the planar section, False for the axisymmetric body.
        velocity_basis, pressure_basis: The P2 vector and the P1 scalar basis.
    """

    def __init__(
        self,
        meridian: MeridianMesh,
        boundaries: dict[str, BoundaryVelocity],
        *,
        planar: bool,
        stream_boundaries: tuple[str, ...] = (),
    ):
        """
        Args:
            meridian: The mesh.
            boundaries: What each named boundary fixes.
            planar: Planar section (True) or axisymmetric body (False).
            stream_boundaries: Boundaries on which ψ = 0 (the axis, an
                impermeable wall); empty: no stream function.
        """
        self.meridian, self.planar, self.boundaries = meridian, planar, boundaries
        mesh = meridian.mesh
        self.velocity_basis = Basis(mesh, ElementVector(ElementTriP2()), intorder=QUADRATURE_ORDER)
        self.pressure_basis = Basis(mesh, ElementTriP1(), intorder=QUADRATURE_ORDER)
        self._weight = _weight(planar)
        stiffness, constraint = _assembled(self.velocity_basis, self.pressure_basis, planar)
        self._size = stiffness.shape[0]
        system = bmat([[stiffness, -constraint.T], [-constraint, None]], format="csc")
        self._fixed = self._fixed_dofs()
        self._free = np.setdiff1d(np.arange(system.shape[0]), self._fixed)
        self._system = system
        self._factors = SymmetricFactors(system[self._free][:, self._free])
        self._stream = _StreamProjection(self, stream_boundaries) if stream_boundaries else None

    def _fixed_dofs(self) -> np.ndarray:
        fixed = [
            self.velocity_basis.get_dofs(self.meridian.boundaries[name]).all(
                [COMPONENTS[c] for c in spec.components]
            )
            for name, spec in self.boundaries.items()
        ]
        return np.unique(np.concatenate(fixed)) if fixed else np.array([], int)

    def _boundary_values(self) -> np.ndarray:
        """The fixed velocity components' values at the fixed dofs' places."""
        values = np.zeros(self._size)
        locations = self.velocity_basis.doflocs
        for name, spec in self.boundaries.items():
            if spec.values is None:
                continue
            dofs = self.velocity_basis.get_dofs(self.meridian.boundaries[name])
            for component in spec.components:
                index = dofs.all(COMPONENTS[component])
                values[index] = spec.values(locations[:, index])[component]
        return values

    def solve(self, force: Callable | None = None, *, moving_boundaries: bool = True) -> StokesFlow:
        """The flow under the body force `force` (a callable of points (2, ...)
        giving (2, ...), per viscosity) and, if `moving_boundaries`, the
        boundaries' prescribed velocities (else those are zero)."""
        right = np.zeros(self._system.shape[0])
        if force is not None:  # (evaluated once at the quadrature points, not per shape)
            points = self.velocity_basis.global_coordinates()

            @LinearForm
            def load(v, w):
                return dot(w.force, v) * self._weight(w.x)

            right[: self._size] = asm(load, self.velocity_basis,
                                      force=np.asarray(force(points)))  # fmt: skip
        solution = np.zeros_like(right)
        if moving_boundaries:
            solution[: self._size] = self._boundary_values()
        right = right - self._system @ solution
        solution[self._free] = self._factors.solve(right[self._free])
        velocity, pressure = solution[: self._size], solution[self._size :]
        stream = None if self._stream is None else self._stream.project(velocity)
        return StokesFlow(self, velocity, pressure, stream)


class _StreamProjection:
    """ψ from u: ∫ ∇ψ·∇φ / w = ∫ (u_z ∂_rφ − u_r ∂_zφ), ψ = 0 on the named boundaries."""

    def __init__(self, operator: StokesOperator, boundaries: tuple[str, ...]):
        self.operator = operator
        self.basis = operator.velocity_basis.with_element(ElementTriP2())
        weight = operator._weight

        @BilinearForm
        def laplacian(psi, phi, w):
            return dot(grad(psi), grad(phi)) / weight(w.x)

        matrix = asm(laplacian, self.basis)
        fixed = np.unique(
            np.concatenate([self.basis.get_dofs(operator.meridian.boundaries[b]).all()
                            for b in boundaries])
        )  # fmt: skip
        self._free = np.setdiff1d(np.arange(matrix.shape[0]), fixed)
        self._factors = SymmetricFactors(matrix[self._free][:, self._free])

    def project(self, velocity: np.ndarray) -> np.ndarray:
        field = self.operator.velocity_basis.interpolate(velocity)

        @LinearForm
        def curl(phi, w):
            return w.u[1] * phi.grad[0] - w.u[0] * phi.grad[1]

        right = asm(curl, self.basis, u=field)
        stream = np.zeros(self.basis.N)
        stream[self._free] = self._factors.solve(right[self._free])
        return stream


@dataclass(frozen=True)
class StokesFlow:
    """One solution: dofs of u (P2), p (P1) and ψ (P2, or None).

    Attributes:
        operator: The :class:`StokesOperator` that solved it.
        velocity, pressure, stream: The dof vectors.
    """

    operator: StokesOperator
    velocity: np.ndarray
    pressure: np.ndarray
    stream: np.ndarray | None

    def scaled(self, factor: float, plus: StokesFlow | None = None) -> StokesFlow:
        """factor × this flow (+ `plus`): Stokes flow is linear in its data."""

        def combine(mine, theirs):
            if mine is None:
                return None
            return factor * mine + (0 if theirs is None else theirs)

        mine = (self.velocity, self.pressure, self.stream)
        theirs = (None, None, None) if plus is None else (plus.velocity, plus.pressure, plus.stream)
        return StokesFlow(self.operator, *(combine(m, t) for m, t in zip(mine, theirs)))

    def velocity_at(self, points: np.ndarray) -> np.ndarray:
        """u at points (2, n) inside the mesh, shape (2, n)."""
        points = np.asarray(points, float)
        values = self.operator.velocity_basis.probes(points) @ self.velocity
        return values.reshape(2, points.shape[1])

    def stream_at(self, points: np.ndarray) -> np.ndarray:
        """ψ at points (2, n) inside the mesh."""
        if self.stream is None:
            raise ValueError("this operator recovers no stream function")
        basis = self.operator._stream.basis  # type: ignore[union-attr]
        return basis.probes(np.asarray(points, float)) @ self.stream

    def divergence_norm(self) -> float:
        """‖∇·u‖ over the domain, weighted by w (L²)."""
        field, x, weights = self._quadrature()
        divergence = field.grad[0][0] + field.grad[1][1]
        if not self.operator.planar:
            divergence = divergence + field[0] / x[0]
        return float(np.sqrt(np.sum(divergence**2 * weights)))

    def velocity_norm(self) -> float:
        """‖u‖ over the domain, weighted by w (L²)."""
        field, _, weights = self._quadrature()
        return float(np.sqrt(np.sum((field[0] ** 2 + field[1] ** 2) * weights)))

    def _quadrature(self):
        """u at the quadrature points, the points, and their weights times w."""
        basis = self.operator.velocity_basis
        x = basis.global_coordinates()
        return basis.interpolate(self.velocity), x, basis.dx * self.operator._weight(x)
