"""The parameters of the cell-wall model (part 1), as one section ``[wall]``."""

from __future__ import annotations

from dataclasses import dataclass

from ...core.parameters import parameter, positive, validate
from ..constants import DEFAULT_RADIUS, GROWTH_RATE_PER_MIN, NUM_POINTS
from .shape import DEFAULT_NU_PROFILE, NU_PROFILES, SHAPE_METHODS, WallShape, solve_wall_shape


@dataclass(frozen=True)
class WallParameters:
    """Parameters of the cell-wall model (part 1); see :mod:`pollenpde.core.parameters`."""

    radius: float = positive(
        DEFAULT_RADIUS,
        "Tube radius a",
        unit="µm",
        source="choice: with nu = 'sine' the dome area is the SI's S_A = 415 µm² (0.01 %)",
    )
    nu: str = parameter(
        DEFAULT_NU_PROFILE,
        "Flow-coupling profile ν(u), u = s/S",
        source="choice: ν = ½ sin²(πu/2), smooth at both ends",
        choices=tuple(NU_PROFILES),
    )
    growth_rate_per_min: float = positive(
        GROWTH_RATE_PER_MIN, "Axial growth rate v_g", unit="µm/min", source="SI"
    )
    pressure: float = positive(
        0.2, "Turgor pressure p", unit="MPa", source="choice: typical turgor; scales stresses only"
    )
    thickness: float = positive(
        0.2,
        "Wall thickness τ",
        unit="µm",
        source="choice; scales the stresses and the uncalibrated deposition rate only",
    )
    num_points: int = parameter(
        NUM_POINTS, "Points along the meridian", unit="points", source="choice", low=11
    )
    method: str = parameter(
        "shooting", "Shape solver: ODE shooting or the SI's fixed-point iteration (eqs. 14–16)",
        source="choice; both agree to 1e-10", choices=tuple(SHAPE_METHODS),
    )  # fmt: skip

    def __post_init__(self):
        validate(self)

    def make_shape(self) -> WallShape:
        """The solved dome shape of these parameters."""
        return solve_wall_shape(
            self.nu, self.radius, method=self.method, num_points=self.num_points
        )

    @property
    def growth_rate(self) -> float:
        """Axial growth rate v_g in µm/s."""
        return self.growth_rate_per_min / 60
