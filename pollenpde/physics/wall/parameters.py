"""The parameters of the cell-wall model (part 1), as one section ``[wall]``."""

from __future__ import annotations

import functools
from dataclasses import dataclass

from ...core.parameters import parameter, validate
from ..constants import GROWTH_RATE_PER_MIN
from .shape import (
    DEFAULT_NU_PROFILE,
    DEFAULT_RADIUS,
    NU_PROFILES,
    NUM_POINTS,
    SHAPE_METHODS,
    WallShape,
    read_only,
    solve_wall_shape,
)

#: The laws of the wall's extensibility under its mechanics (part 6,
#: :func:`~pollenpde.physics.wall.mechanics.shape_from_mechanics`'s ``law``): the
#: secretion law Φ = Φ₀ × a profile, or fresh wall hardening as it flows.
MECHANICS_LAWS = ("secretion", "fresh")


@dataclass(frozen=True)
class WallParameters:
    """Parameters of the cell-wall model (part 1); see :mod:`pollenpde.core.parameters`."""

    radius: float = parameter(
        DEFAULT_RADIUS,
        "Tube radius a (tip-growing cells: about 1–50)",
        unit="µm",
        source="choice: with nu = 'sine' the dome area is the SI's S_A = 415 µm² (0.01 %)",
        low=0.1,
        high=1000.0,
    )
    nu: str = parameter(
        DEFAULT_NU_PROFILE,
        "Flow-coupling profile ν(u), u = s/S",
        source="choice: ν = ½ sin²(πu/2), smooth at both ends",
        choices=tuple(NU_PROFILES),
    )
    growth_rate_per_min: float = parameter(
        GROWTH_RATE_PER_MIN,
        "Axial growth rate v_g",
        unit="µm/min",
        source="SI",
        low=0.0,
        low_open=True,
        high=1000.0,
    )
    pressure: float = parameter(
        0.2,
        "Turgor pressure p",
        unit="MPa",
        source="choice: typical turgor; scales stresses only",
        low=0.0,
        low_open=True,
        high=10.0,
    )
    thickness: float = parameter(
        0.2,
        "Wall thickness τ",
        unit="µm",
        source="choice; scales the stresses and the uncalibrated deposition rate only",
        low=0.0,
        low_open=True,
        high=10.0,
    )
    num_points: int = parameter(
        NUM_POINTS,
        "Points along the meridian",
        unit="points",
        source="choice (converged at a few hundred)",
        low=11,
        high=10**6,
    )
    method: str = parameter(
        "shooting", "Shape solver: ODE shooting or the SI's fixed-point iteration (eqs. 14–16)",
        source="choice; both agree to 1e-10", choices=tuple(SHAPE_METHODS),
    )  # fmt: skip
    contour_pixel_size: float | None = parameter(
        None, "µm per pixel of an ImageJ outline given as --contour (.roi, RoiSet.zip)",
        unit="µm", source="the image the outline was drawn on", low=0.0, low_open=True,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)

    def make_shape(self) -> WallShape:
        """The solved dome shape of these parameters (solved once per parameters and
        process; its arrays are read-only)."""
        return _solved_shape(self)

    @property
    def growth_rate(self) -> float:
        """Axial growth rate v_g in µm/s."""
        return self.growth_rate_per_min / 60


@functools.lru_cache(maxsize=16)
def _solved_shape(params: WallParameters) -> WallShape:
    """The shape of `params`, shared by every run that needs it: read-only arrays."""
    return read_only(
        solve_wall_shape(
            params.nu, params.radius, method=params.method, num_points=params.num_points
        )
    )
