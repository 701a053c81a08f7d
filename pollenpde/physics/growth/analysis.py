"""A growth record analysed: a kymograph's tip (:func:`analyse_growth`) or a tip track
(:func:`analyse_track`), their growth rate and oscillation, with units
(:func:`growth_summary`)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ...core.memory import check_memory
from .kymograph import Kymograph, TipTrack, detect_tip, frames_in_field
from .oscillation import (
    FEWEST_FRAMES,
    SMOOTHING_FRAMES,
    GrowthRate,
    Oscillation,
    analysis_bytes,
    in_runs,
)
from .oscillation import growth_rate as rate_of
from .oscillation import oscillation as oscillation_of


@dataclass(frozen=True)
class GrowthAnalysis:
    """The tip, growth rate and oscillation of one kymograph.

    Attributes:
        kymograph: The oriented record (None for a tip track).
        track: Its tip in pixels (None for a tip track).
        rate: Its growth rate (µm/min).
        oscillation: The oscillation of the raw rate (dropped frames bridged), or None
            for a record too short to seek one.
        source: The record's name.
        frames_cut: The frames cut from the record's end, where its tip had left the
            field of view.
    """

    kymograph: Kymograph | None
    track: TipTrack | None
    rate: GrowthRate
    oscillation: Oscillation | None
    source: str = ""
    frames_cut: int = 0


def tip_in_field(kymograph: Kymograph) -> tuple[Kymograph, TipTrack, int]:
    """(the stretch of the record before its tip leaves the field of view, its tip, the
    frames cut) (:func:`~pollenpde.physics.growth.kymograph.frames_in_field`).

    Raises:
        ValueError: if the record has no tip edge (NoEdgeError), or its tip leaves the
            field before :data:`FEWEST_ANALYSED` frames.
    """
    track = detect_tip(kymograph)
    inside = frames_in_field(track, kymograph.intensity.shape[1])
    cut = kymograph.frames - inside
    if cut:
        check_record_size(inside, f"{kymograph.source or 'the record'} (its tip leaves the "
                          f"field of view after {inside} frames)")  # fmt: skip
        kymograph = kymograph.first_frames(inside)
        track = detect_tip(kymograph)
    return kymograph, track, cut


def analyse_growth(kymograph: Kymograph) -> GrowthAnalysis:
    """Detect the tip, its growth rate and its oscillation (of the raw rate between
    frames, the track bridged over dropped frames). The analysed stretch ends where the
    tip leaves the field of view (:func:`~pollenpde.physics.growth.kymograph.
    frames_in_field`); the frames cut are counted in the analysis.

    Raises:
        ValueError: as :func:`tip_in_field`.
    """
    kymograph, track, cut = tip_in_field(kymograph)
    rate = rate_of(track.position, kymograph.pixel_size, kymograph.frame_interval)
    between = np.diff(rate.position) / (kymograph.frame_interval / 60)
    return GrowthAnalysis(
        kymograph=kymograph, track=track, rate=rate,
        oscillation=_oscillation(between, kymograph.frame_interval, rate), source=kymograph.source,
        frames_cut=cut,
    )  # fmt: skip


def _oscillation(
    between: np.ndarray, frame_interval: float, rate: GrowthRate, noise: float | None = None
) -> Oscillation | None:
    """The oscillation of a rate between frames, with the noise (µm; None: the rate's
    own) and the stops of `rate`, or None for too few frames."""
    if len(between) < FEWEST_FRAMES:
        return None
    middles = 0.5 * (rate.time[1:] + rate.time[:-1])
    noise = rate.noise if noise is None else noise
    return oscillation_of(between, frame_interval, noise, in_runs(middles, rate.stops))


#: A track's times are uniform if their steps differ from the median by at most this part.
UNIFORM_STEPS = 0.01
#: Uneven times are interpolated onto their median step into at most this many times
#: their rows.
MOST_INTERPOLATED = 4
#: The fewest frames a record is analysed in (the smoothed rate's fit).
FEWEST_ANALYSED = SMOOTHING_FRAMES
#: The most frames a record is analysed in: its wavelet transform then takes about 20 s
#: on 2 cores (the transform's cost grows as frames × log(frames)²).
MOST_ANALYSED = 100_000


def check_record_size(frames: int, source: str = "the record") -> None:
    """Refuse a record too short to analyse, too long to analyse in seconds, or whose
    analysis would not fit in memory.

    Raises:
        ValueError: naming the record, its frames and the limit.
    """
    if frames < FEWEST_ANALYSED:
        raise ValueError(
            f"{source}: {frames} frames; a growth record needs at least {FEWEST_ANALYSED} "
            f"(the smoothed rate is fitted over {SMOOTHING_FRAMES})"
        )
    if frames > MOST_ANALYSED:
        raise ValueError(
            f"{source}: {frames} frames; a growth record is analysed in at most "
            f"{MOST_ANALYSED} (its wavelet transform would take minutes): analyse a part of "
            f"it, or a track sampled less often"
        )
    check_memory(f"{source}: the oscillation of {frames} frames", analysis_bytes(frames))


def even_times(time: np.ndarray) -> np.ndarray:
    """The times of a track on its median step (min): `time` itself if it is uniform.

    Raises:
        ValueError: if the even times would be more than MOST_INTERPOLATED times as many.
    """
    step = float(np.median(np.diff(time)))
    if np.max(np.abs(np.diff(time) / step - 1)) <= UNIFORM_STEPS:
        return time
    count = int((time[-1] - time[0]) / step) + 1
    if count > MOST_INTERPOLATED * len(time):
        raise ValueError(
            f"the track's times are uneven: on their median step ({60 * step:.3g} s) its "
            f"{len(time)} rows would become {count}; give a track with even times, or "
            f"drop the rows of the short steps"
        )
    return time[0] + step * np.arange(count)


def analyse_track(
    time: np.ndarray, value: np.ndarray, kind: str, source: str = ""
) -> GrowthAnalysis:
    """The growth rate and oscillation of a tip track: times in min, and the tip's
    advance in µm (`kind` ``"position"``) or its growth rate in µm/min (``"rate"``).
    Uneven times are interpolated onto the median step; a rate is analysed as given
    (its advance, for the smoothed rate and the stops, is its integral).

    Raises:
        ValueError: for uneven times that would interpolate into too many, or a record
            too short or too long (:func:`check_record_size`).
    """
    even = even_times(time)
    value, time = np.interp(even, time, value), even
    step = float(time[1] - time[0])
    check_record_size(len(time), source or "the track")
    interval = step * 60  # s
    if kind == "rate":
        position = np.concatenate([[0.0], np.cumsum(0.5 * (value[1:] + value[:-1]) * step)])
        between = 0.5 * (value[1:] + value[:-1])
    else:
        position = value
        between = np.diff(value) / step
    rate = rate_of(position, 1.0, interval)  # (µm: a pixel of 1 µm)
    return GrowthAnalysis(
        kymograph=None, track=None, rate=rate,
        oscillation=_oscillation(between, interval, rate, 0.0 if kind == "rate" else None),
        source=source,
    )  # fmt: skip


#: The fastest growth rate a record may show without a warning, µm/min: maize pollen
#: tubes, the fastest known, grow about 1 cm an hour (170 µm/min).
FASTEST_GROWTH = 200.0


class ImplausibleGrowthWarning(UserWarning):
    """A record whose growth rate no pollen tube reaches: its scale is likely wrong."""


def growth_summary(analysis: GrowthAnalysis) -> tuple[dict, dict]:
    """The numbers of an analysis, with units.

    Warns (:class:`ImplausibleGrowthWarning`) for a mean growth rate above
    :data:`FASTEST_GROWTH`.
    """
    kymo, rate, found = analysis.kymograph, analysis.rate, analysis.oscillation
    if abs(rate.mean) > FASTEST_GROWTH:
        interval = float(rate.time[1] - rate.time[0]) * 60
        warnings.warn(
            f"{analysis.source}: a mean growth rate of {rate.mean:.4g} µm/min, faster than any "
            f"pollen tube (maize: about 170 µm/min): check the pixel size and the frame "
            f"interval ({interval:.3g} s between frames; a MetaMorph export's own time "
            f"stamps can be wrong: give --frame-interval)",
            ImplausibleGrowthWarning, stacklevel=2,
        )  # fmt: skip
    frames = len(rate.time)
    interval = float(rate.time[1] - rate.time[0]) * 60
    values = {
        "mean_growth_rate_per_min": rate.mean,
        "median_growth_rate_per_min": rate.median,
        "growth_rate_spread_per_min": rate.spread,
        "period_min": None if found is None else found.period,
        "periodogram_period_min": None if found is None else found.periodogram_period,
        "amplitude_per_min": None if found is None else found.amplitude,
        "oscillating": None if found is None else found.oscillating,
        "oscillation_significance": None if found is None else found.significance,
        "oscillation_reason": "too few frames" if found is None else found.reason,
        "stops": [list(stop) for stop in rate.stops],
        "retractions": [list(back) for back in rate.retractions],
        "stop_rate_per_min": rate.stop_rate,
        "localisation_noise_um": rate.noise,
        "smoothing_frames": rate.window,
        "pixel_size": None if kymo is None else kymo.pixel_size,
        "frame_interval": interval,
        "frames": frames,
        "pixels": None if kymo is None else int(kymo.intensity.shape[1]),
        "dropped_frames": None if analysis.track is None else int(analysis.track.dropped.sum()),
        "tip_end": None if kymo is None else ("first column" if kymo.flipped else "last column"),
        "tube_contrast": None if kymo is None else ("dark" if kymo.inverted else "bright"),
        "frames_cut": analysis.frames_cut,
        "record": analysis.source,
    }
    units = {
        "mean_growth_rate_per_min": "µm/min (the net advance over the record's duration)",
        "median_growth_rate_per_min": "µm/min (of the rate between frames)",
        "growth_rate_spread_per_min": "µm/min (standard deviation of the rate between frames)",
        "period_min": "min (median of the Morlet wavelet's ridge; none: no oscillation)",
        "periodogram_period_min": "min (the periodogram's peak above the noise; none: no "
        "oscillation)",
        "amplitude_per_min": "µm/min (median amplitude of the rate's oscillation on the ridge)",
        "oscillating": "the global wavelet spectrum above the 99 % level of red growth noise "
        "and blue localisation noise, moving the tip by more than its noise",
        "oscillation_significance": "its largest ratio to that level",
        "oscillation_reason": "why the record does not oscillate (empty: it does)",
        "stops": "min (start, end) of each stretch where the tube stood (|v| < stop rate)",
        "retractions": "min (start, end) of each stretch where the tip went back",
        "stop_rate_per_min": "µm/min, max(10 % of the mean rate, 3 × the smoothed rate's noise)",
        "localisation_noise_um": "µm, the tip position's noise (from its second differences)",
        "smoothing_frames": "frames of the smoothed rate's fit (wider on noisier records)",
        "pixel_size": "µm per pixel (none: a track in µm)",
        "frame_interval": "s between frames (a track's median step)",
        "frames": "frames of the record",
        "pixels": "pixels along the midline (a kymograph's)",
        "dropped_frames": "frames without a tip edge (bridged; a kymograph's)",
        "tip_end": "the kymograph's column at the tube's tip end",
        "tube_contrast": "the tube against its medium (dark: bright field, inverted to read)",
        "frames_cut": "frames cut from the end, where the tip had left the field of view",
        "record": "the record's file",
    }
    return values, units
