r"""Linear stability of the homogeneous actin state (SI eq. 18 on a periodic x).

:func:`homogeneous_state` gives the steady (N0, F0) of a total mass, and
:func:`growth_rate` the growth rate of the mode exp(i(qx + mΘ)) from the
eigenvalues of :func:`stability_matrix`; :func:`fastest_mode` finds the
fastest-growing one. Wavenumbers in 1/length, rates in 1/time (model units).
"""

from __future__ import annotations

import math

import numpy as np

from ...core.checks import check_positive
from .parameters import ActinParameters


def kernel_transform(q, m, params: ActinParameters | None = None):
    r"""K̂(q, m) = K̂1(q) K̂2(m): the continuous Fourier transform of the kernel.

    .. math::
        \hat K_1(q) = w\sqrt{\pi}\, e^{-(wq)^2/4}, \qquad
        \hat K_2(m) = 2 k_2 \frac{\sin(m w_{hi}) - \sin(m w_{lo})}{m}
        \quad (2 k_2 (w_{hi} - w_{lo}) \text{ at } m = 0)

    Args:
        q: Wavenumbers along x (1/length).
        m: Angular mode numbers (integers).
        params: The :class:`ActinParameters` (default: the SI's).
    """
    params = ActinParameters() if params is None else params
    q, m = np.asarray(q, dtype=float), np.asarray(m, dtype=float)
    width, strength = params.kernel_width, params.kernel_strength
    low, high = params.window_low, params.window_high
    spatial = width * math.sqrt(math.pi) * np.exp(-((width * q) ** 2) / 4)
    with np.errstate(invalid="ignore", divide="ignore"):
        angular = np.where(
            m == 0, 2 * strength * (high - low),
            2 * strength * (np.sin(m * high) - np.sin(m * low)) / np.where(m == 0, 1, m),
        )  # fmt: skip
    return spatial * angular


def homogeneous_state(mass: float, params: ActinParameters | None = None) -> tuple[float, float]:
    r"""The homogeneous steady state (N0, F0) of eq. 18 with N0 + F0 = `mass`.

    With K∗F0 = K̄ F0 (K̄ = K̂(0, 0)), ∂t N = 0 reads
    β1 K̄ F0² + β2 K̄ N0 F0 = γ N0, and ∂t F = 0 is the same equation when
    β1 = β2 = β (the case in which mass is conserved). Then it is linear in F0:

    .. math::
        F_0 = \frac{\gamma M}{\beta \bar K M + \gamma}, \qquad N_0 = M - F_0 .

    Args:
        mass: M = N0 + F0 per unit length and angle.
        params: The :class:`ActinParameters` (default: the SI's).

    Raises:
        ValueError: if β1 ≠ β2 (no homogeneous state of fixed mass is steady
            for both fields) or the mass is not positive.
    """
    params = ActinParameters() if params is None else params
    check_positive("mass", mass)
    if params.beta1 != params.beta2:
        raise ValueError(
            f"a homogeneous steady state of given mass needs beta1 == beta2, got "
            f"{params.beta1} and {params.beta2}"
        )
    k_bar = float(kernel_transform(0.0, 0, params))
    rate = params.beta1 * k_bar * mass + params.gamma
    free = params.gamma * mass / rate if rate > 0 else mass
    return mass - free, free


def stability_matrix(q, m, mass: float, params: ActinParameters | None = None) -> np.ndarray:
    r"""The 2 × 2 matrix of eq. 18 linearised about :func:`homogeneous_state`.

    For perturbations (n, f) e^{σt + i(qx + mΘ)}, with K̂ = K̂(q, m) and
    K̄ = K̂(0, 0), σ is an eigenvalue of

    .. math::
        J = \begin{pmatrix}
            \beta_2 \bar K F_0 - \gamma &
            \beta_1 F_0 (\hat K + \bar K) + \beta_2 N_0 \hat K \\
            \gamma - \beta_1 F_0 \hat K &
            -\beta_1 \bar K N_0 - \beta_2 F_0 (\hat K + \bar K) - \mu_1 m^2 - \mu_2 q^2
        \end{pmatrix}.

    Its columns sum to zero at q = m = 0: the mass mode is neutral.

    Returns:
        Array of shape (..., 2, 2) over the broadcast shape of q and m.
    """
    params = ActinParameters() if params is None else params
    network, free = homogeneous_state(mass, params)
    b1, b2, gamma = params.beta1, params.beta2, params.gamma
    k_hat = kernel_transform(q, m, params)
    k_bar = float(kernel_transform(0.0, 0, params))
    q, m = np.broadcast_arrays(np.asarray(q, dtype=float), np.asarray(m, dtype=float))
    matrix = np.empty((*q.shape, 2, 2))
    matrix[..., 0, 0] = b2 * k_bar * free - gamma
    matrix[..., 0, 1] = b1 * free * (k_hat + k_bar) + b2 * network * k_hat
    matrix[..., 1, 0] = gamma - b1 * free * k_hat
    matrix[..., 1, 1] = (
        -b1 * k_bar * network - b2 * free * (k_hat + k_bar) - params.mu1 * m**2 - params.mu2 * q**2
    )
    return matrix


def growth_rate(q, m, mass: float, params: ActinParameters | None = None):
    """σ(q, m): the largest real part of the eigenvalues of :func:`stability_matrix` (1/time).

    Positive σ: the mode grows from the homogeneous state; it takes about
    ln(1/ξ̄)/σ for noise of amplitude ξ̄ to reach order one.
    """
    return np.linalg.eigvals(stability_matrix(q, m, mass, params)).real.max(axis=-1)


def fastest_mode(mass: float, params: ActinParameters | None = None, periodic_length=None):
    """(q, m, σ) of the fastest-growing mode; q on the periodic domain's 2πk/L if given.

    Scans q in [0, 1] (1/length) and the angular modes 0 … 12.
    """
    params = ActinParameters() if params is None else params
    if periodic_length is None:
        q = np.linspace(0.0, 1.0, 401)
    else:
        q = 2 * np.pi * np.arange(0, int(periodic_length / (2 * np.pi)) + 1) / periodic_length
    m = np.arange(0, 13)
    sigma = growth_rate(q[:, None], m[None, :], mass, params)
    i, j = np.unravel_index(np.argmax(sigma), sigma.shape)
    return float(q[i]), int(m[j]), float(sigma[i, j])
