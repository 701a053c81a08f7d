r"""The growth rate of a tip track, its stops and its oscillation.

**Growth rate.** v_g(t) = dx_t/dt in µm/min: raw, the difference of consecutive tip
positions (dropped frames bridged by linear interpolation of the track), and smoothed,
the slope of a least-squares line over W frames (a Savitzky–Golay fit of degree 1; at
the record's ends, the slope of its first or last W frames). The mean growth rate
is the mean of the raw rate, the net advance over the record's duration.

**Noise.** The localisation noise σ_x (µm) of the tip's position is measured from the
track itself: a path that is smooth over three frames has second differences of
variance 6σ_x², so σ_x = 1.4826 MAD(Δ²x)/√6. The smoothed rate then scatters by
σ_v(W) = (σ_x/Δt) √(12/(W(W² − 1))) (the least-squares slope over W frames); W is the
smallest odd number of frames from :data:`SMOOTHING_FRAMES` on at which
:data:`STOP_NOISE` σ_v(W) is at most half the mean rate (at most
:data:`WIDEST_WINDOW`, an eighth, of the record).

**Stops and retractions** are defined against the record's own growth: a stop is a
stretch of at least max(:data:`STOP_FRAMES`, W/2) frames (none shorter is resolved)
whose smoothed rate is within ±v_stop,
v_stop = max(:data:`STOP_FRACTION` v̄, :data:`STOP_NOISE` σ_v(W)), a retraction one
below −v_stop.

**Oscillation.** The raw rate less its slow trend (a Gaussian of :data:`TREND_PERIODS`
of the longest period sought), the trend of the frames outside its stops alone and the
stops' frames set to it (a stop is an event, found as one, not a cycle of a rhythm), is
analysed two ways:

- a periodogram of the whole record: its highest peak between :data:`SHORTEST_FRAMES`
  frames and a third of the record (:data:`LONGEST_FRACTION`);
- a continuous wavelet transform with a Morlet wavelet (ω₀ = 6, written here: an
  analytic Gaussian filter in the frequency domain, G(sω) = 2 exp(−(sω − ω₀)²/2) for
  ω > 0, so that a sinusoid of amplitude A has ∣W∣ = A at its period P = 2πs/ω₀).

Both are held against the null spectrum of a rate that does not oscillate: red noise of
the growth (AR(1), lag-1 autocorrelation α) plus the localisation noise's blue noise,
the difference of white positions, 2σ_r²(1 − cos ω) with σ_r = σ_x/Δt. Its red part's
variance and α come from the rate's own moments less the blue noise's (variance 2σ_r²,
lag-1 covariance −σ_r²), so that the blue noise is not read as a lack of memory. Its
wavelet power is E∣W∣²(s) = Σ_ω ∣G(sω)∣² S(ω)/N.

The dominant period is where the global wavelet spectrum (the power averaged over the
times outside the cone of influence, √2 s from either end) stands highest above the
null's: where the signal stands above the noise, not where the blue noise's power is
highest. The **ridge** is the period of the largest power over the null's at each time
where the dominant period is outside the cone, within :data:`RIDGE_OCTAVES` octaves of
it (near the ends, where only shorter periods are outside the cone, it would read
them). The record's period is the ridge's median, its amplitude the ridge's median ∣W∣.

The record **oscillates** if its global wavelet spectrum exceeds, at some period, the
null's level E∣W∣²(s) χ²_ν(p)/ν with ν = 2√(1 + (n/(2.32 s))²) degrees of freedom for n
times (Torrence & Compo 1998, eqs. 16 and 23), at p = 1 − (1 − :data:`SIGNIFICANCE`)/K
for the K = octaves/0.60 independent scales sought (their δj₀), so that a record of noise
alone passes at one of them with a chance of 1 − SIGNIFICANCE, not K times that; and if
the oscillation moves the tip by more than the position's noise averaged over its
cycles, A P/2π > max(σ_x/√(cycles), :data:`POSITION_FLOOR`): a rate that is flat to
round-off does not oscillate. A record that does not oscillate has no period (None), and
says why.

Units: min and µm/min.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage, signal, stats

#: Frames of the Savitzky–Golay fit of the smoothed growth rate (odd).
SMOOTHING_FRAMES = 7
#: A stop: the smoothed rate below this part of the mean rate ...
STOP_FRACTION = 0.1
#: ... or below this many times its noise σ_v(W) ...
STOP_NOISE = 3.0
#: ... for at least this many frames.
STOP_FRAMES = 3
#: The smoothed rate's window W widens with the noise up to this part of the record.
WIDEST_WINDOW = 1 / 8
#: The shortest period sought, in frames (two frames is the Nyquist period).
SHORTEST_FRAMES = 4
#: The longest period sought is the record's length over this.
LONGEST_FRACTION = 3
#: The width of the trend's Gaussian, in units of the longest period sought.
TREND_PERIODS = 1.0
#: The red-noise level that a global wavelet spectrum must exceed to oscillate.
SIGNIFICANCE = 0.99
#: Torrence & Compo's decorrelation factor of the Morlet wavelet (ω₀ = 6) in time ...
DECORRELATION = 2.32
#: ... and in scale, octaves (δj₀, their Table 2).
SCALE_DECORRELATION = 0.60
#: The Morlet wavelet's ω₀.
MORLET = 6.0
#: Scales of the wavelet transform per octave of period.
VOICES = 24
#: The ridge is sought within this many octaves of the dominant period.
RIDGE_OCTAVES = 1.0
#: The smallest displacement an oscillation may have, µm: a nanometre, far below what
#: a light microscope resolves, so that round-off is not an oscillation.
POSITION_FLOOR = 1e-3
#: The bytes of FFTs the wavelet transform holds at once.
FFT_BYTES = 2**26
#: The fewest frames an oscillation is sought in: sixteen of the shortest periods.
FEWEST_FRAMES = 16 * SHORTEST_FRAMES


@dataclass(frozen=True)
class GrowthRate:
    """The growth rate of a track (module docstring).

    Attributes:
        time: min, of each frame.
        position: µm, the tip's track with dropped frames bridged.
        raw: µm/min between consecutive frames (at the interval's middle), NaN where
            either end dropped out.
        smoothed: µm/min at each frame.
        mean, median, spread: of the raw rate, µm/min (spread: its standard deviation).
        stops: (start, end) in min of each stretch where the tube stopped.
        retractions: (start, end) in min of each stretch where the tip went back.
        noise: σ_x, the localisation noise of the tip's position, µm.
        window: W, the frames of the smoothed rate's fit.
        stop_rate: v_stop, the smoothed rate below which the tube stands, µm/min.
    """

    time: np.ndarray
    position: np.ndarray
    raw: np.ndarray
    smoothed: np.ndarray
    mean: float
    median: float
    spread: float
    stops: list
    retractions: list
    noise: float
    window: int
    stop_rate: float


def localisation_noise(position: np.ndarray) -> float:
    """σ_x of a track's positions (any length unit): 1.4826 MAD(Δ²x)/√6 (module
    docstring)."""
    second = np.diff(position, 2)
    return float(1.4826 * np.median(np.abs(second - np.median(second))) / np.sqrt(6))


def rate_noise(noise: float, dt: float, window: int) -> float:
    """σ_v(W) = (σ_x/Δt) √(12/(W(W² − 1))): the scatter of a slope fitted over `window`
    frames `dt` apart to positions of noise `noise`."""
    return noise / dt * np.sqrt(12.0 / (window * (window**2 - 1)))


def smoothing_window(noise: float, dt: float, mean: float, frames: int) -> int:
    """W: the smallest odd number of frames from SMOOTHING_FRAMES on at which
    STOP_NOISE σ_v(W) ≤ v̄/2, at most :data:`WIDEST_WINDOW` of the record (module
    docstring)."""
    widest = max(SMOOTHING_FRAMES, int(WIDEST_WINDOW * frames) | 1)
    window = SMOOTHING_FRAMES
    while window < widest and STOP_NOISE * rate_noise(noise, dt, window) > 0.5 * mean:
        window += 2
    return min(window, frames - (1 - frames % 2))


def growth_rate(position_px: np.ndarray, pixel_size: float, frame_interval: float) -> GrowthRate:
    """The growth rate of a tip track (pixels, NaN for dropped frames) in µm/min."""
    frames = len(position_px)
    dt = frame_interval / 60.0  # min
    time = np.arange(frames) * dt
    valid = np.isfinite(position_px)
    position = np.interp(time, time[valid], position_px[valid]) * pixel_size
    raw = np.diff(position) / dt
    raw[~(valid[1:] & valid[:-1])] = np.nan
    rates = np.diff(position) / dt  # (bridged: the net advance over the record)
    mean = float(rates.mean())
    noise = localisation_noise(position)
    window = smoothing_window(noise, dt, mean, frames)
    smoothed = signal.savgol_filter(position, window, 1, deriv=1, delta=dt)
    stop_rate = max(STOP_FRACTION * mean, STOP_NOISE * rate_noise(noise, dt, window))
    return GrowthRate(
        time=time, position=position, raw=raw, smoothed=smoothed, mean=mean,
        median=float(np.nanmedian(raw)), spread=float(np.nanstd(raw)),
        stops=_runs(time, np.abs(smoothed) < stop_rate, window),
        retractions=_runs(time, smoothed < -stop_rate, window),
        noise=noise, window=int(window), stop_rate=float(stop_rate),
    )  # fmt: skip


def in_runs(time: np.ndarray, runs: list) -> np.ndarray:
    """Which of the times `time` (min) lie in one of the (start, end) `runs`."""
    inside = np.zeros(len(time), dtype=bool)
    for start, end in runs:
        inside |= (time >= start) & (time <= end)
    return inside


def _runs(time, slow, window: int) -> list:
    """(start, end) in min of each run of at least max(STOP_FRAMES, W/2) frames where
    `slow` holds, runs closer than that joined (noise about the threshold)."""
    shortest = max(STOP_FRAMES, (window + 1) // 2)
    slow = np.concatenate([[False], slow, [False]])
    edges = np.flatnonzero(np.diff(slow.astype(int)))
    runs: list[list[int]] = []
    for start, end in zip(edges[::2], edges[1::2], strict=True):
        if runs and start - runs[-1][1] < shortest:
            runs[-1][1] = end
        else:
            runs.append([start, end])
    return [(float(time[a]), float(time[b - 1])) for a, b in runs if b - a >= shortest]


@dataclass(frozen=True)
class Oscillation:
    """The oscillation of a growth rate (module docstring).

    Attributes:
        periods: min, the wavelet's periods.
        power: ∣W∣² (µm/min)², shape (periods, times).
        cone: Whether each (period, time) lies inside the cone of influence (unreliable).
        ridge_period, ridge_amplitude: Along the ridge, per time (NaN in the cone), min
            and µm/min.
        period: The ridge's median period, min (None: it does not oscillate).
        amplitude: The ridge's median amplitude, µm/min (None: it does not oscillate).
        periodogram_period: The periodogram's peak period, min (None: it does not
            oscillate).
        significance: The largest ratio of the global wavelet spectrum to the null
            spectrum's :data:`SIGNIFICANCE` level.
        oscillating: Whether it oscillates (module docstring).
        reason: Why it does not (empty if it does).
    """

    periods: np.ndarray
    power: np.ndarray
    cone: np.ndarray
    ridge_period: np.ndarray
    ridge_amplitude: np.ndarray
    period: float | None
    amplitude: float | None
    periodogram_period: float | None
    significance: float
    oscillating: bool
    reason: str = ""


def detrended(rate: np.ndarray, longest: float, growing: np.ndarray | None = None) -> np.ndarray:
    """The rate less its trend, a Gaussian of TREND_PERIODS × `longest` frames; with the
    mask `growing`, the trend of those frames alone (a normalised convolution) and the
    others set to it (0)."""
    width = TREND_PERIODS * longest
    if growing is None or growing.all():
        return rate - ndimage.gaussian_filter1d(rate, width, mode="nearest")
    weight = growing.astype(float)
    trend = ndimage.gaussian_filter1d(rate * weight, width, mode="nearest") / np.maximum(
        ndimage.gaussian_filter1d(weight, width, mode="nearest"), 1e-12
    )
    return np.where(growing, rate - trend, 0.0)


def oscillation(
    rate: np.ndarray, frame_interval: float, noise: float = 0.0, stopped: np.ndarray | None = None
) -> Oscillation:
    """The oscillation of the growth rate `rate` between frames (µm/min, one per frame)
    sampled every `frame_interval` s, whose positions have the localisation noise `noise`
    (σ_x, µm), with the frames `stopped` (a mask; None: none) in stops (module docstring).

    Raises:
        ValueError: for fewer than :data:`FEWEST_FRAMES` frames.
    """
    frames = len(rate)
    if frames < FEWEST_FRAMES:
        raise ValueError(
            f"an oscillation needs at least {FEWEST_FRAMES} frames, the record has {frames}"
        )
    dt = frame_interval / 60.0
    longest = frames / LONGEST_FRACTION  # frames
    growing = ~stopped if stopped is not None and not stopped.all() else np.ones(frames, bool)
    series = detrended(rate, longest, growing)
    periods, transform = morlet_transform(series, SHORTEST_FRAMES, longest)
    power = np.abs(transform) ** 2
    null = NullSpectrum.fit(series, noise / dt, growing)
    expected = null.power(periods, frames)
    t = np.arange(frames)
    scales = MORLET * periods / (2 * np.pi)
    cone = np.sqrt(2) * scales[:, None] > np.minimum(t, frames - 1 - t)[None, :]
    ratio = _global_ratio(periods, power, cone, expected)
    significance = float(ratio.max())
    dominant = int(np.argmax(ratio))
    near = np.abs(np.log2(periods / periods[dominant])) <= RIDGE_OCTAVES
    best = np.argmax(np.where(cone | ~near[:, None], -np.inf, power / expected[:, None]), axis=0)
    inside = ~cone[dominant] & ~cone[best, t] & near[best]
    ridge_period = np.where(inside, periods[best], np.nan) * dt
    ridge_amplitude = np.where(inside, np.abs(transform[best, t]), np.nan)
    period, amplitude = float(np.nanmedian(ridge_period)), float(np.nanmedian(ridge_amplitude))
    reason = _no_oscillation(significance, period, amplitude, noise, frames * dt)
    frequency, spectrum = signal.periodogram(series, fs=1.0)
    band = (frequency >= 1 / longest) & (frequency <= 1 / SHORTEST_FRAMES)
    above = spectrum[band] / null.density(2 * np.pi * frequency[band])
    peak = np.flatnonzero(band)[np.argmax(above)]
    found = not reason
    return Oscillation(
        periods=periods * dt, power=power, cone=cone, ridge_period=ridge_period,
        ridge_amplitude=ridge_amplitude, period=period if found else None,
        amplitude=amplitude if found else None,
        periodogram_period=float(dt / frequency[peak]) if found else None,
        significance=significance, oscillating=found, reason=reason,
    )  # fmt: skip


def _no_oscillation(significance, period, amplitude, noise, duration) -> str:
    """Why a record does not oscillate (module docstring), or "" if it does."""
    if not significance > 1:
        return (
            f"its wavelet spectrum stays below the {SIGNIFICANCE:.0%} level of a rate that "
            f"does not oscillate (largest ratio {significance:.3g})"
        )
    displacement = amplitude * period / (2 * np.pi)  # µm
    floor = max(noise / np.sqrt(duration / period), POSITION_FLOOR)
    if not displacement > floor:
        return (
            f"its oscillation moves the tip by {displacement:.3g} µm, not more than the "
            f"position's noise over its cycles ({floor:.3g} µm)"
        )
    return ""


@dataclass(frozen=True)
class NullSpectrum:
    """The spectrum of a rate that does not oscillate (module docstring): red AR(1)
    noise of variance `variance` and lag-1 autocorrelation `alpha`, plus the blue noise
    of positions whose noise gives the rate σ_r = `rate_noise` (µm/min)."""

    variance: float
    alpha: float
    rate_noise: float

    @classmethod
    def fit(cls, series: np.ndarray, rate_noise: float, used: np.ndarray) -> NullSpectrum:
        """The red part from the moments of `series` at the frames `used` less those of
        the blue noise (module docstring), at least two standard errors of the variance."""
        values = series[used]
        total = float(values.var())
        floor = 2 * total * np.sqrt(2 / max(len(values), 1))
        variance = max(total - 2 * rate_noise**2, floor)
        if variance <= 0:
            return cls(0.0, 0.0, rate_noise)
        pairs = used[1:] & used[:-1]
        centred = series - values.mean()
        lagged = float(np.mean(centred[:-1][pairs] * centred[1:][pairs])) if pairs.any() else 0.0
        alpha = float(np.clip((lagged + rate_noise**2) / variance, 0.0, 0.99))
        return cls(variance, alpha, rate_noise)

    def density(self, omega: np.ndarray) -> np.ndarray:
        """S(ω) at ω in rad per sample (its mean over ω is the variance)."""
        alpha = self.alpha
        red = self.variance * (1 - alpha**2) / (1 + alpha**2 - 2 * alpha * np.cos(omega))
        return red + 2 * self.rate_noise**2 * (1 - np.cos(omega)) + 1e-300

    def power(self, periods: np.ndarray, samples: int) -> np.ndarray:
        """E∣W∣²(s) at each period (in samples) of a record of `samples` samples, on the
        frequencies of its transform (:func:`morlet_transform`)."""
        omega = _frequencies(samples)
        density = self.density(omega)
        scales = MORLET * periods / (2 * np.pi)
        return np.concatenate([(_gain(scales[block], omega) ** 2 * density).mean(axis=1)
                               for block in _blocks(len(periods), len(omega))])  # fmt: skip


def _global_ratio(periods, power, cone, expected) -> np.ndarray:
    """The ratio of the global wavelet spectrum to the null spectrum's SIGNIFICANCE
    level at each period (module docstring; 0 where the cone covers every time)."""
    scales = MORLET * periods / (2 * np.pi)
    counts = (~cone).sum(axis=1)
    spectrum = np.where(~cone, power, 0.0).sum(axis=1) / np.maximum(counts, 1)
    dof = 2 * np.sqrt(1 + (counts / (DECORRELATION * scales)) ** 2)
    independent = max(1.0, math.log2(periods[-1] / periods[0]) / SCALE_DECORRELATION)
    level = stats.chi2.ppf(1 - (1 - SIGNIFICANCE) / independent, dof) / dof
    return np.where(counts > 0, spectrum / (expected * level), 0.0)


def _gain(scales: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """G(sω) = 2 exp(−(sω − ω₀)²/2) for ω > 0, else 0: the analytic Morlet filter."""
    return np.where(
        omega[None, :] > 0, 2 * np.exp(-0.5 * (scales[:, None] * omega[None, :] - MORLET) ** 2), 0
    )


def morlet_transform(series: np.ndarray, shortest: float, longest: float):
    """(periods in samples, W of shape (periods, samples)) of the Morlet transform of
    `series` from `shortest` to `longest` samples, :data:`VOICES` per octave (module
    docstring); the series is extended by its mirror images at both ends (so that a
    period near the record's length meets no step at its ends) and padded with zeros to
    a power of two."""
    n = len(series)
    centred = series - series.mean()
    omega = _frequencies(n)  # rad per sample
    spectrum = np.fft.fft(np.concatenate([centred[::-1], centred, centred[::-1]]), len(omega))
    octaves = math.log2(longest / shortest)
    periods = shortest * 2.0 ** (np.arange(int(octaves * VOICES) + 1) / VOICES)
    scales = MORLET * periods / (2 * np.pi)
    transform = np.empty((len(periods), n), dtype=complex)
    for block in _blocks(len(periods), len(omega)):
        gain = _gain(scales[block], omega)
        transform[block] = np.fft.ifft(spectrum[None, :] * gain, axis=1)[:, n : 2 * n]
    return periods, transform


def _frequencies(samples: int) -> np.ndarray:
    """ω (rad per sample) of the FFT of a series of `samples` extended by its mirror
    images (3 × `samples`) and padded with zeros to twice a power of two."""
    return 2 * np.pi * np.fft.fftfreq(2 ** (math.ceil(math.log2(3 * samples)) + 1))


def _blocks(count: int, size: int) -> list[slice]:
    """Slices of `count` scales, each few enough that their FFTs of `size` points hold at
    most :data:`FFT_BYTES` (a long record's memory)."""
    step = max(1, FFT_BYTES // (16 * size))
    return [slice(start, start + step) for start in range(0, count, step)]


def analysis_bytes(frames: int) -> float:
    """The bytes the oscillation of `frames` frames holds at once: the transform, its
    power, the cone and their masks (about 48 bytes a period and frame), and one chunk of
    FFTs."""
    octaves = math.log2(max(frames / LONGEST_FRACTION / SHORTEST_FRAMES, 1.0))
    return 48.0 * (octaves * VOICES + 1) * frames + 2 * FFT_BYTES
