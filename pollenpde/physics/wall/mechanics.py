r"""The shape that the wall's mechanics builds from a deposition profile (part 6).

Part 5's shape step (:mod:`~pollenpde.physics.wall.deposition`) imposes orthogonal
growth and a constant thickness, so that the deposition must equal the local
expansion. Here the wall material also flows along the surface and its thickness
varies; the wall's mechanics sets the shape. In the frame of the tip, steady, with s
the arc length from the pole (docs/model.md, part 6):

- kinematics: the material moves along the meridian at W(s) (W = v_t + v_g sin φ;
  orthogonal growth is W = v_g sin φ), so ε̇s = dW/ds and ε̇θ = W cos φ / r;
- force balance (any material): σs = p / (2τκθ), σθ = σs (2 − x), x = κs/κθ;
- the wall's law, linear (part 1's Lockhart law at σy = 0, with its factor σe/K in
  Φ): ε̇s = Φ (σs − ν σθ), ε̇θ = Φ (σθ − ν σs);
- wall mass: (1/r) d(r τ W)/ds = R, so r τ W = M(s) = ∫₀ˢ r R ds′.

With τ = M/(rW) the hoop law loses τ and W, and the shape obeys

.. math::
    \frac{d\varphi}{ds} = \kappa_\theta (2 - \nu - Q), \quad
    Q = \frac{2 \kappa_\theta \cos\varphi\, M}{p\, \Phi\, r^2}, \quad
    \frac{dr}{ds} = \cos\varphi, \quad \frac{dz}{ds} = -\sin\varphi, \quad
    \frac{dM}{ds} = r R,

while the meridional law gives the speed,
dW/ds = W p Φ r (1 − ν(2 − x)) / (2 κθ M), and τ = M/(rW).

The extensibility follows the secretion law (Campàs & Mahadevan 2009): Φ = Φ₀ R(s)/R(0),
or a fluidity zone of its own, Φ = Φ₀ exp(−s²/(2 w_Φ²)), or any given Φ(s)/Φ₀. The
amplitude of W is then free: the shape fixes τ∞ v_g = M(∞)/a, and a given shank
thickness τ∞ gives v_g. (Part 6's fresh-material law is not built yet: its fresh
fraction relaxes at the rate (2 + k/ε̇₀)/s at the pole, too stiff for these shots.)

At the pole x = 1, which fixes κ₀ = (1 − ν) p Φ₀/R(0). On the far shank the cylinder
is an unstable manifold of a forward integration: a perturbation of φ grows like
exp ∫ 2κθ² M sin φ/(pΦr²) ds. So the tube condition is one condition on one free
number, the eigenvalue Π = p Φ₀ w/R(0) (w a width, :func:`profile_width`, or w_Φ),
and the radius a is an output. Π is bracketed and bisected on forward shots (too
small turns the wall outward, κs < 0; too large overturns it, cos φ < 0). Then the
shape is polished by Newton's method on a shot from each end that meet before the
forward shot departs: forward from the pole (its series start), and backward from the
far shank, where Φ has fallen to :data:`FAR_FLUIDITY` of Φ₀ and φ starts on the slow
manifold x = 0 (Q = 2 − ν), whose error there the backward shot damps. The unknowns
are Π and the far state (r, M, W); beyond the far end the meridian follows the slow
manifold to the cylinder. The shots are fixed-step RK4 on one grid (a compiled
kernel), so the mismatch is smooth in the unknowns.

Units: µm, s, MPa; R in µm/s, Φ in 1/(MPa s).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np
from scipy import integrate, interpolate

from ...core.checks import check_positive
from ..constants import NUM_POINTS
from .deposition import profile_arrays
from .shape import WallShape

#: The far end of the shots: where Φ has fallen to this part of Φ₀. The backward shot
#: starts there on the slow manifold (whose first-order error, x ≈ 2 % there, it damps),
#: and the meridian follows that manifold beyond it (from 1e-3 to 1e-4 on the Gaussian a
#: and κ₀a change by 1e-5, L99/a by 1.5e-4; a backward RK4 step at 1e-4 is unstable).
FAR_FLUIDITY = 1e-3
#: The slow manifold's tail beyond the far end runs until sin 2φ is this small.
TAIL_FLUIDITY = 1e-12
#: The returned dome ends where 1 − r/a falls below this (its meridian then runs
#: within 10⁻⁴ a of the shank cylinder).
DOME_END = 1e-4
#: RK4 step of the shots, in units of the width w (a, κ₀a and L99/a change by < 2e-6
#: from 1e-3 to 2.5e-4 on the Gaussian).
STEP = 1e-3
#: Bisections of the eigenvalue before Newton's polish (2⁻²⁵ of its bracket).
BISECTIONS = 25
#: Where the shots meet, as a part of the arc length at which the bisected forward
#: shot departs from the tube.
MEET_FRACTION = 0.6
#: The largest relative mismatch of the two shots that counts as one meridian.
MATCH_TOLERANCE = 1e-10


class NoTubeError(ValueError):
    """A deposition (and extensibility) profile that closes into no tube: the wall never
    turns parallel to the axis, or keeps widening."""


class MechanicsNotConverged(RuntimeError):
    """Newton's method on the two shots failed (a solver failure, not a tip that does
    not exist)."""


@dataclass(frozen=True)
class MechanicalShape(WallShape):
    """A tip whose wall's mechanics builds it (:func:`shape_from_mechanics`).

    The inherited arrays run from the pole to where the meridian comes within
    :data:`DOME_END` × a of the shank cylinder; `radius` is the cylinder's a, and
    `nu` the material's flow coupling (not (1 − κs/κθ)/2, which holds only for
    orthogonal growth).

    Attributes:
        tube_radius: a = r(∞), µm.
        deposition: R(s) in µm/s.
        fluidity: Φ(s) in 1/(MPa s).
        speed: W(s), the wall material's speed along the meridian in the tip frame, µm/s
            (→ v_g on the shank).
        thickness: τ(s) in µm (→ τ∞ on the shank).
        meridional_strain_rate, hoop_strain_rate: ε̇s = dW/ds and ε̇θ = W cos φ / r
            in 1/s.
        pressure: The turgor p in MPa.
        eigenvalue: Π = p Φ₀ w / R(0), w the width of :func:`shape_from_mechanics`.
        width: That w in µm.
        growth_rate: v_g in µm/s.
        shank_thickness: τ∞ in µm.
        mass_flux: τ∞ v_g = M(∞)/a in µm²/s, the wall deposited per unit length of the
            shank's circumference.
        length_99, length_999: Axial distance from the pole to where r = 0.99 a and
            0.999 a, µm.
    """

    tube_radius: float
    deposition: np.ndarray
    fluidity: np.ndarray
    speed: np.ndarray
    thickness: np.ndarray
    meridional_strain_rate: np.ndarray
    hoop_strain_rate: np.ndarray
    pressure: float
    eigenvalue: float
    width: float
    growth_rate: float
    shank_thickness: float
    mass_flux: float
    length_99: float
    length_999: float

    @property
    def radius(self) -> float:  # type: ignore[override]
        """The tube radius a = r(∞) in µm."""
        return self.tube_radius

    @property
    def physical(self) -> bool:
        """Whether this is a wall of part 1: ε̇s, ε̇θ ≥ 0, τ > 0 and ν ∈ [0, ½]."""
        rates = np.concatenate([self.meridional_strain_rate, self.hoop_strain_rate])
        return bool(
            rates.min() >= -1e-9 * np.abs(rates).max()
            and self.thickness.min() > 0
            and self.nu.min() >= 0
            and self.nu.max() <= 0.5
        )


def profile_width(rate: Callable, end: float) -> float:
    """w of R(s) in µm: √(∫ s² R ds / ∫ R ds) on [0, `end`], the Gaussian's w."""
    s = np.linspace(0.0, end, 4001)
    values = rate(s)
    return float(math.sqrt(integrate.simpson(s**2 * values, x=s) / integrate.simpson(values, x=s)))


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _derivative(y, k, eigen, rate, shape, nu):  # pragma: no cover (compiled)
    """dy/ds of the scaled state y = (φ, r, M, W) at the half-step sample k."""
    phi, r, mass, speed = y[0], y[1], y[2], y[3]
    fluidity = eigen * shape[k]
    kappa_theta = math.sin(phi) / r
    x = 2.0 - nu[k] - 2.0 * kappa_theta * math.cos(phi) * mass / (fluidity * r * r)
    out = np.empty(4)
    out[0] = kappa_theta * x
    out[1] = math.cos(phi)
    out[2] = r * rate[k]
    out[3] = speed * fluidity * r * (1.0 - nu[k] * (2.0 - x)) / (2.0 * kappa_theta * mass)
    return out


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _shoot(y0, first, last, step, eigen, rate, shape, nu, record=True):  # pragma: no cover
    """RK4 from grid index `first` to `last` (either way; samples at half steps), stopped
    forwards where the wall overturns (cos φ < 0: +1) or turns outward (x < 0: −1).

    Returns:
        (the trajectory, shape (steps + 1, 4), NaN after a stop, if `record` (else one
        row); the sign; the index it stopped at)
    """
    direction = 1 if last >= first else -1
    h = direction * step
    steps = abs(last - first)
    path = np.full((steps + 1 if record else 1, 4), np.nan)
    path[0] = y0
    y = y0.copy()
    for n in range(steps):
        k = 2 * (first + direction * n)
        a = _derivative(y, k, eigen, rate, shape, nu)
        b = _derivative(y + 0.5 * h * a, k + direction, eigen, rate, shape, nu)
        c = _derivative(y + 0.5 * h * b, k + direction, eigen, rate, shape, nu)
        d = _derivative(y + h * c, k + 2 * direction, eigen, rate, shape, nu)
        y = y + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
        if not np.all(np.isfinite(y)) or y[1] <= 0.0:
            return path, -1, first + direction * n
        if record:
            path[n + 1] = y
        if direction > 0:
            if math.cos(y[0]) < 0.0:
                return path, 1, first + n + 1
            if _derivative(y, k + 2, eigen, rate, shape, nu)[0] < 0.0:
                return path, -1, first + n + 1
    return path, 0, last


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _on_manifold(y, k, eigen, rate, shape, nu):  # pragma: no cover (compiled)
    """(φ on the slow manifold x = 0 at the sample k, sin 2φ there, d(r, M, W)/ds)."""
    r, mass, speed = y[1], y[2], y[3]
    fluidity = eigen * shape[k]
    sine = min((2.0 - nu[k]) * fluidity * r**3 / mass, 1.0)
    phi = 0.5 * (math.pi - math.asin(sine))
    out = np.zeros(4)
    out[1] = math.cos(phi)
    out[2] = r * rate[k]
    out[3] = speed * fluidity * r * r * (1.0 - 2.0 * nu[k]) / (2.0 * math.sin(phi) * mass)
    return phi, sine, out


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _tail(y0, first, last, step, eigen, rate, shape, nu):  # pragma: no cover (compiled)
    """RK4 of (r, M, W) with φ on the slow manifold x = 0, from grid index `first` on,
    until sin 2φ < TAIL_FLUIDITY (the cylinder) or `last`; the trajectory, φ included."""
    path = np.full((last - first + 1, 4), np.nan)
    path[0] = y0
    y = y0.copy()
    for n in range(last - first):
        k = 2 * (first + n)
        a = _on_manifold(y, k, eigen, rate, shape, nu)[2]
        b = _on_manifold(y + 0.5 * step * a, k + 1, eigen, rate, shape, nu)[2]
        c = _on_manifold(y + 0.5 * step * b, k + 1, eigen, rate, shape, nu)[2]
        d = _on_manifold(y + step * c, k + 2, eigen, rate, shape, nu)[2]
        y = y + step / 6.0 * (a + 2.0 * b + 2.0 * c + d)
        phi, sine, _ = _on_manifold(y, k + 2, eigen, rate, shape, nu)
        y[0] = phi
        path[n + 1] = y
        if sine < TAIL_FLUIDITY:
            return path[: n + 2]
    return path


