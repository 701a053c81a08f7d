r"""Shape of the growing cell wall: a viscoplastic shell with orthogonal growth.

This is part 1 of the model (SI eqs. 1–17 of Kroeger et al., Biophys. J. 2009,
with the corrections listed in docs/model.md). The wall is an axisymmetric thin
shell. Along its meridian, the arc length :math:`s` runs from the pole
(:math:`s = 0`) to the equator (:math:`s = S`), where the dome meets the
cylindrical shank of radius :math:`a`. The tangent angle :math:`\varphi(s)`,
the radius :math:`r(s)` and the axial position :math:`z(s)` obey

.. math::
    \frac{d\varphi}{ds} = \kappa_s, \qquad
    \frac{dr}{ds} = \cos\varphi, \qquad
    \frac{dz}{ds} = -\sin\varphi, \qquad
    \kappa_\theta = \frac{\sin\varphi}{r},

and orthogonal growth of a Lockhart material with the flow coupling
:math:`\nu(s)` gives the shape law

.. math::
    \kappa_s = (1 - 2\nu)\,\kappa_\theta .

The shape is scale-free, so it is solved for a normalised arc length
:math:`u = s/S \in [0, 1]` and then scaled so that :math:`r(S) = a`.

Units: lengths in µm, curvatures in µm⁻¹, angles in rad, pressure and stresses
in MPa, growth rate in µm/s (the SI's 7 µm/min is converted at the boundary),
deposition rate :math:`R` in µm/s (volume of wall material per area and time).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from scipy import integrate, optimize

from ...core.checks import check_choice, check_count, check_non_negative, check_positive
from ..constants import APEX_AREA, VESICLE_VOLUME, VESICLES_PER_MIN

#: Default tube radius a in µm, chosen with the default ν profile so that the
#: dome area is the SI's S_A = 415 µm² (it gives 414.97 µm², see docs/model.md).
DEFAULT_RADIUS = 5.65
#: Default number of points along the meridian (and along the fringe front).
NUM_POINTS = 401

#: Default flow-coupling profile (name in :data:`NU_PROFILES`).
DEFAULT_NU_PROFILE = "sine"


def _nu_hemisphere(u):
    return np.zeros_like(np.asarray(u, dtype=float))


def _nu_linear(u):
    return 0.5 * np.asarray(u, dtype=float)


def _nu_quadratic(u):
    return 0.5 * np.asarray(u, dtype=float) ** 2


def _nu_sine(u):
    return 0.5 * np.sin(0.5 * np.pi * np.asarray(u, dtype=float)) ** 2


#: Built-in flow-coupling profiles ν(u), u = s/S. ``"hemisphere"`` (ν ≡ 0) is
#: the isotropic limit, the only profile allowed to miss ν(1) = ½.
NU_PROFILES: dict[str, Callable] = {
    "hemisphere": _nu_hemisphere,
    "linear": _nu_linear,
    "quadratic": _nu_quadratic,
    "sine": _nu_sine,
}


def nu_profile(nu: str | Callable | None) -> Callable:
    """Return the flow-coupling profile ν(u) for a name, a callable or None.

    Args:
        nu: Name of a built-in profile (see :data:`NU_PROFILES`), a vectorised
            callable ν(u) of the normalised arc length u = s/S ∈ [0, 1], or
            None for the default profile.

    Returns:
        A vectorised callable ν(u) that has been checked: 0 ≤ ν ≤ ½ on [0, 1],
        ν(0) = 0, and ν(1) = ½ unless ν ≡ 0 (the hemisphere).

    Raises:
        ValueError: if the profile is unknown or violates these conditions.
    """
    if nu is None:
        nu = DEFAULT_NU_PROFILE
    if isinstance(nu, str):
        check_choice("nu", nu, NU_PROFILES)
        func = NU_PROFILES[nu]
    elif callable(nu):
        func = nu
    else:
        raise ValueError(f"nu must be a profile name or a callable, got {nu!r}")

    u = np.linspace(0.0, 1.0, 201)
    values = np.broadcast_to(np.asarray(func(u), dtype=float), u.shape)
    tol = 1e-12
    if not np.all(np.isfinite(values)):
        raise ValueError("nu(u) must be finite on [0, 1]")
    if values.min() < -tol or values.max() > 0.5 + tol:
        raise ValueError(
            f"nu(u) must lie in [0, 1/2] on [0, 1], got values in "
            f"[{values.min():.6g}, {values.max():.6g}]"
        )
    if abs(values[0]) > tol:
        raise ValueError(f"nu(0) must be 0 (equal curvatures at the pole), got {values[0]:.6g}")
    if abs(values[-1] - 0.5) > tol and np.any(values != 0):
        raise ValueError(
            f"nu(1) must be 1/2 (no meridional curvature at the equator), got "
            f"{values[-1]:.6g}; only nu == 0 (the hemisphere) may differ"
        )
    return func


def membrane_stresses(
    pressure: float, thickness, kappa_s, kappa_theta
) -> tuple[np.ndarray, np.ndarray]:
    r"""Meridional and circumferential stresses of a pressurised shell of revolution (SI
    eqs. 5, 6 corrected), in MPa.

    .. math::
        \sigma_s = \frac{p}{2\tau\kappa_\theta}, \qquad
        \sigma_\theta = \sigma_s \left(2 - \frac{\kappa_s}{\kappa_\theta}\right)

    Args:
        pressure: Turgor p in MPa.
        thickness: τ in µm (a number, or τ(s)).
        kappa_s, kappa_theta: The curvatures in 1/µm.
    """
    sigma_s = pressure / (2 * thickness * kappa_theta)
    return sigma_s, sigma_s * (2 - kappa_s / kappa_theta)


def effective_stress(sigma_s, sigma_theta, nu):
    r"""Effective stress σe of Dumais et al. (2006) (numbers or arrays; compiled in
    :mod:`~pollenpde.physics.wall.shots`).

    .. math::
        \sigma_e^2 = \nu(\sigma_\theta - \sigma_s)^2
            + (1 - \nu)(\sigma_\theta^2 + \sigma_s^2)
    """
    return np.sqrt(nu * (sigma_theta - sigma_s) ** 2 + (1 - nu) * (sigma_theta**2 + sigma_s**2))


@dataclass(frozen=True)
class Meridian:
    """The meridian of a tip from the pole (s = 0): its geometry, which every tip has,
    whatever built it.

    All arrays have the same length and are sampled at equidistant arc length.

    Attributes:
        s: Arc length from the pole in µm.
        phi: Tangent angle φ in rad (0 at the pole, π/2 at the equator).
        r: Distance from the tube axis in µm.
        z: Axial position in µm (0 at the pole, negative towards the shank).
        kappa_s: Meridional curvature κs in µm⁻¹.
        kappa_theta: Circumferential curvature κθ = sin φ / r in µm⁻¹.
    """

    s: np.ndarray
    phi: np.ndarray
    r: np.ndarray
    z: np.ndarray
    kappa_s: np.ndarray
    kappa_theta: np.ndarray

    @property
    def arc_length(self) -> float:
        """Arc length S from the pole to the equator in µm."""
        return float(self.s[-1])

    @property
    def radius(self) -> float:
        """Tube radius a = r(S) in µm."""
        return float(self.r[-1])

    @property
    def length(self) -> float:
        """Axial length of the dome, −z(S), in µm."""
        return float(-self.z[-1])

    def axial_length(self, fraction: float) -> float:
        """Axial distance in µm from the pole to where r = `fraction` × a (L99 at 0.99:
        a tip that nears its shank exponentially is compared by L99 and L999)."""
        return -float(np.interp(fraction * self.radius, self.r, self.z))

    def integrate(self, values: np.ndarray) -> float:
        r"""Integrate a quantity over the dome surface: ∫ values 2π r ds (µm² × unit)."""
        return float(integrate.simpson(2 * np.pi * self.r * values, x=self.s))

    @property
    def dome_area(self) -> float:
        """Surface area of the dome from pole to equator in µm²."""
        return self.integrate(np.ones_like(self.s))


@dataclass(frozen=True)
class WallShape(Meridian):
    """A dome grown orthogonally at a constant thickness (part 1): its meridian from the
    pole to the equator (s = S), with the flow coupling ν(s) that the shape needs.

    Its stresses, strain rates, deposition and extensibility hold for orthogonal growth
    (v_t = 0) at one thickness τ, given to each method.

    Attributes:
        nu: Flow coupling ν at each point.
        iterations: Fixed-point iterations (method "iteration") or root-finding
            steps (method "shooting") that the solve took (0 for a measured shape).
        solver_residual: Final residual of the solve (max relative change of
            κs for "iteration", ∣φ(S) − π/2∣ for "shooting"; 0 for a measured
            shape).
    """

    nu: np.ndarray
    iterations: int
    solver_residual: float

    def stresses(self, pressure: float, thickness: float) -> tuple[np.ndarray, np.ndarray]:
        """(σs, σθ) in MPa at turgor p (MPa) and thickness τ (µm): :func:`membrane_stresses`."""
        check_positive("pressure", pressure)
        check_positive("thickness", thickness)
        return membrane_stresses(pressure, thickness, self.kappa_s, self.kappa_theta)

    def effective_stress(self, pressure: float, thickness: float) -> np.ndarray:
        """Effective stress σe in MPa (:func:`effective_stress`)."""
        return effective_stress(*self.stresses(pressure, thickness), self.nu)

    def flow_norm(self, pressure: float, thickness: float) -> np.ndarray:
        r"""Norm K of the flow rule (SI eqs. 2–4) in MPa.

        .. math::
            K = \sqrt{2[(\nu^2 - \nu + 1)(\sigma_s^2 + \sigma_\theta^2)
                + (\nu^2 - 4\nu + 1)\sigma_s\sigma_\theta]}
        """
        sigma_s, sigma_theta = self.stresses(pressure, thickness)
        nu = self.nu
        return np.sqrt(
            2
            * (
                (nu**2 - nu + 1) * (sigma_s**2 + sigma_theta**2)
                + (nu**2 - 4 * nu + 1) * sigma_s * sigma_theta
            )
        )

    def normal_velocity(self, growth_rate: float) -> np.ndarray:
        """Normal velocity v_n = v_g cos φ of the wall in µm/s for axial speed v_g (µm/s)."""
        check_positive("growth_rate", growth_rate)
        return growth_rate * np.cos(self.phi)

    def strain_rates(self, growth_rate: float) -> tuple[np.ndarray, np.ndarray]:
        """Meridional and circumferential strain rates in 1/s (SI eqs. 7, 8, v_t = 0).

        Args:
            growth_rate: Axial growth rate v_g in µm/s.

        Returns:
            (ε̇s, ε̇θ) = (v_n κs, v_n κθ) in 1/s.
        """
        v_n = self.normal_velocity(growth_rate)
        return v_n * self.kappa_s, v_n * self.kappa_theta

    def deposition_rate(self, growth_rate: float, thickness: float) -> np.ndarray:
        r"""Rate R(s) of wall deposition that keeps the thickness constant (SI eq. 17).

        .. math::
            R = \tau(\dot\epsilon_s + \dot\epsilon_\theta)
              = \tau v_g \cos\varphi\,(\kappa_s + \kappa_\theta)

        Its integral over the dome is exactly 2π a τ v_g.

        Args:
            growth_rate: Axial growth rate v_g in µm/s.
            thickness: Wall thickness τ in µm.

        Returns:
            R(s) in µm/s (volume per area and time).
        """
        check_positive("thickness", thickness)
        eps_s, eps_theta = self.strain_rates(growth_rate)
        return thickness * (eps_s + eps_theta)

    def calibrated_deposition_rate(self, mean_rate: float) -> np.ndarray:
        """Deposition rate R(s) in µm/s scaled so that its dome average is `mean_rate`.

        This fixes the product τ v_g = mean_rate · A / (2π a), with A the dome area.

        Args:
            mean_rate: Dome average of R in µm/s, e.g. ``mean_fusion_rate() / 60``.
        """
        check_non_negative("mean_rate", mean_rate)
        shape = np.cos(self.phi) * (self.kappa_s + self.kappa_theta)
        return mean_rate * self.dome_area / (2 * np.pi * self.radius) * shape

    def extensibility(
        self,
        pressure: float,
        thickness: float,
        growth_rate: float,
        yield_stress: float = 0.0,
    ) -> np.ndarray:
        r"""Extensibility Φ(s) that the shape needs, in 1/(MPa s) (SI eq. 3).

        .. math::
            \Phi = \frac{\dot\epsilon_\theta K}{(\sigma_\theta - \nu\sigma_s)
                   (\sigma_e - \sigma_y)}

        Args:
            pressure: Turgor pressure p in MPa.
            thickness: Wall thickness τ in µm.
            growth_rate: Axial growth rate v_g in µm/s.
            yield_stress: Yield stress σy in MPa; must be below σe everywhere.

        Raises:
            ValueError: if σe ≤ σy somewhere on the dome.
        """
        check_non_negative("yield_stress", yield_stress)
        sigma_s, sigma_theta = self.stresses(pressure, thickness)
        sigma_e = self.effective_stress(pressure, thickness)
        if np.any(sigma_e <= yield_stress):
            raise ValueError(
                f"yield_stress={yield_stress} MPa must be below the effective stress, "
                f"whose minimum on the dome is {sigma_e.min():.4g} MPa"
            )
        _, eps_theta = self.strain_rates(growth_rate)
        rate = eps_theta * self.flow_norm(pressure, thickness)
        return rate / ((sigma_theta - self.nu * sigma_s) * (sigma_e - yield_stress))


def _unit_shape_rhs(u, y, nu, kappa0):
    """Right-hand side of the shape ODE in normalised arc length u (S = 1)."""
    phi, r, _ = y
    kappa_theta = np.sin(phi) / r if r > 1e-300 else kappa0
    return [(1 - 2 * nu(u)) * kappa_theta, np.cos(phi), -np.sin(phi)]


def _overturned(u, y, nu, kappa0):
    """Event: the meridian has turned past 3π/4, far beyond the equator's π/2."""
    return y[0] - 0.75 * np.pi


