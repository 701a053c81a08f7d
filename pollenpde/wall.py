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
import functools
import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import integrate, interpolate, optimize, spatial

from ._validation import check_choice, check_count, check_non_negative, check_positive
from .parameters import parameter, positive, validate

#: Vesicles fusing with the apex per minute at 7 µm/min growth (SI, N_V).
VESICLES_PER_MIN = 3939.0
#: Volume of one secretory vesicle in µm³ (SI, V_ol).
VESICLE_VOLUME = 0.0026
#: Surface area of the apex (dome) in µm² (SI, S_A).
APEX_AREA = 415.0
#: Axial growth rate of the tube in µm/min (SI).
GROWTH_RATE_PER_MIN = 7.0
#: The mean net fusion rate printed in the SI in µm/min (the product is 0.02468).
SI_MEAN_FUSION_RATE = 0.0244

#: Default tube radius a in µm, chosen with the default ν profile so that the
#: dome area is the SI's S_A = 415 µm² (it gives 414.97 µm², see docs/model.md).
DEFAULT_RADIUS = 5.65
#: Default flow-coupling profile (name in :data:`NU_PROFILES`).
DEFAULT_NU_PROFILE = "sine"
#: Default number of points along the meridian (and along the fringe front).
NUM_POINTS = 401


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


@dataclass(frozen=True)
class WallShape:
    """Meridian of the dome from the pole (s = 0) to the equator (s = S).

    All arrays have the same length and are sampled at equidistant arc length.

    Attributes:
        s: Arc length from the pole in µm.
        phi: Tangent angle φ in rad (0 at the pole, π/2 at the equator).
        r: Distance from the tube axis in µm.
        z: Axial position in µm (0 at the pole, negative towards the shank).
        kappa_s: Meridional curvature κs in µm⁻¹.
        kappa_theta: Circumferential curvature κθ = sin φ / r in µm⁻¹.
        nu: Flow coupling ν at each point.
        iterations: Fixed-point iterations (method "iteration") or root-finding
            steps (method "shooting") that the solve took (0 for a measured shape).
        solver_residual: Final residual of the solve (max relative change of
            κs for "iteration", ∣φ(S) − π/2∣ for "shooting"; 0 for a measured
            shape).
    """

    s: np.ndarray
    phi: np.ndarray
    r: np.ndarray
    z: np.ndarray
    kappa_s: np.ndarray
    kappa_theta: np.ndarray
    nu: np.ndarray
    iterations: int
    solver_residual: float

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

    def integrate(self, values: np.ndarray) -> float:
        r"""Integrate a quantity over the dome surface: ∫ values 2π r ds (µm² × unit)."""
        return float(integrate.simpson(2 * np.pi * self.r * values, x=self.s))

    @property
    def dome_area(self) -> float:
        """Surface area of the dome from pole to equator in µm²."""
        return self.integrate(np.ones_like(self.s))

    def stresses(self, pressure: float, thickness: float) -> tuple[np.ndarray, np.ndarray]:
        r"""Meridional and circumferential wall stresses (SI eqs. 5, 6 corrected).

        .. math::
            \sigma_s = \frac{p}{2\tau\kappa_\theta}, \qquad
            \sigma_\theta = \sigma_s \left(2 - \frac{\kappa_s}{\kappa_\theta}\right)

        Args:
            pressure: Turgor pressure p in MPa.
            thickness: Wall thickness τ in µm.

        Returns:
            (σs, σθ) in MPa.
        """
        check_positive("pressure", pressure)
        check_positive("thickness", thickness)
        sigma_s = pressure / (2 * thickness * self.kappa_theta)
        sigma_theta = sigma_s * (2 - self.kappa_s / self.kappa_theta)
        return sigma_s, sigma_theta

    def effective_stress(self, pressure: float, thickness: float) -> np.ndarray:
        r"""Effective stress σe of Dumais et al. (2006) in MPa.

        .. math::
            \sigma_e^2 = \nu(\sigma_\theta - \sigma_s)^2
                + (1 - \nu)(\sigma_\theta^2 + \sigma_s^2)
        """
        sigma_s, sigma_theta = self.stresses(pressure, thickness)
        nu = self.nu
        return np.sqrt(nu * (sigma_theta - sigma_s) ** 2 + (1 - nu) * (sigma_theta**2 + sigma_s**2))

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


# --- measured outlines (the inverse problem) -----------------------------------

