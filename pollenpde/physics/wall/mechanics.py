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

The extensibility Φ(s) follows one of two laws:

- ``"secretion"`` (Campàs & Mahadevan 2009): Φ = Φ₀ R(s)/R(0), or a fluidity zone of
  its own, Φ = Φ₀ exp(−s²/(2 w_Φ²)), or any given Φ(s)/Φ₀. The amplitude of W is then
  free: the shape fixes τ∞ v_g = M(∞)/a, and a given shank thickness τ∞ gives v_g.
- ``"fresh"`` (a Rojas–Hotton–Dumais-type chemistry): the wall is laid down soft and
  hardens at the rate k as it flows to the shank, dN/ds = rR − kN/W, Φ = Φ₁ N/M. Then
  (k, W) → (λk, λW) leaves the shape unchanged, so v_g ∝ k, and τ∞ and v_g come out
  separately. The pole's fresh fraction is 2/(2 + k/ε̇₀), not 1: its material stays
  there long.

At the pole x = 1, which fixes κ₀ = (1 − ν) p Φ(0)/R(0). On the far shank the cylinder
is an unstable manifold of a forward integration: a perturbation of φ grows like
exp ∫ 2κθ² M sin φ/(pΦr²) ds. So the tube condition is one condition on one free
number, the eigenvalue: Π = p Φ₀ w/R(0) under the secretion law (w a width,
:func:`profile_width`, or w_Φ), η = k/ε̇₀ (the pole's strain rate ε̇₀) under the
fresh law; the radius a is an output. The eigenvalue is bracketed and bisected on
forward shots (one side turns the wall outward, κs < 0; the other overturns it,
cos φ < 0). Then the shape is polished by Newton's method on a shot from each end that
meet before the forward shot departs: forward from the pole (its series start), and
backward from the far shank, where Φ has fallen to :data:`FAR_FLUIDITY` of Φ₀ (the
fresh law: where its own fresh fraction has fallen to :data:`FRESH_FAR_FLUIDITY`) and φ
starts on the slow manifold x = 0 (Q = 2 − ν), whose error there the backward shot
damps. The unknowns are the eigenvalue and the far state (r, M, W[, N]); beyond the
far end the meridian follows the slow manifold to the cylinder. The shots are
fixed-step RK4 on one grid (a compiled kernel), so the mismatch is smooth in the
unknowns.

Units: µm, s, MPa; R in µm/s, Φ in 1/(MPa s).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import integrate, interpolate

from ...core.checks import check_non_negative, check_positive
from ...core.failures import Failure
from ...numerics.shooting import ShotsDidNotMeet, ShotsLeftTheDomain, newton_match
from .deposition import profile_arrays
from .mechanical_shape import DOME_END, MechanicalShape
from .parameters import MECHANICS_LAWS
from .shape import NUM_POINTS
from .shots import (
    POLE_GRID,
    RESOLUTION,
    TAIL_FLUIDITY,
    MechanicsResolution,
    ScaledWall,
    flow_law,
    wall_states,
)

#: Arc length of shank (units of w) beyond the deposition profile in which the fresh
#: law's wall may harden.
FRESH_SHANK = 40.0
#: Where the shots meet, as a part of the arc length at which the bisected forward
#: shot departs from the tube.
MEET_FRACTION = 0.6
#: The largest relative mismatch of the two shots that counts as one meridian.
MATCH_TOLERANCE = 1e-10
#: Newton steps of one polish of the two shots.
POLISH_STEPS = 30
#: Grid points past the dome's end that its interpolating spline takes in.
SPLINE_MARGIN = 20
#: Most polishes of the fresh law's meridian that move its far end onto its own
#: fresh fraction's FRESH_FAR_FLUIDITY (:func:`_fresh_far_end`).
FAR_POLISHES = 5


class NoTubeError(Failure, ValueError):
    """A deposition (and extensibility) profile that closes into no tube: the wall never
    turns parallel to the axis, or keeps widening."""

    reason = "no tube"


class MechanicsNotConverged(Failure, RuntimeError):
    """Newton's method on the two shots failed (a solver failure, not a tip that does
    not exist)."""

    reason = "shots failed"


def profile_width(rate: Callable, end: float) -> float:
    """w of R(s) in µm: √(∫ s² R ds / ∫ R ds) on [0, `end`], the Gaussian's w."""
    s = np.linspace(0.0, end, 4001)
    values = rate(s)
    return float(math.sqrt(integrate.simpson(s**2 * values, x=s) / integrate.simpson(values, x=s)))


#: A flowing wall whose 1 − σy/σe falls below this is refused (the yield stress stops it).
YIELD_FLOOR = 1e-6


#: Largest k/ε̇₀ of the fresh law that the uniform RK4 steps from POLE_GRID take stably:
#: its fresh fraction relaxes at (2 + k/ε̇₀)/s, and RK4 is stable to a step × rate of 2.8.
FRESH_STIFFNESS = 2.5 * POLE_GRID


def _bracket(problem: ScaledWall, far: int) -> tuple[float, float, int]:
    """Eigenvalues (low, high) whose shots (to the grid index `far`) depart the two ways,
    by a scan of factors of 2 about 1, and the sign of the larger (+1: it overturns, as a
    larger Π does; −1: it turns outward, as a larger η = k/ε̇₀ does).

    Raises:
        NoTubeError: if every shot departs the same way.
    """
    signs: dict[float, int] = {}
    for power in range(40):
        for eigen in (2.0**power, 2.0**-power):
            signs[eigen] = problem.forward(eigen, far, record=False)[1]
        found = sorted((eigen, sign) for eigen, sign in signs.items() if sign)
        for (low, low_sign), (high, high_sign) in itertools.pairwise(found):
            if low_sign != high_sign:
                return low, high, high_sign
    raise NoTubeError(
        "no tube: every shot from the pole overturns, or every one turns outward, for "
        "eigenvalues from 2⁻³⁹ to 2³⁹ (Π = p Φ₀ w / R(0), or k/ε̇₀ of the fresh law); the "
        "deposition (or the fluidity) closes into no shank"
    )


def _bisect(problem: ScaledWall, far: int) -> tuple[float, int]:
    """The eigenvalue bisected on forward shots to the grid index `far`, and the latest
    departure."""
    low, high, larger = _bracket(problem, far)
    latest = 0
    for _ in range(problem.resolution.bisections):
        middle = 0.5 * (low + high)
        _, sign, stop = problem.forward(middle, far, record=False)
        latest = max(latest, stop)
        if sign == 0:
            return middle, stop
        if sign == larger:
            high = middle
        else:
            low = middle
    return 0.5 * (low + high), latest


def _far_index(problem: ScaledWall, limit: int) -> int:
    """The grid index of the far end, where Φ/Φ₀ has fallen to FAR_FLUIDITY (secretion
    law; the fresh law's far end follows its departure, :func:`_fresh_far_index`).

    Raises:
        NoTubeError: if Φ does not fall that far by the grid index `limit` (the end of a
            profile that sets it: a drop to 0 where R ends is no shank).
    """
    if problem.fresh:
        return limit
    grid = problem.shape[: 2 * limit + 1 : 2]
    below = np.nonzero(grid < problem.resolution.far_fluidity)[0]
    if not len(below):
        raise NoTubeError(
            f"the fluidity ends at {grid[-1]:.3g} of Φ₀: under the secretion law the wall "
            f"is fluid wherever it grows, so R (or the fluidity zone) must fall to "
            f"{problem.resolution.far_fluidity:g} of its value at the pole on the shank, "
            f"within the profile, for the wall to stop widening"
        )
    return int(below[0])


def _last_state(problem: ScaledWall, eigen: float, departure: int) -> np.ndarray:
    """The state of the forward shot at its `departure` (its last before it stopped)."""
    path = problem.forward(eigen, departure)[0]
    return path[~np.isnan(path[:, 0])][-1]


def _fresh_far_index(problem: ScaledWall, eigen: float, departure: int, y) -> int:
    """The fresh law's far end: where the fresh fraction f = N/M, hardening at the rate
    η/W along the shank, has fallen from its value at the departure (state `y`) to
    FRESH_FAR_FLUIDITY.

    Raises:
        NoTubeError: if that lies beyond the grid.
    """
    fraction, speed = y[4] / y[2], y[3]
    distance = speed * math.log(max(fraction / problem.resolution.fresh_far_fluidity, 1.0)) / eigen
    far = departure + math.ceil(distance / problem.resolution.step)
    if far >= problem.steps:
        raise NoTubeError(
            "no tube: the fresh wall does not harden before the modelled shank ends (raise "
            "hardening_rate, or give a longer deposition profile)"
        )
    return far


def _far_guess(problem: ScaledWall, known, start: int, far: int, eigen: float) -> np.ndarray:
    """The state at the grid index `far` guessed from the state `known` at `start` on the
    shank: r and W held, M grown by r R, N hardened at η/W (fresh law)."""
    guess = known.copy()
    guess[2] += known[1] * problem.resolution.step * problem.rate[2 * start : 2 * far + 1 : 2].sum()
    if problem.fresh:
        guess[4] *= math.exp(-eigen * (far - start) * problem.resolution.step / known[3])
    return guess


def _fresh_far_end(problem: ScaledWall, eigen: float, states, meet: int, far: int):
    """The fresh law's meridian polished again until its far end is where its own fresh
    fraction N/M has fallen to FRESH_FAR_FLUIDITY (the first far end is estimated from the
    bisected shot's departure: with that one, 20 instead of 25 bisections moved a by
    3e-4).
    Returns (the eigenvalue, the states, the far end)."""
    for _ in range(FAR_POLISHES):
        fraction = states[meet:, 4] / states[meet:, 2]
        below = np.flatnonzero(fraction < problem.resolution.fresh_far_fluidity)
        if len(below):
            moved = meet + int(below[0])
        else:
            moved = _fresh_far_index(problem, eigen, far, states[-1])
        if abs(moved - far) <= 1:
            break
        guess = states[moved] if moved < far else _far_guess(problem, states[-1], far, moved,
                                                             eigen)  # fmt: skip
        far = moved
        eigen, states = _polish(problem, eigen, meet, far, guess)
    return eigen, states, far


def _polish(problem: ScaledWall, eigen: float, meet: int, far: int, guess):
    """Newton's method on (the eigenvalue, the far state) so that the forward and the
    backward shot meet at the grid index `meet` (module docstring), from the far state
    `guess`. Returns (the eigenvalue, the meridian's states on the grid from the pole to
    the far end)."""
    if far <= meet + 1:
        raise NoTubeError("no tube: the fluidity falls away before the wall turns into a shank")
    width = 5 if problem.fresh else 4  # (φ, r, M, W[, N]) matched; φ's unknown: the eigenvalue

    def mismatch(u, base):  # (the forward shot depends on the eigenvalue alone)
        far_state = np.zeros(5)
        far_state[1:width] = u[1:]
        reused = base is not None and base[0] > 0
        forward = base[1][0] if reused else problem.forward(u[0], meet)[0]
        backward = problem.backward(far_state, u[0], far, meet)
        ahead, behind = forward[-1, :width], backward[0, :width]
        scale = np.abs(ahead)
        scale[0] = 1.0
        return (ahead - behind) / scale, (forward, backward)

    try:
        unknowns, (forward, backward), _, _ = newton_match(
            mismatch, [eigen, *guess[1:width]], tolerance=MATCH_TOLERANCE,
            max_steps=POLISH_STEPS,
        )  # fmt: skip
    except ShotsLeftTheDomain as err:
        raise MechanicsNotConverged("the shots of the tip's mechanics left the tube") from err
    except ShotsDidNotMeet as err:
        raise MechanicsNotConverged(
            f"the two shots of the tip's mechanics did not meet in {POLISH_STEPS} Newton "
            f"steps (mismatch {err.mismatch:.3g})"
        ) from err
    states = np.vstack([problem.near_pole(unknowns[0])[:-1], forward, backward[1:]])
    return float(unknowns[0]), states


def shape_from_mechanics(
    deposition: Callable | tuple,
    *,
    pressure: float = 0.2,
    nu: float | Callable = 0.5,
    law: str = "secretion",
    fluidity_width: float | None = None,
    fluidity_profile: Callable | None = None,
    fluidity: float | None = None,
    hardening_rate: float | None = None,
    thickness: float = 0.2,
    yield_stress: float = 0.0,
    arc_length: float | None = None,
    num_points: int = NUM_POINTS,
    resolution: MechanicsResolution = RESOLUTION,
) -> MechanicalShape:
    r"""The tip that the wall's mechanics builds from the deposition R(s) (module docstring).

    Args:
        deposition: R(s) in µm/s on the arc length s from the pole (µm): a vectorised
            callable on [0, `arc_length`], or arrays (s, R) from s = 0 (interpolated
            linearly); R is 0 beyond the profile's end.
        pressure: Turgor p in MPa.
        nu: The flow coupling ν ∈ [0, ½]: a number, or a vectorised callable of s (µm).
        law: ``"secretion"`` (Φ = Φ₀ × a profile, the eigenvalue Π = pΦ₀w/R(0)) or
            ``"fresh"`` (Φ = Φ₁ N/M, the fresh wall hardening at `hardening_rate`; the
            eigenvalue is the pole's strain rate ε̇₀).
        fluidity_width: Secretion law: w_Φ in µm of a fluidity zone
            Φ = Φ₀ exp(−s²/(2 w_Φ²)) (the unit w of Π); None: Φ = Φ₀ R(s)/R(0)
            (w: :func:`profile_width` of R).
        fluidity_profile: Secretion law, instead: any Φ(s)/Φ₀, a vectorised callable of
            s (µm), 1 at the pole (w: R's width).
        fluidity: Fresh law: Φ₁ in 1/(MPa s), the extensibility of fresh wall.
        hardening_rate: Fresh law: k in 1/s.
        thickness: Secretion law: τ∞ in µm, the shank's thickness, which sets
            v_g = M(∞)/(a τ∞) (the fresh law predicts τ∞ and v_g).
        yield_stress: Secretion law: σy in MPa of part 1's Lockhart law,
            ε̇ = Φ (1 − σy/σe)(σ − ν σ′); it brings τ (so W's amplitude) into the hoop
            law, and the problem is solved again until σy/σ* settles.
        arc_length: The end of a callable profile (µm).
        num_points: Points of the returned meridian.
        resolution: How finely the shots resolve the wall (:class:`MechanicsResolution`).

    Returns:
        The :class:`MechanicalShape`, its radius a predicted.

    Raises:
        NoTubeError: if the profile closes into no tube: R(0) = 0, Φ does not fall to
            :data:`FAR_FLUIDITY` of Φ₀ within the profile (under Φ ∝ R: R must end on
            the shank), the fresh wall does not harden within the grid, or no
            eigenvalue gives a tube.
        MechanicsNotConverged: if the two shots do not meet (a solver failure).
        ValueError: for bad arguments.
    """
    check_positive("pressure", pressure)
    if law not in MECHANICS_LAWS:
        raise ValueError(f"law must be one of {MECHANICS_LAWS}, got {law!r}")
    fresh = law == "fresh"
    if fresh and (fluidity_width is not None or fluidity_profile is not None):
        raise ValueError("fluidity_width and fluidity_profile belong to the secretion law")
    if fresh and (fluidity is None or hardening_rate is None):
        raise ValueError("the fresh law needs fluidity (Φ₁, 1/(MPa s)) and hardening_rate (k, 1/s)")
    if not fresh and (fluidity is not None or hardening_rate is not None):
        raise ValueError("fluidity and hardening_rate belong to the fresh law (law='fresh')")
    if fluidity_width is not None and fluidity_profile is not None:
        raise ValueError("give fluidity_width or fluidity_profile, not both")
    if check_non_negative("yield_stress", yield_stress) and fresh:
        raise ValueError("a yield stress is supported under the secretion law only")
    rate, end = _profile(deposition, arc_length)
    rate0 = float(rate(0.0))
    if not rate0 > 0:
        raise NoTubeError(
            "no convex apex: R(0) = 0, so κ₀ = (1 − ν) p Φ(0)/R(0) is undefined",
            reason="no convex apex",
        )
    if fluidity_width is None:
        width = profile_width(rate, end)
        extent = end / width + (FRESH_SHANK if fresh else 0.0)
    else:
        width = check_positive("fluidity_width", fluidity_width)
        extent = max(end / width, math.sqrt(2 * math.log(1 / TAIL_FLUIDITY)))
    samples = (
        np.arange(2 * math.ceil(extent / resolution.step) + 1) * 0.5 * resolution.step
    )  # (units of w)
    scaled_rate = rate(samples * width) / rate0
    group = 0.0
    if fresh:
        group = pressure * check_positive("fluidity", fluidity) * width / rate0  # type: ignore[arg-type]
        check_positive("hardening_rate", hardening_rate)  # type: ignore[arg-type]
        shape = np.zeros_like(samples)
    elif fluidity_profile is not None:
        shape = np.asarray(fluidity_profile(samples * width), dtype=float)
    else:
        shape = scaled_rate if fluidity_width is None else np.exp(-0.5 * samples**2)
    problem = ScaledWall(scaled_rate, shape, _nu(nu)(samples * width), fresh, group, resolution)
    own_end = fluidity_width is None and not fresh  # Φ set by the profile: it ends there
    far = _far_index(problem, int(end / width / resolution.step) if own_end else problem.steps)
    eigen, states = _solve(problem, far)
    if fresh:
        scale = _Scale(width, rate0, pressure, hardening_rate=hardening_rate,
                       fresh_fluidity=fluidity)  # fmt: skip
    else:
        scale = _Scale(width, rate0, pressure, thickness=check_positive("thickness", thickness))
    if yield_stress:
        scale = dataclasses.replace(scale, yield_stress=yield_stress)
        problem, eigen, states = _with_yield(problem, far, eigen, states, scale, yield_stress)
    return _assemble(problem, states, eigen, scale, law, num_points)


@dataclass(frozen=True)
class _Scale:
    """The units of a solve: w (µm), R(0) (µm/s), p (MPa), and what fixes W's amplitude:
    the shank's thickness τ∞ (µm, secretion law) or the hardening rate k (1/s, fresh,
    with its Φ₁ in 1/(MPa s))."""

    width: float
    rate0: float
    pressure: float
    thickness: float | None = None
    hardening_rate: float | None = None
    fresh_fluidity: float | None = None
    yield_stress: float = 0.0


def _solve(problem: ScaledWall, far: int) -> tuple[float, np.ndarray]:
    """(the eigenvalue, the meridian's scaled states on the grid to the cylinder): the
    bracketed and bisected eigenvalue, Newton's polish of the two shots, the slow
    manifold's tail (module docstring)."""
    eigen, departure = _bisect(problem, far)
    if problem.fresh and eigen > FRESH_STIFFNESS:
        raise MechanicsNotConverged(
            f"the fresh law's k/ε̇₀ = {eigen:.3g} is too stiff for the shots: its fresh "
            f"fraction relaxes at (2 + k/ε̇₀)/s, and an explicit step from s = "
            f"{POLE_GRID} steps is stable up to k/ε̇₀ ≈ {FRESH_STIFFNESS:g}"
        )
    known = _last_state(problem, eigen, departure)
    meet = max(int(MEET_FRACTION * departure), POLE_GRID + 1)
    if problem.fresh:
        far = _fresh_far_index(problem, eigen, departure, known)
    eigen, states = _polish(problem, eigen, meet, far, _far_guess(problem, known, departure,
                                                                  far, eigen))  # fmt: skip
    if problem.fresh:
        eigen, states, far = _fresh_far_end(problem, eigen, states, meet, far)
    return eigen, np.vstack([states, problem.tail(states[-1], far, eigen)[1:]])


#: Most solves of the yield group's fixed point, and its relative tolerance.
YIELD_SOLVES, YIELD_TOLERANCE = 30, 1e-10


def _yield_group(states: np.ndarray, yield_stress: float, scale: _Scale) -> float:
    """Y = σy/σ* of a solution: σ* = p ε̇₀ w/(2R(0)) = p w M∞/(2 a τ∞ W∞) in the scaled
    states (ε̇₀ = v_g/(w W∞), v_g = M∞ R(0) w/(a τ∞))."""
    radius, mass, speed = states[-1, 1], states[-1, 2], states[-1, 3]
    thickness = float(scale.thickness)  # type: ignore[arg-type]
    return 2 * yield_stress * speed * radius * thickness / (scale.pressure * scale.width * mass)


def _with_yield(problem, far, eigen, states, scale: _Scale, yield_stress: float):
    """(the problem, eigenvalue and states) with the yield stress σy: Y = σy/σ* depends on
    the pole's strain rate, which the solution sets, so the problem is solved again at
    the Y its last solution implies until Y stays (:data:`YIELD_TOLERANCE`).

    Raises:
        MechanicsNotConverged: if Y does not settle in :data:`YIELD_SOLVES` solves.
    """
    group = _yield_group(states, yield_stress, scale)
    for _ in range(YIELD_SOLVES):
        problem = dataclasses.replace(problem, group=group)
        try:
            eigen, states = _solve(problem, far)
        except NoTubeError as err:
            raise NoTubeError(
                f"{err}; with σy = {yield_stress:g} MPa (σy/σ* = {group:.3g}) the yield "
                f"stress may stop the wall where it must flow"
            ) from err
        implied = _yield_group(states, yield_stress, scale)
        if abs(implied - group) <= YIELD_TOLERANCE * implied:
            return problem, eigen, states
        group = implied
    raise MechanicsNotConverged(
        f"the yield stress's group σy/σ* did not settle in {YIELD_SOLVES} solves (last "
        f"{group:.6g}): σy = {yield_stress} MPa may be too close to the wall's stress"
    )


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


def _assemble(problem, states, eigen, scale: _Scale, law: str, num_points) -> MechanicalShape:
    """The dimensional shape of the meridian's scaled states on the grid (units: module
    docstring): every quantity is computed on the shots' grid, then interpolated onto
    `num_points` points of the dome."""
    width, rate0, pressure = scale.width, scale.rate0, scale.pressure
    s = np.arange(len(states)) * problem.resolution.step
    phi, r, mass, speed, _ = states.T
    k = 2 * np.arange(len(states))
    nu, rate = problem.nu[k], problem.rate[k]
    # the compiled right-hand side's local laws, on every row (x = κs/κθ, factor = 1 − σy/σe)
    fluidity, kappa_theta, turn, factor, _ = wall_states(
        states, eigen, problem.group, problem.fresh, problem.shape, problem.nu
    )
    turn[~np.isfinite(turn)] = 0.0  # (Φ = 0: rigid, cos φ = 0, x = 0)
    tau = np.empty_like(s)
    tau[1:] = mass[1:] / (r[1:] * speed[1:])  # (in R(0) / ε̇₀)
    for values in (fluidity, kappa_theta, turn, tau, factor):  # the pole: even in s
        values[0] = (4 * values[1] - values[2]) / 3
    z = -integrate.cumulative_simpson(np.sin(phi), x=s, initial=0.0)
    radius = r[-1]
    mass_flux = mass[-1] * rate0 * width / radius  # τ∞ v_g = M∞ / a, µm²/s
    if problem.fresh:
        pole_rate = scale.hardening_rate / eigen  # ε̇₀ = k/η, 1/s
        growth_rate = pole_rate * width * speed[-1]
        thickness = mass_flux / growth_rate
    else:
        thickness = scale.thickness
        growth_rate = mass_flux / thickness
        pole_rate = growth_rate / (width * speed[-1])
    stress = pressure * pole_rate * width / (2 * tau * rate0 * kappa_theta)  # σs, MPa
    phi_fluid = fluidity * rate0 / (pressure * width)
    meridional, hoop = flow_law(phi_fluid, factor, 2 * stress, turn, nu)  # ε̇s, ε̇θ in 1/s
    end = s[np.argmax(r >= (1 - DOME_END) * radius)]
    flowing = (s <= end) & (fluidity >= problem.resolution.far_fluidity * fluidity[0])
    if factor[flowing].min() < YIELD_FLOOR:
        where = s[flowing][np.argmin(factor[flowing])] * width
        raise NoTubeError(
            f"no tube: the yield stress exceeds the wall's effective stress at s = "
            f"{where:.3g} µm, where the wall would have to flow"
        )
    lengths = [-float(np.interp(f * radius, r, z)) * width for f in (0.99, 0.999)]
    grid = np.linspace(0.0, end, num_points)
    # one cubic spline of every column, on the grid to just past the dome's end (cubic:
    # linear interpolation of M ∝ s² near the pole is 1e-5 off)
    last = min(int(np.searchsorted(s, end)) + SPLINE_MARGIN, len(s))
    columns = np.column_stack([
        phi, r, z, kappa_theta * turn, kappa_theta, nu, rate, phi_fluid, speed, tau,
        meridional, hoop,
    ])[:last]  # fmt: skip
    (phi, r, z, kappa_s, kappa_theta, nu, rate, phi_fluid, speed, tau, meridional,
     hoop) = interpolate.CubicSpline(s[:last], columns)(grid).T  # fmt: skip
    return MechanicalShape(
        s=grid * width, phi=phi, r=r * width, z=z * width,
        kappa_s=kappa_s / width, kappa_theta=kappa_theta / width,
        nu=nu, tube_radius=float(radius * width),
        deposition=rate * rate0, fluidity=phi_fluid,
        speed=speed * pole_rate * width, thickness=tau * rate0 / pole_rate,
        meridional_strain_rate=meridional, hoop_strain_rate=hoop, pressure=pressure,
        eigenvalue=float(pole_rate if problem.fresh else eigen), width=float(width),
        growth_rate=float(growth_rate), shank_thickness=float(thickness),
        mass_flux=float(mass_flux), law=law, length_99=lengths[0], length_999=lengths[1],
        fresh_fluidity=scale.fresh_fluidity, hardening_rate=scale.hardening_rate,
        yield_stress=scale.yield_stress,
    )  # fmt: skip
