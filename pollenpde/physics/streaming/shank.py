r"""The developed flow far down the shank, in closed form (docs/model.md, part 7).

Far behind the fringe the bundles run axially and the flow no longer changes
along the tube: u = u_z(r) e_z, with a uniform pressure gradient G = (dp/dz)/μ.
With g(r) = f_z/μ the force per viscosity (1/(µm s)) and the wall moving back at
v_g (tip frame):

.. math::
    \text{axisymmetric:}\quad \frac1r\left(r u'\right)' = G - g, \qquad
    u = -v_g - \frac G4(a^2 - r^2) + \int_r^a \frac{M(\rho)}{\rho}\,d\rho,
    \quad M(r) = \int_0^r g\,\rho\,d\rho;

    \text{planar:}\quad u'' = G - g, \qquad
    u = -v_g - \frac G2(a^2 - x^2) + \int_x^a M\,d\xi, \quad M(x) = \int_0^x g\,d\xi.

The tip is closed, so no net volume crosses a section: ∫₀ᵃ u r dr = 0 (or ∫₀ᵃ u dx = 0),
which fixes G = (16/a⁴)(½∫₀ᵃ M ρ dρ − v_g a²/2) (axisymmetric) or
G = (3/a³)(∫₀ᵃ M ξ dξ − v_g a) (planar). A shank with cortical forcing alone
thus flows backward in its core, driven by the pressure.

Units: µm, s.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import integrate

#: Points of the radial quadrature of the closed-form profile.
QUADRATURE_POINTS = 20001


def developed_profile(
    force: Callable, radius: float, wall_speed: float, *, planar: bool
) -> tuple[np.ndarray, np.ndarray, float]:
    """(r, u_z(r), G) of the developed shank: `force` g(r) in 1/(µm s), `radius` a
    and `wall_speed` v_g in µm/s; r on a fine grid from the axis to the wall."""
    r = np.linspace(0.0, radius, QUADRATURE_POINTS)
    g = np.asarray(force(r), float)
    if planar:
        moment = integrate.cumulative_simpson(g, x=r, initial=0)
        outer = _from_wall(moment, r)
        gradient = 3 / radius**3 * (integrate.simpson(moment * r, x=r) - wall_speed * radius)
        return r, -wall_speed - gradient / 2 * (radius**2 - r**2) + outer, gradient
    moment = integrate.cumulative_simpson(g * r, x=r, initial=0)
    ratio = np.divide(moment, r, out=np.zeros_like(r), where=r > 0)
    outer = _from_wall(ratio, r)
    gradient = (
        16 / radius**4 * (0.5 * integrate.simpson(moment * r, x=r) - wall_speed * radius**2 / 2)
    )
    return r, -wall_speed - gradient / 4 * (radius**2 - r**2) + outer, gradient


def _from_wall(values: np.ndarray, r: np.ndarray) -> np.ndarray:
    """∫_r^a values dρ at every r."""
    cumulative = integrate.cumulative_simpson(values, x=r, initial=0)
    return cumulative[-1] - cumulative


def zero_crossings(r: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Where u changes sign along r (linear interpolation, µm)."""
    change = np.flatnonzero(np.sign(u[:-1]) * np.sign(u[1:]) < 0)
    return r[change] - u[change] * (r[change + 1] - r[change]) / (u[change + 1] - u[change])
