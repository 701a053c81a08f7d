"""Benchmark of the tip in time (part 8): its steady state, its spectrum and its evolution.

Run as ``python benchmarks/dynamics.py [--quick]``. Prints a table of wall-clock times and
their ratio to part 6's steady tip (``solve_tip`` at 0.4 µm) measured in the same run, so
the numbers compare across noisy machines; the last two rows repeat the spectrum and the
pulsing tip while two other processes keep the cores busy. ``--quick`` runs 100 nodes,
one a/v_g, one cycle of the pulsing tip and one of the re-solved transport on 40 nodes
(the CI's check that it runs); the full mode runs the issue's 200 nodes, 10 a/v_g and 10
cycles (the fresh tip whose calcium sets the exocytosis, χ = 9, τ_C = 2 s: T ≈ 200 s,
on 100 nodes, recorded every 10 s, with the default rings' finite volumes on the graded
grid; again with the balances differenced on the even grid, and remeshed at a coarsening
of 0.5 %), and as long a run of the
default tip on 100 nodes with its transport re-solved on the dome at every record.
"""

import argparse
import time

from load import busy

from pollenpde import TipInTime, VesicleParameters, WallParameters, solve_in_time, solve_tip
from pollenpde.physics.tip import TipParameters
from pollenpde.physics.tip.dome_transport import DomeTransport
from pollenpde.physics.tip.dynamics import WallLaw
from pollenpde.physics.tip.dynamics_parameters import DynamicsParameters
from pollenpde.physics.tip.growing import grow_tip, growing_summary, steady_tip_in_time

#: The pulsing tip: the fresh law on the apex zone, calcium setting the exocytosis.
PULSING_TIP = TipParameters(extensibility_law="fresh", fusion_zone="apex", fusion_width=2.0)
#: Its period (s), measured on the even grid with the balances differenced
#: (tests/physics/test_tip_dynamics.py; 201.5 s on the default rings, docs/model.md part 8).
PULSING_PERIOD = 196.5
#: A remeshing tolerance far below what the runs need, so that the pulsing tip remeshes
#: often: what each remesh (a new integrator and compiled rates) costs.
REMESHED = 0.005


def timed(function):
    """(seconds, result) of one call of `function`."""
    start = time.perf_counter()
    result = function()
    return time.perf_counter() - start, result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="100 nodes, one a/v_g")
    quick = parser.parse_args().quick
    nodes, spans = (100, 1) if quick else (200, 10)
    base, solution = timed(
        lambda: solve_tip(WallParameters(), VesicleParameters(spacing=0.4), TipParameters())
    )
    shape = solution.mechanics
    tip = TipInTime(WallLaw.of(shape), solution.delivery.deposition,
                    solution.delivery.wall_end, nodes)  # fmt: skip
    start = tip.state_of(shape)
    rows = [("part 6's steady tip (the baseline)", base, None)]
    seconds, (state, steady) = timed(lambda: tip.steady_state(start))
    rows.append((f"the discrete steady state, {nodes} nodes", seconds, None))
    seconds, leading = timed(lambda: steady.leading_eigenvalue(state))
    rows.append((f"the spectrum, {nodes} nodes", seconds, f"λ₁ = {leading.real:.4g} 1/s"))
    end = spans * shape.radius / shape.growth_rate
    seconds, (_, record) = timed(lambda: solve_in_time(steady, start, end, end / 10))
    rows.append((f"{spans} a/v_g in time ({end:.0f} s), steady profile", seconds,
                 f"v_g {60 * record.growth_rate[-1]:.4f} µm/min"))  # fmt: skip
    rows.append(_pulsing(1 if quick else 10))
    rows.append(_pulsing(1 if quick else 10, balances="differenced", pole_spacing=1.0))
    rows.append(_pulsing(1 if quick else 10, remesh_tolerance=REMESHED))
    rows.append(_re_solved(1, 40) if quick else _re_solved(10, 100))
    load = [busy(60) for _ in range(2)]
    try:
        seconds, _ = timed(lambda: steady.leading_eigenvalue(state))
        rows.append((f"the spectrum, {nodes} nodes, two busy processes", seconds, None))
        name, seconds, result = _pulsing(1 if quick else 10)
        rows.append((f"{name}, two busy processes", seconds, result))
    finally:
        for process in load:
            process.terminate()
    width = max(len(name) for name, *_ in rows)
    print(f"{'case':<{width}} {'time (s)':>9} {'ratio':>7}  result")
    for name, seconds, result in rows:
        print(f"{name:<{width}} {seconds:>9.2f} {seconds / base:>7.2f}  {result or ''}")
    print("ratio: against part 6's steady tip in the same run")


def _pulsing(cycles: int, **grid):
    """The row of `cycles` periods of the pulsing tip in time (its steady tip not timed),
    on the default grid and balances or on `grid`'s (pole_spacing, balances)."""
    solution = solve_tip(WallParameters(), VesicleParameters(spacing=0.4), PULSING_TIP)
    dynamics = DynamicsParameters(
        nodes=100, t_end=cycles * PULSING_PERIOD, interval=10.0, regulator="calcium-exocytosis",
        gain=9.0, relaxation_time=2.0, perturbation="calcium-step", perturbation_size=0.05,
        **grid,
    )  # fmt: skip
    setting = steady_tip_in_time(solution, dynamics)
    seconds, run = timed(lambda: grow_tip(setting, dynamics))
    values, _ = growing_summary(run, dynamics)
    name = f"{cycles} cycle{'s' if cycles > 1 else ''} of the pulsing tip, steady profile"
    if "balances" in grid:
        name += f", {dynamics.balances}, ε = {dynamics.pole_spacing:g}"
    if "remesh_tolerance" in grid:
        name += f", remeshed at {dynamics.remesh_tolerance:g} ({values['remeshes']} times)"
    return name, seconds, (f"{values['outcome']}, v̄ {values['mean_growth_rate_per_min']:.3f} "
                           f"µm/min, budget {values['wall_budget_error']:.1e}")  # fmt: skip


def _re_solved(cycles: int, nodes: int):
    """The row of `cycles` periods of the pulsing tip's time (196.5 s each) of the default tip
    on `nodes` with its transport re-solved on the dome at every 10-s record (its steady
    tip and spectrum, 3 `nodes` transport solves, not timed). The pulsing tip itself does
    not pulse so: it arrests (docs/model.md, part 8)."""
    wall, vesicles, tip = WallParameters(), VesicleParameters(spacing=0.4), TipParameters()
    solution = solve_tip(wall, vesicles, tip)
    dynamics = DynamicsParameters(nodes=nodes, t_end=cycles * PULSING_PERIOD, interval=10.0,
                                  deposition="transport")  # fmt: skip
    transport = DomeTransport(wall, vesicles, tip, solution)
    setting = steady_tip_in_time(solution, dynamics, transport)
    seconds, run = timed(lambda: grow_tip(setting, dynamics))
    name = f"{cycles * PULSING_PERIOD:.0f} s, {nodes} nodes, transport re-solved"
    return name, seconds, f"{run.outcome}, {len(run.record.times)} transport solves"


if __name__ == "__main__":
    main()