#: The series start at the pole, in units of one step: from there geometric RK4 steps
#: (each :data:`POLE_GROWTH` times the last) reach the grid point :data:`POLE_GRID`,
#: where the uniform steps begin. W′ = W g with g ≈ 1/s: a uniform step from s = h
#: put W off by 0.9 % for good (RK4's error grows like (h/s)⁵).
POLE_START, POLE_GROWTH, POLE_GRID = 1e-3, 1.05, 20


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _near_pole(y0, sizes, rate3, shape3, nu3, eigen):  # pragma: no cover (compiled)
    """RK4 over the geometric steps `sizes` from the series start; the samples of each step
    at its start, middle and end are the rows of rate3, shape3, nu3. Returns the state at
    every step's end, shape (steps, 4)."""
    y = y0.copy()
    path = np.empty((len(sizes), 4))
    for n in range(len(sizes)):
        h = sizes[n]
        a = _derivative(y, 0, eigen, rate3[n], shape3[n], nu3[n])
        b = _derivative(y + 0.5 * h * a, 1, eigen, rate3[n], shape3[n], nu3[n])
        c = _derivative(y + 0.5 * h * b, 1, eigen, rate3[n], shape3[n], nu3[n])
        d = _derivative(y + h * c, 2, eigen, rate3[n], shape3[n], nu3[n])
        y = y + h / 6.0 * (a + 2.0 * b + 2.0 * c + d)
        path[n] = y
    return path


