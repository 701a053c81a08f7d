"""The parameters of a growth record's analysis, as one section ``[growth]``."""

from __future__ import annotations

from dataclasses import dataclass

from ...core.parameters import parameter, validate

#: Which axis of a kymograph is time.
TIME_AXES = ("rows", "columns")
#: Which end of the midline is the tube's tip: found, or the first or last pixel.
TIP_ENDS = ("auto", "first", "last")
#: The tube against its medium: found, bright (fluorescence) or dark (bright field).
CONTRASTS = ("auto", "bright", "dark")


@dataclass(frozen=True)
class GrowthParameters:
    """A kymograph's scale and orientation (``[growth]``); the record itself is the
    growth job's argument."""

    pixel_size: float | None = parameter(
        None, "µm per pixel along the midline (none: must be given, e.g. --pixel-size)",
        unit="µm", source="the record (Damineli et al. 2017: 0.216)", low=0.0,
        low_open=True,
    )  # fmt: skip
    frame_interval: float | None = parameter(
        None, "Time between frames (none: must be given, e.g. --frame-interval)", unit="s",
        source="the record (Damineli et al. 2017: 4)", low=0.0, low_open=True,
    )  # fmt: skip
    time_axis: str = parameter(
        "rows", "Which axis of the kymograph is time", source="choice: Fiji's Multiple "
        "Kymograph and the data of Damineli et al. 2017 have one frame per row",
        choices=TIME_AXES,
    )  # fmt: skip
    tip_end: str = parameter(
        "auto", "Which end of the midline is the tip: found (the end the tube grows into), "
        "or the first or the last pixel", source="choice", choices=TIP_ENDS,
    )  # fmt: skip
    contrast: str = parameter(
        "auto", "The tube against its medium: found (from the columns the tip sweeps), "
        "bright (fluorescence) or dark (bright field)", source="choice", choices=CONTRASTS,
    )  # fmt: skip

    time_unit: str | None = parameter(
        None, "Unit of a tip track's time column whose header gives none", source="the "
        "record", choices=(None, "ms", "s", "min", "h"),
    )  # fmt: skip
    length_unit: str | None = parameter(
        None, "Unit of a tip track's position columns whose header gives none (px: of "
        "pixel_size)", source="the record", choices=(None, "nm", "µm", "mm", "px"),
    )  # fmt: skip

    def __post_init__(self):
        validate(self)
