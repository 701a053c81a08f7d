"""Benchmark of a growth record's analysis: the public kymograph of Damineli et al. 2017.

Run as ``python benchmarks/growth.py``. It prints the time of reading the kymograph
(351 frames × 506 pixels, the text matrix), of its analysis (the tip of every frame, the
growth rate, the periodogram and the Morlet transform with its red-noise test) and of its
three figures, each the best of five, with the analysis as a ratio to one pass of a
Gaussian filter over the same record (a baseline measured in the same run); then the
analysis while two busy processes run, as a ratio to the idle time. Goal (issue 30):
the analysis of one 351 × 506 kymograph in ≤ 1 s.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np
from load import busy
from scipy import ndimage

from pollenpde.physics.growth import Kymograph, analyse_growth
from pollenpde.presentation.growth_figures import save_growth_figures
from pollenpde.runs.public_data import RecordUnavailable, public_record
from pollenpde.runs.records import KymographRecord


def best(work, repeats: int = 5) -> float:
    """The shortest of `repeats` runs of `work()`, s."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    try:
        path = public_record("kymograph-190815-A")  # (../shared/data, or fetched)
    except RecordUnavailable as err:
        print(f"skipped: the public kymograph is not available ({err})")
        return
    record = KymographRecord.read(path)
    kymograph = Kymograph(record.array, 0.216, 4.0, source=record.source)
    analysis = analyse_growth(kymograph)
    reading = best(lambda: KymographRecord.read(path))
    analysing = best(lambda: analyse_growth(kymograph))
    baseline = best(lambda: ndimage.gaussian_filter(kymograph.intensity, 1.5))
    with tempfile.TemporaryDirectory() as folder:
        drawing = best(lambda: save_growth_figures(Path(folder), analysis), repeats=2)
    print(f"{'what':>34} {'time (s)':>9} {'/ baseline':>11}")
    print(f"{'read the kymograph (text)':>34} {reading:9.3f}")
    print(f"{'analyse it (goal ≤ 1 s)':>34} {analysing:9.3f} {analysing / baseline:11.1f}")
    print(f"{'a Gaussian filter (baseline)':>34} {baseline:9.4f} {1.0:11.1f}")
    print(f"{'its three figures':>34} {drawing:9.3f}")
    load = [busy(60.0) for _ in range(2)]
    try:
        loaded = best(lambda: analyse_growth(kymograph))
    finally:
        for process in load:
            process.terminate()
    print(f"under load (2 busy processes): the analysis {loaded:.3f} s, "
          f"{loaded / analysing:.2f} × idle")  # fmt: skip
    found = analysis.oscillation
    print(f"mean growth rate {analysis.rate.mean:.4f} µm/min (CHUKNORRIS 3.23), periodogram "
          f"period {found.periodogram_period:.4f} min (0.75), ridge {found.period:.4f} min; "
          f"{int(np.sum(analysis.track.dropped))} dropped frames")  # fmt: skip


if __name__ == "__main__":
    main()
