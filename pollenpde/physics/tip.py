r"""The self-consistent tip (part 5): the wall grows where the vesicles fuse.

The paper prescribes the dome's secretion from the wall's need. Here the loop
is closed: a dome of radius a (the shank exists behind the tip) sets the tube
and its fringe; the crowded vesicle transport, with the fusion law
J·n = k(s) ρ of a fusion zone (:mod:`~pollenpde.physics.vesicles.fusion`),
reaches a steady state; the fusion flux builds the wall at

.. math::
    R(s) = V_{ves}\, k(s)\, \rho_w(s), \qquad
    v_g = \frac{\int R\, dA}{2\pi a \tau},

and R(s) builds a dome: with ``[tip] wall = "orthogonal"`` the dome that needs exactly
R(s) (:func:`~pollenpde.physics.wall.shape_from_deposition`), rescaled to the radius
a; with ``"mechanics"`` (the default, part 6) the tip that the wall's mechanics builds
from R(s) on the whole wall (:mod:`~pollenpde.physics.tip_mechanics`), its radius
predicted or held, and v_g = W(∞) from the wall's mass. The fixed point of

    dome → tube → steady transport → ρ_w(s) → R(s) → dome

is a tip that builds itself, growing at the v_g its own delivery sustains.
The iterate is the tangent angle φ(u) on u = s/S (and a/a₀ when the radius is
predicted, :class:`ShapeStep`); the map is accelerated by Anderson mixing
(:func:`~pollenpde.numerics.fixed_point.anderson`), and the change of a step is
max ∣Δr∣, ∣Δz∣ / a over u.

ρ_w(s) is the density of the cells behind the dome's wall faces, averaged with
a Gaussian kernel one cell wide, so that R(s) is smooth and the map continuous
in the shape between the grid's cells.

Under the orthogonal step the mechanics follows from the fixed point: the flow
coupling the wall must have, ν = (1 − κs/κθ)/2, and the extensibility Φ(s) of SI
eq. 3 (:class:`WallLawWarning` where ν leaves [0, ½]).

Units: µm, s; ρ in vesicles/µm³; R in µm/s; k in µm/s.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pde import ScalarField
from scipy import integrate

from ..core.parameters import with_defaults
from ..numerics.fixed_point import anderson
from .constants import GROWTH_RATE_PER_MIN
from .geometry import TubeGeometry
from .tip_mechanics import held_radius_shape, mechanical_shape, mechanics_summary
from .tip_parameters import TipParameters
from .vesicles import (
    JAMMED,
    VesicleParameters,
    VesicleTransportPDE,
    build_vesicle_model,
)
from .wall import WallParameters, WallShape
from .wall.deposition import SUBSTEPS, NoTipError, check_convex_apex, close_dome
from .wall.mechanics import MechanicalShape, MechanicsNotConverged
from .wall.outline import MeasuredShape, distances_from_curve

#: The tip's capillary length is at most this part of the front's half-width L, so
#: that the fringe exists for the narrow domes the iteration may visit ([R] choice).
CAPILLARY_FRACTION = 0.5
#: Width of the kernel that averages the wall faces' densities into ρ_w(s), in cells.
KERNEL_CELLS = 1.0
#: Least k(s)/k₀ a fusion zone must reach somewhere on the starting dome
#: (:func:`check_zone_on_dome`): a Gaussian 5.3 widths off the dome.
ZONE_REACH = 1e-6


class TipNotConverged(RuntimeError):
    """The fixed point of the tip was not reached (a solver failure, not a tip that
    does not exist)."""


@dataclass(frozen=True)
class WallDelivery:
    """What the transport delivers to one dome.

    Attributes:
        model: The vesicle model on the dome.
        state: Its steady density (vesicles/µm³).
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
    state: ScalarField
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


