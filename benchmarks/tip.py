"""Benchmark of the self-consistent tip: the fixed point against one transport solve.

Run as ``python benchmarks/tip.py [--quick]``. For the default (dome) fusion zone at
the spacings 0.4, 0.2 and 0.1 µm (--quick: 0.4 and 0.2) it prints the time of the
fixed point, its transport solves, the time of one transport solve on the SI's dome
(the first step's work) and their ratio, with the predicted growth rate, κ₀a and a
dome length (L99/a under the mechanics, L/a under the orthogonal step), so that the
table also shows the convergence under refinement. The cases: the wall's mechanics
(the default: Anderson acceleration, memory 2, β = 1, the radius predicted; the radius
held, w_Φ solved; plain Picard) and part 5's orthogonal step (Anderson and Picard, each
undamped and damped β = ½, the default before issue 28). Then a row under load: the
0.2 µm default fixed point while two busy processes run, as a ratio to the idle time
measured in the same run. Goals: ≤ 15 s at 0.2 µm (issue 29; issue 18: ≤ 10 s and ≤ 15
solves for the orthogonal step). Last, one shape of the wall's mechanics (part 6,
``shape_from_mechanics``, a Gaussian R under the secretion law), the best of five after
its kernels are loaded. Goal (issue 29): ≤ 50 ms.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from load import busy

from pollenpde import VesicleParameters, WallParameters, shape_from_mechanics
from pollenpde.physics.tip import TipParameters, deliver, solve_tip, tip_summary, tip_transport

#: (name, [tip] keys) of the cases compared: the wall and the fixed-point method.
CASES = (
    ("mechanics", {}),
    ("mech held", {"radius_mode": "held"}),
    ("mech Picard", {"memory": 0}),
    ("orthogonal", {"shape_builder": "orthogonal"}),
    ("orth Picard", {"shape_builder": "orthogonal", "memory": 0}),
    ("orth ½", {"shape_builder": "orthogonal", "mixing": 0.5}),
    ("orth Pic ½", {"shape_builder": "orthogonal", "memory": 0, "mixing": 0.5}),
)


def fixed_point(spacing: float, **keys):
    wall, vesicles = WallParameters(), VesicleParameters(spacing=spacing)
    tip = TipParameters(max_iterations=100, **keys)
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
    header = (
        f"{'spacing':>8} {'case':>12} {'time (s)':>9} {'solves':>7} {'1 solve (s)':>11} "
        f"{'ratio':>6} {'a (µm)':>8} {'v_g (µm/min)':>13} {'κ₀a':>8} {'L99|L /a':>9}"
    )
    print(header)
    idle = {}
    for spacing in spacings:
        single = one_solve(spacing)
        for name, keys in CASES:
            elapsed, solves, values = fixed_point(spacing, **keys)
            idle[spacing, name] = elapsed
            length = values.get("length_99_over_radius", values["dome_length_over_radius"])
            print(f"{spacing:8.2f} {name:>12} {elapsed:9.2f} {solves:7d} {single:11.3f} "
                  f"{elapsed / single:6.1f} {values['radius']:8.4f} "
                  f"{values['growth_rate_per_min']:13.5f} "
                  f"{values['apex_curvature_times_radius']:8.5f} {length:9.5f}")  # fmt: skip
    load = [busy(120.0) for _ in range(2)]
    try:
        loaded, solves, _ = fixed_point(0.2)
    finally:
        for process in load:
            process.terminate()
    print(
        f"under load (2 busy processes), 0.2 µm, the default (mechanics): {loaded:.2f} s, "
        f"{loaded / idle[0.2, 'mechanics']:.2f} × idle, {solves} solves"
    )
    print(f"one shape of the wall's mechanics (Gaussian R): {mechanical_shape() * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
