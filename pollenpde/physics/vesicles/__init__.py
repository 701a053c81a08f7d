"""Part 4: the vesicle density and flux in the tube interior (reconstructed).

.. autosummary::
   :nosignatures:

   ~model.build_vesicle_model
   ~model.VesicleTransportPDE
   ~parameters.VesicleParameters
   ~analysis.flux
   ~analysis.balance
   ~analysis.transport_summary
"""

from .analysis import (
    apex_profile,
    balance,
    flux,
    pattern_difference,
    region_density,
    streaming,
    transport_summary,
)
from .model import PackingWarning, VesicleTransportPDE, build_vesicle_model, dome_total
from .parameters import CALIBRATED_SUPPLY, SCENARIOS, VesicleParameters

__all__ = [
    "CALIBRATED_SUPPLY",
    "SCENARIOS",
    "PackingWarning",
    "VesicleParameters",
    "VesicleTransportPDE",
    "apex_profile",
    "balance",
    "build_vesicle_model",
    "dome_total",
    "flux",
    "pattern_difference",
    "region_density",
    "streaming",
    "transport_summary",
]
