r"""Vesicle density over the tube interior (docs/model.md, part 4, reconstructed).

The SI refers to the main text for this part; the model here is our
reconstruction, in the frame that moves with the tip. Myosin carries vesicles
along the actin filaments towards their barbed ends, and vesicles exclude
each other (a mean-field exclusion process):

.. math::
    \partial_t \rho = -\nabla\cdot\mathbf J, \qquad
    \mathbf J = -D\nabla\rho + \rho\left(1 - \frac{\rho}{\rho_{max}}\right)\mathbf v,
    \qquad \mathbf v = \chi\, s(\Theta)\,(\operatorname{sign}(x)\cos\Theta, \sin\Theta)

with ρ_max = φ_max / V_ves (``max_volume_fraction = None``: the linear model
J = −D∇ρ + ρv), χ = 0 in the clear zone and 1 below the fringe front
(smoothed over the length δ), and the motor speed
s(Θ) = v_f (1 + sin Θ)/2 + v_b (1 − sin Θ)/2. In the fringe band
Θ = Θ(∣x∣) is the orientation profile of part 3 (linear SI eq. 22 by
default); in the shank the filaments form axial bundles, barbed ends backward
in the core and forward near the cortex: sin Θ = tanh((∣x∣ − r_c)/δ_s).

Boundaries: no flux through the shank wall; secretion through the dome,
either prescribed, J·n = R(s)/V_ves (vesicles µm⁻² s⁻¹, the SI's choice,
normalised to the continuous dome), first-order, J·n = k(s) ρ with
k = R(s)/(V_ves ρ_s), or fusion, J·n = k(s) ρ with k(s) of a fusion zone
(:mod:`~pollenpde.physics.vesicles.fusion`); at the shank cut inflow of density ρ_s into free room
where v_y > 0 (cortex) and free advective outflow where v_y < 0 (axis), no
diffusive flux.

The faces are assembled once (:class:`~pollenpde.numerics.finite_volume.TransportOperator`,
and :class:`~pollenpde.numerics.finite_volume.CrowdedTransport` on top of it); the
py-pde right-hand sides, the steady solves, :func:`flux` and :func:`balance`
all use them, so mass balance closes to round-off.

Units: µm, s; ρ in vesicles/µm³. On the Cartesian grid (the 2-D section)
areas and contents are per µm of depth.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import replace
from functools import cached_property

import numpy as np
from pde import CartesianGrid, PDEBase, ScalarField
from pde.fields.base import FieldBase
from scipy import integrate
from scipy.sparse import linalg as sparse_linalg
from threadpoolctl import threadpool_limits

from ...numerics.bound_free import BoundFreeTransport
from ...numerics.finite_volume import (
    FAR_START_STEP,
    NEAR_START_STEP,
    CrowdedTransport,
    Infeasible,
    NotConverged,
    TransportOperator,
    relative_residual,
    solve_crowded,
)
from ...numerics.grid_stencil import GridStencil, stencil_euler, stencil_rate
from ...numerics.raster import Raster
from ..constants import PACKING_LIMIT
from ..tube import TubeGeometry
from ..wall import WallShape

#: Domain cells above which the crowded steady solve starts from the steady
#: state at twice the spacing (docs/model.md, "Solving for the steady state").
NESTED_CELLS = 4_000


def motor_velocity(geometry: TubeGeometry, orientation: Callable, params, lateral, axial, width):
    r"""Vesicle velocity v = (v_lateral, v_axial) in µm/s at points (µm).

    Zero in the clear zone; along the filaments, s(Θ) (sign(x) cos Θ, sin Θ),
    in the fringe band; axial bundles in the shank, sin Θ = tanh((∣x∣ −
    r_c)/δ_s) with the core radius r_c (a/2 by default): backward in the
    core, forward at the cortex; smooth switches
    of width `width` between them. The motor speed blends the forward and the
    backward speed by the filaments' direction,
    s(Θ) = v_f (1 + sin Θ)/2 + v_b (1 − sin Θ)/2.
    """
    lateral, axial = np.broadcast_arrays(np.asarray(lateral, float), np.asarray(axial, float))
    below_front, in_band = geometry.zones(lateral, axial, width)
    theta = orientation(np.minimum(np.abs(lateral), geometry.front.length))
    side = np.where(lateral < 0, -1.0, 1.0)
    band = motor_speed(params, np.sin(theta)) * np.stack((side * np.cos(theta), np.sin(theta)))
    core = params.bundle_layout(geometry.radius).core_radius
    shank = np.tanh((np.abs(lateral) - core) / params.shank_smoothing)
    v_lateral = below_front * in_band * band[0]
    v_axial = below_front * (in_band * band[1] + (1 - in_band) * motor_speed(params, shank) * shank)
    return v_lateral, v_axial


def motor_speed(params, forwardness):
    """s = v_f (1 + f)/2 + v_b (1 − f)/2 for filaments whose sin Θ is `forwardness` (µm/s)."""
    return 0.5 * (
        params.forward_speed * (1 + forwardness) + params.backward_speed * (1 - forwardness)
    )


class VesicleTransportPDE(PDEBase):
    r"""Advection–diffusion of crowded vesicles in the tube interior (docs/model.md, part 4).

    .. math::
        \partial_t \rho = \nabla\cdot\left(D\nabla\rho
            - \rho\left(1 - \frac{\rho}{\rho_{max}}\right)\mathbf v\right)

    with the boundary fluxes of the module docstring, as a
    :class:`~pollenpde.numerics.finite_volume.TransportOperator` (and, with crowding, a
    :class:`~pollenpde.numerics.finite_volume.CrowdedTransport`) on the domain cells of
    a :class:`~pollenpde.numerics.raster.Raster`. Use :func:`~.build.build_vesicle_model` to
    make one.

    Attributes:
        params: The :class:`VesicleParameters`.
        geometry: The :class:`~pollenpde.physics.tube.TubeGeometry`.
        raster: The rasterised tube; ``grid``, ``domain_mask`` and ``regions`` are its.
        operator: The assembled :class:`~pollenpde.numerics.finite_volume.TransportOperator`.
        crowding: Its :class:`~pollenpde.numerics.finite_volume.CrowdedTransport`, or None
            for the linear model.
        steady_info: Iterations and relative residual of the last steady solve.
        velocity: The vesicle velocity at the cell centres, shape (2, ``*grid.shape``), µm/s.
    """

    explicit_time_dependence = False

    def __init__(
        self,
        params,
        geometry,
        raster: Raster,
        orientation,
        deposition_rate,
        fusion=None,
        flow=None,
    ):
        """
        Args:
            params: The :class:`VesicleParameters` (their scenario included).
            geometry: The :class:`~pollenpde.physics.tube.TubeGeometry`.
            raster: The tube rasterised on the model's grid.
            orientation: Θ(∣x∣) in rad in the fringe band, ∣x∣ in µm.
            deposition_rate: R(s) in µm/s at the wall's arc lengths ``geometry.wall.s``.
            fusion: The fusion law's k(s) in µm/s (``secretion = "fusion"``), a
                vectorised callable of the wall faces' arc length s from the pole
                (µm, dome and shank: e.g. a bound
                :meth:`~pollenpde.physics.vesicles.fusion.FusionZone.velocity`), else None.
            flow: The computed streaming (``flow = "computed"``), a
                :class:`~pollenpde.physics.streaming.flow.CytoplasmicFlow` that the
                vesicles ride, else None (the motors' prescribed field).
        """
        super().__init__()
        if (params.secretion == "fusion") != (fusion is not None):
            raise ValueError("secretion = 'fusion' needs a fusion zone, and only it takes one")
        if (params.flow == "computed") != (flow is not None):
            raise ValueError("flow = 'computed' needs a computed flow, and only it takes one")
        self.params, self.geometry, self.raster = params, geometry, raster
        self.orientation, self.deposition_rate, self.fusion = orientation, deposition_rate, fusion
        self.flow = flow
        secretion, uptake = self._wall_secretion()
        self.velocity = self._cell_velocity()
        self.operator = TransportOperator.assemble(
            raster,
            self._face_velocity(raster.interior),
            self._face_velocity(raster.cut),
            diffusivity=params.diffusivity,
            advection=params.advection,
            inflow_density=params.inflow_density,
            wall_secretion=secretion,
            wall_uptake=uptake,
        )
        self.steady_info: dict = {}
        self.crowding: CrowdedTransport | BoundFreeTransport | None = (
            None
            if params.max_volume_fraction is None
            else CrowdedTransport.build(self.operator, params.capacity)
        )

    @property
    def grid(self):
        """The py-pde grid."""
        return self.raster.grid

    @property
    def domain_mask(self) -> np.ndarray:
        """Boolean array of the grid's shape, True inside the wall."""
        return self.raster.domain_mask

    @property
    def regions(self) -> dict:
        """Boolean arrays ``"clear_zone"``, ``"fringe"``, ``"shank"``."""
        return self.raster.regions

    @property
    def wall(self) -> WallShape:
        """The dome's shape."""
        return self.geometry.wall

    @property
    def scenario(self) -> str:
        """The scenario of the parameters."""
        return self.params.scenario

    def _velocity(self, lateral, axial):
        return motor_velocity(
            self.geometry, self.orientation, self.params, lateral, axial, self.params.smoothing
        )

    def _cell_velocity(self) -> np.ndarray:
        """The vesicle velocity at the cell centres, shape ``(2, *grid.shape)``, 0 outside
        (µm/s)."""
        if self.flow is not None:
            return self.flow.cell_velocity(self.raster)
        lateral, axial = np.meshgrid(*self.grid.axes_coords, indexing="ij")
        return np.stack(self._velocity(lateral, axial)) * self.domain_mask

    def _face_velocity(self, faces) -> np.ndarray:
        """Velocity component along +axis at the face centres (µm/s): the computed
        flow's face flux / area, or the motors' field at the centres."""
        if self.flow is not None:
            return self.flow.face_velocity(self.raster, faces)
        return self.motor_face_velocity(faces)

    def motor_face_velocity(self, faces) -> np.ndarray:
        """The motors' velocity (part 4's field) along +axis at the centres of `faces`
        (µm/s), whatever the model's vesicles ride: bound cargo's (part 9)."""
        v = self._velocity(faces.lateral, faces.axial)
        return np.where(faces.axis == 0, v[0], v[1])

    def _wall_secretion(self) -> tuple[np.ndarray, np.ndarray]:
        """(prescribed vesicles/s, uptake k A in µm³/s) of each wall face, by the law.

        Prescribed: R(s) ν·n A / V_ves, scaled so that the faces secrete exactly
        the continuous dome's ∫R dA / V_ves (:meth:`total_secretion_capacity`;
        the staircase wall's area differs from the dome's by about 0.1 %).
        First order: the same at ρ = ρ_s, so k A = that / ρ_s. Fusion: k(s) ν·n A
        of the fusion law's k(s) at every wall face (zero under growth arrest and
        blocked secretion).
        """
        raster, on_dome = self.raster, self.raster.on_dome
        none = np.zeros(len(raster.wall))
        if self.fusion is not None:
            if self.scenario != "normal":
                return none, none
            area = raster.wall_projection * raster.wall.area
            return none, self.fusion(raster.wall_arc_length) * area
        rate = np.zeros(len(raster.wall))
        rate[on_dome] = (
            np.interp(raster.wall_arc_length[on_dome], self.wall.s, self.deposition_rate)
            * raster.wall_projection[on_dome]
            * raster.wall.area[on_dome]
        )
        total = rate.sum()
        rate = rate * (self.total_secretion_capacity() / total) if total > 0 else rate
        if self.params.secretion == "first-order":
            return none, rate / self.params.inflow_density
        return rate, none

    def domain_values(self, state: FieldBase) -> np.ndarray:
        """The state vector of `state` on the domain cells (what the transport takes)."""
        if state.grid != self.grid:
            raise ValueError("the state must live on the model's grid")
        return self.raster.to_domain(state.data)

    def grid_data(self, values: np.ndarray) -> np.ndarray:
        """A state vector as the data of a state on the grid (0 outside the tube)."""
        return self.raster.to_grid(values)

    def state_of(self, values: np.ndarray) -> FieldBase:
        """The state (vesicles/µm³) of a state vector, floored at 0."""
        return ScalarField(self.grid, self.grid_data(np.maximum(values, 0)), label="ρ")

    def density(self, state: FieldBase) -> ScalarField:
        """ρ, the vesicles' density of `state` (what the observations see)."""
        assert isinstance(state, ScalarField)  # (one population)
        return state

    def total(self, values: np.ndarray) -> np.ndarray:
        """ρ in each domain cell of a state vector (vesicles/µm³)."""
        return values

    def face_flux(self, values: np.ndarray) -> np.ndarray:
        """The vesicles' flux through each interior face, low → high (vesicles/s)."""
        return self.transport.face_flux(values)

    def cut_flux(self, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(in, out): vesicles/s entering and leaving through each cut face."""
        return self.transport.inflow(values), self.operator.cut_outflow @ values

    def resampled(self, coarse: VesicleTransportPDE, values: np.ndarray) -> np.ndarray:
        """A state vector of the `coarse` model carried onto this model's cells."""
        return coarse.raster.resample(values, self.raster)

    @property
    def transport(self):
        """What gives dρ/dt: the crowded transport, or the linear operator."""
        return self.operator if self.crowding is None else self.crowding

    def evolution_rate(self, state: FieldBase, t: float = 0) -> FieldBase:  # type: ignore[override]
        """dρ/dt in the domain cells (of each population), 0 outside (numpy)."""
        rate = state.copy()
        rate.data[...] = self.grid_data(self.transport.rate(self.domain_values(state)))
        return rate

    def make_evolution_rate(self, state: ScalarField, backend):
        """Compiled dρ/dt for py-pde's numba backend: the transport as a
        :class:`~pollenpde.numerics.grid_stencil.GridStencil` on the grid's cells."""
        arguments = self.stencil.arguments()
        shape = self.grid.shape

        def evolution_rate(state_data, t=0):
            out = np.empty(shape)
            stencil_rate(state_data, *arguments, out)  # type: ignore[call-arg]
            return out

        return evolution_rate

    def euler_kernel(self, state: ScalarField):
        """The cached explicit-Euler kernel of the transport and its arguments, for
        :class:`~pollenpde.numerics.compiled_euler.CompiledEulerSolver`."""
        if state.grid != self.grid:
            raise ValueError("the state must live on the model's grid")
        return stencil_euler, self.stencil.arguments()

    @cached_property
    def stencil(self) -> GridStencil:
        """The transport on the grid's whole cell array, for the compiled kernels."""
        cells = np.flatnonzero(self.domain_mask.ravel())  # grid index of each domain cell
        return GridStencil.build(self.transport, cells, self.grid.shape)

    def stable_time_step(self) -> float:
        """The explicit-Euler stability limit in s: 1 / (2D Σ 1/h² + Σ ∣v∣max / h)."""
        spacings = np.asarray(self.grid.discretization, dtype=float)
        speed = np.abs(self.velocity).reshape(2, -1).max(axis=1)
        return 1 / (2 * self.params.diffusivity * np.sum(spacings**-2) + np.sum(speed / spacings))

    def time_step(self) -> float:
        """The time step of a time run in s: ``time_step_fraction`` × :meth:`stable_time_step`."""
        return self.params.time_step_fraction * self.stable_time_step()

    def initial_state(self) -> FieldBase:
        """A tube filled at the inflow density, ρ = ρ_s inside the wall (vesicles/µm³).

        (An empty tube would go negative at the dome under prescribed secretion
        before the first vesicles arrive.)
        """
        density = self.params.inflow_density * self.domain_mask
        return ScalarField(self.grid, density.astype(float), label="vesicle density")

    @threadpool_limits.wrap(limits=1, user_api="blas")
    def steady_state(self, nested: bool = True, near: tuple | None = None) -> FieldBase:
        """The steady density (vesicles/µm³); `nested`: a large grid may start from the
        steady state at twice the spacing (below), else from the filled tube; `near`: a
        (model, steady state) of a nearby tube (another dome of the tip's loop, or of the
        tip in time), whose state carried onto this model's cells is the start instead
        (Newton's method from the first step), or, if that solve fails, as above.

        It runs with one BLAS thread: SuperLU's dense kernels gain nothing
        from OpenBLAS's threads on these matrices, and with two other busy
        processes those threads made the solve 4.8× slower (1.1× with one).

        Linear model: a direct sparse solve of A ρ = −b; a volume fraction
        above the packing limit anywhere gives a :class:`PackingWarning`.
        Crowded model: pseudo-transient continuation
        (:func:`~pollenpde.numerics.finite_volume.solve_crowded`) from the filled
        tube, or, on a grid of more than :data:`NESTED_CELLS` domain cells,
        from the steady state at twice the spacing (nested iteration,
        recursively). ``steady_info`` keeps the finest grid's Newton
        iterations, LU factorisations and relative residual, and the spacing
        of the grid the start came from (None: the filled tube).

        Raises:
            ValueError: if the prescribed secretion takes more vesicles than the
                supply brings (the steady density would be negative somewhere),
                or the crowded solve does not converge (saying what to change).
        """
        if self.crowding is None:
            op = self.operator
            values = sparse_linalg.spsolve(op.matrix.tocsc(), -op.source)
            residual = relative_residual(op, values)
            self.steady_info = {"iterations": 1, "factorizations": 1, "residual": residual,
                                "start_spacing": None}  # fmt: skip
        else:
            values = self._crowded_steady_state(self.crowding, nested, near)
        lowest = values.min()
        if lowest < -1e-9 * max(abs(values).max(), 1e-300):
            raise ValueError(self._overdrawn(lowest))
        fraction = self.total(values).max() * self.params.vesicle_volume
        if fraction > PACKING_LIMIT:
            warnings.warn(
                f"the linear model's steady state reaches a vesicle volume fraction of "
                f"{fraction:.3g}, above random close packing ({PACKING_LIMIT}); it is not "
                f"physical. Set max_volume_fraction for crowding.",
                PackingWarning, stacklevel=2,
            )  # fmt: skip
        return self.state_of(values)

    def _crowded_steady_state(self, crowding, nested: bool, near: tuple | None) -> np.ndarray:
        """The steady state vector of the `crowding` transport (:meth:`steady_state`)."""
        if near is not None:
            other, state = near
            try:
                start = self.resampled(other, other.domain_values(state))
                return self._solved_from(crowding, start, NEAR_START_STEP, other.params.spacing)
            except ValueError:  # (the start was too far for Newton's first steps)
                pass
        coarse = self._coarsened() if nested else None
        if coarse is None:
            start = self.domain_values(self.initial_state())
            return self._solved_from(crowding, start, FAR_START_STEP, None)
        guess = coarse.domain_values(coarse.steady_state())
        return self._solved_from(crowding, self.resampled(coarse, guess), NEAR_START_STEP,
                                 coarse.params.spacing)  # fmt: skip

    def _solved_from(self, crowding, start: np.ndarray, step: float,
                     source: float | None) -> np.ndarray:  # fmt: skip
        """The steady state of `crowding` from `start` with a first pseudo-time step of `step`
        explicit steps (`source`: the start's spacing, None for the filled tube), its
        work kept in ``steady_info``."""
        try:
            solution = solve_crowded(crowding, start, initial_step=step)
        except Infeasible as err:
            raise ValueError(self._overdrawn(err.lowest)) from err
        except NotConverged as err:
            raise ValueError(
                f"{err}; the transport is extreme for this grid (Péclet number "
                f"{self.params.forward_speed * self.wall.radius / self.params.diffusivity:.3g})"
                f": use a finer spacing, a diffusivity nearer 0.1–1 µm²/s, or "
                f"max_volume_fraction = 'none' (the linear model)"
            ) from err
        self.steady_info = {
            "iterations": solution.iterations,
            "factorizations": solution.factorizations,
            "residual": solution.residual,
            "start_spacing": source,
        }
        return solution.values

    def _coarsened(self) -> VesicleTransportPDE | None:
        """This model at twice the spacing, if this grid is large enough to need it."""
        if self.domain_mask.sum() <= NESTED_CELLS:
            return None
        params = replace(self.params, spacing=2 * self.params.spacing)
        try:
            grid = self.geometry.make_grid(params.geometry, params.spacing)
        except ValueError:  # fewer than four cells across the radius
            return None
        raster = self.geometry.rasterize(grid)
        return type(self)(
            params, self.geometry, raster, self.orientation, self.deposition_rate, self.fusion,
            self.flow,
        )  # fmt: skip

    def _overdrawn(self, lowest: float) -> str:
        return (
            f"the prescribed secretion takes more vesicles than the supply brings: "
            f"the steady density would reach {lowest:.3g} vesicles/µm³. Raise "
            f"inflow_density (now {self.params.inflow_density}) or the diffusivity, "
            f"lower mean_fusion_rate_per_min, or use secretion='first-order'"
        )

    def stationarity(self, state: FieldBase) -> float:
        """‖dρ/dt‖₂ / ‖Σ∣F∣/V‖₂ of `state` (relative imbalance of the cells): 0 when steady."""
        return relative_residual(self.transport, self.domain_values(state))

    def total_secretion_capacity(self) -> float:
        """∫ R dA / V_ves over the dome, the secretion of the continuous wall (vesicles/s).

        On the Cartesian grid the line integral over both halves of the meridian
        (per µm of depth); on the axisymmetric one the surface integral.
        """
        cartesian = isinstance(self.grid, CartesianGrid)
        return dome_total(self.wall, self.deposition_rate, cartesian) / self.params.vesicle_volume


def dome_total(wall: WallShape, values, cartesian: bool) -> float:
    """∫ values dA over the dome: both halves of the meridian in 2-D, the surface in 3-D."""
    if cartesian:
        return float(2 * integrate.simpson(values, x=wall.s))
    return wall.integrate(values)


class PackingWarning(UserWarning):
    """A density whose vesicle volume fraction exceeds random close packing."""
