r"""The record a microscope would make of the tip in time: a kymograph of its tube along
the axis, for the growth pipeline (:mod:`pollenpde.physics.growth`) to read as a lab's.

The pole advances in the lab by z_p(t) = ∫₀ᵗ v_g dt′ (the far shank at rest; the
record's :attr:`~pollenpde.physics.tip.time_run.TipTracker.advance`). At each frame
t_k = k Δt the midline's profile is the tube, bright behind the pole, blurred by
a Gaussian point-spread function and noisy
(:func:`~pollenpde.physics.growth.synthetic_kymograph`):

.. math::
    I(t_k, x) = B + A\,\tfrac12\operatorname{erfc}\!\left(\frac{x - x_0 - z_p(t_k)/\delta}
        {\sqrt2\,\sigma}\right) + \text{noise},

with δ the pixel size and σ the point-spread function's width in pixels; z_p between
the run's records is interpolated by a cubic Hermite spline (z_p and dz_p/dt = v_g at
each record).

Units: µm, s; the record's intensities are counts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import interpolate

from ...core.checks import check_positive
from ..growth import synthetic_kymograph

#: Damineli et al. 2017's Arabidopsis records: µm per pixel and s per frame.
PIXEL_SIZE, FRAME_INTERVAL = 0.216, 4.0
#: The point-spread function's σ, in pixels (a confocal's 1–2).
BLUR = 1.5
#: The tube's step over the noise's standard deviation.
SIGNAL_TO_NOISE = 10.0
#: Pixels of the field behind the pole's start and ahead of its end.
MARGIN = 60


@dataclass(frozen=True)
class Microscope:
    """How the record is taken.

    Attributes:
        pixel_size: δ, µm per pixel along the midline.
        frame_interval: Δt, s between frames.
        blur: σ of the point-spread function, in pixels.
        signal_to_noise: The tube's step over the noise's standard deviation.
        seed: Of the noise.
    """

    pixel_size: float = PIXEL_SIZE
    frame_interval: float = FRAME_INTERVAL
    blur: float = BLUR
    signal_to_noise: float = SIGNAL_TO_NOISE
    seed: int = 0

    def __post_init__(self):
        for name in ("pixel_size", "frame_interval", "blur", "signal_to_noise"):
            check_positive(name, getattr(self, name))

    def pole_path(self, times, advance, growth_rate) -> tuple[np.ndarray, np.ndarray]:
        """(the frames' times t_k in s, z_p(t_k) in µm) of a run whose pole had advanced
        by `advance` (µm) at its records' `times` (s), growing at `growth_rate` (µm/s)
        then: a cubic Hermite spline of z_p with its derivative v_g."""
        times, advance = np.asarray(times, dtype=float), np.asarray(advance, dtype=float)
        if len(times) < 4:
            raise ValueError(f"a record needs at least 4 of the run's records, got {len(times)}")
        frames = np.arange(times[0], times[-1] + 1e-9, self.frame_interval)
        return frames, interpolate.CubicHermiteSpline(times, advance, growth_rate)(frames)

    def kymograph(self, times, advance, growth_rate) -> np.ndarray:
        """The record (frames, pixels) of the run (:meth:`pole_path`), time along its rows
        and the tube growing towards its last column."""
        _, path = self.pole_path(times, advance, growth_rate)
        path = MARGIN + (path - path.min()) / self.pixel_size
        pixels = int(np.ceil(path.max())) + MARGIN
        return synthetic_kymograph(path, pixels, blur=self.blur,
                                   snr=self.signal_to_noise, seed=self.seed)  # fmt: skip