def dome_of_angles(phi: np.ndarray, radius: float) -> WallShape:
    """The dome of radius a whose tangent angle is φ(u) on equidistant u = s/S ∈ [0, 1]."""
    u = np.linspace(0.0, 1.0, len(phi))
    r = integrate.cumulative_simpson(np.cos(phi), x=u, initial=0.0)
    z = -integrate.cumulative_simpson(np.sin(phi), x=u, initial=0.0)
    length = radius / r[-1]  # S in µm
    kappa_s = np.gradient(phi, u) / length
    kappa_theta = np.empty_like(u)
    kappa_theta[1:] = np.sin(phi[1:]) / (r[1:] * length)
    kappa_theta[0] = kappa_s[0]
    with np.errstate(divide="ignore", invalid="ignore"):  # ν is undefined where κθ = 0
        nu = 0.5 * (1 - kappa_s / kappa_theta)
    return WallShape(
        s=u * length, phi=np.asarray(phi, dtype=float), r=r * length, z=z * length,
        kappa_s=kappa_s, kappa_theta=kappa_theta, nu=nu, iterations=0, solver_residual=0.0,
    )  # fmt: skip


#: The ``[vesicles]`` keys the tip does not read: it runs the steady 3-D tube with the
#: fusion law (geometry, secretion, scenario and time_run are set, these take their
#: defaults), so that its run definition holds only what it reads.
UNREAD_VESICLE_KEYS = (
    "secretion_profile", "mean_fusion_rate_per_min", "t_end", "interval", "time_stepping",
    "time_step_fraction",
)  # fmt: skip
#: The ``[wall]`` keys the tip does not read: its growth rate is a prediction; with a
#: measured start the dome's radius, ν and solver are the outline's too.
UNREAD_WALL_KEYS = ("growth_rate_per_min",)
MEASURED_WALL_KEYS = ("radius", "nu", "method", "num_points")


def tip_transport(vesicles: VesicleParameters) -> VesicleParameters:
    """The transport of the tip: `vesicles` in the 3-D tube with the fusion law, steady, the
    keys it does not read (:data:`UNREAD_VESICLE_KEYS`) at their defaults.

    Raises:
        ValueError: for the linear model (the tip needs crowding).
    """
    if vesicles.max_volume_fraction is None:
        raise ValueError("the tip needs the crowded transport: set [vesicles] max_volume_fraction")
    return dataclasses.replace(
        with_defaults(vesicles, UNREAD_VESICLE_KEYS), geometry="axisymmetric",
        secretion="fusion", scenario="normal", time_run=False,
    )  # fmt: skip


def tip_wall(wall: WallParameters, measured: bool) -> WallParameters:
    """`wall` with the keys the tip does not read at their defaults (:data:`UNREAD_WALL_KEYS`,
    and :data:`MEASURED_WALL_KEYS` if the start is a `measured` dome)."""
    return with_defaults(wall, UNREAD_WALL_KEYS + (MEASURED_WALL_KEYS if measured else ()))


def transport_on(wall: WallShape, vesicles: VesicleParameters) -> VesicleParameters:
    """The tip's transport on `wall`: its capillary length at most
    :data:`CAPILLARY_FRACTION` of the front's half-width there."""
    half_width = TubeGeometry.fringe_half_width(wall, vesicles.fringe_distance)
    capillary = min(vesicles.capillary_length, CAPILLARY_FRACTION * half_width)
    return dataclasses.replace(vesicles, capillary_length=capillary)


def deliver(
    wall: WallShape, vesicles: VesicleParameters, tip: TipParameters,
    zone_end: float | None = None,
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
            f"zone (it is too narrow or too far from the pole for the radius)"
        )
    params = transport_on(wall, vesicles)
    capillary = params.capillary_length
    whole = zone_end is not None
    zone, end_of_zone = tip.zone, (wall.arc_length if zone_end is None else zone_end)

    def fusion(s):
        return zone.velocity(s, end_of_zone, whole)

    model = build_vesicle_model(params, wall=wall, fusion=fusion)
    state = model.steady_state()
    values = model.raster.to_domain(state.data)
    packing = params.max_volume_fraction or math.inf  # (the tip's transport is crowded)
    if values.max() * params.vesicle_volume >= JAMMED * packing:
        raise NoTipError(
            f"the transport is jammed on this dome: the volume fraction reaches "
            f"{values.max() * params.vesicle_volume:.3g}, the packing limit is "
            f"{params.max_volume_fraction}"
        )
    raster = model.raster
    used = np.ones(len(raster.wall), dtype=bool) if whole else raster.on_dome
    faces = raster.wall
    # per unit length of the meridian (ν·n A / 2π r), so that the pole, where the faces'
    # areas vanish, weighs as much as the shoulder
    weight = raster.wall_projection[used] * faces.area[used] / np.abs(faces.lateral[used])
    s_faces = raster.wall_arc_length[used]
    rho_faces = values[faces.cell[used]]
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


