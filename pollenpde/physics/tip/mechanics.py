r"""The self-consistent tip's shape step under the wall's mechanics (part 6).

The transport's fusion flux is a deposition R(s) = V_ves k(s) ρ_w(s) on the whole
wall, from the pole down the shank; :func:`~pollenpde.physics.wall.shape_from_mechanics`
turns it into the tip that the wall's mechanics builds, its radius a predicted
(:func:`mechanical_shape`), or held at a given a by solving for the width w_Φ of the
fluidity zone Φ = Φ₀ exp(−s²/(2 w_Φ²)), or for the fresh law's Φ₁
(:func:`held_radius_shape`; the fresh law's predicted radius is an unstable fixed
point of the loop, docs/model.md part 6).

With the zone's fluidity a ≈ 1.37 w_Φ for the default dome zone, so a is as much a
prediction as w_Φ is a measurement; the held mode says which w_Φ a tube needs.

Units: µm, s, MPa; R in µm/s.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..wall.deposition import NoTipError, check_convex_apex
from ..wall.mechanical_shape import MechanicalShape
from ..wall.mechanics import (
    MechanicsNotConverged,
    NoTubeError,
    shape_from_mechanics,
)
from .delivery import WallDelivery
from .parameters import TipParameters

#: Least k(s)/k₀ at the end of the modelled wall (the shank's cut) that still counts
#: as a zone ending on the wall: the mechanics takes R = 0 beyond it.
ZONE_END_REACH = 1e-6
#: Most shape solves of one held-radius solve.
RADIUS_SOLVES = 20


def wall_deposition(delivery: WallDelivery, tip: TipParameters) -> tuple[Callable, float]:
    """(R(s) in µm/s, a callable of s in µm; its end in µm) of `delivery` on the whole
    modelled wall, from the pole to the shank's cut, checked on samples every quarter of
    the grid's spacing. The mechanics takes the callable itself: R sampled there and
    interpolated linearly put the fresh law's tip off by 0.95 % in a and 1.9 % in v_g
    (its apex reads the interpolant's kink at the pole; the secretion law's by 3e-9).

    Raises:
        ~pollenpde.physics.wall.deposition.NoTipError: if the zone still fuses at the
            cut (k > :data:`ZONE_END_REACH` k₀ there): the tube is too short to hold it;
            or if R(0) is too small for a convex apex.
    """
    end = delivery.wall_end
    if delivery.fusion_velocity(np.array([end]))[0] > ZONE_END_REACH * tip.fusion_rate:
        raise NoTipError(
            f"the fusion zone still fuses at the modelled tube's cut, {end:.3g} µm of arc "
            f"from the pole: lengthen [vesicles] shank_length, or narrow the zone "
            f"(fusion_width, fusion_position)",
            reason="zone at the cut",
        )
    s = np.linspace(0.0, end, math.ceil(end / (0.25 * delivery.model.params.spacing)) + 1)
    check_convex_apex(delivery.deposition(s))
    return delivery.deposition, end


def _law_input(tip: TipParameters) -> float | None:
    """The ``[tip]`` value of the extensibility law's input
    (:attr:`~pollenpde.physics.tip.parameters.TipParameters.law_input`): w_Φ (zone), Φ₁
    (fresh), or None (Φ ∝ R)."""
    return None if tip.law_input is None else getattr(tip, tip.law_input)


def _solve(profile, tip: TipParameters, pressure: float, thickness: float, value):
    """shape_from_mechanics of the (R(s), end) `profile` with the tip's ν and extensibility law
    (w_Φ = `value`, or None for Φ ∝ R; or the fresh law's Φ₁ = `value` and k), its
    failures as the loop's."""
    if tip.extensibility_law == "fresh":
        law = dict(law="fresh", fluidity=value, hardening_rate=tip.hardening_rate)
    else:
        law = dict(thickness=thickness, fluidity_width=value)
    try:
        deposition, end = profile
        return shape_from_mechanics(deposition, arc_length=end, pressure=pressure,
                                    nu=tip.flow_coupling, **law)  # fmt: skip
    except NoTubeError as err:  # (its message says why there is no tube)
        raise NoTipError(str(err), reason=err.reason) from err


def mechanical_shape(
    delivery: WallDelivery, tip: TipParameters, pressure: float, thickness: float
) -> MechanicalShape:
    """The tip that the mechanics builds from `delivery`'s R(s), its radius predicted.

    Args:
        delivery: The transport's :class:`~pollenpde.physics.tip.delivery.WallDelivery` on the
            whole wall.
        tip: The fluidity law (w_Φ; or the fresh law's Φ₁ and k) and ν.
        pressure: Turgor p in MPa.
        thickness: The shank's thickness τ∞ in µm, which sets v_g (the fresh law
            predicts both).

    Raises:
        ~pollenpde.physics.wall.deposition.NoTipError: if the deposition closes into no tube.
        ~pollenpde.physics.wall.mechanics.MechanicsNotConverged: if the shots fail.
    """
    profile = wall_deposition(delivery, tip)
    return _solve(profile, tip, pressure, thickness, _law_input(tip))


#: Under each input a held radius solves for (a key of ``[tip]``,
#: :attr:`~pollenpde.physics.tip.parameters.TipParameters.law_input`): the first guess
#: of d ln a / d ln(it), and the relative error of a at which the solve stops. a ∝ w_Φ
#: when the fluidity zone sets the tube, smoothly; under the fresh law a falls as Φ₁
#: grows (a Gaussian's a/w: 14.7, 5.41, 3.07 at Π₁ = 0.5, 1.4, 3), and its far end moves
#: by grid steps, each moving a by about 1e-6.
HELD_INPUTS = {
    "fluidity_width": (1.0, 1e-9),
    "fresh_fluidity": (-1.0, 1e-6),
}


def held_radius_shape(
    delivery: WallDelivery, tip: TipParameters, pressure: float, thickness: float, radius: float,
    start: float | None = None,
) -> tuple[MechanicalShape, float]:  # fmt: skip
    """The mechanical tip of the radius `radius` (µm) from `delivery`'s R(s), and the
    input that gives it: the width w_Φ of the fluidity zone (µm), or the fresh law's Φ₁
    (1/(MPa s)) (:data:`HELD_INPUTS`), solved by the secant method on ln a against the
    input's logarithm from `start` (default: the ``[tip]`` value), to the law's
    tolerance.

    Raises:
        ~pollenpde.physics.wall.mechanics.MechanicsNotConverged: if no input gives the
            radius in :data:`RADIUS_SOLVES` shape solves.
    """
    profile = wall_deposition(delivery, tip)
    key = tip.law_input
    assert key is not None  # (TipParameters refuses a held radius that has no input)
    guess, tolerance = HELD_INPUTS[key]
    value = float(getattr(tip, key) if start is None else start)
    shape = _solve(profile, tip, pressure, thickness, value)
    before = None
    for _ in range(RADIUS_SOLVES):
        miss = math.log(shape.radius / radius)
        if abs(miss) < tolerance:
            return shape, value
        slope = guess
        if before is not None:
            secant = (miss - before[1]) / (math.log(value) - before[0])
            slope = secant if secant * guess > 0 else slope
        before = (math.log(value), miss)
        value = math.exp(math.log(value) - miss / slope)
        shape = _solve(profile, tip, pressure, thickness, value)
    raise MechanicsNotConverged(
        f"no {key} gives the held radius a = {radius:.4g} µm in {RADIUS_SOLVES} shape "
        f"solves (the last, {key} = {value:.4g}, gave a = {shape.radius:.4g} µm)"
    )
