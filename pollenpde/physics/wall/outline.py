r"""The inverse problem: the wall shape that a measured meridian outline implies.

:func:`shape_from_contour` smooths the points with symmetric smoothing
splines, reads φ, κs, κθ and ν = (1 − κs/κθ)/2 off the fit, finds the equator
(:mod:`~pollenpde.physics.wall.equator`) and returns a :class:`MeasuredShape`
with the whole fit, the points' scatter, the unresolved end of the dome and an
uncertainty band of ν. :func:`synthetic_contour` makes outlines of solved
shapes to test it. Lengths in µm, curvatures in µm⁻¹.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import integrate, interpolate, spatial
from tqdm.auto import tqdm

from ...core.checks import check_positive
from ..constants import TIP_RADIUS
from .equator import fit_equator
from .shape import NUM_POINTS, WallShape, solve_wall_shape

#: Fewest points a measured outline may have.
MIN_CONTOUR_POINTS = 20
#: Most points a measured outline may have (a few hundred fix the shape as well; the fit
#: averages a denser one in groups of neighbours, :data:`FIT_POINTS`).
MAX_CONTOUR_POINTS = 5000
#: A step between neighbouring points longer than this part of the outline's diagonal
#: is a jump; points with jumps at more than a tenth of their steps are out of order
#: (20 ordered points step about 0.09 of it, shuffled ones mostly more than 0.2).
ORDER_JUMP = 0.2
#: Distance of the pole from the midline between the flanks, in units of the radius,
#: above which an outline warns, and above which it is refused as not one
#: axisymmetric tip (choice: flanks 1.3 times apart give 0.13, 3 times apart 0.5).
ASYMMETRY_WARNING, ASYMMETRY_REFUSED = 0.05, 0.25


#: Multiples of the points' scatter within which the dome's end counts as
#: unresolved from the shank (:func:`_unresolved`).
UNRESOLVED_SCATTER = 2.0


#: Unresolved fraction of S above which :func:`shape_from_contour` warns.
UNRESOLVED_WARNING = 0.1


#: Smoothing penalties λ the cross-validation tries: this many in half-decade steps over
#: :data:`SMOOTHING_RANGE` × the outline's chord length cubed.
SMOOTHING_GRID = 29
#: Smallest and largest λ / (chord length)³ that the cross-validation tries.
SMOOTHING_RANGE = (1e-13, 10.0)
#: Most points the smoothing splines see: a denser outline is averaged in groups of
#: ⌈n / FIT_POINTS⌉ neighbours first (:func:`_binned`), so that its fit does not depend on
#: its point count. Cross-validation takes the structure of a dense polygon (a resampled
#: segmentation) between its neighbouring points for signal: 5000 noise-free points of
#: the default dome gave a κ₀ 43 % high before (docs/model.md, part 1).
FIT_POINTS = 500
#: The re-solved outline may miss the points by this many times the fit's largest miss
#: (and by :data:`RESOLVED_FLOOR` of a) before :func:`shape_from_contour` warns.
RESOLVED_SCATTER = 3.0
#: Misses of the re-solved outline below this part of a never warn: the forward solve's
#: own error on a noise-free outline (0.001–0.09 % of a measured).
RESOLVED_FLOOR = 2e-3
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
            a − r ∝ (z − z_e)^q, in the window that sets S (:func:`fit_equator`).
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


class OutlineWarning(UserWarning):
    """An outline that is fitted, but may not be what it claims: asymmetric flanks, or a
    radius outside the range of tip-growing cells (wrong units?)."""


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
        distance = distances_from_curve(self.outline.points.T, self.re_solved_outline()).max()
        return float(distance), float(distance / self.radius)


def shape_from_contour(
    r, z, *, smoothing: float | None = None, progress: bool = False,
    smoothing_range: tuple[float, float] = SMOOTHING_RANGE, smoothing_grid: int = SMOOTHING_GRID,
) -> MeasuredShape:  # fmt: skip
    r"""The wall shape that a measured meridian outline implies.

    The outline is smoothed by a pair of cubic smoothing splines r(t), z(t)
    in its chord length t (scipy's ``make_smoothing_spline``), fitted to the
    points and their mirror images so that r is odd and z even in t: the
    flanks are symmetrised about the fitted axis. An outline of more than
    :data:`FIT_POINTS` points is averaged in groups of neighbours first, so
    that its fit does not depend on how densely it was sampled. From the fit,

    .. math::
        \varphi = \operatorname{atan2}(-z', r'), \quad
        \kappa_s = \frac{d\varphi}{ds}, \quad
        \kappa_\theta = \frac{\sin\varphi}{r}, \quad
        \nu = \frac{1}{2}\left(1 - \frac{\kappa_s}{\kappa_\theta}\right).

    The equator s = S is where the shank begins. Near it the dome falls
    short of the shank cylinder as a − r = c (z − z_e)^q, q = 3 or 4; that
    law is fitted to the points themselves in nested windows, the window
    chosen by the intersection of confidence intervals (:func:`fit_equator`),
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
        smoothing_range, smoothing_grid: The λ that the scatter's choice tries:
            `smoothing_grid` values, geometric over `smoothing_range` × the outline's
            chord length cubed.
        progress: Whether to show a progress bar over the fits (about 2–3 s
            for :data:`FIT_POINTS` points or more).

    Returns:
        The :class:`MeasuredShape` from the pole to the equator (:data:`NUM_POINTS`
        points), with the whole fit in ``outline``.

    Raises:
        ValueError: for an outline :func:`check_contour` refuses, a shank
            that never becomes straight, or too few points where the dome
            turns into it.

    Warns:
        UnresolvedEquatorWarning: if more than :data:`UNRESOLVED_WARNING` of
            S is unresolved from the shank.
        OutlineWarning: if the pole lies more than :data:`ASYMMETRY_WARNING` of
            the radius off the midline between the flanks, the radius lies outside
            :data:`~pollenpde.physics.constants.TIP_RADIUS` (wrong units?), λ is an
            end of its grid, or the forward shape of the fitted ν misses the points
            by more than :data:`RESOLVED_SCATTER` times the fit does (and more than
            :data:`RESOLVED_FLOOR` of a).
    """
    r, z, asymmetry = _checked_outline(r, z)
    if asymmetry > ASYMMETRY_WARNING:
        warnings.warn(
            f"the outline's pole lies {asymmetry:.0%} of its radius off the midline between "
            f"its flanks; it is fitted as one axisymmetric tip about that midline, which it "
            f"may not be",
            OutlineWarning, stacklevel=2,
        )  # fmt: skip
    t_points, r_points, z_points = _chord_parameter(r, z)
    t, r, z, weights = _binned(t_points, r_points, z_points)
    fits = NU_BAND_SAMPLES + (smoothing_grid if smoothing is None else 0)
    with tqdm(total=fits, desc="fitting the outline", unit="fit", disable=not progress,
              leave=False) as bar:  # fmt: skip
        grid_end = None
        if smoothing is None:
            lambdas = np.geomspace(*smoothing_range, smoothing_grid)
            smoothing, grid_end = _smoothing_from_scatter(t, (r, z), weights, lambdas, bar.update)
        else:
            smoothing = check_positive("smoothing", smoothing)
        fit = _symmetric_fit(t, r, z, smoothing, weights, reach=np.abs(t_points).max())
        points = np.stack([np.abs(r_points), z_points - fit["z0"]])
        equator, exponent, window = fit_equator(fit, points)
        misses = _misses(points, fit)
        scatter = float(np.sqrt(np.mean(misses**2)))
        unresolved = _unresolved(fit, equator, scatter)
        _warn_unresolved_or_scaled(fit, equator, scatter, unresolved)
        if grid_end is not None:
            _warn_grid_end(grid_end, smoothing)
        s = np.linspace(0.0, equator, NUM_POINTS)
        band = _nu_band(t, r, z, weights, fit, smoothing, s, bar.update)
    dome = {
        name: np.interp(s, fit["s"], fit[name])
        for name in ("phi", "r", "z", "kappa_s", "kappa_theta", "nu")
    }
    outline = OutlineFit(
        fit["s"], fit["r"], fit["z"], fit["phi"], fit["kappa_s"], fit["kappa_theta"],
        fit["nu"], points, float(smoothing), scatter, unresolved, exponent, window,
    )  # fmt: skip
    shape = MeasuredShape(
        s=s, phi=dome["phi"], r=dome["r"], z=dome["z"], kappa_s=dome["kappa_s"],
        kappa_theta=dome["kappa_theta"], nu=dome["nu"], iterations=0,
        solver_residual=0.0, outline=outline, nu_band=band,
    )  # fmt: skip
    _warn_missed(shape, float(misses.max()))
    return shape


def _warn_grid_end(end: str, smoothing: float) -> None:
    """Warn that λ sits at the `end` ("smallest" or "largest") of its grid."""
    meaning = {
        "smallest": "the fit may follow the points' noise, and its curvatures with it",
        "largest": "the fit may flatten the outline's shape",
    }[end]
    warnings.warn(
        f"the outline's smoothing λ = {smoothing:.3g} µm³ is the {end} that the fit tries: "
        f"{meaning}; check the outline (units, order, duplicated points) or set the "
        f"smoothing yourself",
        OutlineWarning, stacklevel=3,
    )  # fmt: skip


def _warn_missed(shape: MeasuredShape, fitted: float) -> None:
    """Warn when the re-solved outline misses the points by more than the fit does, whose
    largest miss is `fitted` (µm): :data:`RESOLVED_SCATTER` times that, and
    :data:`RESOLVED_FLOOR` of a."""
    missed, relative = shape.residual()
    if missed > RESOLVED_SCATTER * fitted and relative > RESOLVED_FLOOR:
        warnings.warn(
            f"the forward shape of the outline's ν (clipped to [0, 1/2]) misses its points by "
            f"up to {missed:.3g} µm ({relative:.2%} of a), {missed / fitted:.3g}× the fit's "
            f"largest miss: the fit smooths a sharp change of ν, or no wall of part 1 builds "
            f"this outline; its ν, stresses and deposition describe the fit, not such a wall",
            OutlineWarning, stacklevel=3,
        )  # fmt: skip


def _warn_unresolved_or_scaled(fit, equator: float, scatter: float, unresolved: float) -> None:
    """Warn when much of the dome's end is unresolved, or the radius is not a cell's."""
    if unresolved > UNRESOLVED_WARNING * equator:
        warnings.warn(
            f"the outline leaves the last {unresolved:.3g} µm of the dome "
            f"({unresolved / equator:.0%} of S = {equator:.3g} µm) within "
            f"{UNRESOLVED_SCATTER:g}× its scatter ({scatter:.2g} µm) of the shank: S is "
            f"extrapolated across it, and S, the dome area and ν(u) on u = s/S may be off "
            f"by about as much",
            UnresolvedEquatorWarning, stacklevel=3,
        )  # fmt: skip
    radius = float(np.interp(equator, fit["s"], fit["r"]))
    if not TIP_RADIUS[0] <= radius <= TIP_RADIUS[1]:
        warnings.warn(
            f"the outline's radius {radius:.3g} µm lies outside the range of tip-growing "
            f"cells, about {TIP_RADIUS[0]:g}–{TIP_RADIUS[1]:g} µm: are its coordinates in µm?",
            OutlineWarning, stacklevel=3,
        )  # fmt: skip


def check_contour(r, z) -> None:
    """Raise ValueError for an outline that :func:`shape_from_contour` cannot take: too few
    distinct, too many or non-finite points, points out of order, the apex at the bottom,
    a pole more than :data:`ASYMMETRY_REFUSED` of the radius off the flanks' midline, or
    no pole. The shank is checked by
    the fit."""
    _chord_parameter(*_checked_outline(r, z)[:2])


def _checked_outline(r, z):
    """(r, z, asymmetry): finite 1-D arrays of equal length with enough distinct points in
    order along the outline, the apex on top and the axis at r = 0, and the distance
    of the pole (the top point) from the midline between the two flanks' shanks, in
    units of the radius (0 for a half outline).

    Raises:
        ValueError: for an outline that cannot be fitted as it is given
            (:func:`check_contour`).
    """
    r, z = np.asarray(r, dtype=float), np.asarray(z, dtype=float)
    if r.ndim != 1 or r.shape != z.shape:
        raise ValueError(f"r and z must be 1-D of equal length, got shapes {r.shape}, {z.shape}")
    if len(r) > MAX_CONTOUR_POINTS:
        raise ValueError(
            f"an outline of {len(r)} points is more than {MAX_CONTOUR_POINTS}; thin it (every "
            f"{-(-len(r) // 1000)}th point leaves about 1000, plenty for the fit)"
        )
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(z))):
        raise ValueError("the outline has non-finite values (NaN or inf)")
    distinct = np.concatenate([[True], (np.diff(r) != 0) | (np.diff(z) != 0)])
    r, z = r[distinct], z[distinct]  # a point given twice in a row counts once
    if len(r) < MIN_CONTOUR_POINTS:
        raise ValueError(
            f"an outline needs at least {MIN_CONTOUR_POINTS} points (distinct), got {len(r)}"
        )
    if np.ptp(r) == 0 or np.ptp(z) == 0:
        raise ValueError("the outline is degenerate: all its points share one r or one z")
    _check_order(r, z)
    asymmetry = 0.0
    if r.min() < -0.25 * np.abs(r).max():  # a whole outline: centre it between its flanks
        # compared at equal heights, down to the shorter flank's end
        bottom = max(z[r > 0].min(), z[r < 0].min())
        low = (z >= bottom) & (z < bottom + 0.2 * (z.max() - bottom))
        if not (np.any(low & (r > 0)) and np.any(low & (r < 0))):
            raise ValueError("the outline has no pole: its two flanks do not both reach the shank")
        right, left = r[low & (r > 0)].mean(), -r[low & (r < 0)].mean()
        middle, radius = 0.5 * (right - left), 0.5 * (right + left)
        cap = r[z > z.max() - 0.1 * radius]  # the top of the dome, about the pole
        asymmetry = abs(0.5 * (cap.max() + cap.min()) - middle) / radius
        if asymmetry > ASYMMETRY_REFUSED:
            raise ValueError(
                f"the outline's pole lies {asymmetry:.0%} of its radius off the midline "
                f"between its flanks (shank radii {left:.3g} and {right:.3g} µm about the pole): "
                f"not one axisymmetric tip (at most {ASYMMETRY_REFUSED:.0%}); give one half"
            )
        r = r - middle
    elif r.min() < 0:
        raise ValueError("a half outline needs r ≥ 0 (or give the whole outline, signed)")
    return r, z, asymmetry


def _check_order(r, z) -> None:
    """Refuse points out of order along the outline, or an apex at the bottom."""
    size = float(np.hypot(np.ptp(r), np.ptp(z)))
    jumps = int(np.sum(np.hypot(np.diff(r), np.diff(z)) > ORDER_JUMP * size))
    if jumps > max(3, 0.1 * len(r)):  # a gap in an ordered outline makes one or two
        raise ValueError(
            f"the points are not in order along the outline: {jumps} steps between "
            f"neighbours are longer than {ORDER_JUMP:g} of its size ({size:.3g} µm); order "
            f"them from one flank over the pole to the other (or from the pole down)"
        )
    crossing = self_crossing(r, z)
    if crossing is not None:
        raise ValueError(
            f"the outline crosses itself (its steps {crossing[0] + 1} and {crossing[1] + 1} "
            f"cross); trace it once, from one flank over the pole to the other (or from the "
            f"pole down one flank)"
        )
    apex = z[np.argmin(np.abs(r - 0.5 * (r.max() + r.min())) if r.min() < 0 else r)]
    if apex < z.min() + 0.5 * np.ptp(z):
        raise ValueError(
            f"z must increase towards the apex, but the outline's narrow end is at its bottom "
            f"(z = {apex:.3g} µm); flip the sign of z"
        )


#: Steps of an outline this part of its length apart (and at least 4) that cross make it
#: cross itself; nearer ones are its scatter zigzagging.
CROSSING_APART = 0.05


def self_crossing(r: np.ndarray, z: np.ndarray, rows: int = 256) -> tuple[int, int] | None:
    """The first pair (i, j) of steps of the polyline (r, z), at least
    :data:`CROSSING_APART` of its steps (and 4) apart, that cross each other (each step's
    ends on strictly opposite sides of the other's line), or None: a trace that runs back
    over itself, not the zigzag of its scatter. Pairs are tested `rows` steps at a time."""
    start = np.column_stack([r[:-1], z[:-1]])
    step = np.diff(np.column_stack([r, z]), axis=0)

    def side(origin, direction, points):  # the cross product's sign, (rows, steps)
        offset = points[None, :, :] - origin[:, None, :]
        return np.sign(
            direction[:, None, 0] * offset[..., 1] - direction[:, None, 1] * offset[..., 0]
        )

    count = len(step)
    apart = max(4, int(CROSSING_APART * count))
    for first in range(0, count, rows):
        block = slice(first, min(first + rows, count))
        a, d = start[block], step[block]
        ends = side(a, d, start) * side(a, d, start + step)  # j's ends about i's line
        backs = (side(start, step, a) * side(start, step, a + d)).T  # i's ends about j's
        index = np.arange(block.start, block.stop)[:, None]
        crossed = (ends < 0) & (backs < 0) & (np.arange(count)[None, :] >= index + apart)
        if crossed.any():
            i, j = np.argwhere(crossed)[0]
            return int(index[i, 0]), int(j)
    return None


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


def _binned(t, r, z, most=FIT_POINTS):
    """(t, r, z, weights): the points averaged in groups of m = ⌈n / `most`⌉ neighbours
    along the outline (weights: the points in each group), or the points themselves
    (weights 1) if there are no more than `most`.

    Every group holds m points (the last one may hold fewer), so the averages sit off a
    smooth curve by the same κ var/2 everywhere (var the variance of the points' positions
    along it within a group; 10⁻⁴ µm for pairs 0.06 µm apart on the default dome), which
    changes its curvatures by a relative κ² var/2 (2·10⁻⁵). Bins of equal length would
    hold one point here and two there, and that uneven offset looks like noise.
    """
    size = -(-len(t) // most)
    if size == 1:
        return t, r, z, np.ones_like(t)
    starts = np.arange(0, len(t), size)
    counts = np.diff(np.append(starts, len(t))).astype(float)

    def mean(values):
        return np.add.reduceat(values, starts) / counts

    return mean(t), mean(r), mean(z), counts


def _smoothing_from_scatter(
    t, coordinates, weights, lambdas, tick, folds=5
) -> tuple[float, str | None]:
    """λ by the discrepancy principle, with the scatter from cross-validation (each point
    weighted by `weights`), from the grid `lambdas` × the chord length cubed, and
    "smallest" or "largest" if λ is that end of the grid (else None); `tick()` after each
    λ of the grid."""
    span = t.max() - t.min()
    grid = span**3 * lambdas
    index = np.arange(len(t))
    values = np.stack(coordinates, axis=1)  # (one fit for all coordinates: scipy ≥ 1.16)

    def cross_validated(lam):
        error = 0.0
        for fold in range(folds):
            test, train = index % folds == fold, index % folds != fold
            spline = interpolate.make_smoothing_spline(
                t[train], values[train], w=weights[train], lam=lam
            )
            error += float(weights[test] @ np.sum((spline(t[test]) - values[test]) ** 2, 1))
        return error

    errors = []
    for lam in grid:
        errors.append(cross_validated(lam))
        tick()
    best = int(np.argmin(errors))
    allowed = errors[best]  # ≈ the scatter summed over the points and coordinates
    chosen = best
    for index_lam in range(best + 1, len(grid)):
        fit = interpolate.make_smoothing_spline(t, values, w=weights, lam=grid[index_lam])
        residual = float(weights @ np.sum((fit(t) - values) ** 2, 1))
        if residual > allowed:
            break
        chosen = index_lam
    end = {0: "smallest", len(grid) - 1: "largest"}.get(chosen)
    return float(grid[chosen]), end


def _symmetric_fit(t, r, z, smoothing, weights=None, reach=None, count=4001) -> dict:
    """Smoothing splines of the points and their mirror images, r odd and z even in t,
    evaluated from the pole to `reach` (default: the last point's ∣t∣).

    Returns:
        Arrays t (the chord parameter), s, r, z, phi, kappa_s, kappa_theta, nu
        from the pole (t = 0) to the end of the outline, and z0, the pole's
        height in the data.
    """
    weights = np.ones_like(t) if weights is None else weights
    mirrored = np.concatenate([-t[::-1], t])
    order = np.argsort(mirrored, kind="stable")
    keep = np.concatenate([[True], np.diff(mirrored[order]) > 1e-9 * np.ptp(t)])
    index = order[keep]
    radial = np.concatenate([-r[::-1], r])[index]
    axial = np.concatenate([z[::-1], z])[index]
    # each point counts twice, so twice the penalty keeps λ's balance with the data
    points = np.stack([radial, axial], axis=1)
    spline = interpolate.make_smoothing_spline(
        mirrored[index], points, w=np.concatenate([weights[::-1], weights])[index],
        lam=2 * smoothing,
    )  # fmt: skip
    tt = np.linspace(0.0, np.abs(t).max() if reach is None else reach, count)
    sign = np.array([-1.0, 1.0])  # r odd, z even in t

    def parity(der):
        return (0.5 * (spline(tt, der) + sign * (-1) ** der * spline(-tt, der))).T

    (x, y), (x1, y1), (x2, y2) = (parity(der) for der in (0, 1, 2))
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


def _misses(points, fit) -> np.ndarray:
    """Distance of each point (∣r∣, z − z0), shape (2, n), from the fitted meridian (µm).
    Their RMS is the scatter, the noise σ of each coordinate: isotropic noise has σ along
    the normal too."""
    return distances_from_curve(points.T, np.stack([fit["r"], fit["z"]], 1))


def distances_from_curve(points, curve) -> np.ndarray:
    """Distance of each point from the polyline through `curve` (both shape (n, 2), µm)."""
    nearest = spatial.cKDTree(curve).query(points)[1]
    best = np.full(len(points), np.inf)
    for start in (np.maximum(nearest - 1, 0), np.minimum(nearest, len(curve) - 2)):
        a, b = curve[start], curve[start + 1]
        along = np.clip(np.sum((points - a) * (b - a), 1) / np.sum((b - a) ** 2, 1), 0, 1)
        best = np.minimum(best, np.linalg.norm(points - a - along[:, None] * (b - a), axis=1))
    return best


def _nu_band(t, r, z, weights, fit, smoothing, s, tick, samples=NU_BAND_SAMPLES) -> np.ndarray:
    """Standard deviation of ν(s) over fits to the fit plus resampled residuals (of the
    fitted, binned points with their `weights`); `tick()` after each fit."""
    rng = np.random.default_rng(0)  # the band is part of the result: reproducible
    smooth_r, smooth_z = _fitted_points(t, fit)
    residual_r, residual_z = r - smooth_r, z - smooth_z
    values = []
    for _ in range(samples):
        pick = rng.integers(0, len(t), (2, len(t)))
        sample = _symmetric_fit(
            t, smooth_r + residual_r[pick[0]], smooth_z + residual_z[pick[1]], smoothing, weights
        )
        values.append(np.interp(s, sample["s"], sample["nu"]))
        tick()
    return np.std(values, axis=0)


def synthetic_contour(nu="sine", radius: float | None = None, *, num_points: int = 100,
                      noise: float = 0.0, shank: float = 1.0, rng=None):  # fmt: skip
    """A whole outline of a solved shape, as a micrograph would give it.

    The meridian of :func:`solve_wall_shape` continued by `shank` × a of
    straight shank, on both flanks (r < 0 on one), sampled at `num_points`
    points equidistant in arc length, with Gaussian noise of `noise` × a (µm)
    on each coordinate. Between the solved shape's points the meridian is
    interpolated by cubic splines (10⁻⁹ a from the curve), not by chords (a
    polygon 10⁻⁵ a off it, which a dense outline resolves).

    Returns:
        (r, z, the solved :class:`WallShape`)
    """
    shape = solve_wall_shape(nu, radius)
    a = shape.radius
    arc = np.linspace(-(shape.arc_length + shank * a), shape.arc_length + shank * a, num_points)
    beyond = np.maximum(np.abs(arc) - shape.arc_length, 0.0)
    along = np.minimum(np.abs(arc), shape.arc_length)
    r = np.sign(arc) * interpolate.CubicSpline(shape.s, shape.r)(along)
    z = interpolate.CubicSpline(shape.s, shape.z)(along) - beyond
    if noise:
        rng = np.random.default_rng() if rng is None else rng
        r = r + rng.normal(0.0, noise * a, num_points)
        z = z + rng.normal(0.0, noise * a, num_points)
    return r, z, shape