def grown_dome(delivery: WallDelivery, radius: float) -> WallShape:
    """The dome that the delivery's R(s) builds on [0, S], rescaled to the radius a."""
    wall = delivery.wall
    s = np.linspace(0.0, wall.arc_length, SUBSTEPS * (len(wall.s) - 1) + 1)
    rate = delivery.deposition(s)
    check_convex_apex(rate)
    try:
        dome = close_dome(s, rate)
    except RuntimeError as err:  # Newton's method failed: the solver, not the tip
        raise TipNotConverged(str(err)) from err
    return dome_of_angles(dome.shape(growth_rate=1.0, thickness=1.0).phi, radius)


def shape_change(a: WallShape, b: WallShape) -> float:
    """max ∣Δr∣, ∣Δz∣ / a between two domes of one radius, at equal u = s/S."""
    return float(max(np.abs(a.r - b.r).max(), np.abs(a.z - b.z).max()) / a.radius)


@dataclass(frozen=True)
class TipSolution:
    """The self-consistent tip (:func:`solve_tip`).

    Attributes:
        shape: The dome at the fixed point (µm).
        delivery: The transport's :class:`WallDelivery` to it.
        growth_rate: v_g in µm/s: ∫R dA / (2π a τ) (orthogonal), W(∞) (mechanics).
        thickness: τ in µm (the shank's τ∞ under the mechanics, predicted by the fresh law).
        reference: The start, the SI's dome of ``[wall]`` or a measured one.
        changes: The change of shape of each step (/ a).
        converged: Whether the last change is below the tolerance.
        mechanics: The wall's mechanics at the fixed point (part 6), or None under the
            orthogonal step.
        radius_mode: ``"held"`` (the start's a) or ``"predicted"`` (by the mechanics).
    """

    shape: WallShape
    delivery: WallDelivery
    growth_rate: float
    thickness: float
    reference: WallShape
    changes: list
    converged: bool
    mechanics: MechanicalShape | None = None
    radius_mode: str = "held"

    @property
    def iterations(self) -> int:
        """Transport solves of the fixed point."""
        return len(self.changes)


def sized_tip(tip: TipParameters, vesicles: VesicleParameters, radius: float) -> TipParameters:
    """`tip` in a tube of `radius` (µm): its zone's lengths follow the radius where the
    transport's do (``[vesicles] size_scaling = "radius"``; w_Φ does not: the held radius
    solves for it, and a predicted one follows from it)."""
    return tip.at_radius(radius) if vesicles.size_scaling == "radius" else tip


def check_zone_on_dome(tip: TipParameters, dome: WallShape) -> None:
    """Refuse a fusion zone whose k(s) nowhere on `dome` reaches :data:`ZONE_REACH` of
    its peak k₀: no vesicle would fuse, and no wall would grow.

    Raises:
        ValueError: naming the zone's position and width.
    """
    zone = tip.zone
    if zone.velocity(dome.s, dome.arc_length).max() < ZONE_REACH * zone.fusion_rate:
        raise ValueError(
            f"fusion_position = {zone.fusion_position:g} µm with fusion_width = "
            f"{zone.fusion_width:g} µm puts the {zone.fusion_zone} off the dome (its arc "
            f"length S = {dome.arc_length:.3g} µm): no vesicle fuses on it; put the zone on "
            f"the dome (fusion_position < S) or widen it"
        )


