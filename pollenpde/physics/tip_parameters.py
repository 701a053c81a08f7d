"""The parameters of the self-consistent tip (part 5), as one section ``[tip]``:
the fusion zone, the wall that the fusion builds (part 6) and the fixed-point solver
(:mod:`pollenpde.physics.tip`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ..core.parameters import parameter, validate, with_defaults
from .constants import DEFAULT_RADIUS
from .vesicles.fusion import FusionZone

#: How the tip's shape follows from its deposition: the wall's mechanics (part 6) or
#: part 5's orthogonal growth at a constant thickness.
TIP_WALLS = ("mechanics", "orthogonal")
#: The mechanical tip's radius: predicted by the mechanics, or held at the start's
#: (then the fluidity zone's width w_Φ is solved for).
TIP_RADII = ("auto", "predicted", "held")
#: The wall's extensibility: the secretion law's fluidity zone of its own width, or
#: Φ ∝ R; or the fresh-material law, the wall hardening as it flows.
FLUIDITIES = ("zone", "deposition", "fresh")
#: The ``[tip]`` lengths that follow the tube's radius (:meth:`TipParameters.at_radius`).
SCALED_TIP_LENGTHS = ("fusion_position", "fusion_width")


@dataclass(frozen=True)
class TipParameters(FusionZone):
    """The self-consistent tip (``[tip]``): the fusion zone, its wall and the
    fixed-point solver."""

    wall: str = parameter(
        "mechanics", "What builds the shape from the deposition: the wall's mechanics "
        "(part 6), or orthogonal growth at a constant thickness (part 5's step)",
        source="choice: the orthogonal step builds walls with ν < 0 (docs/model.md, part 6)",
        choices=TIP_WALLS,
    )  # fmt: skip
    radius: str = parameter(
        "auto", "The mechanical tip's radius: predicted, or held at the start's (w_Φ, or "
        "the fresh law's Φ₁, is then solved for); auto: held at a measured outline's "
        "radius (and under the fresh law), predicted otherwise (and under Φ ∝ R)",
        source="choice: the free loop converges (docs/model.md, part 6); a measured "
        "outline says what its radius is", choices=TIP_RADII,
    )  # fmt: skip
    fluidity: str = parameter(
        "zone", "The wall's extensibility: Φ₀ exp(−s²/(2 w_Φ²)), a fluidity zone; Φ ∝ R "
        "(the Campàs–Mahadevan limit); or fresh wall hardening at the rate k as it flows",
        source="choice: Φ ∝ R widens the tube until it jams, the fresh law builds tubes "
        "of 24–90 µm from the dome zone (docs/model.md, part 6)", choices=FLUIDITIES,
    )  # fmt: skip
    fluidity_width: float = parameter(
        4.1, "w_Φ, width of the fluidity zone (the start of its solve when the radius "
        "is held)", unit="µm", source="[R] choice: the width whose predicted tube is the "
        "SI's a = 5.65 µm (held-radius solve: 4.11 µm; docs/model.md, part 6)",
        low=0.0, low_open=True,
    )  # fmt: skip
    fresh_fluidity: float = parameter(
        4e-3, "Φ₁, the extensibility of fresh wall (fluidity = 'fresh'; the start of its "
        "solve: the fresh law's radius is held)", unit="1/(MPa s)",
        source="[R] choice: near the solved Φ₁ of an apical zone of w = 2 µm "
        "(docs/model.md, part 6)", low=0.0, low_open=True,
    )  # fmt: skip
    hardening_rate: float = parameter(
        0.08, "k, the rate at which fresh wall hardens (fluidity = 'fresh'; v_g ∝ k)",
        unit="1/s", source="the SI's tube at 7 µm/min under the fresh law on a Gaussian "
        "(docs/model.md, part 6)", low=0.0, low_open=True,
    )  # fmt: skip
    flow_coupling: float = parameter(
        0.5, "ν of the mechanical wall, constant (part 1's law: 1/2 for an "
        "incompressible isotropic wall)", source="SI: ν(0) = 1/2 at the pole",
        low=0.0, high=0.5,
    )  # fmt: skip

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

    @property
    def zone(self) -> FusionZone:
        """The fusion zone of these parameters."""
        names = [field.name for field in dataclasses.fields(FusionZone)]
        return FusionZone(**{name: getattr(self, name) for name in names})

    def __post_init__(self):
        validate(self)
        if self.wall != "mechanics":
            return
        if self.radius == "held" and self.fluidity == "deposition":
            raise ValueError(
                "radius = 'held' solves for the fluidity zone's width w_Φ or the fresh law's "
                "Φ₁: it needs fluidity = 'zone' or 'fresh'"
            )
        if self.radius == "predicted" and self.fluidity == "fresh":
            raise ValueError(
                "the fresh law's predicted radius is an unstable fixed point of the loop (a "
                "wider tube delivers more, which widens it further; docs/model.md, part 6): "
                "set radius = 'held', which solves for Φ₁"
            )

    def radius_mode(self, measured: bool) -> str:
        """``"held"`` or ``"predicted"``: `radius` as given, or under ``"auto"`` held at a
        measured outline's radius (`measured`) and under the fresh law (whose predicted
        radius is unstable), predicted otherwise and under Φ ∝ R (which has no width to
        solve for)."""
        if self.radius != "auto":
            return self.radius
        if self.fluidity == "deposition":
            return "predicted"
        return "held" if measured or self.fluidity == "fresh" else "predicted"

    def at_radius(self, radius: float) -> TipParameters:
        """These parameters at a tube of `radius` a (µm): each of :data:`SCALED_TIP_LENGTHS`
        × a/5.65 µm (with ``[vesicles] size_scaling = "radius"``, as the tube's)."""
        scale = radius / DEFAULT_RADIUS
        return dataclasses.replace(
            self, **{key: getattr(self, key) * scale for key in SCALED_TIP_LENGTHS}
        )

    @property
    def mechanical(self) -> bool:
        """Whether the wall's mechanics builds the shape (part 6)."""
        return self.wall == "mechanics"

    def read(self) -> TipParameters:
        """These parameters with the keys they do not read at their defaults: the
        position of the dome and the apex zones, the width of the dome zone (under the
        orthogonal step), the mechanics' keys under the orthogonal step, w_Φ without a
        fluidity zone, the fresh law's Φ₁ and k without it."""
        unread = {"dome": ("fusion_position",), "apex": ("fusion_position",)}
        keys: tuple[str, ...] = unread.get(self.fusion_zone, ())
        fresh = ("fresh_fluidity", "hardening_rate")
        if not self.mechanical:
            keys += ("radius", "fluidity", "fluidity_width", "flow_coupling", *fresh)
            keys += ("fusion_width",) if self.fusion_zone == "dome" else ()
        elif self.fluidity != "zone":
            keys += ("fluidity_width",) + (() if self.fluidity == "fresh" else fresh)
        else:
            keys += fresh
        return with_defaults(self, keys)
