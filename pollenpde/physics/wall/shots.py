"""The compiled shots of the wall's mechanics (:mod:`~pollenpde.physics.wall.mechanics`):
the shared fixed-step RK4 (:func:`~pollenpde.numerics.shooting.fixed_step_rk4`) of the
scaled state (φ, r, M, W, N) as 5-tuples, so that a step allocates nothing; the wall's
local laws, each written once (:func:`wall_state`: the fluidity, the hoop law with its
yield factor; :func:`flow_law`), which the right-hand side, the slow manifold and the
assembled shape (:func:`wall_states`) all evaluate; the slow manifold's tail; the
geometric steps from the pole; and the scaled problem that they solve
(:class:`ScaledWall`, whose fields are their arguments) at a resolution
(:class:`MechanicsResolution`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numba
import numpy as np
from scipy import interpolate

from ...numerics.shooting import fixed_step_rk4
from .shape import effective_stress

#: The slow manifold's tail beyond the far end runs until sin 2φ is this small.
TAIL_FLUIDITY = 1e-12

#: Fixed-point steps of the hoop law's x under a yield stress (:func:`_hoop`).
HOOP_STEPS = 40


#: Dumais's effective stress, compiled (:func:`~pollenpde.physics.wall.shape.effective_stress`).
_effective_stress = numba.njit(cache=True)(effective_stress)


@numba.njit(cache=True, error_model="numpy")
def _yield_factor(x, nu, stress, group):  # pragma: no cover (compiled)
    """1 − σy/σe of the Lockhart law, σe = σs g(x) (Dumais's effective stress with
    σθ = σs (2 − x)), σs = σ* `stress`, `group` = Y = σy/σ*; at most 1e-12 below zero."""
    return max(1.0 - group / (stress * _effective_stress(1.0, 2.0 - x, nu)), 1e-12)


@numba.njit(cache=True, error_model="numpy")
def _hoop(q, nu, stress, group):  # pragma: no cover (compiled)
    """(x, 1 − σy/σe) of the hoop law x = 2 − ν − Q/(1 − σy/σe(x)): a fixed point in x
    (without a yield stress, x = 2 − ν − Q at once)."""
    x = 2.0 - nu - q
    if group <= 0.0:
        return x, 1.0
    factor = 1.0
    for _ in range(HOOP_STEPS):
        factor = _yield_factor(x, nu, stress, group)
        step = 2.0 - nu - q / factor
        if abs(step - x) < 1e-14 * (1.0 + abs(x)):
            return step, factor
        x = step
    return x, factor


@numba.njit(cache=True, error_model="numpy")
def _fluidity(mass, new, k, eigen, group, fresh, shape):  # pragma: no cover (compiled)
    """pΦw/R(0) at the sample k: Π `shape` (secretion law) or `group` N/M (fresh law)."""
    return group * new / mass if fresh else eigen * shape[k]


@numba.njit(cache=True, error_model="numpy")
def flow_law(fluidity, factor, stress, x, nu):  # pragma: no cover (compiled)
    """(ε̇s, ε̇θ) of the Lockhart law Φ (1 − σy/σe)(σs − ν σθ, σθ − ν σs), with
    σθ = σs (2 − x) and σs = `stress`/2: in 1/ε̇₀ in the scaled units of the shots, in 1/s
    given Φ in 1/(MPa s) and 2σs in MPa (numbers or arrays)."""
    half = 0.5 * fluidity * factor * stress
    return half * (1.0 - nu * (2.0 - x)), half * (2.0 - x - nu)


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def wall_state(y, k, eigen, group, fresh, shape, nu):  # pragma: no cover (compiled)
    """(pΦw/R(0), κθ, x = κs/κθ, 1 − σy/σe, 2σs/σ* = r W/(M κθ)) of the scaled state
    y = (φ, r, M, W, N) at the half-step sample k; `eigen` is Π (secretion law:
    pΦw/R(0) = Π `shape`; `group` = Y = σy/σ*, the yield stress) or η = k/ε̇₀ (`fresh`:
    pΦw/R(0) = `group` N/M). The hoop law gives x: 2 − ν − Q/(1 − σy/σe)."""
    phi, r, mass, speed, new = y[0], y[1], y[2], y[3], y[4]
    fluidity = _fluidity(mass, new, k, eigen, group, fresh, shape)
    kappa_theta = math.sin(phi) / r
    q = 2.0 * kappa_theta * math.cos(phi) * mass / (fluidity * r * r)
    stress = r * speed / (mass * kappa_theta)
    x, factor = _hoop(q, nu[k], stress, 0.0 if fresh else group)
    return fluidity, kappa_theta, x, factor, stress


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _derivative(y, k, eigen, group, fresh, rate, shape, nu):  # pragma: no cover (compiled)
    """dy/ds of the scaled state y = (φ, r, M, W, N) at the half-step sample k
    (:func:`wall_state`): dφ/ds = κs, dr/ds = cos φ, dM/ds = r R, dW/ds = ε̇s, and the
    fresh material's dN/ds = r R − η N/W."""
    phi, r, speed, new = y[0], y[1], y[3], y[4]
    fluidity, kappa_theta, x, factor, stress = wall_state(y, k, eigen, group, fresh, shape, nu)
    return (
        kappa_theta * x,
        math.cos(phi),
        r * rate[k],
        flow_law(fluidity, factor, stress, x, nu[k])[0],
        r * rate[k] - eigen * new / speed if fresh else 0.0,
    )