_overturned.terminal = True  # type: ignore[attr-defined]


def _shoot(nu, kappa0, u_eval, rtol=1e-11):
    """Integrate the unit shape from the pole with tip curvature `kappa0` (units 1/S).

    An integration that overturns (φ > 3π/4) is stopped there; its end state
    then reports φ > π/2, which is all the root finding needs.
    """
    u0 = 1e-7
    # series at the pole: a sphere of curvature kappa0 to O(u0**3)
    y0 = [kappa0 * u0, math.sin(kappa0 * u0) / kappa0, -(1 - math.cos(kappa0 * u0)) / kappa0]
    sol = integrate.solve_ivp(
        _unit_shape_rhs,
        (u0, 1.0),
        y0,
        args=(nu, kappa0),
        method="DOP853",
        rtol=rtol,
        atol=1e-13,
        dense_output=u_eval is not None,
        events=_overturned,
    )
    if not sol.success:
        raise RuntimeError(f"shape integration failed: {sol.message}")
    if u_eval is None:
        return sol.y[:, -1]
    values = sol.sol(np.clip(u_eval, u0, 1.0))
    values[:, u_eval < u0] = [[0.0], [0.0], [0.0]]
    return values


def _solve_shooting(nu, u):
    """Unit shape (S = 1) by shooting on the tip curvature κ0 so that φ(1) = π/2."""
    count = 0

    def mismatch(kappa0):
        nonlocal count
        count += 1
        return _shoot(nu, kappa0, None, rtol=1e-12)[0] - np.pi / 2

    low, high = 0.1, 2.0
    while mismatch(high) < 0:
        low, high = high, 2 * high
        if high > 1e4:
            raise RuntimeError("no tip curvature found with phi(S) = pi/2")
    kappa0 = optimize.brentq(mismatch, low, high, xtol=1e-15, rtol=1e-15)
    phi, r, z = _shoot(nu, kappa0, u)
    kappa_theta = np.empty_like(u)
    kappa_theta[1:] = np.sin(phi[1:]) / r[1:]
    kappa_theta[0] = kappa0
    return phi, r, z, kappa_theta, count, abs(phi[-1] - np.pi / 2)


