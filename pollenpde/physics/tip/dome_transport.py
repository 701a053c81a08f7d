r"""The deposition in time (part 8): the vesicle transport re-solved on the moving dome.

Part 6's deposition R(s) is the steady transport's fusion flux on its dome (part 5,
:func:`~pollenpde.physics.tip.delivery.deliver`). The transport relaxes in the seconds
that vesicles take to cross the tip at the motors' speed, faster than a pulse of growth
(minutes), so in time it is taken quasi-steady: at every record t_k of the run the
transport is solved on the dome of the state at t_k, and its R(s) holds until the next
record,

.. math::
    R(s, t) = R_k(s) = V_{ves}\, k(s)\, \rho_w(s; \text{dome}(t_k)), \qquad
    t_k \le t < t_{k+1}.

The dome is the meridian from the pole to part 6's dome length S (the nodes keep their
arc length from the pole), sampled as part 6's dome, of the radius r(S) it has then; the
transport, the fusion zone and the zone's end are part 6's
(:class:`~pollenpde.physics.tip.step.ShapeStep` of the same setting), and each solve
starts from part 6's steady transport (Newton's method from the first step, the dome in
time being near part 6's). R_k depends only on the state at t_k, so a run resumed from a
stored record re-solves the same R_k, and a stored run's records are evaluated under the
R that ran.

Units: µm, s; R in µm/s.
"""

from __future__ import annotations

import numpy as np

from ...numerics.fixed_point import anderson
from ..vesicles import VesicleParameters
from ..wall import WallParameters, WallShape
from .delivery import WallDelivery, deliver, tip_transport
from .dynamics import TipInTime
from .parameters import TipParameters
from .solve import TipSolution
from .step import ShapeStep, dome_of_angles

#: The coupled steady state's R(s) changes by less than this part of max R in a solve.
COUPLED_TOLERANCE = 1e-7
#: Most transport solves of the coupled steady state.
COUPLED_SOLVES = 40
#: The steps in φ (rad) of the transport's differences. The rasterised tube's R(s) jumps
#: as a cell changes sides, and a difference that straddles a jump reads it as a slope
#: (measured: one such column turned the default tip's slowest mode from −3.9e-4 to
#: −4.0e-3 1/s); of the three slopes of a column, the median (by its size) is taken.
DOME_STEPS = (1e-3, 1e-4, 1e-5)


class DomeTransport:
    """Part 6's steady transport, re-solved on the dome of a state of the tip in time
    (module docstring).

    Args:
        wall, vesicles, tip: The setting part 6's tip was solved with.
        solution: That tip (its start sets the transport's and the zone's lengths, its
            dome the length S and the sampling of the dome in time).
    """

    def __init__(self, wall: WallParameters, vesicles: VesicleParameters, tip: TipParameters,
                 solution: TipSolution):  # fmt: skip
        self.step = ShapeStep(wall, tip_transport(vesicles), tip, solution.reference)
        self.dome_length = solution.shape.arc_length
        self.points = len(solution.shape.s)
        #: Part 6's delivery, whose steady transport starts every solve.
        self.start = solution.delivery

    def dome(self, s: np.ndarray, phi: np.ndarray, r: np.ndarray) -> WallShape:
        """The dome of a meridian φ(s), r(s) on [0, L ≥ S]: its first S of arc (µm)."""
        u = np.linspace(0.0, 1.0, self.points)
        angles = np.interp(u * self.dome_length, s, phi)
        return dome_of_angles(angles, float(np.interp(self.dome_length, s, r)))

    def deposition(self, tip: TipInTime, wall_state: np.ndarray) -> np.ndarray:
        """R(s_j) in µm/s at the nodes of `tip`, delivered by the steady transport to the
        dome of its state `wall_state` (a computed flow's wall moving at the state's v_g).

        Raises:
            ~pollenpde.physics.wall.deposition.NoTipError: if the transport jams on the
                dome, or the dome outgrows the modelled tube.
        """
        moving = tip.kinematics(wall_state)
        dome = self.dome(tip.s, moving["phi"], moving["r"])
        return self.delivery(dome, float(moving["growth_rate"])).deposition(tip.s)

    def delivery(self, dome: WallShape, growth_rate: float | None = None) -> WallDelivery:
        """Part 6's steady transport to `dome` (its fusion zone on the whole wall), a
        computed flow's wall moving at `growth_rate` v_g (µm/s; None: the SI's), solved
        from part 6's (:attr:`start`)."""
        step = self.step
        return deliver(dome, step.transport, step.tip, step.zone_end, growth_rate, self.start)

    def steady_state(self, tip: TipInTime, start: np.ndarray) -> tuple[np.ndarray, TipInTime]:
        """(state, tip): the steady state of `tip` (from `start`) under the R(s) that the
        transport delivers to its own dome, the fixed point R = F(dome(steady state
        under R)) by Anderson mixing from `tip`'s R, to :data:`COUPLED_TOLERANCE`.

        Raises:
            RuntimeError: if it does not converge in :data:`COUPLED_SOLVES` solves, or a
                deposition on the way has no steady tip.
        """
        last = [start]

        def delivered(rate):
            state, steady = tip.with_deposition(rate).steady_state(last[0])
            last[0] = state
            return self.deposition(steady, state)

        try:
            result = anderson(
                delivered, tip.deposition, tolerance=COUPLED_TOLERANCE,
                max_iterations=COUPLED_SOLVES, change=_relative_change,
            )  # fmt: skip
        except RuntimeError as err:
            raise RuntimeError(
                f"the tip in time has no steady state under the transport re-solved on its "
                f"dome near part 6's: on the way, {err}"
            ) from err
        if not result.converged:
            raise RuntimeError(
                f"the tip in time has no steady state under the transport re-solved on its "
                f"dome near part 6's: R(s) still changed by {result.changes[-1]:.3g} of its "
                f"peak after {result.iterations} transport solves"
            )
        return tip.with_deposition(result.x).steady_state(last[0])

    def coupling(self, tip: TipInTime, state: np.ndarray) -> np.ndarray:
        """∂(rates)/∂(state) through R (1/s): R enters the rates of τ and m, and the dome
        of φ sets R; its columns in φ by forward differences (:data:`DOME_STEPS`), the
        columns in τ and m zero (the dome does not depend on them)."""
        nodes, base = tip.nodes, self.deposition(tip, state)
        coupling = np.zeros((len(state), len(state)))
        for j in range(nodes):
            slope = self._median_slope(tip, state, j, base)
            for field in range(1, tip.fields):  # (τ, then m: N + 1 rows each after φ's N)
                start = nodes + (field - 1) * (nodes + 1)
                coupling[start : start + nodes + 1, j] = slope
        return coupling

    def _median_slope(self, tip: TipInTime, state: np.ndarray, j: int, base: np.ndarray):
        """∂R/∂φ_j (µm/s per rad): of its differences at :data:`DOME_STEPS`, the median."""
        slopes = []
        for step in DOME_STEPS:
            moved = state.copy()
            moved[j] += step
            slopes.append((self.deposition(tip, moved) - base) / step)
        sizes = [np.abs(slope).max() for slope in slopes]
        return slopes[int(np.argsort(sizes)[len(sizes) // 2])]


def _relative_change(rate: np.ndarray, image: np.ndarray) -> float:
    """max ∣ΔR∣ / max R of a transport solve."""
    return float(np.abs(image - rate).max() / np.abs(image).max())
