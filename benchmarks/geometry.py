"""Benchmark of the geometry modules: wall-shape methods and the fringe front.

Run as ``python benchmarks/geometry.py``. Prints a table of wall-clock times
(best of several repeats) and the ratio to the shooting method measured in
the same run, so the numbers compare across noisy machines.
"""

import timeit

from pollenpde import fringe_front, solve_wall_shape


def best_of(func, repeat=5):
    """Best wall-clock time in s of one call of `func`."""
    return min(timeit.repeat(func, number=1, repeat=repeat))


def main():
    rows = []
    for points in (201, 801, 3201):
        base = best_of(lambda points=points: solve_wall_shape(num_points=points))
        rows.append((f"wall shape, shooting, {points} pts", base, 1.0))
        time = best_of(
            lambda points=points: solve_wall_shape(num_points=points, method="iteration")
        )
        rows.append((f"wall shape, iteration, {points} pts", time, time / base))
    base = best_of(lambda: fringe_front("linear", 5.65))
    rows.append(("fringe front, linear, 401 pts", base, 1.0))
    time = best_of(lambda: fringe_front("sigmoid", 5.65))
    rows.append(("fringe front, sigmoid, 401 pts", time, time / base))
    print(f"{'case':<40} {'time (ms)':>10} {'ratio':>8}")
    for name, time, ratio in rows:
        print(f"{name:<40} {1e3 * time:>10.2f} {ratio:>8.2f}")
    print(
        "ratio: wall rows against shooting at the same number of points, "
        "fringe rows against the linear profile"
    )


if __name__ == "__main__":
    main()
