"""The parameters of the vesicle transport (part 4), as one section ``[vesicles]``."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ...core.parameters import parameter, positive, validate
from ...numerics.finite_volume import ADVECTION_SCHEMES
from ..constants import (
    CAPILLARY_LENGTH,
    MEAN_FUSION_RATE,
    PACKING_LIMIT,
    VESICLE_VOLUME,
)
from ..fringe import ORIENTATIONS
from ..streaming.forcing import BUNDLE_LAYOUTS, BundleLayout
from ..tube import GEOMETRIES
from ..wall.shape import DEFAULT_RADIUS

#: Scenarios of the SI: normal growth, growth arrest, secretion blocked.
SCENARIOS = ("normal", "arrest", "no-secretion")


#: Secretion at the dome: J·n = R(s)/V_ves, k ρ with k = R(s)/(V_ves ρ_s), or k(s) ρ with
#: k(s) of a fusion zone (:mod:`~pollenpde.physics.vesicles.fusion`, the tip of part 5).
SECRETION_LAWS = ("prescribed", "first-order", "fusion")


#: The vesicles' velocity: motors along the filaments (today's field), or the
#: cytoplasm's Stokes flow driven by them (:mod:`~pollenpde.physics.streaming`).
FLOWS = ("prescribed", "computed")
#: How the tube's lengths follow its radius: scaled with it from the SI's, or as given.
SIZE_SCALINGS = ("radius", "none")
#: The lengths that ``size_scaling = "radius"`` scales by a / :data:`DEFAULT_RADIUS`:
#: the geometry of the tube, the fringe and the bundles, and the grid and the mesh
#: that resolve them.
SCALED_LENGTHS = (
    "shank_length", "fringe_distance", "band_width", "capillary_length", "smoothing",
    "core_radius", "shank_smoothing", "cortex_width", "mesh_size", "spacing",
)  # fmt: skip

#: Backward streaming speed in µm/s measured by volumetric STICS in Camellia pollen
#: tubes (Mahmood & Wiseman 2026, arXiv 2603.27484): the computed flow's calibration.
STICS_BACKWARD_SPEED = 3.0


#: The cargo: one population on the vesicles' velocity (part 4, part 7), or bound to the
#: actin and free in the cytoplasm (part 9, :mod:`~pollenpde.physics.vesicles.cargo`).
BINDINGS = ("none", "actin")
#: k_on and k_off in 1/s: co-localisations of myosin XIa and vesicles last a few seconds
#: and half of myosin XIa is vesicle-bound at the tip (Bibeau et al. 2020, J Cell Sci
#: 133:jcs234682, moss caulonemata): k_off = 0.5 1/s, and k_on = k_off for a bound half.
BINDING_RATES = (0.5, 0.5)

#: Time stepping of the vesicle time run.
TIME_STEPPING = ("implicit", "explicit")


#: Where the dome secretes: as the wall needs (R(s) of part 1), or mirrored to the shoulder.
SECRETION_PROFILES = ("wall", "shoulder")


@dataclass(frozen=True)
class GeometryCalibration:
    """The supply, backward speed and diffusivity of one geometry, and how they were found.

    Attributes:
        inflow_density: ρ_s in vesicles/µm³.
        backward_speed: v_b in µm/s.
        diffusivity: D in µm²/s.
        spacing: The grid spacing (µm) of the calibration.
        how: What was chosen and what was calibrated, to which target.
    """

    inflow_density: float
    backward_speed: float
    diffusivity: float
    spacing: float
    how: str


#: The calibrated ρ_s, v_b and D of each geometry: ρ_s from
#: :func:`pollenpde.runs.observations.calibrate_vesicles` (delivered = 10 × secretion)
#: with the other parameters at their defaults (docs/model.md, part 4; a slow test
#: recalibrates both).
CALIBRATIONS = {
    "cartesian": GeometryCalibration(
        59.50, 0.8, 0.25, 0.2,
        "v_b = v_f and D = 0.25 µm²/s (choices); ρ_s calibrated to delivered = 10 × "
        "secretion (φ_s = 0.155)",
    ),
    "axisymmetric": GeometryCalibration(
        27.59, 3.0, 0.5, 0.2,
        "v_b = 3 µm/s, the backward speed of volumetric STICS (at 0.8 µm/s the tube jams "
        "at every supply); D = 0.5 µm²/s, the top of the SI's range (at 0.25 the resolved "
        "tube reaches 10 × only 3 % below packing and jams 20 % above that supply); ρ_s "
        "calibrated to delivered = 10 × secretion",
    ),
}  # fmt: skip


@dataclass(frozen=True)
class VesicleParameters:
    """Parameters of the vesicle transport (part 4); see :mod:`pollenpde.core.parameters`.

    All are reconstructed [R] choices unless their source says otherwise
    (docs/model.md, part 4).
    """

    diffusivity: float | None = parameter(
        None,
        "Vesicle diffusivity D (none: the geometry's value, 0.25 in 2-D, 0.5 in 3-D; "
        "Stokes–Einstein in water: about 3 for r = 85 nm)",
        unit="µm²/s",
        source="[R] per geometry, CALIBRATIONS (range 0.1–0.5)",
        low=0.0,
        low_open=True,
        high=10.0,
    )
    forward_speed: float = positive(
        0.8,
        "Myosin speed v_f along forward-pointing filaments (cortex)",
        unit="µm/s",
        source="[R] choice (range 0.5–1; STICS: 0.1–1 forward)",
    )
    backward_speed: float | None = parameter(
        None,
        "Myosin speed v_b along backward-pointing filaments (axial core; none: the "
        "geometry's calibrated value, 0.8 in 2-D, 3 in 3-D)",
        unit="µm/s",
        source="[R] per geometry, CALIBRATIONS (STICS: up to about 3 backward; myosin XI: "
        "at most 7)",
        low=0.0,
        low_open=True,
    )
    inflow_density: float | None = parameter(
        None,
        "Density ρ_s of vesicles arriving at the shank cut (none: the geometry's "
        "calibrated value, 59.50 in 2-D, 27.59 in 3-D)",
        unit="vesicles/µm³",
        source="calibrated per geometry: delivered = 10 × secretion (CALIBRATIONS)",
        low=0.0,
        low_open=True,
    )
    vesicle_volume: float = positive(
        VESICLE_VOLUME, "Volume V_ves of one vesicle", unit="µm³", source="SI"
    )
    mean_fusion_rate_per_min: float = parameter(
        MEAN_FUSION_RATE,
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
    core_radius: float | None = parameter(
        None,
        "Radius of the axial core whose bundles point backward (none: half the tube radius)",
        unit="µm",
        source="[R] choice",
        low=0.0,
        low_open=True,
    )
    shank_smoothing: float = positive(
        0.5,
        "δ_s, width of the switch between the axial and the cortical bundle",
        unit="µm",
        source="[R] choice",
    )
    flow: str = parameter(
        "prescribed",
        "The vesicles' velocity: the motors' field along the filaments, or the "
        "cytoplasm's Stokes flow that the motors drive along the bundles",
        source="prescribed: [R] choice; computed: docs/model.md, part 7",
        choices=FLOWS,
    )
    bundles: str = parameter(
        "cortex+core",
        "Shank bundles of the computed flow: cortical (forward) and central (backward), "
        "or cortical alone with a pressure-driven return",
        source="[R] choice (Lovy-Wheeler et al. 2005: cortical and central bundles)",
        choices=BUNDLE_LAYOUTS,
    )
    cortex_width: float | None = parameter(
        None,
        "Width w_c of the cortical bundles' layer at the wall (computed flow; none: "
        "the tube radius less core_radius)",
        unit="µm",
        source="[R] choice",
        low=0.0,
        low_open=True,
    )
    binding: str = parameter(
        "none",
        "The cargo: one population on the vesicles' velocity, or bound to the actin (on "
        "the motors' field) and free in the cytoplasm (on the flow), exchanging at k_on "
        "where the filaments are and k_off",
        source="docs/model.md, part 9",
        choices=BINDINGS,
    )
    binding_rate: float = parameter(
        BINDING_RATES[0],
        "k_on, the free cargo's binding rate where the filaments are (none in the clear zone)",
        unit="1/s",
        source="[R] k_on = k_off: half of myosin XIa vesicle-bound (Bibeau et al. 2020)",
        low=0.0,
    )
    unbinding_rate: float = parameter(
        BINDING_RATES[1],
        "k_off, the bound cargo's unbinding rate",
        unit="1/s",
        source="myosin XIa–vesicle co-localisations of a few seconds (Bibeau et al. 2020)",
        low=0.0,
    )
    streaming_speed: float = positive(
        STICS_BACKWARD_SPEED,
        "Fastest backward speed max(−u_z) of the computed flow, to which f₀/μ is calibrated",
        unit="µm/s",
        source="volumetric STICS, Camellia (Mahmood & Wiseman 2026)",
    )
    mesh_size: float = positive(
        0.4,
        "Edge length of the computed flow's Taylor–Hood triangles",
        unit="µm",
        source="choice: the corridor and f₀/μ change by < 2e-4 from 0.4 to 0.2 µm "
        "(docs/model.md, part 7)",
    )
    spacing: float = positive(0.2, "Grid spacing", unit="µm", source="choice")
    max_volume_fraction: float | None = parameter(
        PACKING_LIMIT,
        "Packing limit φ_max of the exclusion flux ρ(1 − ρ V_ves/φ_max) v (none: the linear model)",
        source="random close packing of hard spheres",
        low=0.0,
        low_open=True,
        high=1.0,
    )
    secretion_profile: str = parameter(
        "wall",
        "Where the dome secretes: R(s) of the wall, or the same total mirrored to "
        "peak at the shoulder",
        source="SI (wall); shoulder: a test of the SI's claim",
        choices=SECRETION_PROFILES,
    )
    secretion: str = parameter(
        "prescribed",
        "Secretion law at the dome (fusion: k(s) of the [tip] fusion zone)",
        source="SI (first-order, fusion: [R])",
        choices=SECRETION_LAWS,
    )
    advection: str = parameter(
        "hybrid",
        "Advective face fluxes: central where the cell Péclet number is at most 2, "
        "upwinded just enough to stay monotone above (pollenpde.numerics.finite_volume)",
        source="choice: upwind's numerical diffusion ∣v∣h/2 exceeds D in the 3-D tube at "
        "0.2 µm (docs/model.md, part 4); exponential: Scharfetter–Gummel",
        choices=ADVECTION_SCHEMES,
    )
    size_scaling: str = parameter(
        "radius",
        "How the tube's lengths follow its radius a: 'radius', each length here given for "
        "the SI's a = 5.65 µm and scaled by a/5.65 (the shank, the fringe's distance and "
        "band, the capillary length, the switches, the core and the cortex, the grid and "
        "the mesh); 'none', each in µm as given",
        source="choice: the fringe starts 1–5 µm behind tubes of 2–10 µm radius (Lovy-"
        "Wheeler et al. 2005); a tube in units of its radius keeps its grid and its cost",
        choices=SIZE_SCALINGS,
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
    time_run: bool = parameter(
        True,
        "Step the density in time too (the job's check against the steady solve)",
        source="choice; sweeps of steady states can turn it off",
    )
    time_stepping: str = parameter(
        "implicit",
        "Time stepping of the time run: backward Euler with adaptive steps (the sparse "
        "Jacobian), or explicit Euler at time_step_fraction × the stability limit",
        source="choice: at 0.2 µm implicit reaches the steady state in 1.7 s (2-D) and 1.1 s "
        "(3-D), explicit in 2.8–3.2 s and 1.9–2.1 s",
        choices=TIME_STEPPING,
    )
    time_step_fraction: float = parameter(
        0.9, "Time step of the explicit time run as a fraction of the explicit-Euler "
        "stability limit (the implicit run chooses its own steps)", source="choice",
        low=0.0, low_open=True, high=1.0,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)
        if self.interval > self.t_end:
            raise ValueError(
                f"interval must not exceed t_end = {self.t_end} s, got {self.interval} s"
            )
        if self.binding == "actin":
            self._check_binding()
        if self.inflow_volume_fraction >= (self.max_volume_fraction or math.inf):
            raise ValueError(
                f"inflow_density = {self.supply} vesicles/µm³ is a volume fraction "
                f"{self.inflow_volume_fraction:.3g}, at or above max_volume_fraction = "
                f"{self.max_volume_fraction}"
            )

    def _check_binding(self) -> None:
        """Refuse bound and free cargo that cannot exist or cannot be run."""
        if self.binding_rate + self.unbinding_rate <= 0:
            raise ValueError("binding_rate and unbinding_rate cannot both be 0: no cargo exchanges")
        if self.max_volume_fraction is None:
            raise ValueError("bound and free cargo exclude each other: set max_volume_fraction")
        if self.time_stepping != "implicit":
            raise ValueError("bound and free cargo step in time implicitly: set "
                             "time_stepping = 'implicit'")  # fmt: skip

    @property
    def bound_share(self) -> float:
        """k_on/(k_on + k_off): the bound part of the cargo at equilibrium where the
        filaments are (the shank's, where the supply enters)."""
        return self.binding_rate / (self.binding_rate + self.unbinding_rate)

    def calibrated(self) -> VesicleParameters:
        """These parameters with the geometry's calibrated ρ_s, v_b and D
        (:data:`CALIBRATIONS`) wherever they are None; a model is built from these."""
        calibration = CALIBRATIONS[self.geometry]
        return replace(
            self,
            inflow_density=self.supply,
            backward_speed=_given(self.backward_speed, calibration.backward_speed),
            diffusivity=_given(self.diffusivity, calibration.diffusivity),
        )

    def at_radius(self, radius: float) -> VesicleParameters:
        """These parameters in a tube of `radius` a (µm): under ``size_scaling =
        "radius"`` each of :data:`SCALED_LENGTHS` × a/5.65 µm, and ``size_scaling``
        then ``"none"`` (so that they are scaled once); as they are otherwise."""
        if self.size_scaling == "none":
            return self
        scale = radius / DEFAULT_RADIUS  # (1 for the SI's tube: the lengths as given)
        lengths = {key: getattr(self, key) * scale for key in SCALED_LENGTHS
                   if getattr(self, key) is not None}  # fmt: skip
        return replace(self, size_scaling="none", **lengths)

    def bundle_layout(self, radius: float) -> BundleLayout:
        """The computed flow's bundles in a tube of `radius` a (µm): r_c defaults to
        a/2 and w_c to a − r_c."""
        core = radius / 2 if self.core_radius is None else self.core_radius
        cortex = radius - core if self.cortex_width is None else self.cortex_width
        return BundleLayout(self.bundles, core, cortex, self.smoothing, self.shank_smoothing)

    @property
    def supply(self) -> float:
        """ρ_s in vesicles/µm³: ``inflow_density``, or the geometry's calibrated value."""
        return _given(self.inflow_density, CALIBRATIONS[self.geometry].inflow_density)

    @property
    def inflow_volume_fraction(self) -> float:
        """φ_s = ρ_s V_ves of the supply."""
        return self.supply * self.vesicle_volume

    @property
    def capacity(self) -> float:
        """ρ_max = φ_max / V_ves in vesicles/µm³ (inf for the linear model)."""
        if self.max_volume_fraction is None:
            return math.inf
        return self.max_volume_fraction / self.vesicle_volume

    @property
    def mean_fusion_rate(self) -> float:
        """R̄ in µm/s."""
        return self.mean_fusion_rate_per_min / 60


def _given(value, calibrated):
    """`value`, or the `calibrated` one if it is None."""
    return calibrated if value is None else value
