r"""The finite-volume transport as a stencil on the grid's whole cell array, compiled.

The transport of :class:`~pollenpde.numerics.finite_volume.TransportOperator` and
:class:`~pollenpde.numerics.finite_volume.CrowdedTransport` lives on the domain's
cells and faces, as lists. A compiled step over those lists gathers and scatters
through index arrays, which numba cannot vectorise (2× the cost of a bare numpy
stencil). Here the same transport is written on the rectangular array of the grid:
every face between two neighbouring cells has coefficients, zero where the face is
not an interior one, and every cell has 1/V, zero outside the domain. The kernels
then have no index lists and no branches.

Each face along an axis carries the crowded flux of ``CrowdedTransport``,
multiplied out, from its low cell to its high cell (vesicles/s):

.. math::
    F = p\,\rho_{low} - q\,\rho_{high} + r\,\rho_{low}\rho_{high},\quad
    p = c + a^+,\; q = c + a^-,\; r = \frac{a^- - a^+}{\rho_{max}}

with c = D A/h and a± the face's conductance and advective coefficients (µm³/s);
r = 0 for the linear operator (ρ_max = ∞). Each cell then changes as

.. math::
    V \frac{d\rho}{dt} = s - \ell\rho + \sum_{axes} (F_{low\ face} - F_{high\ face})

with s the inflow and prescribed secretion (vesicles/s) and ℓ the linear losses
(µm³/s): cut outflow, first-order uptake, and the inflow that crowding blocks,
A u⁺ ρ_s / ρ_max.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from .finite_volume import CrowdedTransport, TransportOperator


@dataclass(frozen=True)
class GridStencil:
    """The coefficients of the transport on a grid's cell array (module docstring).

    Attributes:
        source: s of each cell (vesicles/s), grid-shaped.
        loss: ℓ of each cell (µm³/s).
        faces0: (p, q, r) of the faces along axis 0, shape (3, n₀ + 1, n₁): index i
            is the face between the cells i − 1 and i, so the first and the last
            are zero (the kernels read neither).
        faces1: The same along axis 1, shape (3, n₀, n₁ + 1).
        inv_volume: 1/V of each cell (µm⁻³), 0 outside the domain.
    """

    source: np.ndarray
    loss: np.ndarray
    faces0: np.ndarray
    faces1: np.ndarray
    inv_volume: np.ndarray

    @classmethod
    def build(
        cls, transport: TransportOperator | CrowdedTransport, cells: np.ndarray, shape
    ) -> GridStencil:
        """The stencil of `transport`, whose domain cell k is the grid's flat index
        ``cells[k]`` on a 2-D grid of `shape`."""
        if isinstance(transport, CrowdedTransport):
            op, capacity = transport.operator, transport.capacity
        else:
            op, capacity = transport, np.inf
        raster = op.raster
        volume, cut, faces = raster.cell_volume, raster.cut, raster.interior
        count = len(volume)

        def on_grid(values):
            grid = np.zeros(int(np.prod(shape)))
            grid[cells] = values
            return grid.reshape(shape)

        blocked = np.bincount(cut.cell, op.cut_inflow / capacity, count)
        loss = -op.boundary.diagonal() * volume + blocked
        c, forward, backward = op.conductance, op.forward, op.backward
        coefficients = (c + forward, c + backward, (backward - forward) / capacity)
        faces0, faces1 = (
            np.zeros((3, shape[0] + 1, shape[1])),
            np.zeros((3, shape[0], shape[1] + 1)),
        )
        for axis, array in enumerate((faces0, faces1)):
            chosen = faces.axis == axis
            i, j = np.unravel_index(cells[faces.neighbor[chosen]], shape)
            for plane, values in zip(array, coefficients):
                plane[i, j] = values[chosen]
        return cls(on_grid(op.source * volume), on_grid(loss), faces0, faces1, on_grid(1 / volume))

    def arguments(self) -> tuple:
        """The arguments of :func:`stencil_rate` and :func:`stencil_euler` after the state
        (and the steps)."""
        return self.source, self.loss, self.faces0, self.faces1, self.inv_volume


@numba.njit(cache=True)
def stencil_rate(rho, source, loss, faces0, faces1, inv_volume, rate):
    """dρ/dt (vesicles µm⁻³ s⁻¹) of the grid-shaped density `rho` into `rate`."""
    rate[...] = 0.0
    _advance(rho, rate, 1.0, source, loss, faces0, faces1, inv_volume, rate)


@numba.njit(cache=True)
def stencil_euler(rho, steps, dt, source, loss, faces0, faces1, inv_volume):
    """`steps` explicit-Euler steps ρ ← ρ + dt dρ/dt of the grid-shaped `rho`, in place.

    The steps alternate between `rho` and a second array, so that no step writes
    the density it reads.
    """
    current, other = rho, np.empty_like(rho)
    for _ in range(steps):
        _advance(current, current, dt, source, loss, faces0, faces1, inv_volume, other)
        current, other = other, current
    if steps % 2:
        rho[...] = current


@numba.njit(cache=True)
def _advance(rho, start, dt, source, loss, faces0, faces1, inv_volume, out):
    """out ← start + dt dρ/dt, row by row along axis 0.

    Each row takes the fluxes through its faces along axis 1 and through the faces
    to the next row, and keeps those to the previous row, so no flux array of the
    grid's size is written (`out` may be `start`, not `rho`). (The two rows of
    fluxes along axis 0 take turns in one array: swapping two arrays in the loop
    made numba's code three times slower.)
    """
    n0, n1 = rho.shape
    rows, along = np.zeros((2, n1)), np.zeros(n1 + 1)
    for i in range(n0):
        below, above = rows[i % 2], rows[(i + 1) % 2]
        if i + 1 < n0:
            for j in range(n1):
                above[j] = _flux(faces0, i + 1, j, rho[i, j], rho[i + 1, j])
        else:
            above[:] = 0.0
        for j in range(1, n1):
            along[j] = _flux(faces1, i, j, rho[i, j - 1], rho[i, j])
        for j in range(n1):
            net = source[i, j] - loss[i, j] * rho[i, j]
            net += below[j] - above[j] + along[j] - along[j + 1]
            out[i, j] = start[i, j] + dt * inv_volume[i, j] * net


@numba.njit(cache=True, inline="always")
def _flux(faces, i, j, low, high):
    """F = p ρ_low − q ρ_high + r ρ_low ρ_high of the face with (p, q, r) = faces[:, i, j]."""
    return faces[0, i, j] * low - faces[1, i, j] * high + faces[2, i, j] * low * high