class ShapeStep:
    """The map of the fixed point: an iterate → its dome → the steady transport → the
    dome that the delivered R(s) builds → that dome's iterate.

    The iterate is φ(u) on u = s/S, and, when the mechanics predicts the radius, a/a₀
    after it (a₀ the start's). The orthogonal step rescales the grown dome to a₀; the
    mechanics builds it on the whole wall (:mod:`~pollenpde.physics.tip_mechanics`),
    the uniform zone ending at the start's S, with a predicted or a held radius. The
    transport's and the zone's lengths follow the start's radius, once
    (:meth:`~pollenpde.physics.vesicles.VesicleParameters.at_radius`, :func:`sized_tip`).
    """

    def __init__(self, wall: WallParameters, transport, tip: TipParameters, start: WallShape):
        # the transport's and the zone's lengths follow the start's radius, once
        tip = sized_tip(tip, transport, start.radius)
        self.wall, self.transport, self.tip = wall, transport.at_radius(start.radius), tip
        self.radius, self.points = start.radius, len(start.s)
        measured = isinstance(start, MeasuredShape)  # (its radius is held under "auto")
        self.predicted = tip.mechanical and tip.radius_mode(measured) == "predicted"
        self.zone_end = start.arc_length if tip.mechanical else None
        # the last held solve's w_Φ or Φ₁, the start of the next one
        self.held_input: float | None = None

    def iterate(self, dome: WallShape) -> np.ndarray:
        """The iterate of `dome`."""
        u = np.linspace(0.0, 1.0, self.points)
        phi = np.interp(u, dome.s / dome.arc_length, dome.phi)
        return np.append(phi, dome.radius / self.radius) if self.predicted else phi

    def dome(self, x: np.ndarray) -> WallShape:
        """The dome of the iterate `x` (an accelerated iterate may leave [0, π/2]; its
        dome may not)."""
        phi = np.clip(x[: self.points], 0.0, 0.5 * np.pi)
        return dome_of_angles(phi, self.radius * x[-1] if self.predicted else self.radius)

    def build(self, dome: WallShape) -> tuple[WallDelivery, WallShape, MechanicalShape | None]:
        """(the transport's delivery to `dome`, the dome it builds, its mechanics)."""
        delivery = deliver(dome, self.transport, self.tip, self.zone_end)
        if not self.tip.mechanical:
            return delivery, grown_dome(delivery, self.radius), None
        pressure, thickness = self.wall.pressure, self.wall.thickness
        try:
            if self.predicted:
                built = mechanical_shape(delivery, self.tip, pressure, thickness)
            else:
                built, self.held_input = held_radius_shape(
                    delivery, self.tip, pressure, thickness, self.radius, self.held_input
                )
        except MechanicsNotConverged as err:  # the solver, not the tip
            raise TipNotConverged(f"{err}: {mechanics_advice(self.tip)}") from err
        return delivery, self.dome(self.iterate(built)), built

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.iterate(self.build(self.dome(x))[1])

    def change(self, x: np.ndarray, image: np.ndarray) -> float:
        """max ∣Δr∣, ∣Δz∣ / a between the domes of `x` and its `image` at equal u."""
        return shape_change(self.dome(x), self.dome(image))


