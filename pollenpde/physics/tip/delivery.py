r"""What the transport delivers to a dome (part 5): the steady crowded transport in
the 3-D tube with the fusion law J·n = k(s) ρ, and the deposition it builds,

.. math::
    R(s) = V_{ves}\, k(s)\, \rho_w(s), \qquad
    v_g = \frac{\int R\, dA}{2\pi a \tau}.

ρ_w(s) is the density of the cells behind the dome's wall faces, averaged with
a Gaussian kernel one cell wide, so that R(s) is smooth and the map continuous
in the shape between the grid's cells.

Units: µm, s; ρ in vesicles/µm³; R in µm/s; k in µm/s.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pde.fields.base import FieldBase

from ..tube import TubeGeometry
from ..vesicles import JAMMED, VesicleParameters, VesicleTransportPDE, build_vesicle_model
from ..wall import WallShape
from ..wall.deposition import NoTipError
from .parameters import TipParameters

#: The tip's capillary length is at most this part of the front's half-width L, so
#: that the fringe exists for the narrow domes the iteration may visit ([R] choice).
CAPILLARY_FRACTION = 0.5
#: Width of the kernel that averages the wall faces' densities into ρ_w(s), in cells.
KERNEL_CELLS = 1.0


@dataclass(frozen=True)
class WallDelivery:
    """What the transport delivers to one dome.

    Attributes:
        model: The vesicle model on the dome.
        state: Its steady state (ρ, or bound and free cargo: ``model.density`` is ρ;
            vesicles/µm³).
        face_arc_length: s of each dome face (µm).
        face_density: ρ of the cell behind each dome face (vesicles/µm³).
        face_flux: Vesicles/s fusing through each dome face.
        density: ρ_w(s) averaged over the faces (vesicles/µm³), a callable of s (µm).
        fusion_velocity: k(s) (µm/s), a callable of s.
        capillary_length: The L_c the fringe used (µm).
        wall_end: The arc length (µm) to which ρ_w(s) and R(s) are known: the dome's S,
            or, on the whole wall, the shank's cut.
    """

    model: VesicleTransportPDE
    state: FieldBase
    face_arc_length: np.ndarray
    face_density: np.ndarray
    face_flux: np.ndarray
    density: Callable
    fusion_velocity: Callable
    capillary_length: float
    wall_end: float

    @property
    def wall(self) -> WallShape:
        """The dome."""
        return self.model.wall

    def deposition(self, s) -> np.ndarray:
        """R(s) = V_ves k(s) ρ_w(s) in µm/s."""
        volume = self.model.params.vesicle_volume
        return volume * self.fusion_velocity(s) * self.density(s)

    def growth_rate(self, thickness: float) -> float:
        """v_g = ∫ R dA / (2π a τ) in µm/s over the continuous dome."""
        total = self.wall.integrate(self.deposition(self.wall.s))
        return total / (2 * math.pi * self.wall.radius * thickness)


def tip_transport(vesicles: VesicleParameters) -> VesicleParameters:
    """The transport of the tip: `vesicles` in the 3-D tube with the fusion law, steady.

    Raises:
        ValueError: for the linear model (the tip needs crowding).
    """
    if vesicles.max_volume_fraction is None:
        raise ValueError("the tip needs the crowded transport: set [vesicles] max_volume_fraction")
    return dataclasses.replace(
        vesicles, geometry="axisymmetric", secretion="fusion", scenario="normal", time_run=False
    )


def transport_on(wall: WallShape, vesicles: VesicleParameters) -> VesicleParameters:
    """The tip's transport on `wall`: its capillary length at most
    :data:`CAPILLARY_FRACTION` of the front's half-width there."""
    half_width = TubeGeometry.fringe_half_width(wall, vesicles.fringe_distance)
    capillary = min(vesicles.capillary_length, CAPILLARY_FRACTION * half_width)
    return dataclasses.replace(vesicles, capillary_length=capillary)


