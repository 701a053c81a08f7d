r"""Where a measured dome meets its shank: the equator's power-law fit.

Near the equator the meridian falls short of the shank cylinder r = a as
a − r = c (z − z_e)^q, q = 3 or 4 (:func:`fit_equator`); S is the fit's arc
length at z_e. :func:`equator_guess` gives the fit its first S. Lengths in µm,
angles in rad.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

#: Remaining turn π/2 − φ (rad) between which the spline's w/κs is extrapolated
#: to the first guess of the equator (:func:`equator_guess`).
EQUATOR_GUESS_WINDOW = (1e-4, 3e-2)


#: Exponents q of the dome's approach to the shank, a − r = c (z − z_e)^q
#: (:func:`fit_equator`): 3 where κs falls to zero linearly (ν′(1) ≠ 0), 4 where it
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
#: the intersection rule compares across windows (:func:`fit_equator`).
EQUATOR_CONFIDENCE = 2.0


#: Fewest distinct heights of dome points (above z_e) in a window of the
#: equator's fit: two for the power law's c and z_e, and two to test it.
EQUATOR_DOME_POINTS = 4


#: Remaining turn (rad) within which the outline counts as a straight shank.
STRAIGHT = 0.05


def fit_equator(fit, points) -> tuple[float, int, float]:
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
    guess = equator_guess(fit["s"], fit["phi"], fit["kappa_s"])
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
        estimate = approach_fit(points[:, points[1] < top], start, fit["z"][-1])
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
    return arc_length_at_height(fit, height), exponent, turn


def approach_fit(points, start, bottom) -> tuple[float, float, int] | None:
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
    if distinct_heights(z[z > height]) < EQUATOR_DOME_POINTS:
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
    dome = distinct_heights(z[z > fitted])
    if not (bottom < fitted and dome >= EQUATOR_DOME_POINTS and 0 < spread < np.inf):
        return None  # a negative variance: the normal equations are singular in round-off
    return fitted, math.sqrt(spread), exponent


def distinct_heights(z) -> int:
    """How many of the heights z (µm) differ by more than round-off (10⁻⁹ µm): the two
    flanks of a mirror-symmetric outline give one height each."""
    return int(len(z) and 1 + np.sum(np.diff(np.sort(z)) > 1e-9))


def arc_length_at_height(fit, height) -> float:
    """The fit's arc length s (µm) where its meridian first descends below `height`."""
    k = max(int(np.argmax(fit["z"] < height)), 1)
    (s0, s1), (z0, z1) = fit["s"][k - 1 : k + 1], fit["z"][k - 1 : k + 1]
    return float(s0 + (z0 - height) / (z0 - z1) * (s1 - s0))


def equator_guess(s, phi, kappa_s) -> float:
    """A first S (µm), the start of :func:`fit_equator`'s fit: the spline's remaining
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
