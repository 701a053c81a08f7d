"""Benchmark of the computed streaming (part 7): one calibrated flow solve.

Run as ``python benchmarks/flow.py [--quick]``. For the 2-D section and the 3-D tube at mesh sizes
0.8, 0.6, 0.4 (the default) and 0.3 µm it prints the triangles, the time of one flow
(mesh, assembly and factorisation, the driven and the wall-driven solve, the stream
function, the calibration: the best of three), its ratio to the prescribed field's
vesicle model built in the same run (the baseline: what ``flow = "prescribed"`` costs),
and the corridor width and f₀/μ, so that the table also shows the mesh convergence.
Then the time to build the vesicle model on the computed flow (the flow, and its face
fluxes on the 0.2 µm grid), and a row under load: the default 3-D flow while two busy
processes run, as a ratio to its idle time measured in the same run. Goal (issue 31):
one flow at the default resolution ≤ 2 s on 2 cores.

Then part 9 (issue 39): the steady state of bound and free cargo against the single
population's on the same computed flow (goal ≤ 2×), in both geometries; and, unless
``--quick``, ``pollenpde reproduce --flow computed`` (with and without ``--binding
actin``) against ``pollenpde reproduce``, each a fresh process into its own folder
(goal ≤ 1.6×). Every model here is built with the process's shared flows cleared, so
that each times its own flow. ``--quick`` (the CI's check that it runs) times each case
once, at 0.8 and 0.4 µm only.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time

from load import busy

from pollenpde import VesicleParameters
from pollenpde.physics.vesicles import build, computed_flow, tube_geometry
from pollenpde.physics.wall import solve_wall_shape

SIZES = (0.8, 0.6, 0.4, 0.3)


def best_of(count: int, work) -> tuple[float, object]:
    """(the shortest of `count` timings of work(), its last result)."""
    times, result = [], None
    for _ in range(count):
        start = time.perf_counter()
        result = work()
        times.append(time.perf_counter() - start)
    return min(times), result


def build_vesicle_model(params, **kwargs):
    """The vesicle model with its own flow: the process's shared flows cleared first."""
    build._FLOWS.clear()
    build._PARTS.clear()
    return build.build_vesicle_model(params, **kwargs)


def cargo_rows(wall, repeats: int) -> None:
    """The bound and free cargo's steady state against the single population's, on the
    same computed flow (the default grid)."""
    for geometry in ("cartesian", "axisymmetric"):
        times = {}
        for binding in ("none", "actin"):
            params = VesicleParameters(geometry=geometry, flow="computed", binding=binding)
            model = build_vesicle_model(params, wall=wall)
            times[binding], _ = best_of(repeats, model.steady_state)
        print(f"{geometry:<13} steady state, one population {times['none']:.3f} s, bound and "
              f"free {times['actin']:.3f} s ({times['actin'] / times['none']:.2f} ×)")  # fmt: skip


def reproduce_rows() -> None:
    """``pollenpde reproduce`` with the prescribed field, then on the computed flow (with
    and without binding), each a fresh process (figures and tip included)."""
    cases = {"prescribed": [], "computed": ["--flow", "computed"],
             "computed, bound and free": ["--flow", "computed", "--binding", "actin"]}  # fmt: skip
    times = {}
    with tempfile.TemporaryDirectory() as folder:
        for name, options in cases.items():
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "pollenpde", "reproduce", *options, "--out",
                            f"{folder}/{len(times)}"], check=True, capture_output=True)  # fmt: skip
            times[name] = time.perf_counter() - start
    base = times["prescribed"]
    for name, elapsed in times.items():
        print(f"reproduce, {name:<26}{elapsed:>8.1f} s ({elapsed / base:.2f} × prescribed)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="once each, at 0.8 and 0.4 µm")
    quick = parser.parse_args().quick
    sizes, repeats = ((0.8, 0.4), 1) if quick else (SIZES, 3)
    wall = solve_wall_shape()
    print(f"{'geometry':<13}{'h (µm)':>7}{'triangles':>10}{'flow (s)':>10}{'× base':>8}"
          f"{'corridor (µm)':>15}{'f₀/μ (1/µm s)':>15}")  # fmt: skip
    idle = {}
    for geometry in ("cartesian", "axisymmetric"):
        baseline, _ = best_of(repeats, lambda g=geometry: build_vesicle_model(
            VesicleParameters(geometry=g), wall=wall))  # fmt: skip
        for size in sizes:
            params = VesicleParameters(flow="computed", geometry=geometry, mesh_size=size)
            tube, theta = tube_geometry(wall, params)
            elapsed, flow = best_of(
                repeats, lambda p=params, t=tube, th=theta: computed_flow(p, t, th)
            )
            idle[(geometry, size)] = elapsed
            print(f"{geometry:<13}{size:>7.2f}{flow.summary()[0]['flow_elements']:>10d}"
                  f"{elapsed:>10.3f}{elapsed / baseline:>8.1f}{flow.corridor_width():>15.5f}"
                  f"{flow.force_per_viscosity:>15.6f}")  # fmt: skip
        print(f"{geometry:<13} baseline (prescribed vesicle model): {baseline:.3f} s")
        model_time, _ = best_of(repeats, lambda g=geometry: build_vesicle_model(
            VesicleParameters(geometry=g, flow="computed"), wall=wall))  # fmt: skip
        print(
            f"{geometry:<13} vesicle model on the computed flow: {model_time:.3f} s "
            f"({model_time / baseline:.1f} × base)"
        )
    params = VesicleParameters(flow="computed", geometry="axisymmetric")
    tube, theta = tube_geometry(wall, params)
    load = [busy(60.0) for _ in range(2)]
    try:
        loaded, _ = best_of(repeats, lambda: computed_flow(params, tube, theta))
    finally:
        for process in load:
            process.terminate()
    reference = idle[("axisymmetric", params.mesh_size)]
    print(
        f"under load (2 busy processes), 3-D at {params.mesh_size} µm: {loaded:.3f} s "
        f"({loaded / reference:.2f} × idle)"
    )
    cargo_rows(wall, repeats)
    if not quick:
        reproduce_rows()


if __name__ == "__main__":
    main()