@numba.njit(cache=True)
def _along(y, h, a):  # pragma: no cover (compiled)
    """y + h a of two 5-tuples (tuples: the kernels allocate no arrays per step)."""
    return (y[0] + h * a[0], y[1] + h * a[1], y[2] + h * a[2], y[3] + h * a[3], y[4] + h * a[4])


#: One RK4 step of the state as a 5-tuple from the sample k, its middle at k + d and its
#: end at k + 2d: ``_rk4_step(y, k, d, h, (eigen, group, fresh, rate, shape, nu))``.
_rk4_step = fixed_step_rk4(_derivative, _along)


@numba.njit(cache=True)
def _finite(y):  # pragma: no cover (compiled)
    """Whether every entry of a 5-tuple is finite."""
    return (math.isfinite(y[0]) and math.isfinite(y[1]) and math.isfinite(y[2])
            and math.isfinite(y[3]) and math.isfinite(y[4]))  # fmt: skip


@numba.njit(cache=True)
def _store(path, row, y):  # pragma: no cover (compiled)
    """path[row] = the 5-tuple y."""
    for j in range(5):
        path[row, j] = y[j]


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def shoot(
    y0, first, last, step, eigen, group, fresh, rate, shape, nu, record=True
):  # pragma: no cover
    """RK4 from grid index `first` to `last` (either way; samples at half steps), stopped
    forwards where the wall overturns (cos φ < 0: +1) or turns outward (x < 0: −1).

    Returns:
        (the trajectory, shape (steps + 1, 5), NaN after a stop, if `record` (else one
        row); the sign; the index it stopped at)
    """
    direction = 1 if last >= first else -1
    h = direction * step
    steps = abs(last - first)
    path = np.full((steps + 1 if record else 1, 5), np.nan)
    path[0] = y0
    y = (y0[0], y0[1], y0[2], y0[3], y0[4])
    for n in range(steps):
        k = 2 * (first + direction * n)
        y = _rk4_step(y, k, direction, h, (eigen, group, fresh, rate, shape, nu))
        if not _finite(y) or y[1] <= 0.0:
            return path, -1, first + direction * n
        if record:
            _store(path, n + 1, y)
        if direction > 0:
            if math.cos(y[0]) < 0.0:
                return path, 1, first + n + 1
            if _derivative(y, k + 2, eigen, group, fresh, rate, shape, nu)[0] < 0.0:
                return path, -1, first + n + 1
    return path, 0, last


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def on_manifold(y, k, eigen, group, fresh, rate, shape, nu):  # pragma: no cover (compiled)
    """(φ on the slow manifold x = 0 at the sample k, sin 2φ there, d(r, M, W, N)/ds)."""
    r, mass, speed, new = y[1], y[2], y[3], y[4]
    fluidity = _fluidity(mass, new, k, eigen, group, fresh, shape)
    factor = 1.0
    sine = min((2.0 - nu[k]) * fluidity * r**3 / mass, 1.0)
    phi = 0.5 * (math.pi - math.asin(sine))
    if not fresh and group > 0.0:  # (the yield factor at x = 0 needs φ: one more pass)
        stress = r * r * speed / (mass * math.sin(phi))
        factor = _yield_factor(0.0, nu[k], stress, group)
        sine = min((2.0 - nu[k]) * fluidity * factor * r**3 / mass, 1.0)
        phi = 0.5 * (math.pi - math.asin(sine))
    out = np.zeros(5)
    out[1] = math.cos(phi)
    out[2] = r * rate[k]
    out[3] = flow_law(fluidity, factor, r * r * speed / (mass * math.sin(phi)), 0.0, nu[k])[0]
    out[4] = r * rate[k] - eigen * new / speed if fresh else 0.0
    return phi, sine, out


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def _manifold_rate(y, k, eigen, group, fresh, rate, shape, nu):  # pragma: no cover (compiled)
    """d(r, M, W, N)/ds on the slow manifold (:func:`on_manifold`), an array of 5."""
    return on_manifold(y, k, eigen, group, fresh, rate, shape, nu)[2]


