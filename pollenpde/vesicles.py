r"""Vesicle density over the tube interior (MODEL.md part 4, reconstructed).

The SI refers to the main text for this part; the model here is our
reconstruction, in the frame that moves with the tip. Myosin carries vesicles
along the actin filaments towards their barbed ends:

.. math::
    \partial_t \rho = -\nabla\cdot\mathbf J, \qquad
    \mathbf J = -D\nabla\rho + \rho\,\mathbf v, \qquad
    \mathbf v = v_m\,\chi\,(\operatorname{sign}(x)\cos\Theta, \sin\Theta)

with χ = 0 in the clear zone and 1 below the fringe front (smoothed over the
length δ). In the fringe band Θ = Θ(∣x∣) is the orientation profile of part 3
(linear SI eq. 22 by default); in the shank the filaments form axial bundles,
barbed ends backward near the axis and forward near the cortex:
v = (0, v_m tanh((∣x∣ − a/2)/δ_s)).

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
from scipy import integrate
from scipy.sparse import linalg as sparse_linalg

from .finite_volume import ADVECTION_SCHEMES, TransportOperator
from .fringe import CAPILLARY_LENGTH, ORIENTATIONS, fringe_front, orientation_profile
from .geometry import GEOMETRIES, Raster, TubeGeometry
from .parameters import parameter, positive, validate
from .wall import VESICLE_VOLUME, WallShape, mean_fusion_rate, solve_wall_shape

#: Scenarios of the SI: normal growth, growth arrest, secretion blocked.
SCENARIOS = ("normal", "arrest", "no-secretion")
#: The SI's mean net fusion rate N_V V_ves / S_A in µm/min.
SI_FUSION_RATE = mean_fusion_rate()
SECRETION_LAWS = ("prescribed", "first-order")


@dataclass(frozen=True)
class VesicleParameters:
    """Parameters of the vesicle transport (part 4); see :mod:`pollenpde.parameters`.

    All are reconstructed [R] choices unless their source says otherwise
    (docs/model.md, part 4).
    """

    diffusivity: float = positive(
        0.25, "Vesicle diffusivity D", unit="µm²/s", source="[R] choice (range 0.1–0.5)"
    )
    motor_speed: float = positive(
        0.8, "Myosin speed v_m", unit="µm/s", source="[R] choice (range 0.5–1)"
    )
    inflow_density: float = positive(
        20.0,
        "Density ρ_s of vesicles arriving at the shank cut",
        unit="vesicles/µm³",
        source="[R] choice; the linear pattern scales with ρ_s and R",
    )
    vesicle_volume: float = positive(
        VESICLE_VOLUME, "Volume V_ves of one vesicle", unit="µm³", source="SI"
    )
    mean_fusion_rate_per_min: float = parameter(
        SI_FUSION_RATE,
        "Dome average R̄ of the deposition rate",
        unit="µm/min",
        source="SI: N_V V_ves / S_A (computed)",
        low=0.0,
    )
    shank_length: float = positive(40.0, "ℓ, tip to shank cut", unit="µm", source="[R] choice")
    fringe_distance: float = positive(
        5.0,
        "d_F, where the front meets the wall behind the tip",
        unit="µm",
        source="[R] choice (Lovy-Wheeler et al. 2005: 1–5)",
    )
    band_width: float = positive(
        5.0, "W, vertical width of the fringe band", unit="µm", source="[R] choice"
    )
    orientation: str = parameter(
        "linear",
        "Filament orientation in the band (a measured Θ̄(x) is given as data)",
        source="SI eq. 22",
        choices=ORIENTATIONS,
    )
    capillary_length: float = positive(
        CAPILLARY_LENGTH, "L_c of the front's tail", unit="µm", source="SI"
    )
    smoothing: float = positive(
        0.5,
        "δ, width of the velocity switch at the front and between band and shank",
        unit="µm",
        source="[R] choice: about two cells, fixed in µm so refinement converges",
    )
    shank_smoothing: float = positive(
        0.5,
        "δ_s, width of the switch between the axial and the cortical bundle",
        unit="µm",
        source="[R] choice",
    )
    spacing: float = positive(0.2, "Grid spacing", unit="µm", source="choice")
    secretion: str = parameter(
        "prescribed",
        "Secretion law at the dome",
        source="SI (first-order: [R])",
        choices=SECRETION_LAWS,
    )
    advection: str = parameter(
        "upwind",
        "Advective face fluxes",
        source="choice (exponential: Scharfetter–Gummel)",
        choices=ADVECTION_SCHEMES,
    )
    geometry: str = parameter(
        "cartesian",
        "Cartesian 2-D section (per µm of depth) or the axisymmetric tube",
        source="the paper's 2-D section",
        choices=GEOMETRIES,
    )
    scenario: str = parameter(
        "normal",
        "Normal growth, growth arrest (SI Fig. 2) or blocked secretion",
        source="SI",
        choices=SCENARIOS,
    )
    t_end: float = positive(
        30000.0,
        "End of the time run",
        unit="s",
        source="choice: the 3-D tube is steady after about 17 000 s",
    )
    interval: float = positive(200.0, "Time between stored frames", unit="s", source="choice")
    time_step_fraction: float = parameter(
        0.9, "Time step as a fraction of the explicit-Euler stability limit", source="choice",
        low=0.0, low_open=True, high=1.0,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)
        if self.interval > self.t_end:
            raise ValueError(
                f"interval must not exceed t_end = {self.t_end} s, got {self.interval} s"
            )

    @property
    def mean_fusion_rate(self) -> float:
        """R̄ in µm/s."""
        return self.mean_fusion_rate_per_min / 60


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


class VesicleTransportPDE(PDEBase):
    r"""Advection–diffusion of vesicles in the tube interior (docs/model.md, part 4).

    .. math::
        \partial_t \rho = \nabla\cdot(D\nabla\rho - \rho\,\mathbf v)

    with the boundary fluxes of the module docstring, as a
    :class:`~pollenpde.finite_volume.TransportOperator` on the domain cells of
    a :class:`~pollenpde.geometry.Raster`. Use :func:`build_vesicle_model` to
    make one.

    Attributes:
        params: The :class:`VesicleParameters`.
        geometry: The :class:`~pollenpde.geometry.TubeGeometry`.
        raster: The rasterised tube; ``grid``, ``domain_mask`` and ``regions`` are its.
        operator: The assembled :class:`~pollenpde.finite_volume.TransportOperator`.
        velocity: The vesicle velocity at the cell centres, shape (2, ``*grid.shape``), µm/s.
    """

    explicit_time_dependence = False

    def __init__(self, params, geometry, raster: Raster, orientation, deposition_rate):
        """
        Args:
            params: The :class:`VesicleParameters` (their scenario included).
            geometry: The :class:`~pollenpde.geometry.TubeGeometry`.
            raster: The tube rasterised on the model's grid.
            orientation: Θ(∣x∣) in rad in the fringe band, ∣x∣ in µm.
            deposition_rate: R(s) in µm/s at the wall's arc lengths ``geometry.wall.s``.
        """
        super().__init__()
        self.params, self.geometry, self.raster = params, geometry, raster
        self.orientation, self.deposition_rate = orientation, deposition_rate
        lateral, axial = np.meshgrid(*self.grid.axes_coords, indexing="ij")
        self.velocity = np.stack(self._velocity(lateral, axial)) * self.domain_mask
        self.operator = TransportOperator.assemble(
            raster,
            self._face_velocity(raster.interior),
            self._face_velocity(raster.cut),
            diffusivity=params.diffusivity,
            advection=params.advection,
            inflow_density=params.inflow_density,
            wall_secretion=self._wall_secretion(),
            first_order=params.secretion == "first-order",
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

    def _face_velocity(self, faces) -> np.ndarray:
        """Velocity component along +axis at the face centres (µm/s)."""
        v = self._velocity(faces.lateral, faces.axial)
        return np.where(faces.axis == 0, v[0], v[1])

    def _wall_secretion(self) -> np.ndarray:
        """R(s) ν·n A / V_ves through each wall face: vesicles/s (at ρ_s if first order)."""
        raster, on_dome = self.raster, self.raster.on_dome
        rate = np.zeros(len(raster.wall))
        rate[on_dome] = (
            np.interp(raster.wall_arc_length[on_dome], self.wall.s, self.deposition_rate)
            * raster.wall_projection[on_dome]
            * raster.wall.area[on_dome]
            / self.params.vesicle_volume
        )
        return rate

    def _domain_values(self, state: ScalarField) -> np.ndarray:
        if state.grid != self.grid:
            raise ValueError("the state must live on the model's grid")
        return self.raster.to_domain(state.data)

    def evolution_rate(self, state: ScalarField, t: float = 0) -> ScalarField:  # type: ignore[override]
        """dρ/dt = A ρ + b in the domain cells, 0 outside (numpy)."""
        rate = self.operator.rate(self._domain_values(state))
        return ScalarField(self.grid, self.raster.to_grid(rate), label="evolution rate")

    def make_evolution_rate(self, state: ScalarField, backend):
        """Compiled dρ/dt = A ρ + b (a CSR product in numba) for py-pde's numba backend."""
        matrix = self.operator.matrix
        cells = np.flatnonzero(self.domain_mask.ravel())  # grid index of each domain cell
        indptr, values, source = matrix.indptr, matrix.data, self.operator.source
        columns = cells[matrix.indices]  # grid index of each matrix column
        shape = self.grid.shape

        def evolution_rate(state_data, t=0):
            out = np.zeros(shape)
            _csr_rate(indptr, columns, values, source, cells, state_data.ravel(), out.ravel())
            return out

        return evolution_rate

    def stable_time_step(self) -> float:
        """The explicit-Euler stability limit in s: 1 / (2D Σ 1/h² + Σ ∣v∣max / h)."""
        spacings = np.asarray(self.grid.discretization, dtype=float)
        speed = np.abs(self.velocity).reshape(2, -1).max(axis=1)
        return 1 / (2 * self.params.diffusivity * np.sum(spacings**-2) + np.sum(speed / spacings))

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
        op = self.operator
        values = sparse_linalg.spsolve(op.matrix.tocsc(), -op.source)
        lowest = values.min()
        if lowest < -1e-9 * max(abs(values).max(), 1e-300):
            raise ValueError(
                f"the prescribed secretion takes more vesicles than the supply brings: "
                f"the steady density would reach {lowest:.3g} vesicles/µm³. Raise "
                f"inflow_density (now {self.params.inflow_density}) or the diffusivity, "
                f"lower mean_fusion_rate_per_min, or use secretion='first-order'"
            )
        return ScalarField(self.grid, self.raster.to_grid(np.maximum(values, 0)), label="ρ")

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
    *, wall: WallShape | None = None, profile: Callable | None = None, **parameters
) -> VesicleTransportPDE:
    """Build the vesicle transport model of the default tube (or of a given wall).

    Args:
        wall: The dome's shape (default: :func:`~pollenpde.wall.solve_wall_shape`).
        profile: A measured Θ(∣x∣) in the fringe band, a callable of the
            distance from the axis in µm (e.g. Θ̄(x) of an actin run scaled to
            the half-width L), instead of the named ``parameters["orientation"]``.
        **parameters: Fields of :class:`VesicleParameters`, among them
            ``geometry`` (``"cartesian"``, the paper's 2-D section, or
            ``"axisymmetric"``) and ``scenario``: ``"normal"``; ``"arrest"``
            (growth arrest, SI Fig. 2: R = 0, the front does not advance,
            delivery and retrieval kept); or ``"no-secretion"`` (exocytosis
            blocked, streaming kept). In this reconstruction the tip frame
            carries no bulk flow, so both perturbations set R = 0 and give the
            same transport.
    """
    params = VesicleParameters(**parameters)
    wall = solve_wall_shape() if wall is None else wall
    half_width = TubeGeometry.fringe_half_width(wall, params.fringe_distance)
    theta = orientation_profile(params.orientation if profile is None else profile, half_width)
    front = fringe_front(theta, half_width, capillary_length=params.capillary_length)
    tube = TubeGeometry(
        wall,
        front,
        fringe_distance=params.fringe_distance,
        band_width=params.band_width,
        shank_length=params.shank_length,
    )
    raster = tube.rasterize(tube.make_grid(params.geometry, params.spacing))
    if params.scenario == "normal":
        deposition = wall.calibrated_deposition_rate(params.mean_fusion_rate)
    else:
        deposition = np.zeros_like(wall.s)
    return VesicleTransportPDE(params, tube, raster, theta, deposition)


