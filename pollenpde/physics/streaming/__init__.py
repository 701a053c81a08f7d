"""Part 7: cytoplasmic streaming computed from the actin, a Stokes flow driven by
myosin along the bundles (docs/model.md, part 7).

.. autosummary::
   :nosignatures:

   ~flow.CytoplasmicFlow
   ~forcing.BundleLayout
   ~forcing.actin_force
   ~shank.developed_profile
"""

from typing import TYPE_CHECKING

from ...core.lazy import lazy_exports

if TYPE_CHECKING:  # the public names, imported on first use (pollenpde.core.lazy)
    from .flow import CytoplasmicFlow, FlowSpeedWarning
    from .forcing import BUNDLE_LAYOUTS, BundleLayout, actin_force
    from .shank import developed_profile, zero_crossings

__getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)