#: Fewest points a measured outline may have.
MIN_CONTOUR_POINTS = 20
#: Remaining turn π/2 − φ (rad) between which the spline's w/κs is extrapolated
#: to the first guess of the equator (:func:`_equator_guess`).
EQUATOR_GUESS_WINDOW = (1e-4, 3e-2)
#: Exponents q of the dome's approach to the shank, a − r = c (z − z_e)^q
#: (:func:`_equator`): 3 where κs falls to zero linearly (ν′(1) ≠ 0), 4 where it
#: falls quadratically (ν′(1) = 0). A continuous ν reaching ½ gives no other
#: generic case; q = 2, a jump of κs (the hemisphere), lets noise pick it
#: wrongly (docs/model.md).
EQUATOR_EXPONENTS = (3, 4)
#: Remaining turns w_max (rad) of the nested windows of the equator's fit: from
#: the shank up to where the spline's w = π/2 − φ falls below w_max; 0.0125
#: to 0.8 in steps of √2 (the narrow ones need dense points, see
#: :data:`EQUATOR_DOME_POINTS`).
EQUATOR_WINDOWS = tuple(0.0125 * 2 ** (k / 2) for k in range(13))
#: Half-width Γ, in standard errors, of the confidence intervals of z_e that
#: the intersection rule compares across windows (:func:`_equator`).
EQUATOR_CONFIDENCE = 2.0
#: Fewest distinct heights of dome points (above z_e) in a window of the
#: equator's fit: two for the power law's c and z_e, and two to test it.
EQUATOR_DOME_POINTS = 4
#: Multiples of the points' scatter within which the dome's end counts as
#: unresolved from the shank (:func:`_unresolved`).
UNRESOLVED_SCATTER = 2.0
#: Unresolved fraction of S above which :func:`shape_from_contour` warns.
UNRESOLVED_WARNING = 0.1
#: Remaining turn (rad) within which the outline counts as a straight shank.
STRAIGHT = 0.05
#: Resampled fits that give the uncertainty band of ν.
NU_BAND_SAMPLES = 20


@dataclass(frozen=True)
class OutlineFit:
    """The smoothed meridian of a measured outline, from the pole to its end.

    All arrays are sampled densely in the spline's parameter and reach past
    the equator down the shank.

    Attributes:
        s: Arc length from the pole (µm).
        r, z: The smoothed meridian (µm; z = 0 at the pole).
        phi: Tangent angle φ (rad).
        kappa_s, kappa_theta: Curvatures (1/µm).
        nu: ν = (1 − κs/κθ)/2, unclipped.
        points: The measured points, symmetrised onto one half: (∣r∣, z) in µm
            relative to the fitted axis and pole, shape (2, n).
        smoothing: The spline penalty λ of the fit (µm³).
        scatter: RMS distance of the points from the fitted meridian (µm): the
            noise of each coordinate.
        unresolved: Length of the dome's end within twice the scatter of the
            shank cylinder (µm): S is extrapolated across it, and may be off by
            about as much (a resolution, not a confidence interval).
        exponent: The exponent q of the dome's approach to the shank,
            a − r ∝ (z − z_e)^q, in the window that sets S (:func:`_equator`).
        equator_window: That window's w_max (rad).
    """

    s: np.ndarray
    r: np.ndarray
    z: np.ndarray
    phi: np.ndarray
    kappa_s: np.ndarray
    kappa_theta: np.ndarray
    nu: np.ndarray
    points: np.ndarray
    smoothing: float
    scatter: float
    unresolved: float
    exponent: int
    equator_window: float


class UnresolvedEquatorWarning(UserWarning):
    """The points leave a large part of the dome's end unresolved from the shank."""


@dataclass(frozen=True)
class MeasuredShape(WallShape):
    """A :class:`WallShape` fitted to a measured outline (:func:`shape_from_contour`).

    Attributes:
        outline: The whole smoothed meridian and the points (:class:`OutlineFit`).
        nu_band: Standard deviation of ν at each ``s`` over fits to the
            fitted outline plus resampled residuals.
    """

    outline: OutlineFit
    nu_band: np.ndarray

    def nu_profile(self, u):
        """ν(u) on u = s/S for :func:`solve_wall_shape`: in [0, ½], ν(0) = 0, ν(1) = ½.

        The measured ν, with a linear correction that enforces the end
        conditions, clipped to [0, ½].
        """
        u = np.asarray(u, dtype=float)
        nu = np.interp(u, self.s / self.arc_length, self.nu)
        nu = nu - (1 - u) * self.nu[0] + u * (0.5 - self.nu[-1])
        return np.clip(nu, 0.0, 0.5)

    def re_solved(self) -> WallShape:
        """The forward shape of :meth:`nu_profile` and this radius (the SI's iteration,
        which evaluates ν once on its grid); solved once per shape."""
        return self._re_solved

    def re_solved_outline(self) -> np.ndarray:
        """The meridian of :meth:`re_solved`, then its shank as one straight segment down
        to the lowest measured point: (r, z) in µm, shape (n, 2)."""
        shape = self.re_solved()
        depth = max(0.0, -float(self.outline.points[1].min()) - shape.length)
        return np.column_stack(
            [np.append(shape.r, shape.radius), np.append(shape.z, shape.z[-1] - depth)]
        )

    def residual(self) -> tuple[float, float]:
        """Re-solve the shape from :meth:`nu_profile` and compare it with the points.

        Returns:
            (the largest distance of a measured point from the re-solved
            meridian continued by its shank, in µm; that distance / a),
            computed once per shape.
        """
        return self._residual

    @functools.cached_property
    def _re_solved(self) -> WallShape:
        return solve_wall_shape(self.nu_profile, self.radius, method="iteration", num_points=2001)

    @functools.cached_property
    def _residual(self) -> tuple[float, float]:
        distance = _distances(self.outline.points.T, self.re_solved_outline()).max()
        return float(distance), float(distance / self.radius)


