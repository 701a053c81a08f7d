"""The ``pollenpde`` command: one subcommand per part of the model.

Each subcommand computes with the physics modules, writes its figures (PNG)
and a ``summary.json`` of its numbers into ``--out`` (default
``./pollenpde-output/<subcommand>/``) and prints a table of the key numbers
with their units.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from . import actin, fringe, wall


def _figure(path: Path, draw, *args, size=(5.5, 4.5), **kwargs):
    """Draw one figure with `draw(*args, ax=ax, **kwargs)` and save it as PNG."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=size, layout="constrained")
    draw(*args, ax=ax, **kwargs)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path.name


def write_summary(out: Path, values: dict, units: dict, figures: list[str]) -> Path:
    """Write ``summary.json`` with the values, their units and the figure files."""
    path = out / "summary.json"
    summary = dict(values, units=units, figures=figures)
    path.write_text(json.dumps(summary, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def print_table(title: str, values: dict, units: dict, file=None) -> None:
    """Print `values` as a two-column table with units."""
    file = sys.stdout if file is None else file
    rows = [(key, f"{value:.6g}" if isinstance(value, float) else str(value)) for key, value in values.items()]
    width = max(len(key) for key, _ in rows)
    print(title, file=file)
    for key, text in rows:
        print(f"  {key:<{width}}  {text:>14}  {units.get(key, '')}", file=file)


def run_wall(params: wall.WallParameters, out: Path) -> dict:
    """Solve the wall shape, check it, draw main Figs. 2A and 2B and summarise."""
    from . import plotting

    shape = wall.solve_wall_shape(
        params.nu, params.radius, method=params.method, num_points=params.num_points
    )
    other_method = "iteration" if params.method == "shooting" else "shooting"
    other = wall.solve_wall_shape(
        params.nu, params.radius, method=other_method, num_points=params.num_points
    )
    s_common = np.linspace(0, shape.arc_length, 201)
    method_difference = max(
        np.max(np.abs(np.interp(s_common, shape.s, a) - np.interp(s_common, other.s, b)))
        for a, b in ((shape.r, other.r), (shape.z, other.z))
    ) / shape.radius

    growth_rate = params.growth_rate / 60  # µm/s
    deposition = shape.deposition_rate(growth_rate, params.thickness)
    expected = 2 * math.pi * shape.radius * params.thickness * growth_rate
    mean_rate = wall.mean_fusion_rate()  # µm/min
    calibrated = shape.calibrated_deposition_rate(mean_rate / 60) * 60  # µm/min
    sigma_s, sigma_theta = shape.stresses(params.pressure, params.thickness)

    values = {
        "radius": shape.radius,
        "arc_length": shape.arc_length,
        "dome_length": shape.length,
        "dome_area": shape.dome_area,
        "dome_area_si": wall.APEX_AREA,
        "tip_curvature": float(shape.kappa_s[0]),
        "method": params.method,
        "solver_steps": shape.iterations,
        "method_difference": float(method_difference),
        "deposition_balance_error": abs(shape.integrate(deposition) / expected - 1),
        "mean_fusion_rate": mean_rate,
        "mean_fusion_rate_si": wall.SI_MEAN_FUSION_RATE,
        "peak_deposition_rate": float(calibrated.max()),
        "sigma_pole": float(sigma_s[0]),
        "sigma_theta_equator": float(sigma_theta[-1]),
        "laplace_stress": params.pressure * shape.radius / params.thickness,
    }
    units = {
        "radius": "µm", "arc_length": "µm", "dome_length": "µm", "dome_area": "µm²",
        "dome_area_si": "µm²", "tip_curvature": "1/µm",
        "method_difference": "max |Δr|, |Δz| between methods / a",
        "deposition_balance_error": "|∫R dA / (2π a τ v_g) − 1|",
        "mean_fusion_rate": "µm/min (N_V V_ves / S_A)", "mean_fusion_rate_si": "µm/min (printed)",
        "peak_deposition_rate": "µm/min", "sigma_pole": "MPa",
        "sigma_theta_equator": "MPa", "laplace_stress": "MPa (p a / τ)",
    }  # fmt: skip
    figures = [
        _figure(out / "wall_shape.png", plotting.plot_wall_shape, shape, calibrated),
        _figure(out / "wall_curvatures.png", plotting.plot_wall_curvatures, shape),
        _figure(
            out / "wall_stresses.png",
            plotting.plot_wall_stresses,
            shape,
            params.pressure,
            params.thickness,
        ),
        _figure(
            out / "wall_deposition.png", plotting.plot_deposition, shape, calibrated, mean_rate
        ),
    ]
    write_summary(out, values, units, figures)
    print_table("cell wall (part 1)", values, units)
    return values


def run_fringe(params: fringe.FringeParameters, out: Path) -> dict:
    """Compute the fringe front and its tail, draw main Fig. 2C and summarise."""
    from . import plotting

    def front(orientation):
        return fringe.fringe_front(
            orientation,
            params.length,
            speed_ratio=params.speed_ratio,
            capillary_length=params.capillary_length,
            num_points=params.num_points,
            sigmoid_width=params.sigmoid_width,
        )

    main = front(params.orientation)
    other_name = "sigmoid" if params.orientation == "linear" else "linear"
    other = front(other_name)
    tension = fringe.surface_tension(
        params.capillary_length, params.actin_concentration, params.temperature
    )
    values = {
        "length": main.length,
        "orientation": params.orientation,
        "depth": main.depth,
        "x_join": main.x_join,
        "tail_center": main.tail_center,
        f"depth_{other_name}": other.depth,
        "surface_tension": tension,
        "surface_tension_si": 4e-5,
    }
    units = {
        "length": "µm", "depth": "µm", "x_join": "µm", "tail_center": "µm",
        f"depth_{other_name}": "µm", "surface_tension": "J/m²",
        "surface_tension_si": "J/m² (order of magnitude)",
    }  # fmt: skip
    figures = [
        _figure(
            out / "fringe_front.png",
            plotting.plot_fringe_front,
            main,
            others=[(f"{other_name} Θ(x)", other)],
            size=(6, 5),
        )
    ]
    write_summary(out, values, units, figures)
    print_table("fringe front (part 3)", values, units)
    return values


def actin_report(params: actin.ActinParameters, history, storage, out: Path) -> dict:
    """Analyse a recorded actin run, draw SI Fig. 1 and write ``summary.json``.

    Used both after a run and by ``pollenpde replay``, so both give the same
    figures and numbers.
    """
    from . import plotting

    if len(history.times) != len(storage):
        raise ValueError("the history and the storage must hold the same frames")
    fringe_time = history.fringe
    index = fringe_time.index
    grid = storage[0].grid
    x = grid.axes_coords[0]
    theta = history.orientation[index]
    line = actin.fit_orientation_line(x, theta)
    try:
        sigmoid = actin.fit_orientation_sigmoid(x, theta)
    except RuntimeError:  # curve_fit found no optimum
        sigmoid = None
    density = actin.density_profile(storage[index])
    late = actin.wrap_angle(history.orientation[-1])
    length = params.length
    values = {
        "length": length,
        "fringe_time": fringe_time.time,
        "fringe_step": fringe_time.steps(params.dt),
        "transient_end": fringe_time.transient_end,
        "slope": line.slope,
        "intercept": line.intercept,
        "r_squared": line.r_squared,
        "slope_over_pi_per_length": line.slope * length / np.pi,
        "sigmoid_r_squared": sigmoid.r_squared if sigmoid else float("nan"),
        "sigmoid_width": sigmoid.width if sigmoid else float("nan"),
        "network_fraction_initial": history.network_fraction[0],
        "network_fraction_at_fringe": history.network_fraction[index],
        "network_fraction_final": history.network_fraction[-1],
        "density_variation_at_fringe": float(density.std() / density.mean()),
        "nematic_order_at_fringe": history.order[index],
        "late_orientation_axis": float(late[0]),
        "late_orientation_cortex": float(late[-1]),
        "mass_drift": history.mass_drift,
        "t_end": history.times[-1],
    }
    units = {
        "length": "SI length units", "fringe_time": "model time",
        "fringe_step": "Δt (SI: 10000)", "transient_end": "model time",
        "slope": "rad per length", "intercept": "rad (eq. 22: −π/2)",
        "slope_over_pi_per_length": "eq. 22: −1, mirror: +1",
        "density_variation_at_fringe": "std/mean of ∫N dΘ along x",
        "late_orientation_axis": "rad (bundles: −π/2)",
        "late_orientation_cortex": "rad (bundles: +π/2)",
        "mass_drift": "|Δ∫∫(N+F)| / ∫∫(N+F)", "t_end": "model time",
    }  # fmt: skip

    import matplotlib.pyplot as plt

    figures = [
        _figure(
            out / "actin_network_total.png",
            plotting.plot_network_total,
            history.times,
            history.network_total,
            fringe_time,
        ),
        _figure(
            out / "actin_orientation.png",
            plotting.plot_orientation,
            grid,
            theta,
            [(f"line, R² = {line.r_squared:.2f}", line)]
            + ([(f"sigmoid, R² = {sigmoid.r_squared:.3f}", sigmoid)] if sigmoid else []),
            title=f"Θ̄(x) at t_i = {fringe_time.time:g}",
        ),
    ]
    early = int(np.searchsorted(history.times, fringe_time.transient_end))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4), layout="constrained")
    for ax, (label, k) in zip(axes, [("early", early), ("t_i", index), ("late", -1)]):
        plotting.plot_network_state(
            storage[k], ax=ax, title=f"{label}: t = {history.times[k]:g}"
        )
    fig.savefig(out / "actin_states.png", dpi=100)
    plt.close(fig)
    figures.append("actin_states.png")
    write_summary(out, values, units, figures)
    print_table("actin network (part 2)", values, units)
    return values


