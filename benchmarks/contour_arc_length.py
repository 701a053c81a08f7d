"""Accuracy of the arc length S fitted to a measured outline, against noise.

Run as ``python benchmarks/contour_arc_length.py``. For round trips of
:func:`pollenpde.wall.synthetic_contour` (the linear, quadratic and sine
profiles; 50, 100 and 200 points; seeds 0–4, one outline without noise) it
prints, at each noise level, the error of S (median and 90th percentile),
the unresolved end of the dome as a fraction of S, how often the error is
within it, and how often :func:`~pollenpde.wall.shape_from_contour` warned.
The table in docs/model.md ("Scatter and the unresolved end of the dome") is
its output. It takes about 90 s.
"""

from __future__ import annotations

import warnings

import numpy as np

from pollenpde.wall import UnresolvedEquatorWarning, shape_from_contour, synthetic_contour

NOISES = (0.0, 0.001, 0.003, 0.01, 0.03)  # of the radius a
PROFILES = ("linear", "quadratic", "sine")
POINTS = (50, 100, 200)
SEEDS = 5


def round_trips(noise: float) -> tuple[np.ndarray, np.ndarray, int]:
    """(|S/S_true − 1|, unresolved/S, warnings) over the outlines at one noise level."""
    errors, unresolved, warned = [], [], 0
    for nu in PROFILES:
        for num_points in POINTS:
            for seed in range(SEEDS if noise else 1):
                rng = np.random.default_rng(seed)
                r, z, true = synthetic_contour(nu, num_points=num_points, noise=noise, rng=rng)
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always", UnresolvedEquatorWarning)
                    shape = shape_from_contour(r, z)
                warned += any(issubclass(w.category, UnresolvedEquatorWarning) for w in caught)
                errors.append(abs(shape.arc_length / true.arc_length - 1))
                unresolved.append(shape.outline.unresolved / shape.arc_length)
    return np.array(errors), np.array(unresolved), warned


def main() -> None:
    print("| noise (of a) | outlines | S error, median / 90th pct. "
          "| unresolved / S, median (range) | error ≤ unresolved | warned |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for noise in NOISES:
        errors, unresolved, warned = round_trips(noise)
        n = len(errors)
        print(
            f"| {100 * noise:g} % | {n} | {100 * np.median(errors):.2f} / "
            f"{100 * np.percentile(errors, 90):.2f} % | {100 * np.median(unresolved):.1f} % "
            f"({100 * unresolved.min():.1f}–{100 * unresolved.max():.1f}) | "
            f"{int(np.sum(errors <= unresolved))} of {n} | {warned} of {n} |"
        )


if __name__ == "__main__":
    main()