def shape_from_contour(r, z, *, smoothing: float | None = None) -> MeasuredShape:
    r"""The wall shape that a measured meridian outline implies.

    The outline is smoothed by a pair of cubic smoothing splines r(t), z(t)
    in its chord length t (scipy's ``make_smoothing_spline``), fitted to the
    points and their mirror images so that r is odd and z even in t: the
    flanks are symmetrised about the fitted axis. From the fit,

    .. math::
        \varphi = \operatorname{atan2}(-z', r'), \quad
        \kappa_s = \frac{d\varphi}{ds}, \quad
        \kappa_\theta = \frac{\sin\varphi}{r}, \quad
        \nu = \frac{1}{2}\left(1 - \frac{\kappa_s}{\kappa_\theta}\right).

    The equator s = S is where the shank begins. Near it the dome falls
    short of the shank cylinder as a − r = c (z − z_e)^q, q = 3 or 4; that
    law is fitted to the points themselves in nested windows, the window
    chosen by the intersection of confidence intervals (:func:`_equator`),
    and S is the fit's arc length at the height z_e.

    S is ill-conditioned: a stretch of dome lies within the points' scatter
    of the cylinder (``outline.unresolved``), and S is extrapolated across
    it. Above a tenth of S this warns.

    Args:
        r: Distances from the growth axis in µm, ordered along the outline:
            signed (negative on one flank) for a whole outline, or ≥ 0 for
            one half from the pole.
        z: Positions along the growth axis in µm, increasing towards the apex.
        smoothing: The spline penalty λ in µm³, or None to set it from the
            points' scatter: the scatter σ² is the five-fold cross-validated
            error of the fit, and λ the largest one whose residual stays
            within it (the discrepancy principle; cross-validation alone
            under-smooths the curvatures).

    Returns:
        The :class:`MeasuredShape` from the pole to the equator (:data:`NUM_POINTS`
        points), with the whole fit in ``outline``.

    Raises:
        ValueError: for too few or non-finite points, an outline without a
            pole (it does not cross or reach the axis near its top), a
            shank that never becomes straight, or too few points where the
            dome turns into it.

    Warns:
        UnresolvedEquatorWarning: if more than :data:`UNRESOLVED_WARNING` of
            S is unresolved from the shank.
    """
    t, r, z = _chord_parameter(*_checked_outline(r, z))
    if smoothing is None:
        smoothing = _smoothing_from_scatter(t, (r, z))
    else:
        smoothing = check_positive("smoothing", smoothing)
    fit = _symmetric_fit(t, r, z, smoothing)
    points = np.stack([np.abs(r), z - fit["z0"]])
    equator, exponent, window = _equator(fit, points)
    scatter = _scatter(points, fit)
    unresolved = _unresolved(fit, equator, scatter)
    if unresolved > UNRESOLVED_WARNING * equator:
        warnings.warn(
            f"the outline leaves the last {unresolved:.3g} µm of the dome "
            f"({unresolved / equator:.0%} of S = {equator:.3g} µm) within "
            f"{UNRESOLVED_SCATTER:g}× its scatter ({scatter:.2g} µm) of the shank: S is "
            f"extrapolated across it, and S, the dome area and ν(u) on u = s/S may be off "
            f"by about as much",
            UnresolvedEquatorWarning, stacklevel=2,
        )  # fmt: skip
    s = np.linspace(0.0, equator, NUM_POINTS)
    dome = {
        name: np.interp(s, fit["s"], fit[name])
        for name in ("phi", "r", "z", "kappa_s", "kappa_theta", "nu")
    }
    outline = OutlineFit(
        fit["s"], fit["r"], fit["z"], fit["phi"], fit["kappa_s"], fit["kappa_theta"],
        fit["nu"], points, float(smoothing), scatter, unresolved, exponent, window,
    )  # fmt: skip
    return MeasuredShape(
        s=s, phi=dome["phi"], r=dome["r"], z=dome["z"], kappa_s=dome["kappa_s"],
        kappa_theta=dome["kappa_theta"], nu=dome["nu"], iterations=0,
        solver_residual=0.0, outline=outline,
        nu_band=_nu_band(t, r, z, fit, smoothing, s),
    )  # fmt: skip


