r"""The dome that a deposition profile builds: the inverse of :meth:`WallShape.deposition_rate`.

Orthogonal growth at axial speed :math:`v_g` with constant wall thickness
:math:`\tau` deposits :math:`R = \tau v_g \cos\varphi\,(\kappa_s + \kappa_\theta)`.
With :math:`dr/ds = \cos\varphi` this is
:math:`R = (\tau v_g / r)\, d(r \sin\varphi)/ds`, so

.. math::
    \tau v_g\, r(s) \sin\varphi(s) = \int_0^s r(s')\, R(s')\, ds' =: M(s),

mass balance across the parallel circle at s: what the cap above s deposits
leaves across that circle. Given R(s), the meridian follows from

.. math::
    \frac{dr}{ds} = \sqrt{1 - q^2}, \qquad \frac{dM}{ds} = r R, \qquad
    \frac{dz}{ds} = -q, \qquad q = \sin\varphi = \frac{M}{\tau v_g\, r},

with r = M = z = 0 at the pole, where κ₀ = R(0) / (2 τ v_g). The dome ends
at the equator s = S, where q = 1 and r = a, so the radius follows from the
total, ∫ R dA = 2π a τ v_g.

Near the equator the forward problem is unstable: with q = 1 − ε, a
perturbation grows like exp(∫ ds / (r √(2ε))), and a forward shot from the
pole with a profile correct to 1e-9 turns back from the shank at 0.75 S (the
sine dome). Backwards from the equator the same term damps. So the meridian
is shot from both ends, forward from the pole and backward from the equator
(r = a, M = τ v_g a there), and the two unknowns, a and the amplitude
c = 1/(τ v_g) that closes the dome, are found by Newton's method so that r
and M agree where the two shots meet. Both shots are fixed-step RK4 on one
fine grid, so the mismatch is a smooth function of (a, c).

Units: lengths in µm, R in µm/s (volume of wall per area and time), v_g in
µm/s, τ in µm.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from scipy import interpolate

from ...core.checks import check_count, check_positive
from ...core.failures import Failure
from ...numerics.shooting import (
    ShotsDidNotMeet,
    ShotsLeftTheDomain,
    fixed_step_rk4,
    newton_match,
)
from .shape import NUM_POINTS, WallShape

#: Largest ∣c τ v_g − 1∣ that :func:`shape_from_deposition` accepts: how far the
#: profile's total may miss the closure 2π a τ v_g (a profile sampled from a solved
#: shape misses by about 1e-9).
CLOSURE_TOLERANCE = 1e-3
#: Bisections of the amplitude whose forward shot grazes q = 1: Newton's start (2⁻³⁰).
GUESS_BISECTIONS = 30
#: The largest mismatch of r and c M (/ a) where the shots meet that closes the dome:
#: above the round-off of the shots (1e-13 stalled at 2e-13 once in 48 sweep points).
CLOSURE_MISMATCH = 1e-11
#: The message of a deposition that no amplitude closes.
NO_CLOSURE = "no dome closes this deposition profile into a shank at S"
#: RK4 steps of the fine grid per step of the returned shape.
SUBSTEPS = 20
#: The shots meet where the forward one reaches sin φ = MATCH_SINE, or at S/2 if
#: that is earlier: the forward shot is accurate there, and the backward one damps.
MATCH_SINE = 0.9


@dataclass(frozen=True)
class GrownShape(WallShape):
    """A :class:`WallShape` built by a deposition profile (:func:`shape_from_deposition`).

    Attributes:
        deposition: R(s) at ``s`` in µm/s as closed: the given profile × ``closure``.
        growth_rate: Axial growth rate v_g in µm/s.
        thickness: Wall thickness τ in µm.
        closure: The factor c τ v_g by which the profile had to be scaled to close
            the dome into the shank at its end (1 for a consistent profile).
    """

    deposition: np.ndarray
    growth_rate: float
    thickness: float
    closure: float


class NoTipError(Failure, ValueError):
    """A deposition profile that builds no tip: no convex apex, or no closure into a shank
    (its :attr:`reason` says which)."""

    reason = "no tip"


def shape_from_deposition(
    deposition: Callable | tuple,
    *,
    growth_rate: float,
    thickness: float,
    arc_length: float | None = None,
    num_points: int = NUM_POINTS,
    tolerance: float = CLOSURE_TOLERANCE,
) -> GrownShape:
    """The dome that the deposition rate R(s) builds at growth rate v_g and thickness τ.

    The inverse of :meth:`WallShape.deposition_rate`: for the R(s) of a shape
    it gives that shape back (to about 3e-6 a for the built-in ν profiles).

    Args:
        deposition: R(s) in µm/s on the arc length s ∈ [0, S] from the pole in µm:
            a vectorised callable (then `arc_length` gives S), or arrays (s, R)
            with s from 0 to S, interpolated monotonically (PCHIP).
        growth_rate: Axial growth rate v_g in µm/s.
        thickness: Wall thickness τ in µm.
        arc_length: S in µm for a callable, where the dome meets the shank.
        num_points: Points of the returned meridian.
        tolerance: Largest ∣c τ v_g − 1∣ accepted, the relative amount by which
            the profile may miss closing the dome at S.

    Returns:
        A :class:`GrownShape` with r(S) = a = ∫R dA / (2π τ v_g).

    Raises:
        NoTipError: if R(0) ≤ FLAT_APEX × max R (κ₀ = R(0)/(2 τ v_g) ≈ 0: no convex apex), if
            the total is too small to turn the wall parallel to the axis by S,
            or so large that sin φ would exceed 1 before S.
        ValueError: for a profile that is not finite and ≥ 0, or bad arguments.
    """
    check_positive("growth_rate", growth_rate)
    check_positive("thickness", thickness)
    s, rate = _sampled_profile(deposition, arc_length, check_count("num_points", num_points, 11))
    dome = close_dome(s, rate)
    closure = dome.amplitude * thickness * growth_rate
    if closure > 1 + tolerance:
        raise NoTipError(
            f"the deposition is too small to close the dome: ∫R dA would have to be "
            f"{closure:.4g} times larger to turn the wall parallel to the axis by "
            f"S = {s[-1]:.4g} µm (2π a τ v_g with the a it reaches)",
            reason="no closure",
        )
    if closure < 1 - tolerance:
        raise NoTipError(
            f"the deposition is too large for the dome: sin φ would exceed 1 before "
            f"the profile ends at S = {s[-1]:.4g} µm (it closes only at {closure:.4g} "
            f"times the given R, or with a faster growth_rate or a thicker wall)",
            reason="no closure",
        )
    return dome.shape(growth_rate=growth_rate, thickness=thickness)


def profile_arrays(deposition) -> tuple[np.ndarray, np.ndarray]:
    """The arrays (s, R) of a deposition profile given as arrays, checked: 1-D, of one
    length, at least 4 points, s from 0 (the pole) increasing.

    Raises:
        ValueError: naming what is wrong.
    """
    s_given, r_given = (np.asarray(v, dtype=float) for v in deposition)
    if s_given.ndim != 1 or s_given.shape != r_given.shape or len(s_given) < 4:
        raise ValueError("deposition arrays (s, R) must be 1-D, of one length, >= 4 points")
    if s_given[0] != 0 or np.any(np.diff(s_given) <= 0):
        raise ValueError("the arc lengths s must start at 0 (the pole) and increase")
    return s_given, r_given


def _sampled_profile(deposition, arc_length, num_points):
    """(s, R) on SUBSTEPS × (num_points − 1) + 1 equidistant points of [0, S], checked."""
    if callable(deposition):
        if arc_length is None:
            raise ValueError("arc_length (S, µm) is needed with a callable deposition R(s)")
        length = check_positive("arc_length", arc_length)
        func = deposition
    else:
        if arc_length is not None:
            raise ValueError("arc_length goes with a callable; arrays (s, R) end at s[-1]")
        s_given, r_given = profile_arrays(deposition)
        length = float(s_given[-1])
        func = interpolate.PchipInterpolator(s_given, r_given)
    s = np.linspace(0.0, length, SUBSTEPS * (num_points - 1) + 1)
    rate = np.broadcast_to(np.asarray(func(s), dtype=float), s.shape).copy()
    if not np.all(np.isfinite(rate)) or rate.min() < -1e-9 * np.abs(rate).max():
        raise ValueError("the deposition rate R(s) must be finite and >= 0 on [0, S]")
    rate = np.maximum(rate, 0.0)  # round-off at the equator, where cos φ = 0
    check_convex_apex(rate)
    return s, rate


#: R(0) below this part of the peak deposition counts as no convex apex: κ₀ = R(0)/(2 τ v_g)
#: would be that small a part of the dome's curvature.
FLAT_APEX = 1e-9


def check_convex_apex(rate: np.ndarray) -> None:
    """Raise NoTipError unless R(0) = `rate[0]` > FLAT_APEX × max R (a convex apex)."""
    if not rate.max() > 0:
        raise NoTipError(
            "no deposition: R(s) is zero on the whole dome, nothing builds a tip",
            reason="no deposition",
        )
    if not rate[0] > FLAT_APEX * rate.max():
        raise NoTipError(
            f"no convex apex: R(0) = {rate[0]:.3g} µm/s, {rate[0] / rate.max():.3g} of the "
            f"peak, gives the apex curvature κ₀ = R(0)/(2 τ v_g) ≈ 0",
            reason="no convex apex",
        )


@dataclass(frozen=True)
class ClosedDome:
    """The meridian that a deposition profile closes into a shank, before v_g and τ.

    Attributes:
        s: Arc length on the fine grid (µm).
        rate: R(s) on it (µm/s), as given.
        r, z: The meridian on it (µm).
        q: sin φ on it.
        amplitude: c = 1/(τ v_g) in s/µm² that closes the dome: q = c M / r.
        iterations: Newton steps of the closure.
        residual: The final mismatch of the two shots where they meet (/ a).
    """

    s: np.ndarray
    rate: np.ndarray
    r: np.ndarray
    z: np.ndarray
    q: np.ndarray
    amplitude: float
    iterations: int
    residual: float

    @property
    def radius(self) -> float:
        """a = r(S) in µm."""
        return float(self.r[-1])

    def shape(self, *, growth_rate: float, thickness: float) -> GrownShape:
        """The :class:`GrownShape` on every SUBSTEPS-th point of the fine grid."""
        phi = np.arcsin(np.clip(self.q, 0.0, 1.0))
        kappa_theta = np.empty_like(self.s)
        kappa_theta[1:] = self.q[1:] / self.r[1:]
        kappa_theta[0] = 0.5 * self.amplitude * self.rate[0]
        kappa_s = _meridional_curvature(self, phi, kappa_theta)
        keep = slice(None, None, SUBSTEPS)
        closure = self.amplitude * growth_rate * thickness
        return GrownShape(
            s=self.s[keep], phi=phi[keep], r=self.r[keep], z=self.z[keep],
            kappa_s=kappa_s[keep], kappa_theta=kappa_theta[keep],
            nu=0.5 * (1 - kappa_s[keep] / kappa_theta[keep]), iterations=self.iterations,
            solver_residual=self.residual, deposition=self.rate[keep] * closure,
            growth_rate=growth_rate, thickness=thickness, closure=closure,
        )  # fmt: skip


#: Below this cos φ, κs is read off the slope of φ instead of c R / cos φ − κθ.
FLAT_COSINE = 1e-2


def _meridional_curvature(dome: ClosedDome, phi, kappa_theta) -> np.ndarray:
    """κs = c R / cos φ − κθ (from R = τ v_g cos φ (κs + κθ)), or dφ/ds where cos φ is small."""
    cosine = np.sqrt(np.maximum(0.0, 1 - dome.q**2))
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa_s = dome.amplitude * dome.rate / cosine - kappa_theta
    flat = cosine < FLAT_COSINE
    kappa_s[flat] = np.gradient(phi, dome.s)[flat]
    return kappa_s


def close_dome(s: np.ndarray, rate: np.ndarray, max_iter: int = 50) -> ClosedDome:
    """Shoot the meridian of R(s) from both ends and close it (the module docstring).

    Args:
        s: Equidistant arc lengths from 0 to S (µm).
        rate: R(s) there, > 0 at the pole (µm/s).
        max_iter: Newton steps allowed.

    Raises:
        NoTipError: if no amplitude closes the dome at S.
        RuntimeError: if Newton's method does not converge.
    """
    step = s[1] - s[0]
    amplitude, radius, meet = _first_guess(rate, step)

    def mismatch(x, _base):
        return _mismatch(rate, step, meet, x), None

    def accept(x):
        if not (np.all(np.isfinite(x)) and x[0] > 0 and x[1] > 0):
            raise NoTipError(NO_CLOSURE, reason="no closure")

    try:
        (amplitude, radius), _, residual, iteration = newton_match(
            mismatch, [amplitude, radius], tolerance=CLOSURE_MISMATCH, max_steps=max_iter,
            accept=accept,
        )  # fmt: skip
    except ShotsLeftTheDomain as err:
        raise NoTipError(NO_CLOSURE, reason="no closure") from err
    except ShotsDidNotMeet as err:
        raise RuntimeError(
            f"the dome's closure did not converge (mismatch {err.mismatch:.3g} a)"
        ) from err
    (r_f, m_f, z_f), (r_b, m_b, z_b) = _shots(rate, step, meet, amplitude, radius)
    r = np.concatenate([r_f, r_b[::-1][1:]])
    m = np.concatenate([m_f, m_b[::-1][1:]])
    z = np.concatenate([z_f, (z_b[::-1] - z_b[-1] + z_f[-1])[1:]])
    q = np.zeros_like(r)
    q[1:] = np.minimum(1.0, amplitude * m[1:] / r[1:])
    return ClosedDome(s, rate, r, z, q, float(amplitude), iteration, residual)


def _first_guess(rate, step):
    """The amplitude whose forward shot just grazes q = 1, the radius where it does,
    and the index where the shots meet."""
    count = len(rate)
    low, high = 0.0, 1.0
    while _shoot_forward(rate, step, high, count - 1)[1] < 0:  # not yet turned
        low, high = high, 2 * high
        if high > 1e300:
            raise NoTipError(NO_CLOSURE, reason="no closure")
    for _ in range(GUESS_BISECTIONS):
        middle = 0.5 * (low + high)
        if _shoot_forward(rate, step, middle, count - 1)[1] < 0:
            low = middle
        else:
            high = middle
    (r, m, _), turned = _shoot_forward(rate, step, high, count - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        q = np.where(r > 0, high * m / r, 0.0)
    reached = np.flatnonzero(q >= MATCH_SINE)
    meet = min(count // 2, int(reached[0]) if len(reached) else count // 2)
    return high, float(r[turned]), max(meet, 1)


def _shots(rate, step, meet, amplitude, radius):
    forward, _ = _shoot_forward(rate, step, amplitude, meet)
    backward = _rk4(rate[meet:][::-1].copy(), -step, amplitude, radius, radius / amplitude)
    return forward, backward


def _shoot_forward(rate, step, amplitude, end):
    """The forward shot to index `end`, and where it turned (index, or −1 if it did not)."""
    r, m, z = _rk4(rate[: end + 1].copy(), step, amplitude, 0.0, 0.0)
    return (r, m, z), _turned_at(r, m, amplitude)


@numba.njit(cache=True)
def _turned_at(r, m, amplitude):
    for k in range(1, len(r)):
        if amplitude * m[k] >= r[k]:
            return k
    return -1


def _mismatch(rate, step, meet, x):
    """(r_f − r_b, c (M_f − M_b)) / a where the shots meet."""
    amplitude, radius = x
    (r_f, m_f, _), (r_b, m_b, _) = _shots(rate, step, meet, amplitude, radius)
    return np.array([r_f[-1] - r_b[-1], amplitude * (m_f[-1] - m_b[-1])]) / radius


@numba.njit(cache=True)
def _rates(y, k, rate, amplitude):  # pragma: no cover (compiled)
    """(dr/ds, dM/ds, dz/ds) at y = (r, M, z) for the deposition rate[k]."""
    r, m = y[0], y[1]
    q = min(amplitude * m / r, 1.0) if r > 0 else 0.0
    return math.sqrt(1 - q * q), r * rate[k], -q


@numba.njit(cache=True)
def _along(y, h, a):  # pragma: no cover (compiled)
    """y + h a of two 3-tuples."""
    return (y[0] + h * a[0], y[1] + h * a[1], y[2] + h * a[2])


#: One RK4 step of (r, M, z) from the half-step sample k of R.
_rk4_step = fixed_step_rk4(_rates, _along)


@numba.njit(cache=True)
def _rk4(rate, step, amplitude, r0, m0):  # pragma: no cover (compiled)
    """Fixed-step RK4 of (r, M, z) over the samples `rate` (R at every step, midpoints
    linearly interpolated), from (r0, M0, 0); q = c M / r, capped at 1."""
    count = len(rate)
    samples = np.empty(2 * count - 1)
    samples[::2] = rate
    samples[1::2] = 0.5 * (rate[:-1] + rate[1:])
    path = np.empty((3, count))
    y = (r0, m0, 0.0)
    path[0, 0], path[1, 0], path[2, 0] = y
    for k in range(count - 1):
        y = _rk4_step(y, 2 * k, 1, step, (samples, amplitude))
        path[0, k + 1], path[1, k + 1], path[2, k + 1] = y
    return path[0], path[1], path[2]
