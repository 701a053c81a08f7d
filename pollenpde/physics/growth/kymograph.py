r"""The growing tip in a kymograph: its position to a fraction of a pixel, frame by frame.

A kymograph along the tube's midline holds one intensity profile I(x) per frame: the
cytoplasm is bright, the medium beyond the tip dark, and the tip is the falling edge
between them. It moves towards the tube's tip end as the tube grows. The edge is found
in two steps, each robust to a slowly varying background (bleaching, a gradient along
the midline), because each uses only the profile next to the edge:

1. **Coarse edge**, to a pixel: the steepest fall of the profile smoothed by a Gaussian
   of :data:`SMOOTHING` pixels. A coarse edge more than :data:`JUMP` pixels from the
   running median of its :data:`NEIGHBOURS` neighbours on either side is searched again
   next to that median.
2. **Subpixel edge**: the blurred step

   .. math:: I(x) = I_{out} + (I_{in} - I_{out})\, \tfrac12
       \operatorname{erfc}\!\left(\frac{x - x_t}{\sqrt 2\, s}\right)

   fitted by least squares (Gauss–Newton on x_t, s, I_in and I_out, all frames at
   once) to the :data:`HALF_WINDOW` pixels on either side of the coarse edge: the
   regression on the intensity edge that CHUKNORRIS does with a line (Damineli et al.
   2017), with a model that is unbiased for any symmetric blur of a step.

A frame whose contrast I_in − I_out is below :data:`DROPOUT` of the record's median is a
dropped frame: its tip is NaN, and the growth rate bridges it.

Units: pixels and frames here; :class:`Kymograph` carries the pixel size (µm) and the
frame interval (s).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, special

#: Width (pixels) of the Gaussian that smooths each profile for the coarse edge.
SMOOTHING = 1.5
#: Frames on either side whose coarse edges make the running median of a frame's.
NEIGHBOURS = 3
#: A coarse edge this far (pixels) from its running median is searched again near it.
JUMP = 6.0
#: Pixels on either side of the coarse edge to which the blurred step is fitted.
HALF_WINDOW = 8
#: Gauss–Newton steps of the fit.
FIT_STEPS = 12
#: A frame whose contrast is below this part of the record's median is a dropped frame.
DROPOUT = 0.25
#: A record has no edge if its median contrast is at most this many times its noise.
EDGE_NOISE = 3.0


class NoEdgeError(ValueError):
    """A record with no tip edge to follow: no frame has a contrast above its noise."""


@dataclass(frozen=True)
class Kymograph:
    """A kymograph, oriented: one row per frame, the tip moving towards larger columns.

    Attributes:
        intensity: Array (frames, pixels) of intensities (any units).
        pixel_size: µm per pixel along the midline.
        frame_interval: s between frames.
        flipped: Whether the record's columns were reversed (its tip end was the first
            column).
        source: Where it came from (a file name), for the report.
        inverted: Whether its intensities were inverted (a dark tube on a bright medium,
            turned into a bright one).
    """

    intensity: np.ndarray
    pixel_size: float
    frame_interval: float
    flipped: bool = False
    source: str = ""
    inverted: bool = False

    @property
    def frames(self) -> int:
        return int(self.intensity.shape[0])

    @property
    def time(self) -> np.ndarray:
        """The frames' times in s from the first."""
        return np.arange(self.frames) * self.frame_interval

    def first_frames(self, frames: int) -> Kymograph:
        """The record's first `frames` frames."""
        return dataclasses.replace(self, intensity=self.intensity[:frames])


@dataclass(frozen=True)
class TipTrack:
    """The tip of each frame of a :class:`Kymograph`.

    Attributes:
        position: Subpixel tip position in pixels along the oriented midline, NaN in a
            dropped frame.
        coarse: The coarse edge (pixels).
        contrast: I_in − I_out of each frame.
        dropped: Which frames dropped out (contrast below :data:`DROPOUT` of the median).
    """

    position: np.ndarray
    coarse: np.ndarray
    contrast: np.ndarray
    dropped: np.ndarray


def _scaled(intensity: np.ndarray) -> np.ndarray:
    """Each frame of a (frames, pixels) record scaled to its own 5–95 % range (which
    removes bleaching)."""
    low = np.percentile(intensity, 5, axis=1, keepdims=True)
    high = np.percentile(intensity, 95, axis=1, keepdims=True)
    return (intensity - low) / np.maximum(high - low, 1e-12)