def check_contour(r, z) -> None:
    """Raise ValueError for an outline that :func:`shape_from_contour` cannot take
    (too few or non-finite points, no pole); the shank is checked by the fit."""
    _chord_parameter(*_checked_outline(r, z))


def _checked_outline(r, z):
    """Finite 1-D arrays of equal length with enough points, the axis at r = 0."""
    r, z = np.asarray(r, dtype=float), np.asarray(z, dtype=float)
    if r.ndim != 1 or r.shape != z.shape:
        raise ValueError(f"r and z must be 1-D of equal length, got shapes {r.shape}, {z.shape}")
    if len(r) < MIN_CONTOUR_POINTS:
        raise ValueError(f"an outline needs at least {MIN_CONTOUR_POINTS} points, got {len(r)}")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(z))):
        raise ValueError("the outline has non-finite values (NaN or inf)")
    width = np.abs(r).max()
    if r.min() < -0.25 * width:  # a whole outline: centre it between its shank flanks
        low = z < z.min() + 0.2 * (z.max() - z.min())
        if not (np.any(low & (r > 0)) and np.any(low & (r < 0))):
            raise ValueError("the outline has no pole: its two flanks do not both reach the shank")
        r = r - 0.5 * (r[low & (r > 0)].mean() + r[low & (r < 0)].mean())
    elif r.min() < 0:
        raise ValueError("a half outline needs r ≥ 0 (or give the whole outline, signed)")
    return r, z


def _chord_parameter(r, z):
    """(t, r, z): t the chord length along the outline, 0 at the pole, increasing down
    the positive flank, with the points sorted by t."""
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    top = int(np.argmax(z))
    sign = np.sign(r)
    on_axis = np.nonzero((r[1:-1] == 0) & (sign[:-2] * sign[2:] < 0))[0] + 1
    crossings = np.union1d(np.nonzero(sign[:-1] * sign[1:] < 0)[0], on_axis)
    if len(crossings):  # a whole outline: the pole is where it crosses the axis
        k = crossings[np.argmin(np.abs(crossings - top))]
        pole = chord[k] + r[k] / (r[k] - r[k + 1]) * (chord[k + 1] - chord[k])
        t = (chord - pole) * np.sign(r[k + 1])
    else:  # one half: it must start (or end) near the axis, at the top
        if r.min() > 0.1 * r.max() or abs(z[np.argmin(r)] - z.max()) > 0.1 * np.ptp(z):
            raise ValueError("the outline has no pole: it neither crosses nor reaches the axis")
        if r[0] > r[-1]:
            r, z, chord = r[::-1], z[::-1], chord[-1] - chord[::-1]
        t = chord + r[0]
    order = np.argsort(t, kind="stable")
    return t[order], r[order], z[order]


def _smoothing_from_scatter(t, coordinates, folds=5) -> float:
    """λ by the discrepancy principle, with the scatter from cross-validation."""
    span = t.max() - t.min()
    grid = span**3 * 10.0 ** np.linspace(-13, 1, 29)  # half-decade steps
    index = np.arange(len(t))

    def cross_validated(lam):
        error = 0.0
        for fold in range(folds):
            test = index % folds == fold
            for values in coordinates:
                spline = interpolate.make_smoothing_spline(t[~test], values[~test], lam=lam)
                error += float(np.sum((spline(t[test]) - values[test]) ** 2))
        return error

    errors = [cross_validated(lam) for lam in grid]
    best = int(np.argmin(errors))
    allowed = errors[best]  # ≈ the scatter summed over the points and coordinates
    chosen = grid[best]
    for lam in grid[best + 1 :]:
        residual = sum(
            float(np.sum((interpolate.make_smoothing_spline(t, v, lam=lam)(t) - v) ** 2))
            for v in coordinates
        )
        if residual > allowed:
            break
        chosen = lam
    return float(chosen)


