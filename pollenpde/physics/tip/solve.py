r"""The self-consistent tip (part 5): the fixed point of
:class:`~pollenpde.physics.tip.step.ShapeStep`, accelerated by Anderson mixing
(:func:`~pollenpde.numerics.fixed_point.anderson`), the change of a step being
max ∣Δr∣, ∣Δz∣ / a over u (:func:`solve_tip`), and what to change when it does not
converge (:func:`convergence_advice`).

Units: µm, s.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ...numerics.fixed_point import anderson
from ..vesicles import VesicleParameters
from ..wall import WallParameters, WallShape
from ..wall.mechanical_shape import MechanicalShape
from .delivery import WallDelivery, tip_transport
from .parameters import TipParameters
from .step import ShapeStep, TipNotConverged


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
        ~pollenpde.physics.tip.step.TipNotConverged: if `tip.max_iterations` run out, or
            the mechanics' shots fail (a solver failure).
    """
    reference = wall.make_shape() if reference is None else reference
    step = ShapeStep(wall, tip_transport(vesicles), tip, reference)
    tip = step.tip
    result = anderson(
        step, step.encode(reference), tolerance=tip.tolerance,
        max_iterations=tip.max_iterations, memory=tip.memory, mixing=tip.mixing,
        change=step.change, on_step=on_step,
    )  # fmt: skip
    if not result.converged:
        raise TipNotConverged(
            f"the tip's fixed point did not converge in {result.iterations} transport solves "
            f"(last change {result.changes[-1]:.3g} a, [tip] tolerance = {tip.tolerance:g}): "
            f"{convergence_advice(result.changes, tip)}"
        )
    shape = step.decode(result.x)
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
