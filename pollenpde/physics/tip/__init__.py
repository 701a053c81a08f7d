r"""The self-consistent tip (part 5): the wall grows where the vesicles fuse.

The paper prescribes the dome's secretion from the wall's need. Here the loop
is closed: a dome of radius a (the shank exists behind the tip) sets the tube
and its fringe; the crowded vesicle transport, with the fusion law
J·n = k(s) ρ of a fusion zone (:mod:`~pollenpde.physics.vesicles.fusion`),
reaches a steady state; the fusion flux builds the wall at

.. math::
    R(s) = V_{ves}\, k(s)\, \rho_w(s), \qquad
    v_g = \frac{\int R\, dA}{2\pi a \tau},

and R(s) builds a dome: with ``[tip] shape_builder = "orthogonal"`` the dome that needs exactly
R(s) (:func:`~pollenpde.physics.wall.shape_from_deposition`), rescaled to the radius
a; with ``"mechanics"`` (the default, part 6) the tip that the wall's mechanics builds
from R(s) on the whole wall (:mod:`~pollenpde.physics.tip.mechanics`), its radius
predicted or held, and v_g = W(∞) from the wall's mass. The fixed point of

    dome → tube → steady transport → ρ_w(s) → R(s) → dome

is a tip that builds itself, growing at the v_g its own delivery sustains.
The iterate is the tangent angle φ(u) on u = s/S (and a/a₀ when the radius is
predicted, :class:`~pollenpde.physics.tip.step.ShapeStep`); the map is accelerated by
Anderson mixing (:func:`~pollenpde.numerics.fixed_point.anderson`), and the change of a
step is max ∣Δr∣, ∣Δz∣ / a over u.

ρ_w(s) is the density of the cells behind the dome's wall faces, averaged with
a Gaussian kernel one cell wide, so that R(s) is smooth and the map continuous
in the shape between the grid's cells.

Under the orthogonal step the mechanics follows from the fixed point: the flow
coupling the wall must have, ν = (1 − κs/κθ)/2, and the extensibility Φ(s) of SI
eq. 3 (:class:`WallLawWarning` where ν leaves [0, ½]).

Units: µm, s; ρ in vesicles/µm³; R in µm/s; k in µm/s.

.. autosummary::
   :nosignatures:

   parameters
   delivery
   mechanics
   step
   solve
   summary
   dynamics
   regulator
   time_run
   remeshing
"""

from typing import TYPE_CHECKING

from ...core.lazy import lazy_exports

if TYPE_CHECKING:  # the public names, imported on first use (pollenpde.core.lazy)
    from .delivery import WallDelivery, deliver, tip_transport, transport_on
    from .dynamics import TipInTime, WallLaw, frozen_apex
    from .dynamics_parameters import REGULATORS, DynamicsParameters
    from .mechanics import held_radius_shape, mechanical_shape, wall_deposition
    from .parameters import TipParameters
    from .regulator import (
        RegulatedTip,
        Regulator,
        hopf_point,
        onset_phases,
        stability_map,
    )
    from .remeshing import GridFollower, carried_state
    from .solve import TipSolution, convergence_advice, solve_tip
    from .step import (
        ShapeStep,
        TipNotConverged,
        check_zone_on_dome,
        dome_of_angles,
        mechanics_advice,
        sized_tip,
    )
    from .summary import (
        WallLawWarning,
        WallThicknessWarning,
        deposition_mismatch,
        mechanics_summary,
        meridian_distance,
        tip_summary,
    )
    from .time_run import DynamicTipPDE, RemeshWarning, TipTracker, solve_in_time

__getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)