@dataclass(frozen=True)
class _Problem:
    """The scaled equations on the shots' grid: lengths in units of w, R in units of R(0),
    M in R(0) w², W in ε̇₀ w (W = s near the pole), Φ in Φ₀; samples at half steps."""

    rate: np.ndarray  # R/R(0) at s = k h/2
    shape: np.ndarray  # Φ/Φ₀
    nu: np.ndarray

    @property
    def steps(self) -> int:
        return (len(self.rate) - 1) // 2

    def pole_path(self, eigen: float) -> np.ndarray:
        """The states at the edges of the geometric steps: the series r = s, M = s²/2,
        W = s, φ = κ₀ s (κ₀ from x = 1) at POLE_START steps, then RK4."""
        edges, sizes, rate3, shape3, nu3 = self.pole_steps
        s0 = edges[0]
        kappa0 = (1 - self.nu[0]) * eigen
        series = np.array([kappa0 * s0, s0, 0.5 * s0**2, s0])
        return np.vstack([series, _near_pole(series, sizes, rate3, shape3, nu3, eigen)])

    def near_pole(self, eigen: float) -> np.ndarray:
        """The states at the grid points 0 … POLE_GRID (cubic interpolation of the
        geometric steps' states; the pole's are 0)."""
        path = self.pole_path(eigen)
        states = np.zeros((POLE_GRID + 1, 4))
        grid = STEP * np.arange(1, POLE_GRID + 1)
        states[1:] = interpolate.CubicSpline(self.pole_steps[0], path)(grid)
        states[-1] = path[-1]
        return states

    def pole(self, eigen: float) -> np.ndarray:
        """The state at the grid point POLE_GRID, where the uniform shots start."""
        return self.pole_path(eigen)[-1]

    @functools.cached_property
    def pole_steps(self):
        """(the geometric steps' edges and sizes, and the samples of R, Φ/Φ₀ and ν at
        each step's start, middle and end) from POLE_START steps to POLE_GRID steps."""
        end = float(POLE_GRID)
        count = math.ceil(math.log(end / POLE_START) / math.log(POLE_GROWTH))
        edges = STEP * np.geomspace(POLE_START, end, count + 1)
        points = np.stack([edges[:-1], 0.5 * (edges[:-1] + edges[1:]), edges[1:]], axis=1)
        first = 0.5 * STEP * np.arange(2 * POLE_GRID + 1)

        def sampled(values):
            return np.interp(points, first, values[: 2 * POLE_GRID + 1])

        sizes = np.diff(edges)
        return edges, sizes, sampled(self.rate), sampled(self.shape), sampled(self.nu)

    def forward(self, eigen: float, last: int | None = None, record: bool = True):
        """(trajectory (one row unless `record`), sign, stop index) of the shot from the
        pole (from grid index POLE_GRID)."""
        last = self.steps if last is None else last
        return _shoot(self.pole(eigen), POLE_GRID, last, STEP, eigen, self.rate, self.shape,
                      self.nu, record)  # fmt: skip

    def backward(self, far_state: np.ndarray, eigen: float, far: int, meet: int):
        """The trajectory from grid index `far`, φ on the slow manifold, back to `meet`
        (returned from `meet` on)."""
        start = far_state.copy()
        start[0] = _on_manifold(far_state, 2 * far, eigen, self.rate, self.shape, self.nu)[0]
        path = _shoot(start, far, meet, STEP, eigen, self.rate, self.shape, self.nu)[0]
        return path[::-1]

    def tail(self, state: np.ndarray, far: int, eigen: float) -> np.ndarray:
        """The slow manifold from `far` to the cylinder."""
        return _tail(state, far, self.steps, STEP, eigen, self.rate, self.shape, self.nu)