@numba.njit(cache=True)
def _along_array(y, h, a):  # pragma: no cover (compiled)
    """y + h a of two arrays."""
    return y + h * a


#: One RK4 step on the slow manifold, the state an array (φ is set after the step).
_manifold_step = fixed_step_rk4(_manifold_rate, _along_array)


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def manifold_tail(y0, first, last, step, eigen, group, fresh, rate, shape, nu):  # pragma: no cover
    """RK4 of (r, M, W, N) with φ on the slow manifold x = 0, from grid index `first` on,
    until sin 2φ < TAIL_FLUIDITY (the cylinder) or `last`; the trajectory, φ included."""
    path = np.full((last - first + 1, 5), np.nan)
    path[0] = y0
    y = y0.copy()
    for n in range(last - first):
        k = 2 * (first + n)
        y = _manifold_step(y, k, 1, step, (eigen, group, fresh, rate, shape, nu))
        phi, sine, _ = on_manifold(y, k + 2, eigen, group, fresh, rate, shape, nu)
        y[0] = phi
        path[n + 1] = y
        if sine < TAIL_FLUIDITY:
            return path[: n + 2]
    return path


@numba.njit(cache=True, error_model="numpy")  # (x/0: inf, a shot leaving the tube)
def pole_rk4(y0, sizes, rate3, shape3, nu3, eigen, group, fresh):  # pragma: no cover
    """RK4 over the geometric steps `sizes` from the series start; the samples of each step
    at its start, middle and end are the rows of rate3, shape3, nu3. Returns the state at
    every step's end, shape (steps, 5)."""
    y = (y0[0], y0[1], y0[2], y0[3], y0[4])
    path = np.empty((len(sizes), 5))
    for n in range(len(sizes)):
        y = _rk4_step(y, 0, 1, sizes[n], (eigen, group, fresh, rate3[n], shape3[n], nu3[n]))
        _store(path, n, y)
    return path


@numba.njit(cache=True, error_model="numpy")  # (the pole: 0/0)
def wall_states(states, eigen, group, fresh, shape, nu):  # pragma: no cover (compiled)
    """:func:`wall_state` of each row of `states` (the grid's samples k = 2 × row): five
    arrays, NaN or inf at the pole (r = 0), whose limits the caller takes."""
    count = len(states)
    out = np.empty((5, count))
    for row in range(count):
        y = (states[row, 0], states[row, 1], states[row, 2], states[row, 3], states[row, 4])
        values = wall_state(y, 2 * row, eigen, group, fresh, shape, nu)
        for j in range(5):
            out[j, row] = values[j]
    return out


