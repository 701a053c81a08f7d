"""Part 2: actin network and free filaments over position and orientation (SI eqs. 18–22).

.. autosummary::
   :nosignatures:

   ~model.ActinNetworkPDE
   ~model.actin_grid
   ~model.initial_actin_state
   ~parameters.ActinParameters
   ~analysis.mean_orientation
   ~analysis.fit_orientation_line
   ~analysis.detect_fringe_time
   ~analysis.run_summary
   ~stability.growth_rate
   ~stability.fastest_mode
   ~simulation.simulate_actin
   ~trackers.NetworkTracker
"""

from typing import TYPE_CHECKING

from ...core.lazy import lazy_exports

if TYPE_CHECKING:  # the public names, imported on first use (pollenpde.core.lazy)
    from .analysis import (
        FringeTime,
        LineFit,
        SigmoidFit,
        density_profile,
        detect_fringe_time,
        fit_orientation_line,
        fit_orientation_sigmoid,
        mean_orientation,
        nematic_order,
        network_fraction,
        orientation_fits,
        run_summary,
    )
    from .model import (
        ActinNetworkPDE,
        BindingKernel,
        actin_grid,
        build_actin_grid,
        build_actin_model,
        build_initial_state,
        initial_actin_state,
        wrap_angle,
    )
    from .parameters import ActinParameters
    from .simulation import simulate_actin
    from .stability import (
        fastest_mode,
        growth_rate,
        homogeneous_state,
        kernel_transform,
        stability_matrix,
    )
    from .trackers import NetworkTracker

__getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)