def _bracket(problem: _Problem, far: int) -> tuple[float, float]:
    """Eigenvalues (low, high) whose shots (to the grid index `far`) turn outward and
    overturn, by a scan of factors of 2 about 1.

    Raises:
        NoTubeError: if every shot departs the same way.
    """
    signs: dict[float, int] = {}
    for power in range(40):
        for eigen in (2.0**power, 2.0**-power):
            signs[eigen] = problem.forward(eigen, far, record=False)[1]
        found = sorted((eigen, sign) for eigen, sign in signs.items() if sign)
        for (low, low_sign), (high, high_sign) in itertools.pairwise(found):
            if (low_sign, high_sign) == (-1, 1):
                return low, high
    raise NoTubeError(
        "no tube: every shot from the pole overturns, or every one turns outward, for "
        "Π = p Φ₀ w / R(0) from 2⁻³⁹ to 2³⁹; the deposition (or the fluidity) closes into "
        "no shank"
    )


def _bisect(problem: _Problem, far: int) -> tuple[float, int]:
    """Π bisected on forward shots to the grid index `far`, and the latest departure."""
    low, high = _bracket(problem, far)
    latest = 0
    for _ in range(BISECTIONS):
        middle = 0.5 * (low + high)
        _, sign, stop = problem.forward(middle, far, record=False)
        latest = max(latest, stop)
        if sign == 0:
            return middle, stop
        if sign > 0:
            high = middle
        else:
            low = middle
    return 0.5 * (low + high), latest


