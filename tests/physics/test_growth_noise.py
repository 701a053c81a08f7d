"""Noisy tip tracks (0.5 px of localisation noise, 0.2 µm pixels, 2 s frames: 0.5 px a
frame is 3.0 µm/min): their advance along the tube, growth rate, stops, retractions and
oscillation (pollenpde.physics.growth)."""

import numpy as np
import pytest

from pollenpde.physics.growth import analyse_track, oscillating_path
from pollenpde.physics.growth.oscillation import growth_rate, localisation_noise
from pollenpde.physics.growth.path import advance_along_path

PIXEL, FRAME, FRAMES = 0.2, 2.0, 600  # µm, s
MINUTES = np.arange(FRAMES) * FRAME / 60
SPEED = 0.5  # px a frame: 3.0 µm/min


def _rate_per_min(pixels_per_frame):
    return pixels_per_frame * PIXEL / (FRAME / 60)


def _paths():
    """(name, x, y in pixels, the true mean rate in µm/min, stop or retraction (start,
    end) in min or None)."""
    t = np.arange(FRAMES, dtype=float)
    zero = np.zeros(FRAMES)
    bend = 150.0  # px: the tube turns through 115° along a circle
    retracting = np.where(t < 400, 0.5 * t, 200 - 0.25 * (t - 400))  # back from frame 400
    arrested = np.where(t < 200, SPEED * t, np.where(t < 300, SPEED * 200, SPEED * (t - 100)))
    return [
        ("stopped", zero, zero, 0.0, None),
        ("slow", SPEED / 3 * t, zero, _rate_per_min(SPEED / 3), None),
        ("diagonal", SPEED * t / np.sqrt(2), SPEED * t / np.sqrt(2), 3.0, None),
        ("turning", bend * np.sin(SPEED * t / bend), bend * (1 - np.cos(SPEED * t / bend)),
         3.0, None),
        ("leftward", -SPEED * t, zero, 3.0, None),
        ("retracting", retracting, zero, _rate_per_min(retracting[-1] / (FRAMES - 1)),
         ("retraction", 400, FRAMES - 1)),
        ("arrested", arrested, zero, _rate_per_min(arrested[-1] / (FRAMES - 1)),
         ("stop", 200, 300)),
    ]  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("name, x, y, truth, event", _paths(), ids=[p[0] for p in _paths()])
def test_a_noisy_track_s_rate_is_its_advance_along_the_tube(name, x, y, truth, event, seed):
    """The mean within 0.15 µm/min of the truth (the path's length read a stopped tip's
    noise as 4.9 µm/min); the noise measured within 20 %; a stop or a retraction found
    within the smoothing window of where it was drawn, and none where there is none."""
    rng = np.random.default_rng(seed)
    xy = np.c_[x, y] + rng.normal(0.0, 0.5, (FRAMES, 2))
    advance = advance_along_path(xy) * PIXEL
    analysis = analyse_track(MINUTES, advance, "position")
    rate = analysis.rate
    assert rate.mean == pytest.approx(truth, abs=0.15)
    assert rate.noise == pytest.approx(0.5 * PIXEL, rel=0.2)
    found = {"stop": rate.stops, "retraction": rate.retractions}
    if name == "stopped":
        assert len(rate.stops) == 1 and rate.retractions == []
        assert rate.stops[0][1] - rate.stops[0][0] > 0.9 * MINUTES[-1]
        return
    expected = {} if event is None else {event[0]: (MINUTES[event[1]], MINUTES[event[2]])}
    for kind, runs in found.items():
        if kind not in expected:
            assert runs == [], kind
            continue
        assert len(runs) == 1, kind
        slack = rate.window * FRAME / 60
        assert runs[0][0] == pytest.approx(expected[kind][0], abs=slack)
        assert runs[0][1] == pytest.approx(expected[kind][1], abs=slack)


def test_a_lone_x_column_of_a_tube_growing_leftward_grows():
    x = -SPEED * np.arange(50.0)
    advance = advance_along_path(np.c_[x, np.zeros_like(x)])
    np.testing.assert_allclose(advance, SPEED * np.arange(50.0), atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_the_localisation_noise_is_measured_from_a_smooth_path(seed):
    """2000 frames: within 10 % (the median absolute deviation's error is about 4 %)."""
    rng = np.random.default_rng(seed)
    path = oscillating_path(2000, 0.5, 60.0, 0.5) + rng.normal(0.0, 0.3, 2000)
    assert localisation_noise(path) == pytest.approx(0.3, rel=0.1)


def _oscillating(period_min, noise, seed):
    rng = np.random.default_rng(seed)
    x = oscillating_path(FRAMES, SPEED, period_min * 60 / FRAME, 0.5) + rng.normal(
        0.0, noise, FRAMES
    )
    return analyse_track(MINUTES, x * PIXEL, "position").oscillation


@pytest.mark.parametrize("period", [0.3, 0.5, 1.0, 4 / 3, 2.0, 7 / 3, 10 / 3])
def test_the_ridge_and_the_periodogram_find_the_period_through_blue_noise(period):
    """A 50 % oscillation of the rate under 0.5 px of noise, 20 min: both periods within
    10 % in each of 4 records (the ridge read 0.168 min for 2 min before: the blue noise of
    differenced positions)."""
    for seed in range(4):
        found = _oscillating(period, 0.5, seed)
        assert found.oscillating, (seed, found.reason)
        assert found.period == pytest.approx(period, rel=0.1)
        assert found.periodogram_period == pytest.approx(period, rel=0.1)


def test_a_period_of_a_third_of_the_record_is_found():
    """20/3 min in a 20 min record: without noise both periods within 10 %; under 0.25 px
    of noise in at least 6 of 8 records (measured: 7 of 8; with 0.1 px 7 of 8, with 0.5 px
    4 of 8: three cycles, most of their times in the cone of influence, and a record the
    test does not call oscillating reports no period)."""
    period = MINUTES[-1] / 3
    exact = _oscillating(period, 0.0, 0)  # (without noise: found, both within 10 %)
    assert exact.oscillating and exact.period == pytest.approx(period, rel=0.1)
    assert exact.periodogram_period == pytest.approx(period, rel=0.1)
    right = 0
    for seed in range(8):
        found = _oscillating(period, 0.25, seed)
        right += bool(
            found.oscillating
            and found.period == pytest.approx(period, rel=0.1)
            and found.periodogram_period == pytest.approx(period, rel=0.1)
        )
    assert right >= 6


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_steady_noisy_track_has_no_period(seed):
    rng = np.random.default_rng(seed)
    x = SPEED * np.arange(FRAMES) + rng.normal(0.0, 0.5, FRAMES)
    found = analyse_track(MINUTES, x * PIXEL, "position").oscillation
    assert not found.oscillating
    assert found.period is None and found.periodogram_period is None and found.amplitude is None
    assert "below the 99% level" in found.reason


def test_a_rate_flat_to_round_off_does_not_oscillate():
    """A constant rate: round-off (1e-14 µm/min) is no oscillation (it passed the
    scale-free red-noise test before)."""
    rate = growth_rate(SPEED * np.arange(FRAMES), PIXEL, FRAME)
    found = analyse_track(MINUTES, rate.position, "position").oscillation
    assert not found.oscillating and found.period is None
    assert found.reason
