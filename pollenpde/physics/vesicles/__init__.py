"""Part 4: the vesicle density and flux in the tube interior (reconstructed).

.. autosummary::
   :nosignatures:

   ~model.build_vesicle_model
   ~model.VesicleTransportPDE
   ~parameters.VesicleParameters
   ~fusion.FusionZone
   ~analysis.flux
   ~analysis.balance
   ~analysis.transport_summary
"""

from .analysis import (
    JAMMED,
    JammedTubeWarning,
    apex_profile,
    balance,
    flux,
    pattern_difference,
    region_density,
    streaming,
    transport_summary,
)
from .fusion import FUSION_ZONES, FusionZone
from .model import (
    PackingWarning,
    VesicleTransportPDE,
    build_vesicle_model,
    dome_total,
    tube_geometry,
)
from .parameters import CALIBRATIONS, SCENARIOS, GeometryCalibration, VesicleParameters

__all__ = [
    "CALIBRATIONS",
    "FUSION_ZONES",
    "JAMMED",
    "SCENARIOS",
    "FusionZone",
    "GeometryCalibration",
    "JammedTubeWarning",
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
    "tube_geometry",
]