def solve_tip(
    wall: WallParameters,
    vesicles: VesicleParameters,
    tip: TipParameters,
    on_step: Callable[[int, float], None] | None = None,
    reference: WallShape | None = None,
) -> TipSolution:
    """The fixed point dome → transport → R(s) → dome (module docstring).

    Args:
        wall: The SI's dome (its radius a, its ν for the start), the turgor p and τ.
        vesicles: The transport (run in the 3-D tube with the fusion law, crowded).
        tip: The fusion zone, the wall that builds the shape, and the solver.
        on_step: Called with (iteration, change) after each transport solve.
        reference: The start and the dome the tip is compared with (default: the SI's
            dome of `wall`; e.g. a measured outline's, whose radius is then the held one).
            The transport's and the zone's lengths follow its radius once
            (:meth:`~pollenpde.physics.vesicles.VesicleParameters.at_radius`,
            :func:`sized_tip`), not each dome's on the way.

    Raises:
        ~pollenpde.physics.wall.deposition.NoTipError: if a dome on the way has no
            convex apex, no closure, or a jammed tube: the tip does not exist.
        TipNotConverged: if `tip.max_iterations` run out, or the mechanics' shots fail
            (a solver failure).
    """
    reference = wall.make_shape() if reference is None else reference
    step = ShapeStep(wall, tip_transport(vesicles), tip, reference)
    tip = step.tip
    result = anderson(
        step, step.iterate(reference), tolerance=tip.tolerance,
        max_iterations=tip.max_iterations, memory=tip.memory, mixing=tip.mixing,
        change=step.change, on_step=on_step,
    )  # fmt: skip
    if not result.converged:
        raise TipNotConverged(
            f"the tip's fixed point did not converge in {result.iterations} transport solves "
            f"(last change {result.changes[-1]:.3g} a, [tip] tolerance = {tip.tolerance:g}): "
            f"{convergence_advice(result.changes, tip)}"
        )
    shape = step.dome(result.x)
    delivery, _, mechanics = step.build(shape)
    if mechanics is None:
        growth_rate, thickness = delivery.growth_rate(wall.thickness), wall.thickness
    else:  # (τ∞ is [wall]'s, or the fresh law's prediction)
        growth_rate, thickness = mechanics.growth_rate, mechanics.shank_thickness
    return TipSolution(
        shape=shape, delivery=delivery, growth_rate=growth_rate, thickness=thickness,
        reference=reference, changes=result.changes, converged=True, mechanics=mechanics,
        radius_mode="predicted" if step.predicted else "held",
    )  # fmt: skip


#: A change of shape (/ a) below which a loop that no longer shrinks it has reached the
#: round-off of its transport solve and dome closure (about 1e-11 a measured at 0.4 µm).
ROUND_OFF = 1e-9
#: Solves over which :func:`convergence_advice` measures how the change shrinks.
TREND_SOLVES = 5
#: Changes of shape (/ a) below which a loop that no longer shrinks them is stopped by
#: the jumps of its map: a cell of the rasterised tube that changes sides as the dome
#: moves changes R(s) by a step (measured: 2.7e-5 a at 0.4 µm, w_Φ = 5.5 µm).
JUMP_SIZE = 1e-3


def mechanics_advice(tip: TipParameters) -> str:
    """What would let the mechanics' shots build a tube where they failed: under the fresh
    law a narrower deposition (with the radius held, wider zones need Π₁ above what the
    shots solve), else a fluidity zone nearer the deposition's width (docs/model.md,
    part 6)."""
    if tip.fluidity == "fresh":
        return (
            "the fresh law holds the tube's radius only from a narrow deposition: set "
            "[tip] fusion_zone = 'apex' with fusion_width = 2 µm (docs/model.md, part 6)"
        )
    return (
        "the wall this fluidity builds from this deposition has no tube the shots reach: "
        "bring [tip] fluidity_width nearer the fusion zone's width, or use fluidity = 'zone'"
    )


def convergence_advice(changes: list, tip: TipParameters) -> str:
    """What would let a loop that ran out of solves converge, from its changes of shape:
    a higher tolerance if they stalled at round-off, more solves (or more mixing) if they
    were still shrinking, a higher tolerance or a finer grid if they stalled at the jumps
    of the map (below :data:`JUMP_SIZE`), less mixing (or more memory) if they oscillate
    or grow."""
    if len(changes) < 2:
        return (
            f"one solve shows no trend: raise [tip] max_iterations (it is "
            f"{tip.max_iterations}; the defaults converge in 4)"
        )
    recent = changes[-TREND_SOLVES:]
    factor = (recent[-1] / recent[0]) ** (1 / max(len(recent) - 1, 1)) if recent[0] else 1.0
    if factor < 0.9:
        advice = f"it was still shrinking, by {factor:.2g}× a solve: raise [tip] max_iterations"
        if tip.mixing < 0.5:
            advice += f", or raise mixing (β = {tip.mixing:g} moves each step little)"
        return advice
    if recent[-1] < ROUND_OFF:
        return (
            f"it stalled at {recent[-1]:.2g} a, the round-off of the transport and the "
            f"dome's closure: raise [tip] tolerance above it"
        )
    if max(recent) < JUMP_SIZE:
        return (
            f"it does not shrink below {min(recent):.2g}–{max(recent):.2g} a: the map jumps "
            f"there (the rasterised tube gains or loses a cell as the dome moves), so on "
            f"this grid the fixed point is resolved to about that: raise [tip] tolerance "
            f"above it, or refine [vesicles] spacing"
        )
    if tip.mixing > 0.1:
        return "it does not shrink (it oscillates or grows): lower [tip] mixing or raise memory"
    return "it does not shrink (it oscillates or grows): raise [tip] memory"


