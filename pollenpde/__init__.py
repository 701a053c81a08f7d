"""pollenpde: the physics of pollen-tube tip growth on py-pde.

The model of Kroeger, Bou Daher, Grant & Geitmann (Biophys. J. 97:1822, 2009),
in six layers, each importing only the ones below it:

- :mod:`pollenpde.core`: parameter metadata, value checks, the memory guard
- :mod:`pollenpde.numerics`: finite volumes on a raster, finite-element Stokes flow,
  time runs, health checks
- :mod:`pollenpde.physics`: the wall, actin, the fringe, the tube geometry, the
  vesicles, the streaming and the trackers that record them
- :mod:`pollenpde.runs`: run definitions, configuration, storage, observations
- :mod:`pollenpde.presentation`: figures, live views, movies, sweep maps, the report
- :mod:`pollenpde.app`: the jobs, the sweep runner and the command line

This module is the public API, as ``pde`` is py-pde's: the names below are
the ones users import. Lengths are in µm and times in s unless a name or
docstring says otherwise.
"""

from typing import TYPE_CHECKING

from .core.lazy import lazy_exports
from .core.version import VERSION

#: The installed version (from the package metadata, written once in pyproject.toml).
__version__ = VERSION

if TYPE_CHECKING:  # the public names, imported on first use (pollenpde.core.lazy)
    from .numerics.health import UnstableRunError
    from .numerics.time_run import RunInterrupted
    from .physics.actin import (
        ActinNetworkPDE,
        ActinParameters,
        actin_grid,
        fit_orientation_line,
        initial_actin_state,
        mean_orientation,
    )
    from .physics.actin.simulation import simulate_actin
    from .physics.actin.trackers import NetworkTracker
    from .physics.fringe import (
        FringeFront,
        FringeParameters,
        fringe_front,
        linear_orientation,
        sigmoid_orientation,
        surface_tension,
    )
    from .physics.growth import (
        Kymograph,
        advance_along_path,
        analyse_growth,
        analyse_track,
        synthetic_kymograph,
    )
    from .physics.streaming import BundleLayout, CytoplasmicFlow
    from .physics.tip import (
        DynamicTipPDE,
        TipInTime,
        TipNotConverged,
        TipParameters,
        TipSolution,
        solve_in_time,
        solve_tip,
    )
    from .physics.vesicles import (
        FusionZone,
        VesicleParameters,
        VesicleTransportPDE,
        balance,
        build_vesicle_model,
        computed_flow,
        flux,
        pattern_difference,
    )
    from .physics.vesicles.simulation import simulate_vesicles
    from .physics.vesicles.trackers import TubeTracker
    from .physics.wall import (
        GrownShape,
        MeasuredShape,
        MechanicalShape,
        NoTipError,
        WallParameters,
        WallShape,
        mean_fusion_rate,
        shape_from_contour,
        shape_from_deposition,
        shape_from_mechanics,
        solve_wall_shape,
        synthetic_contour,
    )
    from .presentation.figures import (
        plot_deposition,
        plot_fringe_front,
        plot_measured_nu,
        plot_measured_outline,
        plot_vesicles,
        plot_wall_shape,
        plot_wall_stresses,
    )
    from .presentation.flow_figures import plot_shank_profile, plot_streamlines
    from .presentation.tip_figures import plot_tip_deposition, plot_tip_outline, plot_tip_wall
    from .presentation.views import NetworkPlotTracker, TubePlotTracker
    from .runs.config import Config, ConfigError, load_config
    from .runs.definitions import (
        ActinRun,
        FlowRun,
        FringeRun,
        GrowthRun,
        ReproduceRun,
        TipRun,
        VesicleRun,
        WallRun,
    )
    from .runs.measured import MeasuredContour, MeasuredOrientation
    from .runs.public_data import RecordUnavailable, public_record
    from .runs.records import KymographRecord, TipTrackRecord
    from .runs.storage import read_run

__getattr__, __dir__, __all__ = lazy_exports(__name__, __file__)
