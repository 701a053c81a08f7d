"""Accuracy of the arc length S fitted to a measured outline, against noise.

Run as ``python benchmarks/contour_arc_length.py [seeds]``. For round trips of
:func:`pollenpde.physics.wall.synthetic_contour` (the linear, quadratic and sine
profiles; 50, 100 and 200 points; ``seeds`` noisy outlines each, default 5,
and one without noise) it prints, at each noise level, the error of S
(median, 90th percentile and largest) of :func:`~pollenpde.physics.wall.shape_from_contour`
and, as the baseline of the same outlines, of the spline's w/κs extrapolation
that starts its fit; the unresolved end of the dome as a fraction of S; how
often the error is within it; and how often it warned. The table in
docs/model.md ("Scatter and the unresolved end of the dome") is its output
with 20 seeds (about 4 times as long as the default 5).
"""

from __future__ import annotations

import sys
import warnings

import numpy as np

from pollenpde import shape_from_contour, synthetic_contour
from pollenpde.physics.wall.equator import equator_guess
from pollenpde.physics.wall.outline import UnresolvedEquatorWarning

NOISES = (0.0, 0.001, 0.003, 0.01, 0.03)  # of the radius a
PROFILES = ("linear", "quadratic", "sine")
POINTS = (50, 100, 200)


def round_trips(noise: float, seeds: int) -> dict:
    """|S/S_true − 1| of the fit and of the extrapolation, unresolved/S and warnings."""
    rows = {"fit": [], "extrapolation": [], "unresolved": [], "warned": 0}
    for nu in PROFILES:
        for num_points in POINTS:
            for seed in range(seeds if noise else 1):
                rng = np.random.default_rng(seed)
                r, z, true = synthetic_contour(nu, num_points=num_points, noise=noise, rng=rng)
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always", UnresolvedEquatorWarning)
                    shape = shape_from_contour(r, z)
                outline = shape.outline
                guess = equator_guess(outline.s, outline.phi, outline.kappa_s)
                rows["warned"] += any(w.category is UnresolvedEquatorWarning for w in caught)
                rows["fit"].append(abs(shape.arc_length / true.arc_length - 1))
                rows["extrapolation"].append(abs(guess / true.arc_length - 1))
                rows["unresolved"].append(outline.unresolved / shape.arc_length)
    return {key: np.array(value) for key, value in rows.items()}


def percent(errors: np.ndarray) -> str:
    """Median / 90th percentile / largest, in %."""
    return "{:.2f} / {:.2f} / {:.2f} %".format(*(100 * np.percentile(errors, (50, 90, 100))))


def main(seeds: int = 5) -> None:
    print("| noise (of a) | outlines | S error of the fit, median / 90th pct. / max "
          "| of the w/κs extrapolation | unresolved / S, median | error ≤ unresolved "
          "| warned |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for noise in NOISES:
        rows = round_trips(noise, seeds)
        n = len(rows["fit"])
        print(
            f"| {100 * noise:g} % | {n} | {percent(rows['fit'])} | "
            f"{percent(rows['extrapolation'])} | {100 * np.median(rows['unresolved']):.1f} % | "
            f"{int(np.sum(rows['fit'] <= rows['unresolved']))} of {n} | "
            f"{int(rows['warned'])} of {n} |",
            flush=True,
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
