"""Part 4: the vesicle density and flux in the tube interior (reconstructed).

.. autosummary::
   :nosignatures:

   ~build.build_vesicle_model
   ~model.VesicleTransportPDE
   ~parameters.VesicleParameters
   ~fusion.FusionZone
   ~analysis.flux
   ~analysis.balance
   ~analysis.transport_summary
   ~simulation.simulate_vesicles
   ~trackers.TubeTracker
   ~cargo.CargoTransportPDE
"""

from typing import TYPE_CHECKING

from ...core.lazy import lazy_exports

if TYPE_CHECKING:  # the public names, imported on first use (pollenpde.core.lazy)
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
    from .build import build_vesicle_model, check_streaming_speed, computed_flow, tube_geometry
    from .cargo import CargoTransportPDE
    from .fusion import FUSION_ZONES, FusionZone
    from .model import PackingWarning, VesicleTransportPDE, dome_total
    from .parameters import (
        BINDINGS,
        CALIBRATIONS,
        FLOWS,
        SCALED_LENGTHS,
        SCENARIOS,
        GeometryCalibration,
        VesicleParameters,
    )
    from .simulation import simulate_vesicles
    from .trackers import TubeTracker

__getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)