#: The far end of the shots: where Φ has fallen to this part of Φ₀. The backward shot
#: starts there on the slow manifold (whose first-order error, x ≈ 2 % there, it damps),
#: and the meridian follows that manifold beyond it (from 1e-3 to 1e-4 on the Gaussian a
#: and κ₀a change by 1e-5, L99/a by 1.5e-4; a backward RK4 step at 1e-4 is unstable).
FAR_FLUIDITY = 1e-3
#: The fresh law's far end: where its fresh fraction N/M has fallen to this (from 1e-3
#: to 3e-4 its a moves by 1.0 %, from 3e-4 to 1e-4 by 0.08 %: it converges more slowly
#: than the secretion law's).
FRESH_FAR_FLUIDITY = 1e-4
#: RK4 step of the shots, in units of the width w (a, κ₀a and L99/a change by < 2e-6
#: from 1e-3 to 2.5e-4 on the Gaussian).
STEP = 1e-3
#: Bisections of the eigenvalue before Newton's polish (2⁻¹⁶ of its bracket: 25 give
#: the Gaussian's shape to 1e-10 and the fresh law's to 1.4e-7 again, in a third more time).
BISECTIONS = 16
#: The series start at the pole, in units of one step: from there geometric RK4 steps
#: (each :data:`POLE_GROWTH` times the last) reach the grid point :data:`POLE_GRID`,
#: where the uniform steps begin. W′ = W g with g ≈ 1/s: a uniform step from s = h
#: put W off by 0.9 % for good (RK4's error grows like (h/s)⁵).
POLE_START, POLE_GROWTH, POLE_GRID = 1e-3, 1.05, 20
#: The fresh law's geometric steps grow by less: its fresh fraction relaxes at
#: (2 + η)/s, and at 1.05 the steps put a off by 0.7 % and τ(0)/τ∞ by 3 % (1.02:
#: 0.02 %; 1.01 and 1.005 agree to 1e-5, as do half the uniform steps).
FRESH_POLE_GROWTH = 1.01


@dataclass(frozen=True)
class MechanicsResolution:
    """How finely the shots resolve the wall (the keyword `resolution` of
    :func:`~pollenpde.physics.wall.mechanics.shape_from_mechanics`; the defaults are the
    module's constants, each measured).

    Attributes:
        step: The RK4 step, in units of the width w (:data:`STEP`).
        bisections: Bisections of the eigenvalue before Newton's polish (:data:`BISECTIONS`).
        far_fluidity: The secretion law's far end, Φ/Φ₀ there (:data:`FAR_FLUIDITY`).
        fresh_far_fluidity: The fresh law's far end, N/M there (:data:`FRESH_FAR_FLUIDITY`).
        fresh_pole_growth: The fresh law's geometric steps from the pole, each this many
            times the last (:data:`FRESH_POLE_GROWTH`).
    """

    step: float = STEP
    bisections: int = BISECTIONS
    far_fluidity: float = FAR_FLUIDITY
    fresh_far_fluidity: float = FRESH_FAR_FLUIDITY
    fresh_pole_growth: float = FRESH_POLE_GROWTH


#: The measured resolution, the default of every solve.
RESOLUTION = MechanicsResolution()