def _symmetric_fit(t, r, z, smoothing, count=4001) -> dict:
    """Smoothing splines of the points and their mirror images, r odd and z even in t.

    Returns:
        Arrays t (the chord parameter), s, r, z, phi, kappa_s, kappa_theta, nu
        from the pole (t = 0) to the end of the outline, and z0, the pole's
        height in the data.
    """
    mirrored = np.concatenate([-t[::-1], t])
    order = np.argsort(mirrored, kind="stable")
    keep = np.concatenate([[True], np.diff(mirrored[order]) > 1e-9 * np.ptp(t)])
    index = order[keep]
    radial = np.concatenate([-r[::-1], r])[index]
    axial = np.concatenate([z[::-1], z])[index]
    # each point counts twice, so twice the penalty keeps λ's balance with the data
    spline_r = interpolate.make_smoothing_spline(mirrored[index], radial, lam=2 * smoothing)
    spline_z = interpolate.make_smoothing_spline(mirrored[index], axial, lam=2 * smoothing)
    tt = np.linspace(0.0, np.abs(t).max(), count)

    def parity(spline, der, sign):
        return 0.5 * (spline(tt, der) + sign * (-1) ** der * spline(-tt, der))

    x, x1, x2 = (parity(spline_r, der, -1) for der in (0, 1, 2))
    y, y1, y2 = (parity(spline_z, der, 1) for der in (0, 1, 2))
    speed = np.hypot(x1, y1)
    s = integrate.cumulative_trapezoid(speed, tt, initial=0.0)
    phi = np.arctan2(-y1, x1)
    kappa_s = (y1 * x2 - x1 * y2) / speed**3
    kappa_theta = np.empty_like(s)
    kappa_theta[1:] = np.sin(phi[1:]) / x[1:]
    kappa_theta[0] = kappa_s[0]
    nu = 0.5 * (1 - kappa_s / kappa_theta)
    return dict(t=tt, s=s, r=x, z=y - y[0], phi=phi, kappa_s=kappa_s,
                kappa_theta=kappa_theta, nu=nu, z0=float(y[0]))  # fmt: skip


def _equator(fit, points) -> tuple[float, int, float]:
    r"""Arc length S where the dome meets the shank, with the exponent q and the
    window w_max (rad) that set it.

    Near the equator the meridian falls short of the shank cylinder r = a as

    .. math::
        a - r = c\,(z - z_e)_+^q, \qquad q \in \{3, 4\},

    since κs = (1 − 2ν) κθ falls to zero as (S − s)^(q−2) when ν reaches ½
    continuously. This is fitted by least
    squares (a, c, z_e) to the points (∣r∣, z) themselves, not to the spline,
    whose curvature is smeared over its resolution where κs meets zero. The
    fits run over nested windows, from the shank up to where the spline's
    remaining turn falls below each w_max of :data:`EQUATOR_WINDOWS`; in each
    the best-fitting q counts. A narrow window has little bias from the
    law's higher orders and a large variance, a wide one the reverse. The
    intersection of confidence intervals rule (Goldenshluger & Nemirovski,
    Math. Methods Stat. 1997; Katkovnik, IEEE Trans. Signal Process. 1999)
    takes the widest window whose z_e ± Γ σ(z_e), Γ = :data:`EQUATOR_CONFIDENCE`,
    overlaps those of all narrower ones. S is the fit's arc length at z_e.

    Raises:
        ValueError: if no window holds :data:`EQUATOR_DOME_POINTS` dome points.
    """
    guess = _equator_guess(fit["s"], fit["phi"], fit["kappa_s"])
    start = (
        float(np.interp(guess, fit["s"], fit["r"])),
        float(np.interp(guess, fit["s"], fit["z"])),
    )
    remaining = np.pi / 2 - fit["phi"]
    low, high, chosen = -np.inf, np.inf, None
    for turn in EQUATOR_WINDOWS:
        straighter = remaining < turn
        if not straighter.any():  # the spline never gets this straight
            continue
        top = fit["z"][np.argmax(straighter)]
        estimate = _approach_fit(points[:, points[1] < top], start, fit["z"][-1])
        if estimate is None:
            continue
        height, error, exponent = estimate
        low = max(low, height - EQUATOR_CONFIDENCE * error)
        high = min(high, height + EQUATOR_CONFIDENCE * error)
        if low > high:  # this window's z_e leaves the narrower ones' intervals
            break
        chosen = (height, exponent, turn)
    if chosen is None:
        raise ValueError(
            f"the outline has fewer than {EQUATOR_DOME_POINTS} points on the dome's last "
            f"{EQUATOR_WINDOWS[-1]:g} rad of turn into the shank: the equator cannot be fitted"
        )
    height, exponent, turn = chosen
    return _arc_length_at_height(fit, height), exponent, turn


def _approach_fit(points, start, bottom) -> tuple[float, float, int] | None:
    """(z_e, its standard error, q) of the best of a − r = c (z − z_e)₊^q, q in
    :data:`EQUATOR_EXPONENTS`, fitted to the points (∣r∣, z) in µm, shape (2, n).

    Args:
        start: The guessed (a, z_e) in µm.
        bottom: The lowest height of the fit (µm); z_e must lie above it.

    Returns:
        None if fewer than :data:`EQUATOR_DOME_POINTS` distinct heights lie
        above the guessed or the fitted z_e, or z_e falls below the fit's end.
    """
    r, z = points
    radius, height = start
    if _distinct_heights(z[z > height]) < EQUATOR_DOME_POINTS:
        return None
    top = z.max()
    best = None
    for exponent in EQUATOR_EXPONENTS:  # parameters a, log c (c > 0: inside the cylinder), z_e
        scale = max(radius - r[np.argmax(z)], 1e-12) / (top - height) ** exponent

        def residual(p, exponent=exponent):
            return r - p[0] + np.exp(p[1]) * np.maximum(z - p[2], 0.0) ** exponent

        with np.errstate(over="ignore", invalid="ignore"):  # trial steps may overflow
            solution = optimize.least_squares(
                residual, [radius, np.log(scale), height], method="lm"
            )
        if np.isfinite(solution.cost) and (best is None or solution.cost < best[0].cost):
            best = (solution, exponent)
    if best is None:
        return None
    solution, exponent = best
    variance = 2 * solution.cost / (len(z) - 3)
    try:
        covariance = np.linalg.inv(solution.jac.T @ solution.jac) * variance
    except np.linalg.LinAlgError:
        return None
    fitted, spread = float(solution.x[2]), float(covariance[2, 2])
    dome = _distinct_heights(z[z > fitted])
    if not (bottom < fitted and dome >= EQUATOR_DOME_POINTS and 0 < spread < np.inf):
        return None  # a negative variance: the normal equations are singular in round-off
    return fitted, math.sqrt(spread), exponent


