"""The parameters of the self-consistent tip (part 5), as one section ``[tip]``:
the fusion zone and the fixed-point solver (:mod:`pollenpde.physics.tip`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..core.parameters import parameter, validate, with_defaults
from .vesicles.fusion import FusionZone


@dataclass(frozen=True)
class TipParameters(FusionZone):
    """The self-consistent tip (``[tip]``): the fusion zone and the fixed-point solver."""

    tolerance: float = parameter(
        1e-6, "Largest change of shape max ∣Δr∣, ∣Δz∣ of the last step, in units of a",
        source="choice; at least 1e-10: the loop's round-off is about 1e-11 a",
        low=1e-10, high=0.1,
    )  # fmt: skip
    max_iterations: int = parameter(
        40, "Most transport solves of the fixed point", unit="solves", source="choice",
        low=1, high=1000,
    )  # fmt: skip
    memory: int = parameter(
        2, "Past steps in Anderson's least squares (0: damped Picard)", unit="steps",
        source="choice: measured in benchmarks/tip.py", low=0, high=20,
    )  # fmt: skip
    mixing: float = parameter(
        1.0, "β, the weight of the new image in each step", source="choice: measured in "
        "seven zones, β = 1 takes 7–12 solves, β = 0.5 12–23 (docs/model.md, part 5)",
        low=0.0, low_open=True, high=1.0,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)

    @property
    def zone(self) -> FusionZone:
        """The fusion zone of these parameters."""
        names = [field.name for field in dataclasses.fields(FusionZone)]
        return FusionZone(**{name: getattr(self, name) for name in names})

    def read(self) -> TipParameters:
        """These parameters with the zone keys that the zone does not read at their
        defaults: the position of the dome and the apex, the width of the dome."""
        unread = {"dome": ("fusion_position", "fusion_width"), "apex": ("fusion_position",)}
        return with_defaults(self, unread.get(self.fusion_zone, ()))
