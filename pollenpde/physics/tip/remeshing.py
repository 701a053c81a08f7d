r"""Remeshing the tip in time (part 8): nodes that follow the curvature and the strain
rates where they move.

The run starts on :class:`~pollenpde.physics.tip.dynamics.TipInTime`'s grid graded to
the pole, where part 6's tip has its curvature and its strain rates. Where a run departs
far from that tip (a bulge on the flank before a burst), its features leave the nodes
behind. The grid then follows a monitor of the features,

.. math::
    M(s) = 1 + a\,|\kappa_s| + \frac{|\dot\epsilon_A|}{\dot\epsilon_{A,0}}
        + a\,\left|\partial_s \ln\tau\right|,

a and ε̇_{A,0} the start's radius and areal strain rate at the pole (µm, 1/s), smoothed
over the nodes. Each node keeps its share of the monitor's integral: with
G(s) = ∫₀ˢ M ds′ / ∫₀ᴸ M ds′, the start's share q_j = G₀(s_j) at its node s_j, the grid
that follows the tip at time t puts node j at s*_j = G_t⁻¹(q_j). A tip whose monitor
has not changed keeps its nodes; one whose features moved gets nodes that moved with
them, as many per feature as the start had. The run remeshes at a record where its
grid is coarser somewhere than the one that follows the tip by more than `tolerance` of
the local spacing (:class:`GridFollower`), and continues on the new nodes with the
state carried over (:func:`carried_state`): φ by the odd cubic spline through the
nodes, τ and m by the even one (differenced balances), or conservatively (the rings'
finite volumes: each new ring's volume of wall ∫τ dA and of fresh material from the old
rings' cumulative volume, so the totals are unchanged to round-off).

Units: µm, s.
"""

from __future__ import annotations

import numpy as np
from scipy import interpolate

from .dynamics import TipInTime, mirrored_spline

#: Passes of the (1, 2, 1)/4 filter that smooth the monitor over the nodes.
SMOOTHING = 4
#: Samples of the cumulative monitor per interval of the grid, inverted for the nodes.
SAMPLES = 16


class GridFollower:
    """The grid that follows the tip's features (module docstring): the start's shares of
    the monitor q_j, and when the run remeshes.

    Args:
        tip: The tip in time on its starting grid.
        state: Its starting wall state (φ, τ[, m]; the steady tip's).
        tolerance: How much coarser than the grid that follows the tip its grid may be
            anywhere (a part of the local spacing) before the run remeshes (> 0).
    """

    def __init__(self, tip: TipInTime, state: np.ndarray, tolerance: float):
        if not tolerance > 0:
            raise ValueError(f"the remeshing tolerance must be > 0, got {tolerance}")
        self.tolerance = float(tolerance)
        moving = tip.kinematics(state)
        #: a (µm) and ε̇_{A,0} (1/s) of the start: the monitor's scales
        self.radius = float(moving["r"][-1])
        self.strain_rate = float(
            abs(moving["meridional_strain_rate"][0] + moving["hoop_strain_rate"][0])
        )
        self.shares = self._cumulative(tip, moving)(tip.s)

    def monitor(self, tip: TipInTime, moving: dict) -> np.ndarray:
        """M at the nodes of the tip whose kinematics are `moving` (module docstring),
        smoothed (:data:`SMOOTHING`; mirrored at the pole)."""
        areal = moving["meridional_strain_rate"] + moving["hoop_strain_rate"]
        thickness = np.gradient(np.log(moving["thickness"]), tip.s)
        values = (1 + self.radius * np.abs(moving["kappa_s"]) + np.abs(areal) / self.strain_rate
                  + self.radius * np.abs(thickness))  # fmt: skip
        for _ in range(SMOOTHING):
            padded = np.concatenate([values[1:2], values, values[-1:]])
            values = 0.25 * padded[:-2] + 0.5 * padded[1:-1] + 0.25 * padded[2:]
        return values

    def _cumulative(self, tip: TipInTime, moving: dict):
        """G(s), the monitor's normalised integral (monotone cubic of its nodes' values)."""
        integral = interpolate.PchipInterpolator(tip.s, self.monitor(tip, moving)).antiderivative()
        total = float(integral(tip.length))
        return lambda s: integral(s) / total

    def target(self, tip: TipInTime, state: np.ndarray) -> np.ndarray:
        """s*_j = G_t⁻¹(q_j): the nodes (µm) that follow the tip at the wall `state`."""
        fine = np.linspace(0.0, tip.length, SAMPLES * tip.nodes + 1)
        shares = self._cumulative(tip, tip.kinematics(state))(fine)
        nodes = interpolate.PchipInterpolator(shares, fine)(self.shares)
        nodes[0], nodes[-1] = 0.0, tip.length
        return nodes

    def coarsening(self, tip: TipInTime, nodes: np.ndarray) -> float:
        """How much coarser the tip's grid is than the `nodes` that follow it, at its
        coarsest: the largest ratio of its local spacing (s_{j+1} − s_{j−1})/2 to theirs
        where it is (their spacing interpolated to its nodes), less 1."""
        followed = np.interp(tip.s, nodes, np.gradient(nodes))
        return float(np.max(np.gradient(tip.s) / followed) - 1)

    def due(self, tip: TipInTime, state: np.ndarray) -> np.ndarray | None:
        """The nodes to remesh to at the wall `state`, or None: nowhere is the grid
        coarser than the one that follows the tip by more than the tolerance."""
        nodes = self.target(tip, state)
        return nodes if self.coarsening(tip, nodes) > self.tolerance else None


def carried_state(old: TipInTime, new: TipInTime, state: np.ndarray) -> np.ndarray:
    """The wall `state` (φ, τ[, m]) of the tip `old` on the nodes of `new` (module
    docstring: φ by the odd spline, τ and m by the even one or, on the rings,
    conserving their volumes)."""
    phi, *fields = old.split(state)
    moved = mirrored_spline(old.s, phi, odd=True)(new.s)
    rings = (old.volumes, new.volumes)
    if rings[0] is None or rings[1] is None:
        carried = [mirrored_spline(old.s, values, odd=False)(new.s) for values in fields]
    else:
        area = rings[1].integral(2 * np.pi * new._integral(np.cos(moved)))
        old_area = rings[0].integral(2 * np.pi * old._integral(np.cos(phi)))
        carried = [_ring_volumes(*rings, values * old_area) / area for values in fields]
    return np.concatenate([moved[1:], *carried])


def _ring_volumes(old, new, volumes: np.ndarray) -> np.ndarray:
    """The new rings' volumes (µm³) of a field whose `volumes` are the old rings' (each
    ring's τ_j A_j), from their cumulative volume at the faces (the even cubic spline:
    ∝ s² at the pole, which a monotone cubic's slopes miss by a fixed part), so that
    their sum is the old one."""
    faces = np.concatenate([old.faces, old.s[-1:]])
    cumulative = mirrored_spline(
        np.concatenate([[0.0], faces]), np.append(0.0, np.cumsum(volumes)), False
    )
    at = cumulative(np.concatenate([new.faces, new.s[-1:]]))
    at[-1] = np.sum(volumes)
    return np.diff(np.concatenate([[0.0], at]))
