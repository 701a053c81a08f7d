"""The parameters of the tip in time (part 8), as one section ``[dynamics]``: its grid,
its time run, the perturbation it starts from, and its calcium regulator
(:mod:`pollenpde.physics.tip.dynamics`, :mod:`pollenpde.physics.tip.regulator`)."""

from __future__ import annotations

from dataclasses import dataclass

from ...core.parameters import parameter, validate

#: The regulators: none, calcium that hardens the wall, calcium that sets the exocytosis
#: (:mod:`pollenpde.physics.tip.regulator`).
REGULATORS = ("none", "calcium-hardening", "calcium-exocytosis")

#: Where the tip in time's deposition comes from: part 6's steady profile carried with
#: the pole, or the transport re-solved on the moving dome at every record
#: (:mod:`pollenpde.physics.tip.dome_transport`).
DEPOSITIONS = ("carried", "transport")

#: How the balances of τ and m are discretised: differenced at the nodes (upwind), or as
#: the rings' finite volumes (:mod:`~pollenpde.physics.tip.wall_volumes`: conserved).
BALANCES = ("differenced", "conservative")

#: What the tip in time starts from: part 6's steady tip, or that tip with a pulse of
#: exocytosis (τ + size × R × interval), a step of turgor (p × (1 + size)) or a step of
#: the regulator's calcium (c = 1 + size).
PERTURBATIONS = ("none", "exocytosis-pulse", "turgor-step", "calcium-step")


@dataclass(frozen=True)
class DynamicsParameters:
    """The tip in time (``[dynamics]``)."""

    nodes: int = parameter(
        200, "Intervals of the meridian's grid, from the pole to the modelled wall's cut",
        unit="nodes", source="choice: the spectrum converges to 0.3 % at 100 and 200 "
        "(docs/model.md, part 8)", low=8, high=2000,
    )  # fmt: skip
    pole_spacing: float = parameter(
        0.25, "ε, the grid's spacing at the pole as a part of the even one (the cut's: 3 − 2ε "
        "times); 1: even", source="choice: the rings resolve the fresh law's apex zone only "
        "graded (docs/model.md, part 8)", low=0.0, low_open=True, high=1.0,
    )  # fmt: skip
    balances: str = parameter(
        "conservative", "How the balances of τ and m are discretised: differenced at the nodes "
        "from upwind, or as finite volumes on the nodes' rings, which conserve the wall to "
        "round-off", source="choice: both converge to the same tip, the rings' spectrum at "
        "second order (docs/model.md, part 8)", choices=BALANCES,
    )  # fmt: skip
    remesh_tolerance: float = parameter(
        0.0, "How much coarser than the grid that follows the tip's curvature, strain rates "
        "and thickness gradient the grid may be anywhere, as a part of the local spacing, "
        "before the run remeshes; 0: the run keeps its nodes",
        source="choice: the runs of part 8 stay within 0.11 of it until a burst "
        "(docs/model.md, part 8)", low=0.0, high=100.0,
    )  # fmt: skip
    t_end: float = parameter(
        3000.0, "Duration of the time run", unit="s",
        source="choice: about 10 a/v_g of the default tip", low=0.0, low_open=True,
        high=1e7,
    )  # fmt: skip
    interval: float = parameter(
        50.0, "Time between the records of the run", unit="s", source="choice",
        low=0.0, low_open=True,
    )  # fmt: skip
    tolerance: float = parameter(
        1e-8, "Relative and absolute error of the implicit time steps (BDF)",
        source="choice: 10 a/v_g keep part 6's tip within 1e-4 (docs/model.md, part 8)",
        low=1e-14, high=1e-3,
    )  # fmt: skip
    deposition: str = parameter(
        "carried", "The deposition R(s): part 6's steady profile carried with the pole, or "
        "the vesicle transport re-solved on the moving dome at every record",
        source="choice: the transport relaxes in seconds, faster than a pulse (docs/model.md, "
        "part 8)", choices=DEPOSITIONS,
    )  # fmt: skip
    perturbation: str = parameter(
        "exocytosis-pulse", "What the run starts from: part 6's steady tip, or it perturbed",
        source="choice", choices=PERTURBATIONS,
    )  # fmt: skip
    perturbation_size: float = parameter(
        0.1, "The perturbation's relative size", source="choice", low=-0.9, high=0.9,
    )  # fmt: skip
    regulator: str = parameter(
        "none", "The apical calcium's effect: none, hardening the fresh wall (k), or "
        "setting the exocytosis (R)", source="choice (MODEL.md part 8)", choices=REGULATORS,
    )  # fmt: skip
    gain: float = parameter(
        3.0, "χ, the largest relative change of k or R that calcium makes",
        source="[R] choice: χ ≥ 3 stabilises the fresh saddle (docs/model.md, part 8)",
        low=-0.99, high=1e4,
    )  # fmt: skip
    relaxation_time: float = parameter(
        7.0, "τ_C, the calcium's relaxation time", unit="s",
        source="calcium lags growth by 4–11 s (Messerli et al. 2000)", low=0.0,
        low_open=True, high=1e5,
    )  # fmt: skip
    switch_width: float = parameter(
        0.1, "δ, the width of the channels' switch, as a part of the steady strain rate",
        source="choice", low=0.0, low_open=True, high=10.0,
    )  # fmt: skip

    def __post_init__(self):
        validate(self)
        if self.interval > self.t_end:
            raise ValueError(
                f"interval = {self.interval:g} s is longer than t_end = {self.t_end:g} s: "
                f"the run would record no frame after its start"
            )
        if self.perturbation == "calcium-step" and self.regulator == "none":
            raise ValueError("perturbation = 'calcium-step' needs a regulator")
