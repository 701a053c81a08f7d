r"""Vesicle density over the tube interior (MODEL.md part 4, reconstructed).

The SI refers to the main text for this part; the model here is our
reconstruction, in the frame that moves with the tip. Myosin carries vesicles
along the actin filaments towards their barbed ends:

.. math::
    \partial_t \rho = -\nabla\cdot\mathbf J, \qquad
    \mathbf J = -D\nabla\rho + \rho\,\mathbf v, \qquad
    \mathbf v = v_m\,\chi\,(\operatorname{sign}(x)\cos\Theta, \sin\Theta)

with χ = 0 in the clear zone and 1 below the fringe front (smoothed over the
length δ). In the fringe band Θ = Θ(|x|) is the orientation profile of part 3
(linear SI eq. 22 by default); in the shank the filaments form axial bundles,
barbed ends backward near the axis and forward near the cortex:
v = (0, v_m tanh((|x| − a/2)/δ_s)).

Boundaries: no flux through the shank wall; secretion through the dome,
either prescribed, J·n = R(s)/V_ves (vesicles µm⁻² s⁻¹, the SI's choice), or
first-order, J·n = k(s) ρ with k = R(s)/(V_ves ρ_s); at the shank cut inflow
of density ρ_s where v_y > 0 (cortex) and free advective outflow where
v_y < 0 (axis), no diffusive flux.

The finite-volume operator (diffusion, upwind or exponentially fitted
advection, masked faces, the boundary fluxes) is assembled once as a sparse
matrix A and a vector b with dρ/dt = A ρ + b over the domain cells; the py-pde
right-hand side, the direct steady-state solve and the balance all use it, so
mass balance closes to round-off.

Units: µm, s; ρ in vesicles/µm³. On the Cartesian grid (the 2-D section)
areas and contents are per µm of depth.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from pde import CartesianGrid, PDEBase, ScalarField, VectorField
from scipy import integrate, sparse
from scipy.sparse import linalg as sparse_linalg

from ._validation import check_choice, check_non_negative, check_positive
from .fringe import ORIENTATIONS, fringe_front, orientation_profile
from .geometry import GEOMETRIES, Raster, TubeGeometry
from .wall import VESICLE_VOLUME, WallShape, mean_fusion_rate, solve_wall_shape

SCENARIOS = ("normal", "arrest", "no-secretion")
#: The SI's mean net fusion rate N_V V_ves / S_A in µm/min.
SI_FUSION_RATE = mean_fusion_rate()
SECRETION_LAWS = ("prescribed", "first-order")


@dataclass(frozen=True)
class VesicleParameters:
    """Parameters of the vesicle transport (part 4); all reconstructed [R] choices.

    Attributes:
        diffusivity: Vesicle diffusivity D in µm²/s (choice: 0.25; MODEL.md: 0.1–0.5).
        motor_speed: Myosin speed v_m in µm/s (choice: 0.8; MODEL.md: 0.5–1).
        inflow_density: Density ρ_s of vesicles arriving at the shank cut in
            vesicles/µm³ (choice: 20; the pattern is linear in ρ_s and R).
        vesicle_volume: Volume of one vesicle in µm³ (SI: 0.0026).
        mean_fusion_rate: Dome average of the deposition rate R in µm/min
            (SI: N_V V_ves / S_A = 0.02468).
        shank_length: ℓ, tip to shank cut, in µm (choice: 40).
        fringe_distance: d_F, where the front meets the wall behind the tip,
            in µm (choice: 5; Lovy-Wheeler et al. 2005: 1–5).
        band_width: W, vertical width of the fringe band, in µm (choice: 5).
        orientation: Filament orientation in the band, ``"linear"`` (eq. 22)
            or ``"sigmoid"``; a measured profile is a callable Θ(|x|) given to
            build_vesicle_model instead.
        capillary_length: L_c of the front's tail in µm (SI: 1.5).
        smoothing: δ, width over which the velocity switches off at the front
            and between band and shank, in µm (choice: 0.5, about two cells
            of the default grid; fixed in µm so that grid refinement converges
            to one continuum problem).
        shank_smoothing: δ_s, width of the switch between the backward axial
            and the forward cortical bundle, in µm (choice: 0.5).
        spacing: Grid spacing in µm (choice: 0.2).
        secretion: ``"prescribed"`` (SI) or ``"first-order"``.
        advection: Face fluxes by ``"upwind"`` differences (choice: first
            order, monotone) or ``"exponential"`` fitting (Scharfetter–Gummel,
            exact for a constant 1-D drift, also monotone).
    """

    diffusivity: float = 0.25
    motor_speed: float = 0.8
    inflow_density: float = 20.0
    vesicle_volume: float = VESICLE_VOLUME
    mean_fusion_rate: float = SI_FUSION_RATE
    shank_length: float = 40.0
    fringe_distance: float = 5.0
    band_width: float = 5.0
    orientation: str = "linear"
    capillary_length: float = 1.5
    smoothing: float = 0.5
    shank_smoothing: float = 0.5
    spacing: float = 0.2
    secretion: str = "prescribed"
    advection: str = "upwind"

    def __post_init__(self):
        for name in ("diffusivity", "motor_speed", "inflow_density", "vesicle_volume",
                     "shank_length", "fringe_distance", "band_width", "capillary_length",
                     "smoothing", "shank_smoothing", "spacing"):  # fmt: skip
            check_positive(name, getattr(self, name))
        check_non_negative("mean_fusion_rate", self.mean_fusion_rate)
        check_choice("secretion", self.secretion, SECRETION_LAWS)
        check_choice("advection", self.advection, ("upwind", "exponential"))
        check_choice("orientation", self.orientation, ORIENTATIONS)


def _smooth_step(value, width):
    """0 for value ≪ −width, 1 for value ≫ width: ½(1 + tanh(value/width))."""
    return 0.5 * (1 + np.tanh(np.asarray(value) / width))


def motor_velocity(geometry: TubeGeometry, orientation: Callable, params, lateral, axial, width):
    r"""Vesicle velocity v = (v_lateral, v_axial) in µm/s at points (µm).

    Zero in the clear zone; along the filaments, v_m (sign(x) cos Θ, sin Θ), in
    the fringe band; axial bundles in the shank; smooth switches of width
    `width` between them.
    """
    lateral, axial = np.broadcast_arrays(np.asarray(lateral, float), np.asarray(axial, float))
    height = geometry.height_above_front(lateral, axial)
    below_front = 1 - _smooth_step(height, width)
    in_band = _smooth_step(height + geometry.band_width, width)
    theta = orientation(np.minimum(np.abs(lateral), geometry.front.length))
    side = np.where(lateral < 0, -1.0, 1.0)
    band = (side * np.cos(theta), np.sin(theta))
    shank_axial = np.tanh((np.abs(lateral) - geometry.radius / 2) / params.shank_smoothing)
    speed = params.motor_speed * below_front
    v_lateral = speed * in_band * band[0]
    v_axial = speed * (in_band * band[1] + (1 - in_band) * shank_axial)
    return v_lateral, v_axial


@dataclass(frozen=True)
class _Operator:
    """The assembled transport: dρ/dt = matrix ρ + source over the domain cells."""

    matrix: sparse.csr_matrix
    source: np.ndarray
    interior_flux: sparse.csr_matrix  # face fluxes (vesicles/s, low → high) = this @ ρ
    cut_inflow: np.ndarray  # vesicles/s into each cut face
    cut_outflow: sparse.csr_matrix  # vesicles/s out of each cut face = this @ ρ
    wall_fixed: np.ndarray  # prescribed secretion through each wall face (vesicles/s)
    wall_rate: sparse.csr_matrix  # first-order secretion through each wall face = this @ ρ


class VesicleTransportPDE(PDEBase):
    r"""Advection–diffusion of vesicles in the tube interior (MODEL.md part 4).

    .. math::
        \partial_t \rho = \nabla\cdot(D\nabla\rho - \rho\,\mathbf v)

    with the boundary fluxes of the module docstring, discretised by finite
    volumes on the domain cells of a :class:`~pollenpde.geometry.Raster`. Use
    :func:`build_vesicle_model` to make one.

    Attributes:
        grid: The py-pde grid.
        domain_mask: Boolean array of the grid's shape, True inside the wall.
        regions: Boolean arrays ``"clear_zone"``, ``"fringe"``, ``"shank"``.
        wall: The :class:`~pollenpde.wall.WallShape` of the dome.
        geometry: The :class:`~pollenpde.geometry.TubeGeometry`.
        raster: The rasterised tube.
        velocity: The vesicle velocity at the cell centres, (2, *grid.shape), µm/s.
    """

    explicit_time_dependence = False

    def __init__(self, geometry, raster: Raster, orientation, params, deposition_rate, scenario):
        """
        Args:
            geometry: The :class:`~pollenpde.geometry.TubeGeometry`.
            raster: The tube rasterised on the model's grid.
            orientation: Θ(|x|) in rad in the fringe band, |x| in µm.
            params: The :class:`VesicleParameters`.
            deposition_rate: R(s) in µm/s at the wall's arc lengths `wall.s`.
            scenario: Name of the scenario (``"normal"``, ``"arrest"``, ...).
        """
        super().__init__()
        self.geometry, self.raster, self.params = geometry, raster, params
        self.orientation, self.scenario = orientation, scenario
        self.wall: WallShape = geometry.wall
        self.grid = raster.grid
        self.domain_mask = raster.domain_mask
        self.regions = raster.regions
        self.deposition_rate = deposition_rate  # R(s) in µm/s along wall.s
        lateral, axial = np.meshgrid(*self.grid.axes_coords, indexing="ij")
        self.velocity = np.stack(self._velocity(lateral, axial)) * self.domain_mask
        self._operator = self._assemble()

    def _velocity(self, lateral, axial):
        return motor_velocity(
            self.geometry, self.orientation, self.params, lateral, axial, self.params.smoothing
        )

    def _assemble(self) -> _Operator:
        """Build the sparse operator from the faces of the raster (once)."""
        raster, params = self.raster, self.params
        count = len(raster.cell_volume)
        inv_volume = 1 / raster.cell_volume
        D = params.diffusivity

        faces = raster.interior
        normal = self._face_velocity(faces)
        low, high = faces.cell, faces.neighbor
        diffusive = D * faces.area / faces.distance
        if params.advection == "upwind":
            # flux low → high = (diffusive + A u⁺) ρ_low − (diffusive + A u⁻) ρ_high
            out_low = diffusive + faces.area * np.maximum(normal, 0)
            out_high = diffusive + faces.area * np.maximum(-normal, 0)
        else:  # exponential fitting (Scharfetter–Gummel), Pe = u h / D
            peclet = normal * faces.distance / D
            out_low = diffusive * _bernoulli(-peclet)
            out_high = diffusive * _bernoulli(peclet)
        rows = np.arange(len(faces))
        interior_flux = sparse.csr_matrix(
            (np.concatenate([out_low, -out_high]),
             (np.concatenate([rows, rows]), np.concatenate([low, high]))),
            shape=(len(faces), count),
        )  # fmt: skip
        # divergence: cell low loses the flux, cell high gains it
        gather = sparse.csr_matrix(
            (np.concatenate([-np.ones(len(faces)), np.ones(len(faces))]),
             (np.concatenate([low, high]), np.concatenate([rows, rows]))),
            shape=(count, len(faces)),
        )  # fmt: skip
        matrix = gather @ interior_flux

        cut = raster.cut
        u_cut = self._face_velocity(cut)  # along +y; the cut's outward normal is −y
        inflow = params.inflow_density * np.maximum(u_cut, 0) * cut.area
        outflow = sparse.csr_matrix(
            (np.maximum(-u_cut, 0) * cut.area, (np.arange(len(cut)), cut.cell)),
            shape=(len(cut), count),
        )
        source = np.bincount(cut.cell, inflow, minlength=count)
        matrix = matrix - _scatter(cut.cell, outflow, count)

        wall = raster.wall
        on_dome = raster.on_dome
        rate = np.zeros(len(wall))  # R(s) ν·n A / V_ves: vesicles/s at the reference
        rate[on_dome] = (
            np.interp(raster.wall_arc_length[on_dome], self.wall.s, self.deposition_rate)
            * raster.wall_projection[on_dome]
            * wall.area[on_dome]
            / params.vesicle_volume
        )
        if params.secretion == "prescribed":
            wall_fixed, wall_rate = rate, sparse.csr_matrix((len(wall), count))
            source = source - np.bincount(wall.cell, rate, minlength=count)
        else:  # first order: k = R / (V_ves ρ_s), secretion = k ρ ν·n A
            wall_fixed = np.zeros(len(wall))
            wall_rate = sparse.csr_matrix(
                (rate / params.inflow_density, (np.arange(len(wall)), wall.cell)),
                shape=(len(wall), count),
            )
            matrix = matrix - _scatter(wall.cell, wall_rate, count)

        scale = sparse.diags(inv_volume)
        return _Operator(
            matrix=(scale @ matrix).tocsr(),
            source=inv_volume * source,
            interior_flux=interior_flux,
            cut_inflow=inflow,
            cut_outflow=outflow,
            wall_fixed=wall_fixed,
            wall_rate=wall_rate,
        )

    def _face_velocity(self, faces) -> np.ndarray:
        """Velocity component along +axis at the face centres (µm/s)."""
        v = self._velocity(faces.lateral, faces.axial)
        return np.where(faces.axis == 0, v[0], v[1])

    # --- state ------------------------------------------------------------------

    def _domain_values(self, state: ScalarField) -> np.ndarray:
        if state.grid != self.grid:
            raise ValueError("the state must live on the model's grid")
        return self.raster.to_domain(state.data)

    def evolution_rate(self, state: ScalarField, t: float = 0) -> ScalarField:
        """dρ/dt = A ρ + b in the domain cells, 0 outside (numpy)."""
        op = self._operator
        rate = op.matrix @ self._domain_values(state) + op.source
        return ScalarField(self.grid, self.raster.to_grid(rate), label="evolution rate")

    def make_evolution_rate(self, state: ScalarField, backend):
        """Compiled dρ/dt = A ρ + b (a CSR product in numba) for py-pde's numba backend."""
        op = self._operator
        cells = np.flatnonzero(self.domain_mask.ravel())  # grid index of each domain cell
        indptr, values, source = op.matrix.indptr, op.matrix.data, op.source
        columns = cells[op.matrix.indices]  # grid index of each matrix column
        shape = self.grid.shape

        def evolution_rate(state_data, t=0):
            out = np.zeros(shape)
            _csr_rate(indptr, columns, values, source, cells, state_data.ravel(), out.ravel())
            return out

        return evolution_rate

    def stable_time_step(self) -> float:
        """A stable explicit-Euler step in s: 0.9 / (2D Σ 1/h² + Σ |v|max / h)."""
        spacings = np.asarray(self.grid.discretization, dtype=float)
        speed = np.abs(self.velocity).reshape(2, -1).max(axis=1)
        return 0.9 / (2 * self.params.diffusivity * np.sum(spacings**-2) + np.sum(speed / spacings))

    def initial_state(self) -> ScalarField:
        """A tube filled at the inflow density, ρ = ρ_s inside the wall (vesicles/µm³).

        (An empty tube would go negative at the dome under prescribed secretion
        before the first vesicles arrive.)
        """
        density = self.params.inflow_density * self.domain_mask
        return ScalarField(self.grid, density.astype(float), label="vesicle density")

    def steady_state(self) -> ScalarField:
        """The steady density by a direct sparse solve of A ρ = −b.

        Raises:
            ValueError: if the prescribed secretion takes more vesicles than the
                supply brings (the steady density would be negative somewhere).
        """
        op = self._operator
        values = sparse_linalg.spsolve(op.matrix.tocsc(), -op.source)
        lowest = values.min()
        if lowest < -1e-9 * max(abs(values).max(), 1e-300):
            raise ValueError(
                f"the prescribed secretion takes more vesicles than the supply brings: "
                f"the steady density would reach {lowest:.3g} vesicles/µm³. Raise "
                f"inflow_density (now {self.params.inflow_density}) or the diffusivity, "
                f"lower mean_fusion_rate, or use secretion='first-order'"
            )
        return ScalarField(self.grid, self.raster.to_grid(np.maximum(values, 0)), label="ρ")

    def flux(self, state: ScalarField) -> VectorField:
        """Vesicle flux J = −D∇ρ + ρv at the cell centres (vesicles µm⁻² s⁻¹).

        Each component is the mean of the flux densities through the cell's two
        faces along that axis (boundary faces with their boundary flux).
        """
        op, raster = self._operator, self.raster
        values = self._domain_values(state)
        count = len(values)
        result = np.zeros((2, count))
        faces = raster.interior
        density = (op.interior_flux @ values) / faces.area
        for cells in (faces.cell, faces.neighbor):
            np.add.at(result, (faces.axis, cells), density)
        boundary = (
            (raster.cut, op.cut_outflow @ values - op.cut_inflow),
            (raster.wall, op.wall_fixed + op.wall_rate @ values),
        )
        for faces, outward in boundary:
            np.add.at(result, (faces.axis, faces.cell), faces.sign * outward / faces.area)
        # every cell has two faces along each axis (on the axis r = 0 one of zero
        # area and zero flux), so the mean of the two is half the sum
        components = [raster.to_grid(component / 2) for component in result]
        if not isinstance(self.grid, CartesianGrid):  # (r, z, φ) on CylindricalSymGrid
            components.append(np.zeros(self.grid.shape))
        return VectorField(self.grid, np.stack(components), label="vesicle flux")

    def balance(self, state: ScalarField) -> dict:
        """The vesicle budget of `state` (vesicles/s and vesicles; per µm of depth in 2-D).

        Returns:
            dict with ``inflow`` and ``outflow`` at the shank cut, ``secretion``
            through the dome (``secretion_clear_zone`` the part that leaves
            from clear-zone cells), ``delivered`` and ``retrieved`` (flux across the
            front into and out of the clear zone), ``rate_of_content`` (d/dt
            of the content, from the operator), ``residual`` (inflow − outflow −
            secretion − rate_of_content, zero to round-off), ``content`` and
            ``clear_zone_content`` (vesicles).
        """
        op, raster = self._operator, self.raster
        values = self._domain_values(state)
        inflow = float(op.cut_inflow.sum())
        outflow = float((op.cut_outflow @ values).sum())
        through_wall = op.wall_fixed + op.wall_rate @ values
        secretion = float(through_wall.sum())
        rate_of_content = float(raster.cell_volume @ (op.matrix @ values + op.source))
        clear = raster.to_domain(self.regions["clear_zone"])
        faces = raster.interior
        crossing = clear[faces.cell] != clear[faces.neighbor]
        into_clear = (op.interior_flux @ values) * np.where(clear[faces.neighbor], 1.0, -1.0)
        into_clear = into_clear[crossing]
        return {
            "inflow": inflow,
            "outflow": outflow,
            "secretion": secretion,
            "secretion_clear_zone": float(through_wall[clear[raster.wall.cell]].sum()),
            "delivered": float(into_clear[into_clear > 0].sum()),
            "retrieved": float(-into_clear[into_clear < 0].sum()),
            "rate_of_content": rate_of_content,
            "residual": inflow - outflow - secretion - rate_of_content,
            "content": float(raster.cell_volume @ values),
            "clear_zone_content": float(raster.cell_volume[clear] @ values[clear]),
        }

    def total_secretion_capacity(self) -> float:
        """∫ R dA / V_ves over the dome, the secretion of the continuous wall (vesicles/s).

        On the Cartesian grid the line integral over both halves of the meridian
        (per µm of depth); on the axisymmetric one the surface integral.
        """
        if isinstance(self.grid, CartesianGrid):
            total = 2 * integrate.simpson(self.deposition_rate, x=self.wall.s)
        else:
            total = self.wall.integrate(self.deposition_rate)
        return total / self.params.vesicle_volume


