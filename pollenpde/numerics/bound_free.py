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

import numpy as np
from scipy import sparse

from .finite_volume import TransportOperator, face_matrix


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
        """∂(d(ρ_b, ρ_f)/dt)/∂(ρ_b, ρ_f) as a sparse matrix (1/s)."""
        populations, total = self._populations(values)
        n, m = self.cells, self.capacity
        cut, volume = self.bound.raster.cut, self.bound.raster.cell_volume
        blocks = []
        for op, own in populations:
            low, high = op.raster.interior.cell, op.raster.interior.neighbor
            c, forward, backward = op.conductance, op.forward, op.backward
            # F_p by its own ρ_p (at the low and the high cell) and by the total's room
            by_low = c + forward * (1 - total[high] / m)
            by_high = -c - backward * (1 - total[low] / m)
            room_low, room_high = backward * own[high] / m, -forward * own[low] / m
            faces = np.arange(len(low))
            rows, cols = np.concatenate([faces] * 2), np.concatenate([low, high])
            own_face = face_matrix(rows, cols, np.concatenate([by_low, by_high]), (len(low), n))
            room_face = face_matrix(rows, cols, np.concatenate([room_low, room_high]),
                                    (len(low), n))  # fmt: skip
            inflow = sparse.diags(np.bincount(cut.cell, op.cut_inflow / m, n) / volume)
            shared = op.divergence @ room_face - inflow  # (by either population's ρ)
            blocks.append((op.divergence @ own_face + op.boundary + shared, shared))
        (bound_own, bound_shared), (free_own, free_shared) = blocks
        on, off = sparse.diags(self.binding), sparse.identity(n) * self.unbinding
        (bb, bf), (fb, ff) = self._secretion_jacobian(values)
        return sparse.bmat([
            [bound_own - off - bb, bound_shared + on - bf],
            [free_shared + off - fb, free_own - on - ff],
        ]).tocsr()  # fmt: skip

    def _secretion_jacobian(self, values: np.ndarray):
        """The blocks ∂(S ρ_p/ρ / V)/∂ρ_q of the shared secretion, [[bb, bf], [fb, ff]]:
        ∂(ρ_b/ρ)/∂ρ_b = ρ_f/ρ², ∂(ρ_b/ρ)/∂ρ_f = −ρ_b/ρ², and so for ρ_f."""
        bound, free, total = self._shares(values)
        wall, volume = self.bound.raster.wall, self.bound.raster.cell_volume
        scale = self.secretion / total**2

        def block(weight):
            return sparse.diags(np.bincount(wall.cell, scale * weight, self.cells) / volume)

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
