r"""The balances of the wall's thickness τ and fresh material m as finite volumes on the
tip's rings (part 8, ``[dynamics] balances = "conservative"``): the wall's volume is
conserved to round-off but for the deposition and what leaves through the cut, and the
fresh material but for those and its hardening.

Each node s_j of :class:`~pollenpde.physics.tip.dynamics.TipInTime` owns the ring of wall
between the faces s_{j±1/2} (the midpoints of its even coordinate ξ; the pole's ring from
0, the cut's to L), of area A_j = ∫ 2πr ds (r, and every integrand, linear between the
nodes). The material leaves ring j through its outer face at the areal flux Φ_{j+1/2}
(µm²/s: 2πr times the material's speed past the nodes), which each ring's areal balance
sets from the flow law's strain rates,

.. math::
    \Phi_{j+1/2} = \Phi_{j-1/2} + \int_j 2\pi r\,\dot\epsilon_A\,ds - \frac{dA_j}{dt},
    \qquad \Phi_{-1/2} = 0,

so that the material of each ring stretches at the flow law's ε̇_A = ε̇s + ε̇θ exactly
(dA_j/dt from the shape's motion, ∂t r = −∫₀ˢ sin φ ∂t φ ds′). Then

.. math::
    \frac{d(\tau_j A_j)}{dt} = \int_j 2\pi r R\,ds - (\Phi\tau)_{j+1/2}
        + (\Phi\tau)_{j-1/2},

and the same of m with the sink k m_j A_j, each face's value from upwind (linear from the
ring behind it, mirrored at the pole). The rings' sum telescopes:
d/dt Σ τ_j A_j = Σ_j ∫_j 2πr R ds − (Φτ)_L, whatever the grid. In the continuum this is
part 8's D_t τ = R − τ ε̇_A; the material's speed past the nodes comes from the areal
balance here and from the meridional strain rate in the differenced balances, the same
speed to the grid's error.

Units: µm, s.
"""

from __future__ import annotations

import numpy as np


class WallVolumes:
    """The rings of the tip's nodes and their balances (module docstring).

    Args:
        s: The nodes' arc lengths s_0 = 0 … s_N = L (µm).
        faces: The faces between them, s_{1/2} … s_{N−1/2} (µm).
    """

    def __init__(self, s: np.ndarray, faces: np.ndarray):
        self.s, self.faces = np.asarray(s, dtype=float), np.asarray(faces, dtype=float)
        self.weights = _ring_weights(self.s, self.faces)
        # where each face takes its upwind value: the ring behind it (outwards: node j, its
        # slope from node j − 1, mirrored at the pole), or ahead (inwards: node j + 1)
        behind = np.append(self.faces, self.s[-1])  # (the N faces, and the cut)
        self._outward = behind - self.s
        mirrored = np.concatenate([[-self.s[1]], self.s[:-1]])
        self._outward_span = self.s - mirrored
        ahead = np.append(self.s[2:], 2 * self.s[-1] - self.s[-2])
        self._inward = self.faces - self.s[1:]
        self._inward_span = ahead - self.s[1:]

    def packed(self) -> np.ndarray:
        """The rings for the compiled rates (:mod:`.compiled_dynamics`), (7, N + 1): the
        ring weights' three diagonals (W_{j,j−1}, W_{j,j}, W_{j,j+1}; 0 past the ends), then
        of each face the outward offset and span of its upwind slope and the inward ones
        (the cut's inward entries 0 and 1: the cut takes the last node's value)."""
        count = len(self.s)
        packed = np.zeros((7, count))
        packed[0, 1:] = np.diagonal(self.weights, -1)
        packed[1] = np.diagonal(self.weights)
        packed[2, :-1] = np.diagonal(self.weights, 1)
        packed[3], packed[4] = self._outward, self._outward_span
        packed[5, :-1], packed[6] = self._inward, 1.0
        packed[6, :-1] = self._inward_span
        return packed

    def integral(self, values: np.ndarray) -> np.ndarray:
        """∫ values ds over each ring (values at the nodes, linear between them; of each of
        a stack of fields too, their last axis the nodes)."""
        return values @ self.weights.T

    def areal_flux(self, strained: np.ndarray, area_rate: np.ndarray) -> np.ndarray:
        """Φ through the outer face of each ring (the last: the cut; µm²/s), from each
        ring's ∫2πr ε̇_A ds (`strained`) and dA/dt (`area_rate`)."""
        return np.cumsum(strained - area_rate, axis=-1)

    def face_values(self, values: np.ndarray, flux: np.ndarray) -> np.ndarray:
        """The upwind value of a field at each outer face (the last: the cut, where inflow
        takes the last node's)."""
        mirrored = np.concatenate([values[..., 1:2], values[..., :-1]], axis=-1)
        outward = values + self._outward * (values - mirrored) / self._outward_span
        ahead = np.concatenate([values[..., 2:], values[..., -1:]], axis=-1)
        inward = values[..., -1:].repeat(len(self.s), axis=-1)
        inward[..., :-1] = values[..., 1:] + self._inward * (ahead - values[..., 1:]) / (
            self._inward_span
        )
        return np.where(flux >= 0, outward, inward)

    def carried(self, values: np.ndarray, flux: np.ndarray) -> np.ndarray:
        """Φ × the field's face value at each outer face: what the material carries out of
        each ring (the last: out through the cut)."""
        return flux * self.face_values(values, flux)

    def rate(self, values, source, area, area_rate, flux) -> np.ndarray:
        """d(values)/dt of the field whose ring totals gain `source` (its ∫ over each ring,
        deposition less any sink), carried by the areal `flux` through rings of `area` and
        dA/dt `area_rate`."""
        out = self.carried(values, flux)
        inner = np.concatenate([np.zeros_like(out[..., :1]), out[..., :-1]], axis=-1)
        return (source - (out - inner) - values * area_rate) / area

    def budget_residual(self, values, rate, source, area, area_rate, flux) -> float:
        """d/dt Σ_j values_j A_j − Σ source + what the material carries out through the cut,
        for the field's `rate`: the residual of its budget (µm³/s for τ and m; 0 to
        round-off)."""
        change = np.sum(area * rate + values * area_rate)
        return float(change - np.sum(source) + self.carried(values, flux)[-1])


def _ring_weights(s: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """The matrix W with (W f)_j = ∫ f ds over ring j for f linear between the nodes."""
    count = len(s)
    weights = np.zeros((count, count))
    for j in range(count - 1):  # [s_j, s_{j+1}] split at the face between them
        left, right, face = s[j], s[j + 1], faces[j]
        t = (face - left) / (right - left)
        weights[j, j] += (face - left) * (1 - t / 2)
        weights[j, j + 1] += (face - left) * t / 2
        weights[j + 1, j] += (right - face) * (1 - t) / 2
        weights[j + 1, j + 1] += (right - face) * (1 + t) / 2
    return weights