def _bernoulli(x):
    """B(x) = x / (eˣ − 1), with B(0) = 1 (the Scharfetter–Gummel weight)."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-6
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        value = x / np.expm1(x)
    return np.where(small, 1 - x / 2, np.where(x > 700, 0.0, value))


def _scatter(cells, face_matrix, count):
    """Sum the rows of a face matrix into the rows of their cells."""
    gather = sparse.csr_matrix(
        (np.ones(len(cells)), (cells, np.arange(len(cells)))), shape=(count, len(cells))
    )
    return gather @ face_matrix


@numba.njit(cache=True)
def _csr_rate(indptr, columns, values, source, cells, state, out):
    """out[cells[k]] = Σ A[k, ·] state + source[k], a CSR product on grid indices.

    `columns` are the grid indices of the matrix's columns, `cells` those of its rows.
    """
    for row in range(len(indptr) - 1):
        total = source[row]
        for pos in range(indptr[row], indptr[row + 1]):
            total += values[pos] * state[columns[pos]]
        out[cells[row]] = total


def build_vesicle_model(
    *,
    geometry: str = "cartesian",
    spacing: float | None = None,
    scenario: str = "normal",
    wall: WallShape | None = None,
    orientation: str | Callable | None = None,
    **parameters,
) -> VesicleTransportPDE:
    """Build the vesicle transport model of the default tube (or of a given wall).

    Args:
        geometry: ``"cartesian"`` (the paper's 2-D section) or ``"axisymmetric"``.
        spacing: Grid spacing in µm (default: the parameters', 0.2).
        scenario: ``"normal"``; ``"arrest"`` (growth arrest, SI Fig. 2: R = 0,
            the front does not advance, delivery and retrieval kept); or
            ``"no-secretion"`` (exocytosis blocked, streaming kept). In this
            reconstruction the tip frame carries no bulk flow, so both
            perturbations set R = 0 and give the same transport.
        wall: The dome's shape (default: :func:`~pollenpde.wall.solve_wall_shape`).
        orientation: Θ(|x|) in the fringe band: ``"linear"``, ``"sigmoid"``, or
            a callable of the distance from the axis in µm (e.g. Θ̄(x) of an
            actin run scaled to the half-width L).
        **parameters: Fields of :class:`VesicleParameters`.
    """
    check_choice("geometry", geometry, GEOMETRIES)
    check_choice("scenario", scenario, SCENARIOS)
    if spacing is not None:
        parameters["spacing"] = spacing
    if isinstance(orientation, str):
        parameters["orientation"] = orientation
    params = VesicleParameters(**parameters)
    wall = solve_wall_shape() if wall is None else wall
    half_width = TubeGeometry.fringe_half_width(wall, params.fringe_distance)
    theta = orientation_profile(
        orientation if callable(orientation) else params.orientation, half_width
    )
    front = fringe_front(theta, half_width, capillary_length=params.capillary_length)
    tube = TubeGeometry(
        wall,
        front,
        fringe_distance=params.fringe_distance,
        band_width=params.band_width,
        shank_length=params.shank_length,
    )
    raster = tube.rasterize(tube.make_grid(geometry, params.spacing))
    if scenario == "normal":
        deposition = wall.calibrated_deposition_rate(params.mean_fusion_rate / 60)
    else:
        deposition = np.zeros_like(wall.s)
    return VesicleTransportPDE(tube, raster, theta, params, deposition, scenario)


def pattern_difference(model_a, state_a, model_b, state_b) -> dict:
    """How much two vesicle patterns on the same grid differ.

    Returns:
        dict with ``density_l2``, the relative L2 difference of the densities
        normalised by their domain means, and ``flux_angle``, the |J|-weighted
        mean angle between the two flux fields (rad).
    """
    if model_a.grid != model_b.grid:
        raise ValueError("the two patterns must live on the same grid")
    mask = model_a.domain_mask & model_b.domain_mask
    volume = np.broadcast_to(model_a.grid.cell_volumes, mask.shape)[mask]
    a, b = state_a.data[mask], state_b.data[mask]
    a = a / np.average(a, weights=volume)
    b = b / np.average(b, weights=volume)
    density_l2 = math.sqrt(np.sum(volume * (a - b) ** 2) / np.sum(volume * a**2))
    ja = model_a.flux(state_a).data[:, mask]
    jb = model_b.flux(state_b).data[:, mask]
    norm_a, norm_b = np.hypot(*ja), np.hypot(*jb)
    cosine = np.sum(ja * jb, axis=0) / np.maximum(norm_a * norm_b, 1e-300)
    angle = np.arccos(np.clip(cosine, -1, 1))
    weight = volume * norm_a
    return {
        "density_l2": float(density_l2),
        "flux_angle": float(np.sum(weight * angle) / np.sum(weight)),
    }


def simulate_vesicles(
    model, t_end=30000.0, trackers=(), *, tolerance=1e-9, progress=True, start=None, dt=None
):
    """Step the density towards the steady state with py-pde.

    Explicit Euler with :meth:`VesicleTransportPDE.stable_time_step` (or `dt`)
    on the numba backend, from a tube filled at ρ_s (or from `start` = (t, state) of
    a resumed run). A HealthTracker stops the run if the density turns NaN or
    negative. Stops at `t_end` or when py-pde's SteadyStateTracker finds the
    state steady (|dρ/dt| ≤ tolerance (1 + ρ) everywhere, per second). The
    default tube reaches that after about 3400 s (2-D) or 17 000 s (3-D).

    Returns:
        (final state, info) with the seconds spent compiling and stepping, the
        number of steps and the final time.
    """
    from pde.trackers import SteadyStateTracker

    from .trackers import HealthTracker

    check_positive("t_end", t_end)
    stable = model.stable_time_step()
    dt = stable if dt is None else check_positive("dt", dt)
    t_start, state = (0.0, model.initial_state()) if start is None else start
    steady = SteadyStateTracker(interrupts=t_end / 500, atol=tolerance, rtol=tolerance)
    health = HealthTracker(t_end / 500, dt=dt, stable_dt=stable)
    trackers = [health, *trackers, steady] + (["progress"] if progress else [])
    final = model.solve(
        state,
        t_range=(t_start, t_end),
        dt=dt,
        solver="euler",
        adaptive=False,
        backend="numba",
        tracker=trackers,
    )
    controller = model.diagnostics["controller"]
    info = {
        "compilation": float(controller["profiler"].get("compilation", 0.0)),
        "stepping": float(controller["profiler"]["solver"]),
        "steps": int(model.diagnostics["solver"]["steps"]),
        "t_final": float(controller["t_final"]),
    }
    return final, info