def tip_end_is_first(intensity: np.ndarray) -> bool:
    """Whether the tube's tip end is the first column of a (frames, pixels) record of a
    bright tube: the darker end, with each frame scaled by its own range and averaged over
    the frames. The tube is bright behind its tip, so its base end stays bright, and the
    medium it grows into is dark until the tip reaches it."""
    scaled = _scaled(intensity).mean(axis=0)
    tenth = max(1, len(scaled) // 10)
    return bool(scaled[:tenth].mean() < scaled[-tenth:].mean())


#: The part of the record's columns, those that change most from its first quarter to
#: its last, that the tip sweeps over.
SWEPT = 0.2


#: The least change of the swept columns, in units of a frame's 5–95 % range, from which
#: the tube's contrast is read (below it the tube barely moves: taken as bright).
SWEPT_CHANGE = 0.2


class ReversedRecordError(ValueError):
    """A record in which the tube recedes over its whole length: its time runs backwards."""


def swept_change(intensity: np.ndarray) -> float | None:
    """How the columns the tip sweeps over change through a (frames, pixels) record: the
    mean change, from the record's first quarter to its last, of the :data:`SWEPT` part
    of the columns that change most, each frame scaled to its own 5–95 % range; None if
    it is below :data:`SWEPT_CHANGE` (the tube barely moves).

    As the tube grows the swept columns turn from the medium's intensity to the tube's:
    the change is > 0 for a bright tube (fluorescence) and < 0 for a dark one (bright
    field). A record whose time runs backwards has the sign of the other contrast, so the
    sign says the contrast only where time runs forwards, and the time's direction only
    where the contrast is known.
    """
    scaled = _scaled(intensity)
    quarter = max(1, len(scaled) // 4)
    change = scaled[-quarter:].mean(axis=0) - scaled[:quarter].mean(axis=0)
    swept = np.abs(change) >= np.quantile(np.abs(change), 1 - SWEPT)
    mean = float(change[swept].mean())
    return mean if abs(mean) >= SWEPT_CHANGE else None


def tube_is_dark(intensity: np.ndarray, contrast: str = "auto") -> bool:
    """Whether a (frames, pixels) record shows a dark tube, from :func:`swept_change`
    with time running forwards (``contrast = "auto"``; a tube that barely moves is
    taken as bright), or as given (``"bright"``, ``"dark"``), checked.

    Raises:
        ReversedRecordError: if the given contrast makes the tube recede over the whole
            record.
    """
    change = swept_change(intensity)
    if contrast == "auto":
        return change is not None and change < 0
    dark = contrast == "dark"
    if change is not None and (change < 0) != dark:
        raise ReversedRecordError(
            f"with a {contrast} tube the record's tube recedes over its whole length (the "
            f"columns its tip sweeps turn from the tube's intensity to the medium's): is "
            f"its time reversed? Reverse its frames, or check [growth] contrast and time_axis"
        )
    return dark


def detect_tip(kymograph: Kymograph) -> TipTrack:
    """The tip of every frame (module docstring).

    Raises:
        NoEdgeError: if the frames' median contrast is at most :data:`EDGE_NOISE` times
            the record's noise (from the median absolute difference of neighbouring
            pixels).
    """
    data = np.asarray(kymograph.intensity, dtype=float)
    smooth = ndimage.gaussian_filter1d(data, SMOOTHING, axis=1)
    slope = np.gradient(smooth, axis=1)
    coarse = np.argmin(slope, axis=1).astype(float)
    median = ndimage.median_filter(coarse, size=2 * NEIGHBOURS + 1, mode="nearest")
    for frame in np.flatnonzero(np.abs(coarse - median) > JUMP):
        low = int(max(median[frame] - JUMP, 1))
        high = int(min(median[frame] + JUMP + 1, data.shape[1] - 1))
        coarse[frame] = low + np.argmin(slope[frame, low:high])
    position, contrast = _fit_steps(data, coarse)
    noise = np.median(np.abs(np.diff(data, axis=1))) / (0.6745 * np.sqrt(2))
    noise = max(noise, 1e-9 * float(np.abs(data).max()))  # (a flat record has none)
    typical = np.nanmedian(contrast)
    if not np.isfinite(typical) or typical <= EDGE_NOISE * noise:
        raise NoEdgeError(
            f"no tip edge in the record: its frames' contrast across the steepest fall "
            f"(median {typical:.3g}) is not above {EDGE_NOISE:g} times its noise ({noise:.3g})"
        )
    dropped = ~(contrast >= DROPOUT * typical)
    position[dropped] = np.nan
    return TipTrack(position=position, coarse=coarse, contrast=contrast, dropped=dropped)


def _fit_steps(data: np.ndarray, coarse: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x_t, I_in − I_out) of the blurred step fitted to each frame about its coarse
    edge (module docstring): first with a width s of each frame's own, then again with
    the record's median width held (one blur for the whole record: a fit of three
    parameters, not four, scatters less); NaN and 0 where the fit fails (the step leaves
    the window, or turns over)."""
    centre, width, _ = _fit(data, coarse, np.full(len(data), 2.0), free_width=True)
    typical = np.full(len(data), float(np.nanmedian(width)))
    centre, _, contrast = _fit(data, coarse, typical, free_width=False)
    return centre, contrast


def _fit(data, coarse, width, free_width: bool):
    """Gauss–Newton of the blurred step about the coarse edges: (x_t, s, I_in − I_out)
    of each frame, NaN where the fit fails."""
    pixels = data.shape[1]
    offsets = np.arange(-HALF_WINDOW, HALF_WINDOW + 1)
    columns = np.clip(coarse[:, None].astype(int) + offsets[None, :], 0, pixels - 1)
    x = columns.astype(float)
    values = np.take_along_axis(data, columns, axis=1)
    centre = coarse.astype(float).copy()
    width = width.copy()
    for _ in range(FIT_STEPS):
        u = (x - centre[:, None]) / (np.sqrt(2) * width[:, None])
        shape = 0.5 * special.erfc(u)  # the step's shape, 1 inside, 0 outside
        bump = np.exp(-(u**2)) / (np.sqrt(2 * np.pi) * width[:, None])  # −d shape/dx
        # the levels given the shape (linear least squares), then one Gauss–Newton step
        # of (x_t, s) with the levels held
        design = np.stack([np.ones_like(shape), shape], axis=-1)
        levels = _levels(design, values)
        low, contrast = levels[:, 0], levels[:, 1]
        residual = values - low[:, None] - contrast[:, None] * shape
        d_centre = contrast[:, None] * bump
        if not free_width:
            step = (d_centre * residual).sum(axis=1) / ((d_centre**2).sum(axis=1) + 1e-12)
            centre = centre + np.clip(step, -2.0, 2.0)
            continue
        d_width = contrast[:, None] * bump * (x - centre[:, None]) / width[:, None]
        jacobian = np.stack([d_centre, d_width], axis=-1)
        normal = np.einsum("fki,fkj->fij", jacobian, jacobian) + 1e-12 * np.eye(2)
        gradient = np.einsum("fki,fk->fi", jacobian, residual)
        step = np.linalg.solve(normal, gradient[..., None])[..., 0]
        centre = centre + np.clip(step[:, 0], -2.0, 2.0)
        width = np.clip(width + np.clip(step[:, 1], -1.0, 1.0), 0.3, HALF_WINDOW / 2)
    failed = (centre < coarse - HALF_WINDOW) | (centre > coarse + HALF_WINDOW) | (contrast <= 0)
    return (np.where(failed, np.nan, centre), np.where(failed, np.nan, width),
            np.where(failed, 0.0, contrast))  # fmt: skip


def _levels(design: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(I_out, I_in − I_out) of each frame: the least-squares levels of the model."""
    normal = np.einsum("fki,fkj->fij", design, design) + 1e-12 * np.eye(2)
    right = np.einsum("fki,fk->fi", design, values)
    return np.linalg.solve(normal, right[..., None])[..., 0]


def frames_in_field(track: TipTrack, pixels: int) -> int:
    """The frames before the tip first comes within :data:`HALF_WINDOW` pixels of the
    record's tip end (its running median over :data:`NEIGHBOURS` frames on either side):
    beyond them its edge leaves the field of view, and what is found there is not it."""
    near = ndimage.median_filter(track.coarse, size=2 * NEIGHBOURS + 1, mode="nearest")
    out = np.flatnonzero(near >= pixels - 1 - HALF_WINDOW)
    return int(out[0]) if len(out) else len(track.coarse)