# --- analysis ----------------------------------------------------------------


def flux(model: VesicleTransportPDE, state: ScalarField) -> VectorField:
    """Vesicle flux J = −D∇ρ + ρv at the cell centres (vesicles µm⁻² s⁻¹).

    Each component is the mean of the flux densities through the cell's two
    faces along that axis (boundary faces with their boundary flux).
    """
    op, raster = model.operator, model.raster
    values = model._domain_values(state)
    result = np.zeros((2, len(values)))
    faces = raster.interior
    density = (op.interior_flux @ values) / faces.area
    for cells in (faces.cell, faces.neighbor):
        np.add.at(result, (faces.axis, cells), density)
    boundary = (
        (raster.cut, op.cut_outflow @ values - op.cut_inflow),
        (raster.wall, op.wall_flux(values)),
    )
    for faces, outward in boundary:
        np.add.at(result, (faces.axis, faces.cell), faces.sign * outward / faces.area)
    # every cell has two faces along each axis (on the axis r = 0 one of zero
    # area and zero flux), so the mean of the two is half the sum
    components = [raster.to_grid(component / 2) for component in result]
    if not isinstance(model.grid, CartesianGrid):  # (r, z, φ) on CylindricalSymGrid
        components.append(np.zeros(model.grid.shape))
    return VectorField(model.grid, np.stack(components), label="vesicle flux")


