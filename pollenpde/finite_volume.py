r"""Finite-volume advection–diffusion on the faces of a rasterised domain.

:class:`TransportOperator` is assembled once from a
:class:`~pollenpde.geometry.Raster` (cell volumes, face areas and distances),
the normal velocity at every face and the diffusivity D, in the spirit of
py-pde's ``grid.make_operator``: whatever depends only on the grid and the
parameters is computed here, and a time step or a solve is a sparse product.

Face flux from the low cell to the high cell (vesicles/s):

.. math::
    F = \frac{D A}{h}\left[B(-\mathrm{Pe})\,\rho_{low} - B(\mathrm{Pe})\,\rho_{high}\right]
    \quad\text{(exponential fitting)}, \qquad
    F = \frac{D A}{h}(\rho_{low} - \rho_{high}) + A(u^+\rho_{low} - u^-\rho_{high})
    \quad\text{(upwind)}

with Pe = u h / D, B(x) = x/(eˣ − 1), u the velocity along the face normal,
A the face area and h the distance between the cell centres. Boundaries: an
inflow of density ρ_s through the cut faces where u > 0 (into the domain), free
advective outflow where u < 0, and secretion through the wall faces, either
prescribed (vesicles/s per face) or first order (a rate per face times ρ).
Conservation is exact: every interior flux leaves one cell and enters its
neighbour.

Units: µm, s, vesicles; ρ in vesicles/µm³ (per µm² and µm of depth on a
Cartesian grid).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

#: Advection schemes of the face fluxes.
ADVECTION_SCHEMES = ("upwind", "exponential")


def bernoulli(x):
    """B(x) = x / (eˣ − 1), with B(0) = 1 (the Scharfetter–Gummel weight)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-6
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        value = x / np.expm1(x)
    return np.where(small, 1 - x / 2, np.where(x > 700, 0.0, value))


def face_matrix(rows, columns, values, shape) -> sparse.csr_matrix:
    """A sparse matrix from (row, column, value) triplets."""
    return sparse.csr_matrix((values, (rows, columns)), shape=shape)


def gather(cells, count: int) -> sparse.csr_matrix:
    """The (count × faces) matrix that sums face quantities into their cells."""
    faces = np.arange(len(cells))
    return face_matrix(cells, faces, np.ones(len(cells)), (count, len(cells)))


@dataclass(frozen=True)
class TransportOperator:
    """The linear transport dρ/dt = matrix ρ + source over the domain cells.

    Attributes:
        raster: The :class:`~pollenpde.geometry.Raster` it was built on.
        velocity: Velocity along +axis at the interior faces (µm/s).
        cut_velocity: Velocity along +axis (into the domain) at the cut faces (µm/s).
        conductance: D A / h of each interior face (µm³/s).
        divergence: (cells × interior faces) matrix, −(gain − loss)/volume of a
            face flux vector: ``divergence @ F`` is dρ/dt from the interior faces.
        matrix, source: The assembled linear system (1/s and vesicles µm⁻³ s⁻¹).
        interior_flux: Face fluxes low → high (vesicles/s) = interior_flux @ ρ.
        cut_inflow: Vesicles/s entering through each cut face.
        cut_outflow: Vesicles/s leaving through each cut face = cut_outflow @ ρ.
        wall_fixed: Prescribed secretion through each wall face (vesicles/s).
        wall_rate: First-order secretion through each wall face = wall_rate @ ρ.
    """

    raster: object
    velocity: np.ndarray
    cut_velocity: np.ndarray
    conductance: np.ndarray
    divergence: sparse.csr_matrix
    matrix: sparse.csr_matrix
    source: np.ndarray
    interior_flux: sparse.csr_matrix
    cut_inflow: np.ndarray
    cut_outflow: sparse.csr_matrix
    wall_fixed: np.ndarray
    wall_rate: sparse.csr_matrix

    @classmethod
    def assemble(
        cls,
        raster,
        velocity: np.ndarray,
        cut_velocity: np.ndarray,
        *,
        diffusivity: float,
        advection: str,
        inflow_density: float,
        wall_secretion: np.ndarray,
        first_order: bool,
    ) -> TransportOperator:
        """Build the operator (once per model).

        Args:
            raster: The rasterised domain.
            velocity: Velocity along +axis at ``raster.interior`` (µm/s).
            cut_velocity: Velocity along +axis at ``raster.cut`` (µm/s).
            diffusivity: D in µm²/s.
            advection: ``"upwind"`` or ``"exponential"``.
            inflow_density: ρ_s at the cut where the flow enters (vesicles/µm³).
            wall_secretion: Vesicles/s through each wall face: prescribed, or
                at ρ = ρ_s for the first-order law.
            first_order: Secretion k ρ with k = wall_secretion / ρ_s instead
                of the prescribed flux.
        """
        count = len(raster.cell_volume)
        faces = raster.interior
        conductance = diffusivity * faces.area / faces.distance
        if advection == "upwind":
            out_low = conductance + faces.area * np.maximum(velocity, 0)
            out_high = conductance + faces.area * np.maximum(-velocity, 0)
        else:  # exponential fitting, Pe = u h / D
            peclet = velocity * faces.distance / diffusivity
            out_low, out_high = conductance * bernoulli(-peclet), conductance * bernoulli(peclet)
        rows = np.arange(len(faces))
        interior_flux = face_matrix(
            np.concatenate([rows, rows]), np.concatenate([faces.cell, faces.neighbor]),
            np.concatenate([out_low, -out_high]), (len(faces), count),
        )  # fmt: skip
        net = gather(faces.neighbor, count) - gather(faces.cell, count)  # gain − loss
        scale = sparse.diags(1 / raster.cell_volume)
        matrix = net @ interior_flux

        cut = raster.cut
        inflow = inflow_density * np.maximum(cut_velocity, 0) * cut.area
        outflow = face_matrix(
            np.arange(len(cut)), cut.cell, np.maximum(-cut_velocity, 0) * cut.area,
            (len(cut), count),
        )  # fmt: skip
        source = np.bincount(cut.cell, inflow, minlength=count)
        matrix = matrix - gather(cut.cell, count) @ outflow

        wall = raster.wall
        if first_order:
            wall_fixed = np.zeros(len(wall))
            wall_rate = face_matrix(
                np.arange(len(wall)), wall.cell, wall_secretion / inflow_density,
                (len(wall), count),
            )  # fmt: skip
            matrix = matrix - gather(wall.cell, count) @ wall_rate
        else:
            wall_fixed, wall_rate = wall_secretion, sparse.csr_matrix((len(wall), count))
            source = source - np.bincount(wall.cell, wall_secretion, minlength=count)
        return cls(
            raster=raster,
            velocity=velocity,
            cut_velocity=cut_velocity,
            conductance=conductance,
            divergence=(scale @ net).tocsr(),
            matrix=(scale @ matrix).tocsr(),
            source=source / raster.cell_volume,
            interior_flux=interior_flux,
            cut_inflow=inflow,
            cut_outflow=outflow,
            wall_fixed=wall_fixed,
            wall_rate=wall_rate,
        )

    def rate(self, values: np.ndarray) -> np.ndarray:
        """dρ/dt in the domain cells (vesicles µm⁻³ s⁻¹)."""
        return self.matrix @ values + self.source

    def wall_flux(self, values: np.ndarray) -> np.ndarray:
        """Vesicles/s secreted through each wall face."""
        return self.wall_fixed + self.wall_rate @ values
