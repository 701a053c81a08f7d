r"""The map of the tip's fixed point (part 5): an iterate → its dome → the steady
transport → the deposition R(s) it delivers → the dome that R(s) builds → that dome's
iterate (:class:`ShapeStep`).

The iterate is the tangent angle φ(u) on u = s/S (and a/a₀ when the radius is
predicted). With ``[tip] shape_builder = "orthogonal"`` the dome is the one that needs exactly
R(s) (:func:`~pollenpde.physics.wall.deposition.close_dome`), rescaled to the radius
a; with ``"mechanics"`` it is the tip that the wall's mechanics builds from R(s) on
the whole wall (:mod:`~pollenpde.physics.tip.mechanics`).

Units: µm, s.
"""

from __future__ import annotations

import numpy as np
from scipy import integrate

from ...core.failures import Failure
from ..vesicles import VesicleParameters
from ..wall import WallParameters, WallShape
from ..wall.deposition import SUBSTEPS, check_convex_apex, close_dome
from ..wall.mechanical_shape import MechanicalShape
from ..wall.mechanics import MechanicsNotConverged
from ..wall.outline import MeasuredShape
from ..wall.shape import Meridian
from .delivery import WallDelivery, deliver
from .mechanics import held_radius_shape, mechanical_shape
from .parameters import TipParameters

#: Least k(s)/k₀ a fusion zone must reach somewhere on the starting dome
#: (:func:`check_zone_on_dome`): a Gaussian 5.3 widths off the dome.
ZONE_REACH = 1e-6


class TipNotConverged(Failure, RuntimeError):
    """The fixed point of the tip was not reached (a solver failure, not a tip that
    does not exist)."""

    reason = "did not converge"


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
    mechanics builds it on the whole wall (:mod:`~pollenpde.physics.tip.mechanics`),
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
        self.predicted = tip.mechanical and tip.resolve_radius_mode(measured) == "predicted"
        self.zone_end = start.arc_length if tip.mechanical else None
        # the last held solve's w_Φ or Φ₁, the start of the next one
        self.held_input: float | None = None
        # v_g (µm/s) at which a computed flow's wall moves: [wall]'s, then the last dome's
        self.wall_speed = wall.growth_rate
        # the last dome's delivery, whose steady transport starts the next one's solve
        self.last_delivery: WallDelivery | None = None

    def encode(self, dome: Meridian) -> np.ndarray:
        """The iterate of `dome` (its meridian: any tip's, the mechanics' included)."""
        u = np.linspace(0.0, 1.0, self.points)
        phi = np.interp(u, dome.s / dome.arc_length, dome.phi)
        return np.append(phi, dome.radius / self.radius) if self.predicted else phi

    def decode(self, x: np.ndarray) -> WallShape:
        """The dome of the iterate `x` (an accelerated iterate may leave [0, π/2]; its
        dome may not)."""
        phi = np.clip(x[: self.points], 0.0, 0.5 * np.pi)
        return dome_of_angles(phi, self.radius * x[-1] if self.predicted else self.radius)

    def build(self, dome: WallShape) -> tuple[WallDelivery, WallShape, MechanicalShape | None]:
        """(the transport's delivery to `dome`, the dome it builds, its mechanics).

        A computed flow's wall moves at the v_g of the dome built before (``wall_speed``;
        the first at [wall]'s): at the fixed point, at the tip's own v_g to the loop's
        tolerance."""
        delivery = deliver(dome, self.transport, self.tip, self.zone_end, self.wall_speed,
                           self.last_delivery)  # fmt: skip
        self.last_delivery = delivery
        if not self.tip.mechanical:
            self.wall_speed = delivery.growth_rate(self.wall.thickness)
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
            raise TipNotConverged(f"{err}: {mechanics_advice(self.tip)}", err.reason) from err
        self.wall_speed = built.growth_rate
        return delivery, self.decode(self.encode(built)), built

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return self.encode(self.build(self.decode(x))[1])

    def change(self, x: np.ndarray, image: np.ndarray) -> float:
        """max ∣Δr∣, ∣Δz∣ / a between the domes of `x` and its `image` at equal u."""
        return shape_change(self.decode(x), self.decode(image))


def mechanics_advice(tip: TipParameters) -> str:
    """What would let the mechanics' shots build a tube where they failed: under the fresh
    law a narrower deposition (with the radius held, wider zones need Π₁ above what the
    shots solve), else a fluidity zone nearer the deposition's width (docs/model.md,
    part 6)."""
    if tip.extensibility_law == "fresh":
        return (
            "the fresh law holds the tube's radius only from a narrow deposition: set "
            "[tip] fusion_zone = 'apex' with fusion_width = 2 µm (docs/model.md, part 6)"
        )
    return (
        "the wall this fluidity builds from this deposition has no tube the shots reach: "
        "bring [tip] fluidity_width nearer the fusion zone's width, or use "
        "fluidity_profile = 'zone'"
    )