def _far_index(problem: _Problem, limit: int) -> int:
    """The grid index of the far end, where Φ/Φ₀ has fallen to FAR_FLUIDITY.

    Raises:
        NoTubeError: if Φ does not fall that far by the grid index `limit` (the end of a
            profile that sets it: a drop to 0 where R ends is no shank).
    """
    grid = problem.shape[: 2 * limit + 1 : 2]
    below = np.nonzero(grid < FAR_FLUIDITY)[0]
    if not len(below):
        raise NoTubeError(
            f"the fluidity ends at {grid[-1]:.3g} of Φ₀: under the secretion law the wall "
            f"is fluid wherever it grows, so R (or the fluidity zone) must fall to "
            f"{FAR_FLUIDITY:g} of its value at the pole on the shank, within the profile, "
            f"for the wall to stop widening"
        )
    return int(below[0])


def _polish(problem: _Problem, eigen: float, departure: int, far: int):
    """Newton's method on (Π, the far state) so that the forward and the backward shot
    meet (module docstring). Returns (Π, the meridian's states on the grid from the pole
    to the far end)."""
    meet = max(int(MEET_FRACTION * departure), POLE_GRID + 1)
    if far <= meet + 1:
        raise NoTubeError("no tube: the fluidity falls away before the wall turns into a shank")
    start = problem.forward(eigen, departure)[0]
    known = start[~np.isnan(start[:, 0])][-1]
    unknowns = np.array([eigen, *known[1:]])
    unknowns[2] += known[1] * STEP * problem.rate[2 * departure : 2 * far + 1 : 2].sum()

    def mismatch(u):
        forward = problem.forward(u[0], meet)[0]
        backward = problem.backward(np.append(0.0, u[1:]), u[0], far, meet)
        ahead, behind = forward[-1], backward[0]
        scale = np.abs(ahead)
        scale[0] = 1.0
        return (ahead - behind) / scale, forward, backward

    for _ in range(30):
        residual, forward, backward = mismatch(unknowns)
        if not np.all(np.isfinite(residual)):
            raise MechanicsNotConverged("the shots of the tip's mechanics left the tube")
        if np.abs(residual).max() < MATCH_TOLERANCE:
            states = np.vstack([problem.near_pole(unknowns[0])[:-1], forward, backward[1:]])
            return float(unknowns[0]), states
        jacobian = np.empty((4, 4))
        for j in range(4):
            shifted = unknowns.copy()
            shifted[j] += 1e-7 * abs(unknowns[j])
            jacobian[:, j] = (mismatch(shifted)[0] - residual) / (shifted[j] - unknowns[j])
        unknowns = unknowns - np.linalg.solve(jacobian, residual)
    raise MechanicsNotConverged(
        f"the two shots of the tip's mechanics did not meet in 30 Newton steps (mismatch "
        f"{np.abs(residual).max():.3g})"
    )


