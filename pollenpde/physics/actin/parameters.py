"""The parameters of an actin simulation (part 2), as one section ``[actin]``."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ...core.limits import MAX_STEPS
from ...core.memory import check_memory
from ...core.parameters import parameter, positive, validate
from ..constants import KERNEL_STRENGTH, KERNEL_WIDTH, SI_RATES

#: Default mean ξ̄ of the initial noise: with L = 40 it meets 5 of the SI's 8
#: statements, the most any setting of examples/actin_claims.toml meets
#: (docs/model.md, part 2).
NOISE_MEAN = 0.02
#: Boundary conditions along x: the SI's bounded domain, or periodic.
BOUNDARIES_X = ("no-flux", "periodic")


@dataclass(frozen=True)
class ActinParameters:
    """Parameters of an actin simulation (part 2); see :mod:`pollenpde.core.parameters`.

    Lengths and times are in the SI's model units.
    """

    beta1: float = parameter(
        SI_RATES[0],
        "Association rate β1 of free filaments with free ones",
        unit="1/time",
        source="SI",
        low=0.0,
    )
    beta2: float = parameter(
        SI_RATES[1],
        "Association rate β2 of free filaments with the network",
        unit="1/time",
        source="SI",
        low=0.0,
    )
    gamma: float = parameter(
        SI_RATES[2],
        "Dissociation rate γ of network filaments",
        unit="1/time",
        source="SI",
        low=0.0,
    )
    mu1: float = parameter(
        SI_RATES[3],
        "Rotational diffusivity μ1 of free filaments",
        unit="rad²/time",
        source="SI",
        low=0.0,
    )
    mu2: float = parameter(
        SI_RATES[4],
        "Translational diffusivity μ2 of free filaments along x",
        unit="length²/time",
        source="SI",
        low=0.0,
    )
    kernel_width: float = positive(
        KERNEL_WIDTH, "Width w of K1(x) = exp(−(x/w)²)", unit="length", source="SI"
    )
    kernel_strength: float = parameter(
        KERNEL_STRENGTH, "Value k2 of K2 on its window", source="SI", low=0.0
    )
    window_low: float = parameter(
        0.0,
        "Lower bound w_lo of |Θ − Θ′| where K2 = k2",
        unit="rad",
        source="reading of the garbled SI eq. 20",
        low=0.0,
        high=math.pi,
    )
    window_high: float = parameter(
        math.pi / 2,
        "Upper bound w_hi of |Θ − Θ′| where K2 = k2",
        unit="rad",
        source="reading of the garbled SI eq. 20",
        low=0.0,
        high=math.pi,
    )
    boundary_x: str = parameter(
        BOUNDARIES_X[0],
        "Boundary along x: the SI's bounded domain, or periodic (K1 periodised)",
        source="SI (no-flux); periodic for the linear stability analysis",
        choices=BOUNDARIES_X,
    )
    length: float = positive(
        40.0,
        "Distance L from the axis to the cortex",
        unit="length",
        source="choice: see docs/model.md, part 2",
    )
    num_x: int = parameter(40, "Cells along x", unit="cells", source="choice", low=3)
    num_theta: int = parameter(
        30, "Cells along Θ", unit="cells", source="choice: not a multiple of 4", low=4
    )
    noise_mean: float = positive(
        NOISE_MEAN, "Mean ξ̄ of the uniform noise of the initial state", unit="–",
        source="choice: the most SI statements (5 of 8; examples/actin_claims.toml)",
    )  # fmt: skip
    dt: float = positive(
        0.01,
        "Explicit Euler time step Δt",
        unit="time",
        source="choice: below the stability limit 0.022 of the default grid",
    )
    t_end: float = positive(600.0, "Duration of the run", unit="time", source="choice")
    interval: float = positive(2.0, "Time between stored frames", unit="time", source="choice")
    seed: int = parameter(
        1,
        "Seed of the noise",
        source="choice (a 64-bit integer, as tables store it)",
        low=0,
        high=2**63 - 1,
    )

    def __post_init__(self):
        validate(self)
        if self.window_low >= self.window_high:
            raise ValueError(
                f"window_low must be smaller than window_high, got {self.window_low} "
                f">= {self.window_high}"
            )
        check_memory("the actin grid", self.memory_estimate())
        if self.interval < self.dt or self.interval > self.t_end:
            raise ValueError(
                f"interval must lie in [dt, t_end] = [{self.dt}, {self.t_end}], got {self.interval}"
            )
        if self.t_end / self.dt > MAX_STEPS:
            raise ValueError(
                f"dt = {self.dt} needs {self.t_end / self.dt:.3g} steps to t_end = {self.t_end}, "
                f"more than {MAX_STEPS:.0e}; raise dt or lower t_end"
            )
        limit = self.stable_time_step()
        if self.dt > limit:
            raise ValueError(
                f"dt = {self.dt} exceeds the explicit-Euler stability limit {limit:.4g} of "
                f"the diffusion terms on this grid; use dt <= {limit:.4g}"
            )

    def stable_time_step(self) -> float:
        """Largest stable explicit-Euler step of the diffusion terms: 1/(2μ1/ΔΘ² + 2μ2/Δx²).

        Infinite without diffusion (μ1 = μ2 = 0).
        """
        dx, dtheta = self.length / self.num_x, 2 * math.pi / self.num_theta
        rate = 2 * self.mu1 / dtheta**2 + 2 * self.mu2 / dx**2
        return math.inf if rate == 0 else 1 / rate

    def memory_estimate(self) -> float:
        """Bytes the run needs: the K1 matrix, the state, its copies and the buffers."""
        return 8.0 * (self.num_x**2 + 12 * self.num_x * self.num_theta)
