"""The parameters of the self-consistent tip (part 5), as one section ``[tip]``:
the fusion zone, the wall that the fusion builds (part 6) and the fixed-point solver
(:mod:`pollenpde.physics.tip`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from ...core.parameters import parameter, validate
from ..vesicles.fusion import FusionZone
from ..wall.parameters import MECHANICS_LAWS
from ..wall.shape import DEFAULT_RADIUS

#: How the tip's shape follows from its deposition: the wall's mechanics (part 6) or
#: part 5's orthogonal growth at a constant thickness.
SHAPE_BUILDERS = ("mechanics", "orthogonal")
#: The mechanical tip's radius: predicted by the mechanics, or held at the start's
#: (then the fluidity zone's width w_Φ is solved for).
RADIUS_MODES = ("auto", "predicted", "held")
#: The secretion law's extensibility profile, Φ/Φ₀ along the meridian: a fluidity zone
#: of its own width, or the deposition's profile R/R(0).
FLUIDITY_PROFILES = ("zone", "deposition")
#: The ``[tip]`` keys renamed, each with what to write instead (a configuration that
#: uses one is refused with that advice).
RENAMED_KEYS = {
    "wall": "shape_builder",
    "radius": "radius_mode",
    "fluidity": "extensibility_law ('secretion' or 'fresh'; fluidity = 'zone' or "
    "'deposition' is extensibility_law = 'secretion' with fluidity_profile = 'zone' or "
    "'deposition')",
}
#: The ``[tip]`` lengths that follow the tube's radius (:meth:`TipParameters.at_radius`).
SCALED_TIP_LENGTHS = ("fusion_position", "fusion_width")


@dataclass(frozen=True)
class TipParameters(FusionZone):
    """The self-consistent tip (``[tip]``): the fusion zone, its wall and the
    fixed-point solver."""

    shape_builder: str = parameter(
        "mechanics", "What builds the shape from the deposition: the wall's mechanics "
        "(part 6), or orthogonal growth at a constant thickness (part 5's step)",
        source="choice: the orthogonal step builds walls with ν < 0 (docs/model.md, part 6)",
        choices=SHAPE_BUILDERS,
    )  # fmt: skip
    radius_mode: str = parameter(
        "auto", "The mechanical tip's radius: predicted, or held at the start's (w_Φ, or "
        "the fresh law's Φ₁, is then solved for); auto: held at a measured outline's "
        "radius (and under the fresh law), predicted otherwise (and under Φ ∝ R)",
        source="choice: the free loop converges (docs/model.md, part 6); a measured "
        "outline says what its radius is", choices=RADIUS_MODES,
    )  # fmt: skip
    extensibility_law: str = parameter(
        "secretion", "The wall's extensibility: the secretion law, Φ = Φ₀ × fluidity_profile; "
        "or the fresh law, fresh wall hardening at the rate k as it flows",
        source="choice: the fresh law builds tubes of 24–90 µm from the dome zone "
        "(docs/model.md, part 6)", choices=MECHANICS_LAWS,
    )  # fmt: skip
    fluidity_profile: str = parameter(
        "zone", "The secretion law's Φ(s)/Φ₀: exp(−s²/(2 w_Φ²)), a fluidity zone; or R(s)/R(0), "
        "Φ ∝ R (the Campàs–Mahadevan limit)",
        source="choice: Φ ∝ R widens the tube until it jams (docs/model.md, part 6)",
        choices=FLUIDITY_PROFILES,
    )  # fmt: skip
    fluidity_width: float = parameter(
        4.1, "w_Φ, width of the fluidity zone (the start of its solve when the radius "
        "is held)", unit="µm", source="[R] choice: the width whose predicted tube is the "
        "SI's a = 5.65 µm (held-radius solve: 4.11 µm; docs/model.md, part 6)",
        low=0.0, low_open=True,
    )  # fmt: skip
    fresh_fluidity: float = parameter(
        4e-3, "Φ₁, the extensibility of fresh wall (extensibility_law = 'fresh'; the start of its "
        "solve: the fresh law's radius is held)", unit="1/(MPa s)",
        source="[R] choice: near the solved Φ₁ of an apical zone of w = 2 µm "
        "(docs/model.md, part 6)", low=0.0, low_open=True,
    )  # fmt: skip
    hardening_rate: float = parameter(
        0.08, "k, the rate at which fresh wall hardens (extensibility_law = 'fresh'; v_g ∝ k)",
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
        if self.shape_builder != "mechanics":
            return
        if self.radius_mode == "held" and self.law_input is None:
            raise ValueError(
                "radius_mode = 'held' solves for the fluidity zone's width w_Φ or the fresh "
                "law's Φ₁: it needs fluidity_profile = 'zone' or extensibility_law = 'fresh'"
            )
        if self.radius_mode == "predicted" and self.extensibility_law == "fresh":
            raise ValueError(
                "the fresh law's predicted radius is an unstable fixed point of the loop (a "
                "wider tube delivers more, which widens it further; docs/model.md, part 6): "
                "set radius_mode = 'held', which solves for Φ₁"
            )

    @property
    def law_input(self) -> str | None:
        """The ``[tip]`` key of the extensibility law's input, which a held radius solves
        for: ``"fluidity_width"`` (w_Φ of a fluidity zone), ``"fresh_fluidity"`` (the
        fresh law's Φ₁), or None (Φ ∝ R has none)."""
        if self.extensibility_law == "fresh":
            return "fresh_fluidity"
        return "fluidity_width" if self.fluidity_profile == "zone" else None

    def resolve_radius_mode(self, measured: bool) -> str:
        """``"held"`` or ``"predicted"``: `radius_mode` as given, or under ``"auto"`` held at
        a measured outline's radius (`measured`) and under the fresh law (whose predicted
        radius is unstable), predicted otherwise and under Φ ∝ R (which has no width to
        solve for)."""
        if self.radius_mode != "auto":
            return self.radius_mode
        if self.law_input is None:
            return "predicted"
        return "held" if measured or self.extensibility_law == "fresh" else "predicted"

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
        return self.shape_builder == "mechanics"