@dataclass(frozen=True)
class ScaledWall:
    """The scaled equations on the shots' grid: lengths in units of w, R in units of R(0),
    M and N in R(0) w², W in ε̇₀ w (W = s near the pole), pΦw/R(0) as Π Φ/Φ₀ (secretion
    law; `group` = Y = σy/σ*, σ* = pε̇₀w/(2R(0)), the yield stress) or Π₁ N/M (`fresh`,
    Π₁ = `group` = pΦ₁w/R(0)); samples at half steps."""

    rate: np.ndarray  # R/R(0) at s = k h/2
    shape: np.ndarray  # Φ/Φ₀ (secretion law; unused by the fresh law)
    nu: np.ndarray
    fresh: bool = False
    group: float = 0.0
    resolution: MechanicsResolution = RESOLUTION

    @property
    def steps(self) -> int:
        return (len(self.rate) - 1) // 2

    @property
    def law(self) -> tuple[float, bool, np.ndarray, np.ndarray, np.ndarray]:
        """The kernels' arguments after the eigenvalue: (group, fresh, rate, shape, nu)."""
        return self.group, self.fresh, self.rate, self.shape, self.nu

    def pole_path(self, eigen: float) -> np.ndarray:
        """The states at the edges of the geometric steps: the series r = s, M = s²/2,
        W = s, φ = κ₀ s (κ₀ from x = 1) at POLE_START steps, then RK4."""
        edges, sizes, rate3, shape3, nu3 = self.pole_steps
        series = self.series(edges[0], eigen)
        path = pole_rk4(series, sizes, rate3, shape3, nu3, eigen, self.group, self.fresh)
        return np.vstack([series, path])

    def series(self, s0: float, eigen: float) -> np.ndarray:
        """The state at s0 ≪ 1: r = s, M = s²/2, W = s, φ = κ₀ s with κ₀ from x = 1, and
        (fresh law) N = s²/(2 + η): the pole's fresh fraction is 2/(2 + η), not 1."""
        fraction = 2 / (2 + eigen) if self.fresh else 1.0
        kappa0 = (1 - self.nu[0]) * (self.group * fraction if self.fresh else eigen)
        if not self.fresh and self.group > 0:  # κ₀ = (1 − ν) Π (1 − Y κ₀/(2 g(1)))
            kappa0 /= 1 + kappa0 * self.group / (2 * math.sqrt(2 * (1 - self.nu[0])))
        new = 0.5 * fraction * s0**2 if self.fresh else 0.0
        return np.array([kappa0 * s0, s0, 0.5 * s0**2, s0, new])

    def near_pole(self, eigen: float) -> np.ndarray:
        """The states at the grid points 0 … POLE_GRID (cubic interpolation of the
        geometric steps' states; the pole's are 0)."""
        path = self.pole_path(eigen)
        states = np.zeros((POLE_GRID + 1, 5))
        grid = self.resolution.step * np.arange(1, POLE_GRID + 1)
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
        growth = self.resolution.fresh_pole_growth if self.fresh else POLE_GROWTH
        count = math.ceil(math.log(end / POLE_START) / math.log(growth))
        edges = self.resolution.step * np.geomspace(POLE_START, end, count + 1)
        points = np.stack([edges[:-1], 0.5 * (edges[:-1] + edges[1:]), edges[1:]], axis=1)
        first = 0.5 * self.resolution.step * np.arange(2 * POLE_GRID + 1)

        def sampled(values):
            return np.interp(points, first, values[: 2 * POLE_GRID + 1])

        sizes = np.diff(edges)
        return edges, sizes, sampled(self.rate), sampled(self.shape), sampled(self.nu)

    def forward(self, eigen: float, last: int | None = None, record: bool = True):
        """(trajectory (one row unless `record`), sign, stop index) of the shot from the
        pole (from grid index POLE_GRID)."""
        last = self.steps if last is None else last
        return shoot(
            self.pole(eigen), POLE_GRID, last, self.resolution.step, eigen, *self.law, record
        )

    def backward(self, far_state: np.ndarray, eigen: float, far: int, meet: int):
        """The trajectory from grid index `far`, φ on the slow manifold, back to `meet`
        (returned from `meet` on)."""
        start = far_state.copy()
        start[0] = on_manifold(far_state, 2 * far, eigen, *self.law)[0]
        return shoot(start, far, meet, self.resolution.step, eigen, *self.law)[0][::-1]

    def tail(self, state: np.ndarray, far: int, eigen: float) -> np.ndarray:
        """The slow manifold from `far` to the cylinder."""
        return manifold_tail(state, far, self.steps, self.resolution.step, eigen, *self.law)