def _solve_iteration(nu, u, tol=1e-13, damping=0.5, max_iter=10_000):
    r"""Unit shape (S = 1) by the SI's fixed-point iteration (eqs. 14–16).

    Starting from κs ∝ 1 − 2ν, each step computes φ = ∫κs, r = ∫cos φ,
    κθ = sin φ / r and the new κs = (1 − 2ν) κθ, rescaled so that φ(1) = π/2,
    and mixes it with the old one (`damping` is the weight of the new one).
    Integrals are cumulative Simpson rules on the grid `u`.
    """
    nu_u = nu(u)
    kappa_s = 1 - 2 * nu_u
    kappa_s *= (np.pi / 2) / integrate.simpson(kappa_s, x=u)
    for iteration in range(1, max_iter + 1):  # noqa: B007 (the count is returned)
        phi = integrate.cumulative_simpson(kappa_s, x=u, initial=0.0)
        r = integrate.cumulative_simpson(np.cos(phi), x=u, initial=0.0)
        kappa_theta = np.empty_like(u)
        kappa_theta[1:] = np.sin(phi[1:]) / r[1:]
        kappa_theta[0] = kappa_s[0]
        update = (1 - 2 * nu_u) * kappa_theta
        update *= (np.pi / 2) / integrate.simpson(update, x=u)
        residual = float(np.max(np.abs(update - kappa_s)) / np.max(np.abs(kappa_s)))
        kappa_s = (1 - damping) * kappa_s + damping * update
        if residual < tol:
            break
    else:
        raise RuntimeError(
            f"shape iteration did not converge in {max_iter} steps (residual {residual:.3g})"
        )
    phi = integrate.cumulative_simpson(kappa_s, x=u, initial=0.0)
    r = integrate.cumulative_simpson(np.cos(phi), x=u, initial=0.0)
    z = -integrate.cumulative_simpson(np.sin(phi), x=u, initial=0.0)
    kappa_theta = np.empty_like(u)
    kappa_theta[1:] = np.sin(phi[1:]) / r[1:]
    kappa_theta[0] = kappa_s[0]
    return phi, r, z, kappa_theta, iteration, residual


