r"""Two populations of cargo on the faces of one rasterised domain (MODEL.md part 9, as
corrected in docs/model.md): bound to the filaments and carried at the motors' velocity,
and free in the fluid, riding its flow; both diffuse, both fuse at the wall, and they
exclude each other:

.. math::
    \partial_t\rho_b = -\nabla\cdot\mathbf J_b + k_{on}\rho_f - k_{off}\rho_b, \qquad
    \partial_t\rho_f = -\nabla\cdot\mathbf J_f - k_{on}\rho_f + k_{off}\rho_b,

    \mathbf J_p = -D\nabla\rho_p + \rho_p\left(1 - \frac{\rho}{\rho_{max}}\right)
        \mathbf v_p, \qquad \rho = \rho_b + \rho_f,

with v_b the motors' velocity, v_f the fluid's, and k_on(x) the binding rate of each cell
(0 where there are no filaments). On the faces each population's flux is that of
:class:`~pollenpde.numerics.finite_volume.CrowdedTransport` with the free room of the
total,

.. math::
    F_p = \frac{DA}{h}(\rho_{p,i} - \rho_{p,j})
        + a_p^+\rho_{p,i}\left(1 - \frac{\rho_j}{\rho_{max}}\right)
        - a_p^-\rho_{p,j}\left(1 - \frac{\rho_i}{\rho_{max}}\right),

its advective coefficients a±_p, cut outflow, inflow (its share of ρ_s, into free room)
and first-order wall law those of its own :class:`~pollenpde.numerics.finite_volume.
TransportOperator`. A prescribed secretion S of a wall face (vesicles/s, the wall's need)
is taken from both populations of the cell behind it in proportion to their densities,
S ρ_p/ρ: the wall fuses the cargo it finds. The exchange moves cargo between the
populations of one cell, so the total is conserved apart from the cut and the wall. With
k_on = 0 and no bound inflow this is the free population's crowded transport exactly,
with k_off = 0 and no free inflow the bound one's.

The state is one vector: ρ_b in the domain cells, then ρ_f. Units: µm, s, vesicles; ρ in
vesicles/µm³, k in 1/s.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import sparse

from .finite_volume import TransportOperator


@dataclass(frozen=True)
class _Pattern:
    """A CSR sparsity of (row, column) triplets and the slot of each triplet in it."""

    indptr: np.ndarray
    indices: np.ndarray
    slots: np.ndarray
    shape: tuple[int, int]

    @classmethod
    def of(cls, rows: np.ndarray, columns: np.ndarray, shape: tuple[int, int]) -> _Pattern:
        keys, slots = np.unique(rows * shape[1] + columns, return_inverse=True)
        counts = np.bincount(keys // shape[1], minlength=shape[0])
        indptr = np.concatenate([[0], np.cumsum(counts)])
        return cls(indptr, keys % shape[1], slots, shape)


@dataclass(frozen=True)
class _DivergenceEntries:
    """The entries of one population's divergence D (cells × interior faces), each with what
    the Jacobian needs of its face: the entry's `cell`, its face's `low` and `high` cells,
    `conductance` D A/h and advective coefficients `forward`, `backward` (µm³/s), and
    `weights`, the entry's value (1/µm³) twice (for the low and the high cell's column)."""

    cell: np.ndarray
    low: np.ndarray
    high: np.ndarray
    conductance: np.ndarray
    forward: np.ndarray
    backward: np.ndarray
    weights: np.ndarray

    @classmethod
    def of(cls, op: TransportOperator) -> _DivergenceEntries:
        # (a copy: a CSR matrix may sort its own indices in place, which its COO would share)
        entries = op.divergence.tocoo(copy=True)
        face, interior = entries.col, op.raster.interior
        return cls(entries.row, interior.cell[face], interior.neighbor[face],
                   op.conductance[face], op.forward[face], op.backward[face],
                   np.tile(entries.data, 2))  # fmt: skip


@dataclass(frozen=True)
class BoundFreeTransport:
    """Bound and free cargo (module docstring): the transport that part 4's crowded steady
    solver (:func:`~pollenpde.numerics.finite_volume.solve_crowded`) takes.

    Attributes:
        bound: The bound cargo's operator (the motors' velocity; its inflow density its
            share of ρ_s).
        free: The free cargo's, on the same raster (the fluid's velocity).
        binding: k_on of each domain cell (1/s).
        unbinding: k_off (1/s).
        capacity: ρ_max (vesicles/µm³).
        secretion: The prescribed secretion S of each wall face (vesicles/s), shared by
            the populations (module docstring); the operators' own is none.
    """

    bound: TransportOperator
    free: TransportOperator
    binding: np.ndarray
    unbinding: float
    capacity: float
    secretion: np.ndarray

    def __post_init__(self):
        if self.bound.raster is not self.free.raster:
            raise ValueError("the bound and the free cargo must share one raster")
        if np.any(self.binding < 0) or self.unbinding < 0:
            raise ValueError("the binding and unbinding rates must be ≥ 0")
        if np.any(self.bound.wall_fixed) or np.any(self.free.wall_fixed):
            raise ValueError("the prescribed secretion is the cargo's, not one population's")

    @property
    def cells(self) -> int:
        """The domain's cells."""
        return len(self.bound.raster.cell_volume)

    def split(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ρ_b, ρ_f) of a state vector."""
        return values[: self.cells], values[self.cells :]

    def _populations(self, values: np.ndarray):
        """(operator, its own density) of the bound and the free cargo, and the total."""
        bound, free = self.split(values)
        return ((self.bound, bound), (self.free, free)), bound + free

    def face_flux(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Interior face fluxes low → high (vesicles/s) of the bound and the free cargo."""
        populations, total = self._populations(values)
        room = 1 - total / self.capacity
        fluxes = []
        for op, own in populations:
            low, high = op.raster.interior.cell, op.raster.interior.neighbor
            fluxes.append(op.conductance * (own[low] - own[high])
                          + op.forward * own[low] * room[high]
                          - op.backward * own[high] * room[low])  # fmt: skip
        return fluxes[0], fluxes[1]

    def inflow(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vesicles/s of bound and of free cargo entering through each cut face, into
        the free room of the total."""
        total, cut = self._populations(values)[1], self.bound.raster.cut
        room = 1 - total[cut.cell] / self.capacity
        return self.bound.cut_inflow * room, self.free.cut_inflow * room

    def _shares(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(ρ_b, ρ_f, ρ) in the cell behind each wall face (ρ floored at 1e-300: an empty
        cell gives no share)."""
        bound, free = self.split(values)
        behind = self.bound.raster.wall.cell
        return bound[behind], free[behind], np.maximum(bound[behind] + free[behind], 1e-300)

    def shared_secretion(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """S ρ_b/ρ and S ρ_f/ρ of each wall face: the prescribed secretion taken from the
        bound and the free cargo (vesicles/s)."""
        bound, free, total = self._shares(values)
        return self.secretion * bound / total, self.secretion * free / total

    def exchange(self, values: np.ndarray) -> np.ndarray:
        """k_on ρ_f − k_off ρ_b in each cell: the cargo that binds (vesicles µm⁻³ s⁻¹)."""
        bound, free = self.split(values)
        return self.binding * free - self.unbinding * bound

    def rate(self, values: np.ndarray) -> np.ndarray:
        """d(ρ_b, ρ_f)/dt in the domain cells (vesicles µm⁻³ s⁻¹)."""
        populations, _ = self._populations(values)
        cut, volume = self.bound.raster.cut, self.bound.raster.cell_volume
        binds, wall = self.exchange(values), self.bound.raster.wall
        rates = []
        for (op, own), flux, entering, secreted, sign in zip(
            populations, self.face_flux(values), self.inflow(values),
            self.shared_secretion(values), (1, -1),
        ):  # fmt: skip
            blocked = np.bincount(cut.cell, op.cut_inflow - entering, self.cells)
            taken = np.bincount(wall.cell, secreted, self.cells)
            rates.append(op.divergence @ flux + op.boundary @ own + op.source
                         - (blocked + taken) / volume + sign * binds)  # fmt: skip
        return np.concatenate(rates)

    def jacobian(self, values: np.ndarray) -> sparse.csr_matrix:
        """∂(d(ρ_b, ρ_f)/dt)/∂(ρ_b, ρ_f) as a sparse matrix (1/s): the entries' values
        scattered into :attr:`_pattern` (one sum, not a product of sparse matrices)."""
        pattern = self._pattern
        data = np.bincount(pattern.slots, self._entries(values), len(pattern.indices))
        # (copies: scipy may sort a matrix's indices in place)
        indices, indptr = pattern.indices.copy(), pattern.indptr.copy()
        return sparse.csr_matrix((data, indices, indptr), shape=pattern.shape)

    def _entries(self, values: np.ndarray) -> np.ndarray:
        """The Jacobian's entries in the order of :attr:`_pattern`'s triplets.

        Population p's rate is D_p F_p (D_p its divergence, cells × faces) plus its
        boundary, inflow, exchange and secretion terms. Its face flux F_p depends on its own
        ρ_p at the face's low and high cell (∂F/∂ρ_p,i = c + a⁺(1 − ρ_j/ρ_max), ∂F/∂ρ_p,j =
        −c − a⁻(1 − ρ_i/ρ_max)) and on the total's free room (∂F/∂ρ_i = a⁻ρ_p,j/ρ_max,
        ∂F/∂ρ_j = −a⁺ρ_p,i/ρ_max, by either population)."""
        populations, total = self._populations(values)
        m, parts = self.capacity, []
        for (_, own), d in zip(populations, self._divergences):
            by_low = d.conductance + d.forward * (1 - total[d.high] / m)
            by_high = -d.conductance - d.backward * (1 - total[d.low] / m)
            room_low, room_high = d.backward * own[d.high] / m, -d.forward * own[d.low] / m
            room = np.concatenate([room_low, room_high]) * d.weights
            parts += [np.concatenate([by_low, by_high]) * d.weights, room, room]
        (bb, bf), (fb, ff) = self._secretion_jacobian(values)
        return np.concatenate([*parts, self._constant_entries, -bb, -bf, -fb, -ff])

    @cached_property
    def _divergences(self) -> list[_DivergenceEntries]:
        """Each population's divergence D as its entries (:class:`_DivergenceEntries`)."""
        return [_DivergenceEntries.of(op) for op in (self.bound, self.free)]

    @cached_property
    def _constant_entries(self) -> np.ndarray:
        """The entries that do not depend on ρ: each population's boundary, its inflow
        (into the total's room, by either population's ρ) and the exchange, in the order of
        :meth:`_constant_triplets`."""
        return np.concatenate([values for _, _, values in self._constant_triplets])

    @cached_property
    def _constant_triplets(self) -> list:
        """(rows, columns, values) of the entries that do not depend on ρ."""
        n, m, cut = self.cells, self.capacity, self.bound.raster.cut
        volume, cells = self.bound.raster.cell_volume, np.arange(self.cells)
        triplets = []
        for block, op in enumerate((self.bound, self.free)):
            boundary = op.boundary.tocoo(copy=True)
            triplets.append((boundary.row + block * n, boundary.col + block * n, boundary.data))
            inflow = -np.bincount(cut.cell, op.cut_inflow / m, n) / volume
            for other in range(2):
                triplets.append((cells + block * n, cells + other * n, inflow))
        off, on = np.full(n, self.unbinding), self.binding
        triplets += [(cells, cells, -off), (cells, cells + n, on), (cells + n, cells, off),
                     (cells + n, cells + n, -on)]  # fmt: skip
        return triplets

    @cached_property
    def _pattern(self) -> _Pattern:
        """The Jacobian's sparsity and where each entry of :meth:`_entries` goes."""
        n, rows, columns = self.cells, [], []
        for block, d in enumerate(self._divergences):
            row = np.tile(d.cell, 2) + block * n
            for other in (block, 0, 1):  # (own ρ_p, then the room by ρ_b and by ρ_f)
                rows.append(row)
                columns.append(np.concatenate([d.low, d.high]) + other * n)
        for row, column, _ in self._constant_triplets:
            rows.append(row)
            columns.append(column)
        cells = self._wall_cells
        for block, other in ((0, 0), (0, 1), (1, 0), (1, 1)):  # (the secretion's diagonals)
            rows.append(cells + block * n)
            columns.append(cells + other * n)
        return _Pattern.of(np.concatenate(rows), np.concatenate(columns), (2 * n, 2 * n))

    @cached_property
    def _wall_cells(self) -> np.ndarray:
        """The cells behind the wall's faces, each once (ascending)."""
        return np.unique(self.bound.raster.wall.cell)

    def _secretion_jacobian(self, values: np.ndarray):
        """The diagonals of the blocks ∂(S ρ_p/ρ / V)/∂ρ_q of the shared secretion,
        [[bb, bf], [fb, ff]], at :attr:`_wall_cells`: ∂(ρ_b/ρ)/∂ρ_b = ρ_f/ρ², ∂(ρ_b/ρ)/∂ρ_f =
        −ρ_b/ρ², and so for ρ_f."""
        bound, free, total = self._shares(values)
        wall, volume = self.bound.raster.wall.cell, self.bound.raster.cell_volume
        cells = self._wall_cells
        scale = self.secretion / total**2

        def block(weight):
            return np.bincount(wall, scale * weight, self.cells)[cells] / volume[cells]

        return (block(free), block(-bound)), (block(-free), block(bound))

    def gross_rate(self, values: np.ndarray) -> np.ndarray:
        """Σ ∣face flux∣ / volume of each cell and population: the scale of its budget."""
        return np.concatenate([
            abs(op.divergence) @ np.abs(flux)
            for (op, _), flux in zip(self._populations(values)[0], self.face_flux(values))
        ])  # fmt: skip

    def wall_flux(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s secreted through each wall face, bound and free together."""
        bound, free = self.split(values)
        shared = self.shared_secretion(values)
        return self.bound.wall_flux(bound) + self.free.wall_flux(free) + shared[0] + shared[1]

    def outflow(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s leaving through each cut face, bound and free together."""
        bound, free = self.split(values)
        return self.bound.cut_outflow @ bound + self.free.cut_outflow @ free


def cargo_velocity(bound: np.ndarray, free: np.ndarray, motors: np.ndarray, fluid: np.ndarray):
    """The cargo's mean velocity v̄ = (ρ_b v_b + ρ_f v_f)/(ρ_b + ρ_f) (µm/s; 0 where there
    is no cargo): what STICS and vSTICS measure. The densities have the cells' shape, the
    velocities a leading axis of components."""
    total = bound + free
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = (bound * motors + free * fluid) / total
    return np.where(total > 0, mean, 0.0)