def run_actin(params: actin.ActinParameters, out: Path) -> dict:
    """Run the actin model into ``actin.h5`` and report it."""
    from .storage import actin_storage, open_actin_run
    from .trackers import NetworkTracker

    path = out / "actin.h5"
    storage = actin_storage(path, params)
    history = NetworkTracker(params.interval)
    _, timing = actin.simulate_actin(
        params, [history, storage.tracker(params.interval)]
    )
    storage.close()
    _, _, stored = open_actin_run(path)
    values = actin_report(params, history, stored, out)
    timing_units = {"compilation": "s", "stepping": "s", "steps": "Δt"}
    print_table("run time", timing, timing_units)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    summary.update({f"time_{k}": v for k, v in timing.items()}, storage=path.name)
    (out / "summary.json").write_text(
        json.dumps(summary, indent=2, ensure_ascii=False) + "\n", encoding="utf-8"
    )
    return values | timing


def run_replay(path: Path, out: Path, movie: Path | None = None) -> dict:
    """Redraw the figures of a stored run (and optionally a movie) without recomputing."""
    from .storage import open_actin_run, write_actin_movie

    params, history, storage = open_actin_run(path)
    values = actin_report(params, history, storage, out)
    if movie is not None:
        write_actin_movie(storage, history, movie)
        print(f"movie written to {movie}")
    return values


