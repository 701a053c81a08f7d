r"""Vesicles bound to the actin and free in the cytoplasm (part 9, docs/model.md), on the
tube of a part-4 transport model: the bound cargo rides the motors' field (part 4's
prescribed velocity, zero in the clear zone), the free cargo the model's computed
streaming (part 7; none under the prescribed field: it only diffuses), and they exchange
at

.. math::
    k_{on}(\mathbf x) = k_{on}\,\chi(\mathbf x), \qquad k_{off},

χ the smooth weight of the filaments below the fringe front (1 there, 0 in the clear
zone: no binding there). Both diffuse with D, both fuse by the model's wall law (a
prescribed secretion is taken from each in proportion to its density), and they exclude
each other (:class:`~pollenpde.numerics.bound_free.BoundFreeTransport`). The supply ρ_s
enters at the cut at the shank's binding equilibrium, a bound share k_on/(k_on + k_off).
With k_on = 0 this is the model's own transport on the computed flow (part 7's vesicles);
with k_off = 0 on the prescribed field, part 4's.

:class:`CargoTransportPDE` is the part-4 model with ``[vesicles] binding = "actin"``
(:func:`~pollenpde.physics.vesicles.build_vesicle_model` builds it): its state is a
py-pde :class:`~pde.fields.FieldCollection` (ρ_b, ρ_f), and everything that reads a
vesicle state (the budget, the flux, the scorecard, the figures, the tip's delivery)
reads its total ρ = ρ_b + ρ_f and the flux of both.

Units: µm, s; ρ in vesicles/µm³, k in 1/s, v in µm/s.
"""

from __future__ import annotations

import numpy as np
from pde import FieldCollection, ScalarField, VectorField
from pde.fields.base import FieldBase

from ...numerics.bound_free import BoundFreeTransport, cargo_velocity
from ...numerics.finite_volume import TransportOperator
from .model import VesicleTransportPDE


