"""A lab's growth records: the tip in a kymograph, its growth rate and its oscillation."""

from .analysis import (
    GrowthAnalysis,
    analyse_growth,
    analyse_track,
    check_record_size,
    even_times,
    growth_summary,
    tip_in_field,
)
from .kymograph import (
    Kymograph,
    NoEdgeError,
    ReversedRecordError,
    TipTrack,
    detect_tip,
    frames_in_field,
    swept_change,
    tip_end_is_first,
    tube_is_dark,
)
from .oscillation import GrowthRate, Oscillation, morlet_transform
from .path import advance_along_path
from .synthetic import arrested_path, oscillating_path, steady_path, synthetic_kymograph

__all__ = [
    "GrowthAnalysis",
    "GrowthRate",
    "Kymograph",
    "NoEdgeError",
    "Oscillation",
    "ReversedRecordError",
    "TipTrack",
    "advance_along_path",
    "analyse_growth",
    "analyse_track",
    "arrested_path",
    "check_record_size",
    "detect_tip",
    "even_times",
    "frames_in_field",
    "growth_summary",
    "morlet_transform",
    "oscillating_path",
    "steady_path",
    "swept_change",
    "synthetic_kymograph",
    "tip_end_is_first",
    "tip_in_field",
    "tube_is_dark",
]  # fmt: skip
