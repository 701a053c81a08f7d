"""The thresholds with which the SI's statements about the actin run are read, as one
section ``[actin_claims]`` (:func:`pollenpde.runs.observations.actin_claims`)."""

from __future__ import annotations

import dataclasses

from ..core.parameters import parameter, positive, validate


@dataclasses.dataclass(frozen=True)
class ActinClaimTargets:
    """Thresholds with which the SI's statements about the actin run are read.

    The SI states them in words (text and Fig. 1); the numbers are our
    choices (docs/model.md, part 2). They are part of the actin run
    definition, so a changed target changes the run's fingerprint.
    """

    sudden_rise: float = positive(
        3.0,
        "Steepest rise of ∫∫N over the slow phase's median rate, at least",
        unit="ratio",
        source="choice: a distinct event",
    )
    uniform_density: float = positive(
        0.25,
        "Largest std/mean of the density ∫N dΘ along x at t_i that is near-uniform",
        unit="ratio",
        source="choice",
    )
    slope_tolerance: float = positive(
        0.2,
        "Largest distance of ∣slope L/π∣ from 1 (eq. 22, either branch)",
        unit="–",
        source="choice",
    )
    r_squared: float = parameter(
        0.9,
        "Smallest R² of the line fit (unweighted and density-weighted)",
        unit="–",
        source="choice",
        low=0.0,
        high=1.0,
    )
    bundle_tolerance: float = positive(
        0.35,
        "Largest ∣ΔΘ∣ of the late bundles from −π/2 (axis) and +π/2 (cortex)",
        unit="rad",
        source="choice: 20°",
    )
    fringe_step_factor: float = parameter(
        2.0, "t_i within this factor of the SI's 10⁴ Δt", unit="ratio", source="choice", low=1.0,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)
