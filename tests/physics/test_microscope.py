"""Tests of the microscope's record of the tip in time (pollenpde.physics.tip.microscope),
read by the growth pipeline as a lab's record."""

import numpy as np
import pytest
from scipy import integrate

from pollenpde.physics.growth import Kymograph, analyse_growth, growth_summary
from pollenpde.physics.tip.microscope import Microscope


def _analysed(times, rate):
    """The growth pipeline's numbers of the record of a run with v_g = `rate` (µm/s)."""
    scope = Microscope()
    advance = integrate.cumulative_simpson(rate, x=times, initial=0.0)
    image = scope.kymograph(times, advance, rate)
    analysis = analyse_growth(Kymograph(image, scope.pixel_size, scope.frame_interval))
    return image, growth_summary(analysis)[0]


@pytest.mark.parametrize(
    "period, amplitude, mean, interval",
    [(400.0, 0.3, 4.17, 20.0), (600.0, 0.1, 1.26, 50.0)],
)  # fmt: skip
def test_the_record_of_a_pulsing_run_gives_back_its_period_and_mean_rate(
    period, amplitude, mean, interval
):
    """v_g = v̄ (1 + A sin 2πt/T) recorded every `interval` s for 6000 s: the pipeline finds
    T and v̄ to 2 % (measured: 394.8 s of 400, 608.9 s of 600; v̄ to 0.1 %) from 4-s frames
    of 0.216-µm pixels, the tube blurred by σ = 1.5 px, at a signal-to-noise of 10."""
    times = np.arange(0.0, 6000.0 + 1e-9, interval)
    rate = mean / 60 * (1 + amplitude * np.sin(2 * np.pi * times / period))
    image, numbers = _analysed(times, rate)
    assert image.shape[0] == 6000 / 4 + 1
    assert numbers["oscillating"]
    assert 60 * numbers["period_min"] == pytest.approx(period, rel=0.02)
    assert numbers["mean_growth_rate_per_min"] == pytest.approx(mean, rel=0.02)
    assert numbers["amplitude_per_min"] == pytest.approx(amplitude * mean, rel=0.05)


def test_the_pole_path_interpolates_the_runs_advance():
    """Between records 50 s apart, the frames' pole positions follow z_p = v̄t + (AT/2π)
    (1 − cos 2πt/T) to 2e-3 µm, a hundredth of a pixel (a cubic Hermite spline of z_p
    and v_g at the records; measured 1.2e-3 µm)."""
    times = np.arange(0.0, 3000.0 + 1e-9, 50.0)
    mean, amplitude, period = 4.17 / 60, 0.3, 400.0
    omega = 2 * np.pi / period
    exact = lambda t: mean * (t + amplitude * (1 - np.cos(omega * t)) / omega)  # noqa: E731
    rate = mean * (1 + amplitude * np.sin(omega * times))
    frames, path = Microscope().pole_path(times, exact(times), rate)
    np.testing.assert_allclose(frames, np.arange(0.0, 3000.0 + 1e-9, 4.0))
    np.testing.assert_allclose(path, exact(frames), rtol=0, atol=2e-3)


def test_a_bad_microscope_or_too_short_a_run_is_refused():
    with pytest.raises(ValueError, match="pixel_size must be"):
        Microscope(pixel_size=0.0)
    with pytest.raises(ValueError, match="at least 4 of the run's records"):
        Microscope().kymograph([0.0, 50.0, 100.0], [0.0, 1.0, 2.0], [0.02, 0.02, 0.02])