SHAPE_METHODS = {"shooting": _solve_shooting, "iteration": _solve_iteration}


_Shape = TypeVar("_Shape", bound="WallShape")


def read_only(shape: _Shape) -> _Shape:
    """`shape` with every array read-only, so that runs sharing one cached shape cannot
    change it under each other; returns it."""
    for field in dataclasses.fields(shape):
        value = getattr(shape, field.name)
        if isinstance(value, np.ndarray):
            value.flags.writeable = False
    return shape


def solve_wall_shape(
    nu: str | Callable | None = None,
    radius: float | None = None,
    *,
    method: str = "shooting",
    num_points: int = NUM_POINTS,
) -> WallShape:
    """Solve the dome shape for a flow-coupling profile ν(u) and a tube radius.

    Args:
        nu: Built-in profile name (see :data:`NU_PROFILES`), a vectorised
            callable ν(u) of u = s/S ∈ [0, 1], or None for the default
            (``"sine"``).
        radius: Tube radius a in µm, or None for the default (5.65 µm).
        method: ``"shooting"`` (solve_ivp from the pole, tip curvature by
            brentq so that φ(S) = π/2) or ``"iteration"`` (the SI's fixed-point
            iteration, eqs. 14–16). Both agree to better than 1e-6.
        num_points: Number of equidistant points along the meridian.

    Returns:
        The :class:`WallShape`, scaled so that r(S) = radius.
    """
    nu_func = nu_profile(nu)
    radius = DEFAULT_RADIUS if radius is None else check_positive("radius", radius)
    check_choice("method", method, SHAPE_METHODS)
    num_points = check_count("num_points", num_points, 11)
    # the iteration uses Simpson's rule, which wants an odd number of points
    count = num_points if method == "shooting" else 2 * (num_points // 2) + 1
    u = np.linspace(0.0, 1.0, count)
    phi, r, z, kappa_theta, iterations, residual = SHAPE_METHODS[method](nu_func, u)
    nu_u = np.broadcast_to(np.asarray(nu_func(u), dtype=float), u.shape).copy()
    scale = radius / r[-1]  # the arc length S in µm
    return WallShape(
        s=u * scale,
        phi=phi,
        r=r * scale,
        z=z * scale,
        kappa_s=(1 - 2 * nu_u) * kappa_theta / scale,
        kappa_theta=kappa_theta / scale,
        nu=nu_u,
        iterations=iterations,
        solver_residual=residual,
    )


def mean_fusion_rate(
    vesicles_per_min: float = VESICLES_PER_MIN,
    vesicle_volume: float = VESICLE_VOLUME,
    apex_area: float = APEX_AREA,
) -> float:
    """Mean net fusion rate R̄ = N_V V_ves / S_A in µm/min (SI, text after eq. 17).

    With the SI's numbers (3939 min⁻¹, 0.0026 µm³, 415 µm²) this is
    0.02468 µm/min; the SI prints 0.0244 µm/min, 1 % lower.

    Args:
        vesicles_per_min: Vesicles fusing per minute, N_V (1/min).
        vesicle_volume: Volume of one vesicle, V_ves (µm³).
        apex_area: Surface area of the apex, S_A (µm²).
    """
    check_non_negative("vesicles_per_min", vesicles_per_min)
    check_positive("vesicle_volume", vesicle_volume)
    check_positive("apex_area", apex_area)
    return vesicles_per_min * vesicle_volume / apex_area