def deliver(
    wall: WallShape, vesicles: VesicleParameters, tip: TipParameters,
    zone_end: float | None = None, growth_rate: float | None = None,
    near: WallDelivery | None = None,
) -> WallDelivery:  # fmt: skip
    """The steady transport of the tip's vesicles to `wall` and its fusion flux.

    Args:
        wall: The dome (its shank follows).
        vesicles: The tip's transport.
        tip: The fusion zone.
        zone_end: Under the wall's mechanics, the end S_z (µm) of the uniform zone: the
            zone and ρ_w then live on the whole wall, shank included
            (:meth:`~pollenpde.physics.vesicles.fusion.FusionZone.velocity`). None: on
            the dome only.
        growth_rate: v_g in µm/s at which a computed flow's wall moves in the tip frame
            (None: the SI's 7 µm/min).
        near: The delivery to a nearby dome (the loop's last, or part 6's for the tip in
            time), whose steady state starts this one's solve (the same steady state, to
            the solve's tolerance, in fewer steps).

    Raises:
        ~pollenpde.physics.wall.deposition.NoTipError: if the dome outgrows the modelled
            tube, or the tube jams (a volume fraction ≥ JAMMED × packing).
    """
    room = vesicles.shank_length - vesicles.band_width
    if wall.length >= room:
        raise NoTipError(
            f"no closure: the iteration lengthened the dome to {wall.length:.3g} µm, and the "
            f"fringe band (band_width = {vesicles.band_width} µm) behind it no longer fits in "
            f"the modelled tube (shank_length = {vesicles.shank_length} µm leaves {room:.3g} µm "
            f"for the dome); no tip of radius {wall.radius:.3g} µm closes with this fusion "
            f"zone (it is too narrow or too far from the pole for the radius)",
            reason="no closure",
        )
    params = transport_on(wall, vesicles)
    capillary = params.capillary_length
    whole = zone_end is not None
    zone, end_of_zone = tip.zone, (wall.arc_length if zone_end is None else zone_end)

    def fusion(s):
        return zone.velocity(s, end_of_zone, whole)

    model = build_vesicle_model(params, wall=wall, fusion=fusion, growth_rate=growth_rate)
    state = model.steady_state(near=None if near is None else (near.model, near.state))
    values = model.domain_values(state)
    cargo = model.total(values)  # (both populations, where the cargo is bound and free)
    packing = params.max_volume_fraction or math.inf  # (the tip's transport is crowded)
    if cargo.max() * params.vesicle_volume >= JAMMED * packing:
        raise NoTipError(
            f"the transport is jammed on this dome: the volume fraction reaches "
            f"{cargo.max() * params.vesicle_volume:.3g}, the packing limit is "
            f"{params.max_volume_fraction}",
            reason="jammed",
        )
    raster = model.raster
    used = np.ones(len(raster.wall), dtype=bool) if whole else raster.on_dome
    faces = raster.wall
    # per unit length of the meridian (ν·n A / 2π r), so that the pole, where the faces'
    # areas vanish, weighs as much as the shoulder
    weight = raster.wall_projection[used] * faces.area[used] / np.abs(faces.lateral[used])
    s_faces = raster.wall_arc_length[used]
    rho_faces = cargo[faces.cell[used]]
    end = float(s_faces.max()) if whole else wall.arc_length
    density = _smoothed_density(s_faces, rho_faces, weight, KERNEL_CELLS * params.spacing, end)
    return WallDelivery(
        model=model,
        state=state,
        face_arc_length=s_faces,
        face_density=rho_faces,
        face_flux=model.transport.wall_flux(values)[used],
        density=density,
        fusion_velocity=fusion,
        capillary_length=capillary,
        wall_end=end,
    )


def _smoothed_density(s, rho, weight, width, arc_length) -> Callable:
    """ρ_w(s): the faces' densities averaged with a Gaussian kernel of `width` (µm).

    Nadaraya–Watson weights w_f exp(−(s − s_f)²/(2 width²)), with the faces mirrored at
    the pole so that ρ_w is even there; continuous in s and in the faces' data. It is
    evaluated every quarter width on [0, S] and interpolated linearly in between.
    """
    centres = np.concatenate([s, -s])
    weights = np.concatenate([weight, weight])
    values = np.concatenate([rho, rho])
    nodes = np.linspace(0.0, arc_length, int(np.ceil(4 * arc_length / width)) + 1)
    distance = ((nodes.reshape(-1, 1) - centres) / width) ** 2
    kernel = np.exp(-0.5 * (distance - distance.min(axis=1, keepdims=True))) * weights
    smoothed = kernel @ values / kernel.sum(axis=1)

    def density(points):
        return np.interp(points, nodes, smoothed)

    return density