def shape_from_mechanics(
    deposition: Callable | tuple,
    *,
    pressure: float = 0.2,
    nu: float | Callable = 0.5,
    fluidity_width: float | None = None,
    fluidity_profile: Callable | None = None,
    thickness: float = 0.2,
    arc_length: float | None = None,
    num_points: int = NUM_POINTS,
) -> MechanicalShape:
    r"""The tip that the wall's mechanics builds from the deposition R(s) under the
    secretion law (module docstring).

    Args:
        deposition: R(s) in µm/s on the arc length s from the pole (µm): a vectorised
            callable on [0, `arc_length`], or arrays (s, R) from s = 0 (interpolated
            linearly); R is 0 beyond the profile's end.
        pressure: Turgor p in MPa.
        nu: The flow coupling ν ∈ [0, ½]: a number, or a vectorised callable of s (µm).
        fluidity_width: w_Φ in µm of a fluidity zone Φ = Φ₀ exp(−s²/(2 w_Φ²)) (the unit w
            of Π); None: Φ = Φ₀ R(s)/R(0) (w: :func:`profile_width` of R).
        fluidity_profile: Instead, any Φ(s)/Φ₀, a vectorised callable of s (µm), 1 at the
            pole (w: R's width).
        thickness: τ∞ in µm, the shank's thickness, which sets v_g = M(∞)/(a τ∞).
        arc_length: The end of a callable profile (µm).
        num_points: Points of the returned meridian.

    Returns:
        The :class:`MechanicalShape`, its radius a predicted.

    Raises:
        NoTubeError: if the profile closes into no tube: R(0) = 0, Φ does not fall to
            :data:`FAR_FLUIDITY` of Φ₀ within the profile (under Φ ∝ R: R must end on
            the shank), or no Π gives a tube.
        MechanicsNotConverged: if the two shots do not meet (a solver failure).
        ValueError: for bad arguments.
    """
    check_positive("pressure", pressure)
    if fluidity_width is not None and fluidity_profile is not None:
        raise ValueError("give fluidity_width or fluidity_profile, not both")
    rate, end = _profile(deposition, arc_length)
    rate0 = float(rate(0.0))
    if not rate0 > 0:
        raise NoTubeError("no convex apex: R(0) = 0, so κ₀ = (1 − ν) p Φ₀/R(0) is undefined")
    if fluidity_width is None:
        width = profile_width(rate, end)
        extent = end / width
    else:
        width = check_positive("fluidity_width", fluidity_width)
        extent = max(end / width, math.sqrt(2 * math.log(1 / TAIL_FLUIDITY)))
    samples = np.arange(2 * math.ceil(extent / STEP) + 1) * 0.5 * STEP  # (units of w)
    scaled_rate = rate(samples * width) / rate0
    if fluidity_profile is not None:
        shape = np.asarray(fluidity_profile(samples * width), dtype=float)
    else:
        shape = scaled_rate if fluidity_width is None else np.exp(-0.5 * samples**2)
    problem = _Problem(scaled_rate, shape, _nu(nu)(samples * width))
    far = _far_index(problem, problem.steps if fluidity_width else int(end / width / STEP))
    eigen, departure = _bisect(problem, far)
    eigen, states = _polish(problem, eigen, departure, far)
    states = np.vstack([states, problem.tail(states[-1], far, eigen)[1:]])
    return _assemble(problem, states, eigen, width, rate0, pressure,
                     check_positive("thickness", thickness), num_points)  # fmt: skip


def _profile(deposition, arc_length) -> tuple[Callable, float]:
    """(R(s) in µm/s for every s ≥ 0, 0 beyond the end; the end in µm), checked."""
    if callable(deposition):
        end = check_positive("arc_length", arc_length)

        def rate(s):
            s = np.asarray(s, dtype=float)
            inside = np.broadcast_to(deposition(np.minimum(s, end)), s.shape)
            return np.where(s <= end, inside, 0.0)

    else:
        s_given, r_given = profile_arrays(deposition)
        end = float(s_given[-1])

        def rate(s):
            return np.interp(s, s_given, r_given, right=0.0)

    values = rate(np.linspace(0.0, end, 2001))
    if not np.all(np.isfinite(values)) or values.min() < 0:
        raise ValueError("the deposition rate R(s) must be finite and >= 0")
    return rate, end