def _distinct_heights(z) -> int:
    """How many of the heights z (µm) differ by more than round-off (10⁻⁹ µm): the two
    flanks of a mirror-symmetric outline give one height each."""
    return int(len(z) and 1 + np.sum(np.diff(np.sort(z)) > 1e-9))


def _arc_length_at_height(fit, height) -> float:
    """The fit's arc length s (µm) where its meridian first descends below `height`."""
    k = max(int(np.argmax(fit["z"] < height)), 1)
    (s0, s1), (z0, z1) = fit["s"][k - 1 : k + 1], fit["z"][k - 1 : k + 1]
    return float(s0 + (z0 - height) / (z0 - z1) * (s1 - s0))


def _equator_guess(s, phi, kappa_s) -> float:
    """A first S (µm), the start of :func:`_equator`'s fit: the spline's remaining
    turn w = π/2 − φ falls to zero as (S − s)^p, so w/κs = (S − s)/p, fitted on
    :data:`EQUATOR_GUESS_WINDOW` and extrapolated to zero.

    Raises:
        ValueError: if φ never comes within :data:`STRAIGHT` rad of π/2
            before the last 5 % of the outline (a shank that never becomes
            straight).
    """
    low, high = EQUATOR_GUESS_WINDOW
    remaining = np.pi / 2 - phi
    inside = s <= 0.95 * s[-1]
    straight = np.nonzero(inside & (np.abs(remaining) < STRAIGHT))[0]
    if len(straight) == 0:
        raise ValueError(
            f"the outline's shank never becomes straight: its tangent stays "
            f"{np.abs(remaining[inside]).min():.2g} rad or more from the growth axis "
            f"(a measured outline must reach the cylindrical shank)"
        )
    below = np.nonzero(inside & (remaining < low))[0]
    end = below[0] if len(below) else int(np.argmin(np.where(inside, remaining, np.inf)))
    window = (np.arange(len(s)) < end) & (remaining > low) & (remaining < high) & (kappa_s > 0)
    if window.sum() >= 8:
        ratio = remaining[window] / kappa_s[window]  # = (S − s)/p
        for degree in (2, 1):
            roots = np.roots(np.polyfit(s[window], ratio, degree))
            roots = roots[np.isreal(roots)].real
            roots = roots[(roots > s[window][0]) & (roots < s[-1])]
            if len(roots):
                return float(roots.min())
    return float(s[end])


def _unresolved(fit, equator, scatter) -> float:
    """Length (µm) of the dome's end that the fit keeps within twice the points' scatter
    of the shank cylinder r = a: the points cannot tell it from shank."""
    s, r = fit["s"], fit["r"]
    deficit = np.interp(equator, s, r) - r
    resolved = np.nonzero((s < equator) & (deficit > UNRESOLVED_SCATTER * scatter))[0]
    return float(equator - (s[resolved[-1]] if len(resolved) else 0.0))


def _fitted_points(t, fit) -> tuple[np.ndarray, np.ndarray]:
    """The fit (r, z) at the points' chord parameters t, in the data's frame (µm)."""
    along = np.abs(t)
    return (
        np.sign(t) * np.interp(along, fit["t"], fit["r"]),
        np.interp(along, fit["t"], fit["z"]) + fit["z0"],
    )


def _scatter(points, fit) -> float:
    """RMS distance of the points (∣r∣, z − z0), shape (2, n), from the fitted meridian
    (µm): the noise σ of each coordinate, since isotropic noise has σ along the normal too."""
    distance = _distances(points.T, np.stack([fit["r"], fit["z"]], 1))
    return float(np.sqrt(np.mean(distance**2)))