class CargoTransportPDE(VesicleTransportPDE):
    r"""Bound and free cargo in the tube (module docstring): the part-4 model whose
    ``transport`` is a :class:`~pollenpde.numerics.bound_free.BoundFreeTransport` and whose
    state is ``FieldCollection([ρ_b, ρ_f])`` (vesicles/µm³).

    Attributes:
        motor_velocity: The motors' velocity at the cell centres, the bound cargo's
            (shape (2, ``*grid.shape``), µm/s); ``velocity`` is the free cargo's.
    """

    def __init__(self, params, geometry, raster, orientation, deposition_rate, fusion=None,
                 flow=None):  # fmt: skip
        """The arguments of :class:`~pollenpde.physics.vesicles.VesicleTransportPDE`, with
        ``params.binding = "actin"``; the free cargo's velocity is the computed flow's,
        or none under the prescribed field."""
        if params.binding != "actin":
            raise ValueError("bound and free cargo need [vesicles] binding = 'actin'")
        super().__init__(params, geometry, raster, orientation, deposition_rate, fusion, flow)
        lateral, axial = np.meshgrid(*self.grid.axes_coords, indexing="ij")
        self.motor_velocity = np.stack(self._velocity(lateral, axial)) * self.domain_mask
        if flow is None:
            self.velocity = np.zeros_like(self.velocity)  # (the free cargo only diffuses)
        self.crowding = _cargo_transport(self)

    @property
    def cargo(self) -> BoundFreeTransport:
        """The bound and free cargo's transport."""
        return self.crowding  # type: ignore[return-value]

    @property
    def cells(self) -> int:
        """The domain's cells (the state vector holds twice as many)."""
        return len(self.raster.cell_volume)

    def domain_values(self, state: FieldBase) -> np.ndarray:
        """(ρ_b, ρ_f) of `state` on the domain cells, one vector."""
        if not isinstance(state, FieldCollection) or state.grid != self.grid:
            raise ValueError("the state must be the (ρ_b, ρ_f) collection on the model's grid")
        return np.concatenate([self.raster.to_domain(field.data) for field in state])

    def grid_data(self, values: np.ndarray) -> np.ndarray:
        """(ρ_b, ρ_f) of a state vector as a collection's data, 0 outside the tube."""
        return np.stack([self.raster.to_grid(part) for part in self.cargo.split(values)])

    def state_of(self, values: np.ndarray) -> FieldCollection:
        """The (ρ_b, ρ_f) state of a state vector, floored at 0."""
        data = self.grid_data(np.maximum(values, 0))
        return FieldCollection([ScalarField(self.grid, data[0], label="ρ_b"),
                                ScalarField(self.grid, data[1], label="ρ_f")])  # fmt: skip

    def density(self, state: FieldBase) -> ScalarField:
        """ρ = ρ_b + ρ_f (what the observations see)."""
        assert isinstance(state, FieldCollection)
        return ScalarField(self.grid, state[0].data + state[1].data, label="ρ")

    def total(self, values: np.ndarray) -> np.ndarray:
        """ρ_b + ρ_f in each domain cell of a state vector."""
        bound, free = self.cargo.split(values)
        return bound + free

    def face_flux(self, values: np.ndarray) -> np.ndarray:
        """J_b + J_f through each interior face, low → high (vesicles/s)."""
        bound, free = self.cargo.face_flux(values)
        return bound + free

    def cut_flux(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(in, out) of both populations through each cut face (vesicles/s)."""
        bound, free = self.cargo.inflow(values)
        return bound + free, self.cargo.outflow(values)

    def resampled(self, coarse: VesicleTransportPDE, values: np.ndarray) -> np.ndarray:
        """Each population of the `coarse` model's state vector on this model's cells."""
        parts = coarse.cargo.split(values)  # type: ignore[attr-defined]
        return np.concatenate([coarse.raster.resample(part, self.raster) for part in parts])

    def initial_state(self) -> FieldCollection:
        """The tube filled at ρ_s in the shank's binding equilibrium (vesicles/µm³)."""
        share, supply = self.params.bound_share, self.params.inflow_density
        bound, free = np.full(self.cells, share * supply), np.full(self.cells, (1 - share) * supply)
        return self.state_of(np.concatenate([bound, free]))

    def make_evolution_rate(self, state, backend):
        """Not compiled: the cargo's rates are numpy's (``evolution_rate``)."""
        raise NotImplementedError("bound and free cargo have numpy rates only: backend='numpy'")

    def bound_fraction(self, state: FieldCollection) -> float:
        """Σ V ρ_b / Σ V (ρ_b + ρ_f): the cargo's bound part."""
        bound, free = self.cargo.split(self.domain_values(state))
        volume = self.raster.cell_volume
        return float(volume @ bound / (volume @ (bound + free)))

    def cargo_velocity(self, state: FieldCollection) -> VectorField:
        """v̄ = (ρ_b v_b + ρ_f v_f)/ρ at the cell centres (µm/s, 0 where there is no cargo):
        the cargo's mean velocity, what STICS and vSTICS see moving."""
        data = cargo_velocity(state[0].data, state[1].data, self.motor_velocity, self.velocity)
        return VectorField(self.grid, _components(self.grid, data), label="cargo velocity")


def _components(grid, planar: np.ndarray) -> np.ndarray:
    """(lateral, axial) components with the axisymmetric grid's zero φ component added."""
    if grid.dim == len(planar):
        return planar
    return np.concatenate([planar, np.zeros((1, *planar.shape[1:]))])


def _cargo_transport(model: VesicleTransportPDE) -> BoundFreeTransport:
    """The bound and free cargo of `model`'s tube (module docstring), at its parameters'
    k_on and k_off (checked by :class:`~pollenpde.physics.vesicles.VesicleParameters`)."""
    params = model.params
    raster, op = model.raster, model.operator
    lateral, axial = np.meshgrid(*model.grid.axes_coords, indexing="ij")
    filaments, _ = model.geometry.zones(lateral, axial, params.smoothing)
    share = params.bound_share
    uptake = np.asarray(op.wall_rate.sum(axis=1)).ravel()

    def operator(interior, cut, density) -> TransportOperator:
        return TransportOperator.assemble(
            raster, interior, cut, diffusivity=params.diffusivity, advection=params.advection,
            inflow_density=density, wall_secretion=np.zeros(len(op.wall_fixed)),
            wall_uptake=uptake,
        )  # fmt: skip

    motors = [model.motor_face_velocity(faces) for faces in (raster.interior, raster.cut)]
    fluid = [op.velocity, op.cut_velocity] if model.flow is not None else [0 * v for v in motors]
    return BoundFreeTransport(
        operator(motors[0], motors[1], share * params.inflow_density),
        operator(fluid[0], fluid[1], (1 - share) * params.inflow_density),
        params.binding_rate * raster.to_domain(filaments), params.unbinding_rate,
        params.capacity, op.wall_fixed,
    )  # fmt: skip