def _add_out(parser, name):
    parser.add_argument(
        "--out",
        type=Path,
        default=Path("pollenpde-output") / name,
        help=f"folder for figures and summary.json (default: ./pollenpde-output/{name}/)",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``pollenpde`` command."""
    parser = argparse.ArgumentParser(
        prog="pollenpde",
        description="Actin fringe, clear zone and vesicle flow in growing pollen tubes "
        "(Kroeger et al., Biophys. J. 2009).",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    wall_parser = commands.add_parser(
        "wall", help="cell-wall shape, stresses and deposition rate (part 1)"
    )
    _add_out(wall_parser, "wall")
    wall_parser.set_defaults(run=lambda args: run_wall(wall.WallParameters(), args.out))
    fringe_parser = commands.add_parser(
        "fringe", help="fringe front with its capillary tail (part 3)"
    )
    _add_out(fringe_parser, "fringe")
    fringe_parser.set_defaults(
        run=lambda args: run_fringe(fringe.FringeParameters(), args.out)
    )
    actin_parser = commands.add_parser(
        "actin", help="actin network and free filaments over (x, Θ) (part 2, SI Fig. 1)"
    )
    _add_out(actin_parser, "actin")
    actin_parser.set_defaults(run=lambda args: run_actin(actin.ActinParameters(), args.out))
    replay_parser = commands.add_parser(
        "replay", help="redraw the figures of a stored run, or write a movie, without recomputing"
    )
    replay_parser.add_argument("file", type=Path, help="storage file of a run (e.g. actin.h5)")
    _add_out(replay_parser, "replay")
    replay_parser.add_argument("--movie", type=Path, help="also write a movie (.gif)")
    replay_parser.set_defaults(run=lambda args: run_replay(args.file, args.out, args.movie))
    return parser


def main(argv=None) -> int:
    """Run the ``pollenpde`` command; returns the exit status."""
    import matplotlib

    matplotlib.use("Agg")
    args = build_parser().parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    args.run(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
