"""Benchmark of the self-consistent tip: the fixed point against one transport solve.

Run as ``python benchmarks/tip.py [--quick]``. For the default (dome) fusion zone at
the spacings 0.4, 0.2 and 0.1 µm (--quick: 0.4 and 0.2) it prints the time of the
fixed point, its transport solves, the time of one transport solve on the SI's dome
(the first step's work) and their ratio, for the default (Anderson acceleration,
memory 2, undamped: β = 1), plain Picard (memory 0, β = 1) and the damped forms of both
(β = ½, the default before issue 28), and the predicted growth rate and κ₀a, so that
the table also shows the convergence under refinement. Then a row under load: the
0.2 µm fixed point while two busy processes run, as a ratio to the idle time measured
in the same run. Goal (issue 18): ≤ 10 s and ≤ 15 transport solves at 0.2 µm. Last,
one shape of the wall's mechanics (part 6, ``shape_from_mechanics``, a Gaussian R under
the secretion law), the best of five after its kernels are loaded. Goal (issue 29):
≤ 50 ms.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from load import busy

from pollenpde import VesicleParameters, WallParameters, shape_from_mechanics
from pollenpde.physics.tip import TipParameters, deliver, solve_tip, tip_summary, tip_transport

#: (name, memory, mixing β) of the fixed-point methods compared.
METHODS = (
    ("Anderson", 2, 1.0), ("Picard", 0, 1.0), ("Anderson ½", 2, 0.5), ("Picard ½", 0, 0.5),
)  # fmt: skip


def fixed_point(spacing: float, memory: int = 2, mixing: float = 1.0):
    wall, vesicles = WallParameters(), VesicleParameters(spacing=spacing)
    tip = TipParameters(memory=memory, mixing=mixing, max_iterations=100)
    start = time.perf_counter()
    solution = solve_tip(wall, vesicles, tip)
    elapsed = time.perf_counter() - start
    values, _ = tip_summary(solution)
    return elapsed, solution.iterations, values


def one_solve(spacing: float) -> float:
    transport = tip_transport(VesicleParameters(spacing=spacing))
    shape = WallParameters().make_shape()
    start = time.perf_counter()
    deliver(shape, transport, TipParameters())
    return time.perf_counter() - start


def mechanical_shape() -> float:
    """Seconds of one Gaussian's shape_from_mechanics, the best of five (kernels loaded)."""

    def gaussian(s):
        return 1e-4 * np.exp(-0.5 * (np.asarray(s) / 2.0) ** 2)

    shape_from_mechanics(gaussian, arc_length=40.0)
    times = []
    for _ in range(5):
        start = time.perf_counter()
        shape_from_mechanics(gaussian, arc_length=40.0)
        times.append(time.perf_counter() - start)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="skip the 0.1 µm grid")
    args = parser.parse_args()
    spacings = (0.4, 0.2) if args.quick else (0.4, 0.2, 0.1)
    fixed_point(0.4)  # compile the kernels outside the timings
    print(f"{'spacing':>8} {'method':>10} {'time (s)':>9} {'solves':>7} {'1 solve (s)':>11} "
          f"{'ratio':>6} {'v_g (µm/min)':>13} {'κ₀a':>8} {'L/a':>8}")  # fmt: skip
    idle = {}
    for spacing in spacings:
        single = one_solve(spacing)
        for name, memory, mixing in METHODS:
            elapsed, solves, values = fixed_point(spacing, memory, mixing)
            idle[spacing, name] = elapsed
            print(f"{spacing:8.2f} {name:>10} {elapsed:9.2f} {solves:7d} {single:11.3f} "
                  f"{elapsed / single:6.1f} {values['growth_rate_per_min']:13.5f} "
                  f"{values['apex_curvature_times_radius']:8.5f} "
                  f"{values['dome_length_over_radius']:8.5f}")  # fmt: skip
    load = [busy(120.0) for _ in range(2)]
    try:
        loaded, solves, _ = fixed_point(0.2)
    finally:
        for process in load:
            process.terminate()
    print(
        f"under load (2 busy processes), 0.2 µm Anderson: {loaded:.2f} s, "
        f"{loaded / idle[0.2, 'Anderson']:.2f} × idle, {solves} solves"
    )
    print(f"one shape of the wall's mechanics (Gaussian R): {mechanical_shape() * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
