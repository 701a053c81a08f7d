r"""The tip's advance along its tube from a track of positions (x, y): a signed length,
not the length of the path, so that the localisation noise and a retraction do not count
as growth.

Each step Δp_i of the track is projected on the local direction of growth t̂_i, the
unit tangent of the path smoothed by a Gaussian of :data:`PATH_SMOOTHING` frames where
that path moves by more than :data:`MOVING` times what the noise alone moves it, and the
track's principal axis ê where it does not (a tip that stands still has no direction of
its own):

.. math:: a_i = \sum_{j < i} \Delta p_j \cdot \hat t_j .

The tangents are oriented along the tube, each by the track's principal axis ê signed by
its net displacement (t̂·ê ≥ 0), so that a tube which turns (by less than a half-turn,
whose every tangent is within 90° of its chord) is followed along its bend while a tip
that goes back, whose smoothed path reverses, is counted backwards. (Orienting each
tangent by the one before it instead, by continuity, let a slow stretch whose smoothed
direction wandered through a half-turn in the noise count all the growth after it
backwards: a MetaMorph track of 260713-A read −1.07 µm/min.) On a straight track a is the projection
on the growth axis; for a stopped tip it is the projection of the noise on ê, which
stays at the size of the noise.

The noise σ_x (:func:`~pollenpde.physics.growth.oscillation.localisation_noise`, of
each coordinate) moves the smoothed path by σ_x ‖Δg‖ a frame, with g the Gaussian's
weights.

Units: those of the positions (µm or pixels).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from .oscillation import localisation_noise

#: The width (frames) of the Gaussian that smooths the path for its direction of growth.
PATH_SMOOTHING = 10.0
#: The smoothed path has a direction where it moves by more than this many times the
#: noise's own step.
MOVING = 5.0


def growth_axis(xy: np.ndarray) -> np.ndarray:
    """ê, the principal axis of the positions `xy` (n, 2), oriented by their net
    displacement (the first axis where they have none)."""
    centred = xy - xy.mean(axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    return axis if np.dot(xy[-1] - xy[0], axis) >= 0 else -axis


def advance_along_path(xy: np.ndarray, smoothing: float = PATH_SMOOTHING) -> np.ndarray:
    """a_i, the tip's signed advance along its tube at each of the positions `xy`
    (n, 2), from 0 (module docstring).

    Args:
        xy: The track's positions, one row per frame.
        smoothing: The Gaussian's width in frames.
    """
    xy = np.asarray(xy, dtype=float)
    axis = growth_axis(xy)
    steps = np.diff(xy, axis=0)
    smooth = ndimage.gaussian_filter1d(xy, smoothing, axis=0, mode="nearest")
    tangent = np.diff(smooth, axis=0)  # (at the steps' middles)
    length = np.linalg.norm(tangent, axis=1)
    noise = float(np.hypot(localisation_noise(xy[:, 0]), localisation_noise(xy[:, 1])))
    moving = length > MOVING * noise * _step_gain(smoothing)
    tangent = np.where(moving[:, None], tangent / np.maximum(length, 1e-300)[:, None], axis)
    signs = np.where(tangent @ axis >= 0, 1.0, -1.0)
    return np.concatenate([[0.0], np.cumsum(np.einsum("ij,ij->i", steps, tangent) * signs)])


def _step_gain(smoothing: float) -> float:
    """‖Δg‖: the standard deviation of a frame's step of white noise of unit variance
    smoothed by the Gaussian of `smoothing` frames."""
    size = 8 * int(np.ceil(smoothing)) + 1
    delta = np.zeros(size)
    delta[size // 2] = 1.0
    return float(np.linalg.norm(np.diff(ndimage.gaussian_filter1d(delta, smoothing))))
