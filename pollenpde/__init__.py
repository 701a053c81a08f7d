"""pollenpde: the physics of pollen-tube tip growth on py-pde.

The model of Kroeger, Bou Daher, Grant & Geitmann (Biophys. J. 97:1822, 2009),
one module per part:

- :mod:`pollenpde.wall`: shape of the cell wall, stresses and deposition rate
- :mod:`pollenpde.actin`: network and free actin filaments over (x, Θ)
- :mod:`pollenpde.fringe`: the fringe front (inverted cone) and its tail
- :mod:`pollenpde.geometry`, :mod:`pollenpde.vesicles`: the tube interior and
  the vesicle transport in it
- :mod:`pollenpde.finite_volume`: the transport operator on a rasterised domain
- :mod:`pollenpde.parameters`: parameter metadata (unit, source, range)
- :mod:`pollenpde.runs`: run definitions, one per job
- :mod:`pollenpde.simulation`, :mod:`pollenpde.health`, :mod:`pollenpde.trackers`,
  :mod:`pollenpde.storage`: time runs, their health check, recording, storing and
  replaying

Lengths are in µm and times in s unless a name or docstring says otherwise.
"""

from .actin import (
    ActinNetworkPDE,
    ActinParameters,
    actin_grid,
    fit_orientation_line,
    initial_actin_state,
    mean_orientation,
)
from .fringe import (
    FringeFront,
    FringeParameters,
    fringe_front,
    linear_orientation,
    sigmoid_orientation,
    surface_tension,
)
from .runs import ActinRun, FringeRun, ReproduceRun, VesicleRun, WallRun
from .simulation import simulate_actin, simulate_vesicles
from .vesicles import (
    VesicleParameters,
    VesicleTransportPDE,
    balance,
    build_vesicle_model,
    flux,
)
from .wall import (
    MeasuredShape,
    WallParameters,
    WallShape,
    mean_fusion_rate,
    shape_from_contour,
    solve_wall_shape,
)

__version__ = "0.1.0"

__all__ = [
    "ActinNetworkPDE",
    "ActinParameters",
    "ActinRun",
    "FringeFront",
    "FringeParameters",
    "FringeRun",
    "MeasuredShape",
    "ReproduceRun",
    "VesicleParameters",
    "VesicleRun",
    "VesicleTransportPDE",
    "WallParameters",
    "WallRun",
    "WallShape",
    "actin_grid",
    "balance",
    "build_vesicle_model",
    "fit_orientation_line",
    "flux",
    "fringe_front",
    "initial_actin_state",
    "linear_orientation",
    "mean_fusion_rate",
    "mean_orientation",
    "shape_from_contour",
    "sigmoid_orientation",
    "simulate_actin",
    "simulate_vesicles",
    "solve_wall_shape",
    "surface_tension",
]