def _distances(points, curve) -> np.ndarray:
    """Distance of each point from the polyline through `curve` (both shape (n, 2), µm)."""
    nearest = spatial.cKDTree(curve).query(points)[1]
    best = np.full(len(points), np.inf)
    for start in (np.maximum(nearest - 1, 0), np.minimum(nearest, len(curve) - 2)):
        a, b = curve[start], curve[start + 1]
        along = np.clip(np.sum((points - a) * (b - a), 1) / np.sum((b - a) ** 2, 1), 0, 1)
        best = np.minimum(best, np.linalg.norm(points - a - along[:, None] * (b - a), axis=1))
    return best


def _nu_band(t, r, z, fit, smoothing, s, samples=NU_BAND_SAMPLES) -> np.ndarray:
    """Standard deviation of ν(s) over fits to the fit plus resampled residuals."""
    rng = np.random.default_rng(0)  # the band is part of the result: reproducible
    smooth_r, smooth_z = _fitted_points(t, fit)
    residual_r, residual_z = r - smooth_r, z - smooth_z
    values = []
    for _ in range(samples):
        pick = rng.integers(0, len(t), (2, len(t)))
        sample = _symmetric_fit(
            t, smooth_r + residual_r[pick[0]], smooth_z + residual_z[pick[1]], smoothing
        )
        values.append(np.interp(s, sample["s"], sample["nu"]))
    return np.std(values, axis=0)


def read_contour(path) -> tuple[np.ndarray, np.ndarray]:
    """The points (r, z) in µm of an outline CSV: columns ``r,z``, a header, ``#`` comments.

    Raises:
        ValueError: if the file cannot be read, lacks the columns, or has bad rows.
    """
    try:
        with open(path, encoding="utf-8") as file:
            lines = [(number, line.split("#")[0].strip()) for number, line in enumerate(file, 1)]
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: cannot read the outline ({err})") from err
    rows = [(number, line) for number, line in lines if line]
    if not rows:
        raise ValueError(f"{path}: the outline file is empty")
    header = [name.strip() for name in rows[0][1].split(",")]
    if "r" not in header or "z" not in header:
        raise ValueError(
            f"{path}: an outline needs a header with the columns r,z (µm), got {header}"
        )
    columns = [header.index("r"), header.index("z")]
    points = []
    for number, line in rows[1:]:
        fields = line.split(",")
        try:
            points.append([float(fields[column]) for column in columns])
        except (ValueError, IndexError):
            raise ValueError(f"{path}, line {number}: expected numbers r,z, got {line!r}") from None
    values = np.array(points, dtype=float).reshape(-1, 2)
    return values[:, 0], values[:, 1]


def synthetic_contour(nu="sine", radius: float | None = None, *, num_points: int = 100,
                      noise: float = 0.0, shank: float = 1.0, rng=None):  # fmt: skip
    """A whole outline of a solved shape, as a micrograph would give it.

    The meridian of :func:`solve_wall_shape` continued by `shank` × a of
    straight shank, on both flanks (r < 0 on one), sampled at `num_points`
    points equidistant in arc length, with Gaussian noise of `noise` × a (µm)
    on each coordinate.

    Returns:
        (r, z, the solved :class:`WallShape`)
    """
    shape = solve_wall_shape(nu, radius)
    a = shape.radius
    arc = np.linspace(-(shape.arc_length + shank * a), shape.arc_length + shank * a, num_points)
    beyond = np.maximum(np.abs(arc) - shape.arc_length, 0.0)
    along = np.minimum(np.abs(arc), shape.arc_length)
    r = np.sign(arc) * np.interp(along, shape.s, shape.r)
    z = np.interp(along, shape.s, shape.z) - beyond
    if noise:
        rng = np.random.default_rng() if rng is None else rng
        r = r + rng.normal(0.0, noise * a, num_points)
        z = z + rng.normal(0.0, noise * a, num_points)
    return r, z, shape


@dataclass(frozen=True)
class WallParameters:
    """Parameters of the cell-wall model (part 1); see :mod:`pollenpde.parameters`."""

    radius: float = positive(
        DEFAULT_RADIUS,
        "Tube radius a",
        unit="µm",
        source="choice: with nu = 'sine' the dome area is the SI's S_A = 415 µm² (0.01 %)",
    )
    nu: str = parameter(
        DEFAULT_NU_PROFILE,
        "Flow-coupling profile ν(u), u = s/S",
        source="choice: ν = ½ sin²(πu/2), smooth at both ends",
        choices=tuple(NU_PROFILES),
    )
    growth_rate_per_min: float = positive(
        GROWTH_RATE_PER_MIN, "Axial growth rate v_g", unit="µm/min", source="SI"
    )
    pressure: float = positive(
        0.2, "Turgor pressure p", unit="MPa", source="choice: typical turgor; scales stresses only"
    )
    thickness: float = positive(
        0.2,
        "Wall thickness τ",
        unit="µm",
        source="choice; scales the stresses and the uncalibrated deposition rate only",
    )
    num_points: int = parameter(
        NUM_POINTS, "Points along the meridian", unit="points", source="choice", low=11
    )
    method: str = parameter(
        "shooting", "Shape solver: ODE shooting or the SI's fixed-point iteration (eqs. 14–16)",
        source="choice; both agree to 1e-10", choices=tuple(SHAPE_METHODS),
    )  # fmt: skip

    def __post_init__(self):
        validate(self)

    def make_shape(self) -> WallShape:
        """The solved dome shape of these parameters."""
        return solve_wall_shape(
            self.nu, self.radius, method=self.method, num_points=self.num_points
        )

    @property
    def growth_rate(self) -> float:
        """Axial growth rate v_g in µm/s."""
        return self.growth_rate_per_min / 60


