"""Part 1: the shape of the growing cell wall, forward and from a measured outline; part 6:
the shape its mechanics builds from a deposition profile.

.. autosummary::
   :nosignatures:

   ~shape.solve_wall_shape
   ~shape.WallShape
   ~shape.mean_fusion_rate
   ~deposition.shape_from_deposition
   ~deposition.GrownShape
   ~mechanics.shape_from_mechanics
   ~mechanical_shape.MechanicalShape
   ~parameters.WallParameters
   ~outline.shape_from_contour
   ~outline.MeasuredShape
   ~outline.synthetic_contour
   ~equator.fit_equator
   ~summary.shape_summary
"""

from typing import TYPE_CHECKING

from ...core.lazy import lazy_exports

if TYPE_CHECKING:  # the public names, imported on first use (pollenpde.core.lazy)
    from .deposition import GrownShape, NoTipError, shape_from_deposition
    from .equator import fit_equator
    from .mechanical_shape import MechanicalShape
    from .mechanics import MechanicsNotConverged, NoTubeError, shape_from_mechanics
    from .outline import (
        MeasuredShape,
        OutlineFit,
        OutlineWarning,
        UnresolvedEquatorWarning,
        check_contour,
        shape_from_contour,
        synthetic_contour,
    )
    from .parameters import WallParameters
    from .shape import (
        NU_PROFILES,
        SHAPE_METHODS,
        WallShape,
        mean_fusion_rate,
        nu_profile,
        read_only,
        solve_wall_shape,
    )
    from .shots import MechanicsResolution
    from .summary import shape_summary

__getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)