def _nu(nu) -> Callable:
    """ν(s) as a vectorised callable of s (µm), checked to lie in [0, ½] where it is used."""
    if callable(nu):

        def checked(s):
            values = np.broadcast_to(np.asarray(nu(s), dtype=float), np.shape(s))
            if not np.all((values >= 0) & (values <= 0.5)):
                raise ValueError("the flow coupling ν(s) must lie in [0, 1/2]")
            return values

        return checked
    value = float(nu)
    if not 0 <= value <= 0.5:
        raise ValueError(f"the flow coupling nu must lie in [0, 1/2], got {value}")
    return lambda s: np.full_like(np.asarray(s, dtype=float), value)


def _assemble(problem, states, eigen, width, rate0, pressure, thickness,
              num_points) -> MechanicalShape:  # fmt: skip
    """The dimensional shape of the meridian's scaled states on the grid (units: module
    docstring): every quantity is computed on the shots' grid, then interpolated onto
    `num_points` points of the dome."""
    s = np.arange(len(states)) * STEP
    phi, r, mass, speed = states.T
    k = 2 * np.arange(len(states))
    nu, rate, fluidity = problem.nu[k], problem.rate[k], eigen * problem.shape[k]
    kappa_theta, turn, tau = np.empty_like(s), np.empty_like(s), np.empty_like(s)
    kappa_theta[1:] = np.sin(phi[1:]) / r[1:]
    with np.errstate(divide="ignore", invalid="ignore"):  # Φ = 0: rigid, cos φ = 0, x = 0
        turn[1:] = (
            2
            - nu[1:]
            - 2 * kappa_theta[1:] * np.cos(phi[1:]) * mass[1:] / (fluidity[1:] * r[1:] ** 2)
        )
    turn[~np.isfinite(turn)] = 0.0
    tau[1:] = mass[1:] / (r[1:] * speed[1:])  # (in R(0) / ε̇₀)
    for values in (kappa_theta, turn, tau):  # the pole: even in s, from s₁ and s₂
        values[0] = (4 * values[1] - values[2]) / 3
    z = -integrate.cumulative_simpson(np.sin(phi), x=s, initial=0.0)
    radius = r[-1]
    mass_flux = mass[-1] * rate0 * width / radius  # τ∞ v_g = M∞ / a, µm²/s
    growth_rate = mass_flux / thickness
    pole_rate = growth_rate / (width * speed[-1])  # ε̇₀, 1/s
    stress = pressure * pole_rate * width / (2 * tau * rate0 * kappa_theta)  # σs, MPa
    phi_fluid = fluidity * rate0 / (pressure * width)
    ratio = turn
    end = s[np.argmax(r >= (1 - DOME_END) * radius)]
    lengths = [-float(np.interp(f * radius, r, z)) * width for f in (0.99, 0.999)]
    grid = np.linspace(0.0, end, num_points)

    def at(values):  # (cubic: linear interpolation of M ∝ s² near the pole is 1e-5 off)
        return interpolate.CubicSpline(s, values)(grid)

    return MechanicalShape(
        s=grid * width, phi=at(phi), r=at(r) * width, z=at(z) * width,
        kappa_s=at(kappa_theta * turn) / width, kappa_theta=at(kappa_theta) / width,
        nu=at(nu), iterations=0, solver_residual=0.0, tube_radius=float(radius * width),
        deposition=at(rate) * rate0, fluidity=at(phi_fluid),
        speed=at(speed) * pole_rate * width, thickness=at(tau) * rate0 / pole_rate,
        meridional_strain_rate=at(phi_fluid * stress * (1 - nu * (2 - ratio))),
        hoop_strain_rate=at(phi_fluid * stress * (2 - ratio - nu)), pressure=pressure,
        eigenvalue=float(eigen), width=float(width), growth_rate=float(growth_rate),
        shank_thickness=float(thickness), mass_flux=float(mass_flux), length_99=lengths[0],
        length_999=lengths[1],
    )  # fmt: skip