def shape_summary(params: WallParameters, shape: WallShape) -> tuple[dict, dict]:
    """The numbers of a solved dome (main Figs. 2A, 2B), with units.

    Checks the shape against the other solver, the deposition balance
    ∫R dA = 2π a τ v_g and Laplace's law at the equator.

    Returns:
        (values, units)
    """
    deposition = shape.deposition_rate(params.growth_rate, params.thickness)
    expected = 2 * math.pi * shape.radius * params.thickness * params.growth_rate
    mean_rate = mean_fusion_rate()  # µm/min
    calibrated = shape.calibrated_deposition_rate(mean_rate / 60) * 60  # µm/min
    sigma_s, sigma_theta = shape.stresses(params.pressure, params.thickness)
    values = {
        "radius": shape.radius,
        "arc_length": shape.arc_length,
        "dome_length": shape.length,
        "dome_area": shape.dome_area,
        "dome_area_si": APEX_AREA,
        "tip_curvature": float(shape.kappa_s[0]),
        **(
            _fit_summary(shape)
            if isinstance(shape, MeasuredShape)
            else _solver_summary(params, shape)
        ),
        "deposition_balance_error": abs(shape.integrate(deposition) / expected - 1),
        "mean_fusion_rate": mean_rate,
        "mean_fusion_rate_si": SI_MEAN_FUSION_RATE,
        "peak_deposition_rate": float(calibrated.max()),
        "sigma_pole": float(sigma_s[0]),
        "sigma_theta_equator": float(sigma_theta[-1]),
        "laplace_stress": params.pressure * shape.radius / params.thickness,
    }
    units = {
        "radius": "µm", "arc_length": "µm", "dome_length": "µm", "dome_area": "µm²",
        "dome_area_si": "µm²", "tip_curvature": "1/µm",
        "method_difference": "max |Δr|, |Δz| between methods / a",
        "deposition_balance_error": "|∫R dA / (2π a τ v_g) − 1|",
        "mean_fusion_rate": "µm/min (N_V V_ves / S_A)", "mean_fusion_rate_si": "µm/min (printed)",
        "peak_deposition_rate": "µm/min", "sigma_pole": "MPa",
        "sigma_theta_equator": "MPa", "laplace_stress": "MPa (p a / τ)",
        "smoothing": "µm³ (spline penalty λ)", "scatter": "µm (RMS distance from the fit)",
        "unresolved": f"µm (end of the dome within {UNRESOLVED_SCATTER:g} × scatter of the shank)",
        "unresolved_fraction": "of S",
        "equator_exponent": "q of a − r ∝ (z − z_e)^q at the equator",
        "outline_distance": "µm (largest, measured vs re-solved from ν)",
        "outline_distance_fraction": "of a", "nu_band_max": "largest s.d. of ν on the dome",
    }  # fmt: skip
    return values, units


def _solver_summary(params: WallParameters, shape: WallShape) -> dict:
    """The solve's steps and its difference from the other method (max ∣Δr∣, ∣Δz∣ / a)."""
    other_method = "iteration" if params.method == "shooting" else "shooting"
    other = dataclasses.replace(params, method=other_method).make_shape()
    s_common = np.linspace(0, shape.arc_length, 201)
    difference = max(
        np.max(np.abs(np.interp(s_common, shape.s, a) - np.interp(s_common, other.s, b)))
        for a, b in ((shape.r, other.r), (shape.z, other.z))
    )
    return {
        "method": params.method,
        "solver_steps": shape.iterations,
        "method_difference": float(difference / shape.radius),
    }


def _fit_summary(shape: MeasuredShape) -> dict:
    """How well a measured outline is fitted and re-solved from its ν."""
    distance, fraction = shape.residual()
    return {
        "points": int(shape.outline.points.shape[1]),
        "smoothing": shape.outline.smoothing,
        "scatter": shape.outline.scatter,
        "unresolved": shape.outline.unresolved,
        "unresolved_fraction": shape.outline.unresolved / shape.arc_length,
        "equator_exponent": shape.outline.exponent,
        "outline_distance": distance,
        "outline_distance_fraction": fraction,
        "nu_band_max": float(shape.nu_band.max()),
    }
