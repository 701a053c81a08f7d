r"""Fixed points x = G(x) by Anderson acceleration (Walker & Ni, SIAM J. Numer. Anal. 2011).

With the residuals f_k = G(x_k) − x_k of the last m iterates, each step mixes

.. math::
    x_{k+1} = G(x_k) - \sum_j \gamma_j \left(\Delta G_j\right)
              - (1 - \beta) \left(f_k - \sum_j \gamma_j \Delta f_j\right),

with γ the least-squares fit of f_k by the differences Δf_j and β the mixing
(β = 1: undamped). With m = 0 it is damped Picard iteration,
x_{k+1} = x_k + β f_k. A map whose plain iteration oscillates with period 2
(G′ near −1) converges under Anderson in a few steps.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass
class FixedPoint:
    """The result of :func:`anderson`.

    Attributes:
        x: The last iterate G(x_k) (the map's image, consistent by construction).
        iterations: Evaluations of G.
        changes: The change from x_k to G(x_k) of each evaluation.
        converged: Whether the last change is below the tolerance.
    """

    x: np.ndarray
    iterations: int
    changes: list[float] = field(default_factory=list)
    converged: bool = False


def anderson(
    step: Callable[[np.ndarray], np.ndarray],
    x0: np.ndarray,
    *,
    tolerance: float,
    max_iterations: int,
    memory: int = 5,
    mixing: float = 0.5,
    change: Callable[[np.ndarray, np.ndarray], float] | None = None,
    on_step: Callable[[int, float], None] | None = None,
) -> FixedPoint:
    """Iterate x = G(x) with Anderson acceleration until the change is below `tolerance`.

    Args:
        step: The map G.
        x0: The start.
        tolerance: Stop when ``change(x, G(x))`` falls below it.
        max_iterations: Most evaluations of G.
        memory: m, how many past residuals the least-squares fit uses (0: Picard).
        mixing: β in (0, 1].
        change: The size of the change from x to G(x) (default: max ∣G(x) − x∣).
        on_step: Called with (iteration, change) after each evaluation.

    Returns:
        The :class:`FixedPoint`; ``converged`` is False if `max_iterations` ran out.
    """
    if change is None:
        change = _largest_difference
    x = np.asarray(x0, dtype=float)
    images: list[np.ndarray] = []
    residuals: list[np.ndarray] = []
    result = FixedPoint(x, 0)
    for iteration in range(1, max_iterations + 1):
        image = np.asarray(step(x), dtype=float)
        residual = image - x
        size = change(x, image)
        result.x, result.iterations = image, iteration
        result.changes.append(size)
        if on_step is not None:
            on_step(iteration, size)
        if size < tolerance:
            result.converged = True
            break
        images.append(image)
        residuals.append(residual)
        del images[: -(memory + 1)], residuals[: -(memory + 1)]
        x = _mixed(images, residuals, mixing)
    return result


def _largest_difference(x, image) -> float:
    return float(np.max(np.abs(image - x)))


def _mixed(images, residuals, mixing) -> np.ndarray:
    """The next iterate from the last images G(x_j) and residuals f_j (module docstring)."""
    image, residual = images[-1], residuals[-1]
    if len(residuals) > 1:
        d_residual = np.diff(np.array(residuals), axis=0).T
        d_image = np.diff(np.array(images), axis=0).T
        gamma = np.linalg.lstsq(d_residual, residual, rcond=None)[0]
        image = image - d_image @ gamma
        residual = residual - d_residual @ gamma
    return image - (1 - mixing) * residual
