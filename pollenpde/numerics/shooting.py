r"""Two-sided shooting: fixed-step RK4 over sampled coefficients, and Newton's method
that makes two shots meet.

A shot integrates dy/ds = f(y, k, c) with the classical RK4 step of length h,

.. math::
    y_{n+1} = y_n + \frac{h}{6}(a + 2b + 2c + e),

its stages evaluated at the coefficients' samples k (the start), k + d (the middle)
and k + 2d (the end), so that a coefficient sampled at half steps (a deposition
profile, a shape) is read, never interpolated, inside the step
(:func:`fixed_step_rk4`).

A boundary-value problem shot from both ends has unknowns x (an amplitude, an
eigenvalue, the far end's state) and a mismatch m(x) where the shots meet.
:func:`newton_match` solves m(x) = 0 with a forward-difference Jacobian,

.. math::
    J_{ij} = \frac{m_i(x + h_j e_j) - m_i(x)}{h_j}, \qquad h_j = \epsilon\,|x_j|,
    \qquad x \leftarrow x - J^{-1} m(x),

the shift h_j taken as the difference of the floating-point numbers (so each unknown
must stay away from 0, as an amplitude, a radius or an eigenvalue does). The wall's
closure (:func:`~pollenpde.physics.wall.deposition.close_dome`) and its mechanics
(:mod:`~pollenpde.physics.wall.mechanics`) both match their shots with it.
"""

from __future__ import annotations

from collections.abc import Callable

import numba
import numpy as np

#: The relative shift ε of each unknown in the Jacobian's differences.
RELATIVE_SHIFT = 1e-7


def fixed_step_rk4(derivative: Callable, along: Callable) -> Callable:
    """The compiled RK4 step ``step(y, k, d, h, coefficients)`` of dy/ds = f.

    Args:
        derivative: A compiled ``derivative(y, k, *coefficients)``, dy/ds at the state y
            and the coefficients' sample k.
        along: A compiled ``along(y, h, a)``, the state y + h a (for a tuple state, so
            that a step allocates nothing, or an array).

    Returns:
        The compiled step from the sample k (middle k + d, end k + 2d; d = ±1) by h (in
        the units of s; negative backwards), cached by numba per `derivative`.
    """

    @numba.njit(cache=True)
    def step(y, k, d, h, coefficients):  # pragma: no cover (compiled)
        a = derivative(y, k, *coefficients)
        b = derivative(along(y, 0.5 * h, a), k + d, *coefficients)
        c = derivative(along(y, 0.5 * h, b), k + d, *coefficients)
        e = derivative(along(y, h, c), k + 2 * d, *coefficients)
        return along(y, h / 6.0, along(along(along(a, 2.0, b), 2.0, c), 1.0, e))

    return step


class ShotsLeftTheDomain(RuntimeError):
    """A shot's mismatch is not finite: the shot left the problem's domain."""


class ShotsDidNotMeet(RuntimeError):
    """Newton's method ran out of steps; `mismatch` is the last max ∣m∣."""

    def __init__(self, message: str, mismatch: float):
        super().__init__(message)
        self.mismatch = mismatch


def newton_match(
    mismatch: Callable,
    start,
    *,
    tolerance: float,
    max_steps: int,
    accept: Callable | None = None,
):
    """Unknowns x at which the two shots meet: max ∣m(x)∣ < `tolerance`.

    Args:
        mismatch: ``mismatch(x, base) -> (m, shots)``: the scaled mismatch m (an array)
            at the unknowns x, and the shots (any object, handed back). `base` is None
            at a Newton point, else ``(j, that point's shots)`` while the Jacobian's
            column j is differenced, so that a shot that does not depend on x_j can be
            reused.
        start: The first unknowns.
        tolerance: The largest ∣m∣ accepted.
        max_steps: Mismatch evaluations at Newton points allowed.
        accept: Called with each new x; raises if x leaves the problem's domain.

    Returns:
        (x, the shots there, max ∣m(x)∣, the Newton points evaluated).

    Raises:
        ShotsLeftTheDomain: if a mismatch at a Newton point is not finite.
        ShotsDidNotMeet: if `max_steps` points pass without a match, or if the
            differenced Jacobian is singular (a mismatch that no unknown moves: Newton's
            step does not exist).
    """
    x = np.array(start, dtype=float)
    size = np.inf
    for steps in range(1, max_steps + 1):
        residual, shots = mismatch(x, None)
        if not np.all(np.isfinite(residual)):
            raise ShotsLeftTheDomain(f"the shots' mismatch is not finite at {x}")
        size = float(np.abs(residual).max())
        if size < tolerance:
            return x, shots, size, steps
        jacobian = np.empty((len(residual), len(x)))
        for j in range(len(x)):
            shifted = x.copy()
            shifted[j] += RELATIVE_SHIFT * abs(x[j])
            moved = mismatch(shifted, (j, shots))[0]
            jacobian[:, j] = (moved - residual) / (shifted[j] - x[j])
        try:
            x = x - np.linalg.solve(jacobian, residual)
        except np.linalg.LinAlgError:
            raise ShotsDidNotMeet(
                f"the shots' Jacobian is singular at {x} (mismatch {size:.3g})", size
            ) from None
        if accept is not None:
            accept(x)
    raise ShotsDidNotMeet(
        f"the shots did not meet in {max_steps} Newton steps (mismatch {size:.3g})", size
    )