def meridian_distance(a: WallShape, b: WallShape) -> float:
    """The largest distance of either meridian from the other, each continued by its
    shank down to the deeper dome's end, in units of a (a symmetric Hausdorff distance)."""
    depth = max(a.length, b.length)

    def outline(shape):
        return np.column_stack(
            [np.append(shape.r, shape.radius), np.append(shape.z, -depth - shape.radius)]
        )

    first, second = outline(a), outline(b)
    largest = max(
        distances_from_curve(first, second).max(), distances_from_curve(second, first).max()
    )
    return float(largest / a.radius)


def deposition_mismatch(solution: TipSolution) -> float:
    """max over s of ∣∫₀ˢ r R_delivered ds − τ v_g r sin φ∣ / (τ v_g a): how far the
    deposition the transport delivers is from the one the dome needs (mass balance
    across each parallel circle, the well-conditioned form of R = τ v_g cos φ (κs + κθ))."""
    shape = solution.shape
    delivered = integrate.cumulative_simpson(
        shape.r * solution.delivery.deposition(shape.s), x=shape.s, initial=0.0
    )
    need = solution.thickness * solution.growth_rate
    return float(
        np.max(np.abs(delivered - need * shape.r * np.sin(shape.phi))) / (need * shape.radius)
    )


class WallLawWarning(UserWarning):
    """A tip that no wall of part 1 builds: under the orthogonal step its flow coupling
    ν = (1 − κs/κθ)/2 leaves [0, ½] (its extensibility Φ is undefined there); under the
    mechanics a strain rate falls below 0 or the thickness to 0."""