def balance(model: VesicleTransportPDE, state: ScalarField) -> dict:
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
    op, raster = model.operator, model.raster
    values = model._domain_values(state)
    inflow = float(op.cut_inflow.sum())
    outflow = float((op.cut_outflow @ values).sum())
    through_wall = op.wall_flux(values)
    secretion = float(through_wall.sum())
    rate_of_content = float(raster.cell_volume @ op.rate(values))
    clear = raster.to_domain(model.regions["clear_zone"])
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


def pattern_difference(model_a, state_a, model_b, state_b) -> dict:
    """How much two vesicle patterns on the same grid differ.

    Returns:
        dict with ``density_l2``, the relative L2 difference of the densities
        normalised by their domain means, and ``flux_angle``, the ∣J∣-weighted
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
    ja = flux(model_a, state_a).data[:, mask]
    jb = flux(model_b, state_b).data[:, mask]
    norm_a, norm_b = np.hypot(*ja), np.hypot(*jb)
    cosine = np.sum(ja * jb, axis=0) / np.maximum(norm_a * norm_b, 1e-300)
    angle = np.arccos(np.clip(cosine, -1, 1))
    weight = volume * norm_a
    return {
        "density_l2": float(density_l2),
        "flux_angle": float(np.sum(weight * angle) / np.sum(weight)),
    }


def region_density(model: VesicleTransportPDE, state: ScalarField, region: str) -> float:
    """Volume-weighted mean density of a region (vesicles/µm³)."""
    volume = np.broadcast_to(model.grid.cell_volumes, model.grid.shape)
    mask = model.regions[region]
    return float(np.average(state.data[mask], weights=volume[mask]))


def transport_summary(model, steady, normal, arrest) -> tuple[dict, dict]:
    """The numbers of a steady vesicle pattern (main Fig. 4, SI Fig. 2), with units.

    Args:
        model, steady: The model and its steady state.
        normal, arrest: (model, steady state) of normal growth and of the
            perturbation, for the SI's comparison.

    Returns:
        (values, units)
    """
    budget = balance(model, steady)
    difference = pattern_difference(*normal, *arrest)
    values = dict(budget)
    values.update(
        scenario=model.scenario,
        delivered_over_secretion=budget["delivered"] / budget["secretion"]
        if budget["secretion"] > 0 else float("nan"),
        clear_zone_over_shank=region_density(model, steady, "clear_zone")
        / region_density(model, steady, "shank"),
        arrest_density_l2=difference["density_l2"],
        arrest_flux_angle=difference["flux_angle"],
        secretion_continuous=model.total_secretion_capacity(),
    )  # fmt: skip
    per = "per µm depth" if isinstance(model.grid, CartesianGrid) else "3-D"
    rates = ("inflow", "outflow", "secretion", "secretion_clear_zone", "delivered", "retrieved",
             "rate_of_content", "residual", "secretion_continuous")  # fmt: skip
    units = dict.fromkeys(rates, f"vesicles/s ({per})")
    units.update(
        content=f"vesicles ({per})", clear_zone_content=f"vesicles ({per})",
        clear_zone_over_shank="mean density ratio",
        arrest_density_l2="relative L2 of ρ/⟨ρ⟩, normal vs arrest",
        arrest_flux_angle="rad, |J|-weighted, normal vs arrest",
    )  # fmt: skip
    return values, units