def tip_summary(solution: TipSolution, reference_name: str = "the SI's dome") -> tuple[dict, dict]:
    """The numbers of the self-consistent tip beside its reference dome (the start;
    `reference_name` names it), with units.

    Under the orthogonal step, warns (:class:`WallLawWarning`) when the ν the tip
    needs leaves [0, ½]; under the mechanics, adds the wall's numbers
    (:func:`~pollenpde.physics.tip_mechanics.mechanics_summary`).

    Returns:
        (values, units); the keys ending in ``_si`` are the reference dome's.
    """
    shape, reference, delivery = solution.shape, solution.reference, solution.delivery
    mechanics = solution.mechanics
    built = shape if mechanics is None else mechanics  # the meridian the wall builds
    radius = built.radius
    s = np.linspace(0.0, delivery.wall_end, len(shape.s) if mechanics is None else 4001)
    r = np.interp(s, built.s, built.r, right=radius)  # (the shank beyond the dome)
    deposition = delivery.deposition(s)

    def on_wall(values):  # ∫ values dA over the wall that R(s) covers, µm² × unit
        return float(integrate.simpson(2 * np.pi * r * values, x=s))

    total = on_wall(deposition)
    held = solution.radius_mode == "held"
    values = {
        "wall": "orthogonal" if mechanics is None else "mechanics",
        "radius": radius,
        "radius_si": reference.radius,
        "growth_rate_per_min": solution.growth_rate * 60,
        "growth_rate_si_per_min": GROWTH_RATE_PER_MIN,
        "thickness_times_growth_rate": solution.thickness * solution.growth_rate * 60,
        "dome_length_over_radius": built.length / radius,
        "dome_length_over_radius_si": reference.length / reference.radius,
        "apex_curvature_times_radius": float(built.kappa_s[0] * radius),
        "apex_curvature_times_radius_si": float(reference.kappa_s[0] * reference.radius),
        "distance_from_si_shape": meridian_distance(shape, reference),
        "fusion_weighted_position": on_wall(s * deposition) / total,
        "fusion_weighted_position_over_arc_length": (
            on_wall(s * deposition) / total / built.arc_length
        ),
        "fixed_point_residual": solution.changes[-1],
        "iterations": solution.iterations,
        "fusion_faces_over_wall": float(
            delivery.face_flux.sum() * delivery.model.params.vesicle_volume / total
        ),
        "capillary_length": delivery.capillary_length,
        "max_volume_fraction": float(
            delivery.state.data.max() * delivery.model.params.vesicle_volume
        ),
        "reference_dome": reference_name,
        "flow": delivery.model.params.flow,
    }
    units = {
        "wall": "what builds the shape: the wall's mechanics or orthogonal growth",
        "flow": "the vesicles' velocity: prescribed (motors) or computed (Stokes)",
        "radius": f"µm (a, {'held: the reference dome' if held else 'predicted'})",
        "radius_si": "µm (a of the reference dome)",
        "growth_rate_per_min": "µm/min (v_g, predicted: ∫R dA / (2π a τ∞), or by k)",
        "growth_rate_si_per_min": "µm/min (the SI's pollen tube)",
        "thickness_times_growth_rate": "µm²/min (τ∞ v_g, independent of τ∞)",
        "dome_length_over_radius": "dome length / a (mechanics: to 1 − r/a = 1e-4)",
        "dome_length_over_radius_si": "dome length / a of the reference dome",
        "apex_curvature_times_radius": "κ₀ a",
        "apex_curvature_times_radius_si": "κ₀ a of the reference dome",
        "distance_from_si_shape": "largest distance from the reference dome's meridian / a",
        "fusion_weighted_position": "µm (∫ s R dA / ∫ R dA)",
        "fusion_weighted_position_over_arc_length": "of the dome's S",
        "fixed_point_residual": "max |Δr|, |Δz| / a of the last step",
        "iterations": "transport solves",
        "fusion_faces_over_wall": "fusion through the grid's faces / ∫ R dA of the wall",
        "capillary_length": f"µm (L_c, at most {CAPILLARY_FRACTION} × the front's half-width)",
        "max_volume_fraction": "largest ρ V_ves in the tube",
        "reference_dome": "the start, beside which the tip is set",
    }
    if mechanics is None:
        values["deposition_mismatch"] = deposition_mismatch(solution)
        values["nu_range"] = _orthogonal_nu_range(shape)
        units["deposition_mismatch"] = "max_s |∫ r R ds − τ v_g r sin φ| / (τ v_g a)"
        units["nu_range"] = "min, max of ν = (1 − κs/κθ)/2 the wall must have"
    else:
        if not mechanics.physical:
            warnings.warn(
                f"the wall the mechanics builds is not a wall of part 1: a strain rate "
                f"reaches {mechanics.both_strain_rates.min():.3g} 1/s (below 0, compression) "
                f"or the thickness 0; its numbers describe that wall, not a growing one",
                WallLawWarning, stacklevel=2,
            )  # fmt: skip
        more, more_units = mechanics_summary(mechanics, reference, solution.radius_mode)
        values.update(more)
        units.update(more_units)
    return values, units


def _orthogonal_nu_range(shape: WallShape) -> list[float]:
    """[min, max] of the ν = (1 − κs/κθ)/2 that an orthogonally grown `shape` needs;
    warns (:class:`WallLawWarning`) where it leaves [0, ½]."""
    low, high = float(np.min(shape.nu)), float(np.max(shape.nu))
    if low < -1e-6 or high > 0.5 + 1e-6:
        warnings.warn(
            f"the flow coupling this tip needs, ν = (1 − κs/κθ)/2, reaches [{low:.3g}, "
            f"{high:.3g}], outside [0, 1/2] (where R(s) ends steeply, κs diverges): no "
            f"Lockhart wall (SI eq. 3) builds this dome, and Φ(s) is undefined there",
            WallLawWarning, stacklevel=3,
        )  # fmt: skip
    return [low, high]
