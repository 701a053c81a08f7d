"""The jobs behind the ``pollenpde`` command, one per part of the model.

Each job computes with the physics modules, writes its figures (PNG) and a
``summary.json`` of its numbers into an output folder and prints a table of
the key numbers with their units. :mod:`pollenpde.cli` only parses arguments
and calls these.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np
from pde import CartesianGrid
from pde.trackers.interrupts import ConstantInterrupts, parse_interrupt

from . import actin, fringe, vesicles, wall
from .config import Config


def _figure(path: Path, draw, *args, size=(5.5, 4.5), **kwargs):
    """Draw one figure with `draw(*args, ax=ax, **kwargs)` and save it as PNG."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=size, layout="constrained")
    draw(*args, ax=ax, **kwargs)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path.name


@dataclasses.dataclass
class JobResult:
    """What a job computed: its numbers with units and the figures it drew.

    Attributes:
        title: Heading of the printed table.
        values: The computed numbers (and a few labels), by name.
        units: Unit or meaning of each value, by name.
        figures: File names of the figures, in the job's output folder.
    """

    title: str
    values: dict
    units: dict
    figures: list
    data: dict = dataclasses.field(default_factory=dict)  # for other jobs, not written

    def write(self, out: Path) -> JobResult:
        """Write ``summary.json`` into `out` and print the table; returns self."""
        write_summary(out, self.values, self.units, self.figures)
        print_table(self.title, self.values, self.units)
        return self


def write_summary(out: Path, values: dict, units: dict, figures: list[str]) -> Path:
    """Write ``summary.json`` with the values, their units and the figure files."""
    path = out / "summary.json"
    summary = dict(values, units=units, figures=figures)
    path.write_text(json.dumps(summary, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    return path


def print_table(title: str, values: dict, units: dict, file=None) -> None:
    """Print `values` as a two-column table with units."""
    file = sys.stdout if file is None else file
    rows = [
        (key, f"{value:.6g}" if isinstance(value, float) else str(value))
        for key, value in values.items()
    ]
    width = max(len(key) for key, _ in rows)
    print(title, file=file)
    for key, text in rows:
        print(f"  {key:<{width}}  {text:>14}  {units.get(key, '')}", file=file)


def run_wall(params: wall.WallParameters, out: Path) -> JobResult:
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
    method_difference = (
        max(
            np.max(np.abs(np.interp(s_common, shape.s, a) - np.interp(s_common, other.s, b)))
            for a, b in ((shape.r, other.r), (shape.z, other.z))
        )
        / shape.radius
    )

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
    return JobResult("cell wall (part 1)", values, units, figures)


def run_fringe(params: fringe.FringeParameters, out: Path, orientation=None) -> JobResult:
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

    main = front(params.orientation if orientation is None else orientation)
    other_name = "sigmoid" if params.orientation == "linear" else "linear"
    other = front(other_name)
    tension = fringe.surface_tension(
        params.capillary_length, params.actin_concentration, params.temperature
    )
    values = {
        "length": main.length,
        "orientation": params.orientation if orientation is None else "actin run",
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
    return JobResult("fringe front (part 3)", values, units, figures)


def actin_report(params: actin.ActinParameters, history, storage, out: Path):
    """Analyse a recorded actin run and draw SI Fig. 1 into `out`.

    Used both after a run and by ``pollenpde replay``, so both give the same
    figures and numbers.

    Returns:
        (values, units, figure file names)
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
        plotting.plot_network_state(storage[k], ax=ax, title=f"{label}: t = {history.times[k]:g}")
    fig.savefig(out / "actin_states.png", dpi=100)
    plt.close(fig)
    figures.append("actin_states.png")
    return values, units, figures


def _after(start, interval: float):
    """Tracker interrupts every `interval`, from the first frame after `start`."""
    if start is None:
        return interval
    return ConstantInterrupts(interval, t_start=start[0] + interval)


def _time_run_storage(path: Path, resume: bool, info: dict, reopen, fresh):
    """Storage and history of a time run, and the frame (t, state) to start from.

    With `resume` and an existing file, the stored run continues: its
    history is rebuilt from the frames (`reopen`) and the storage appends
    after its last frame. Otherwise `fresh()` gives a new storage and history
    and the start is None (the initial state).
    """
    from . import storage as runs

    if not (resume and path.is_file()):
        storage, history = fresh()
        return storage, history, None
    _, history, previous = reopen(path)
    previous.close()
    storage, start = runs.resume_storage(path, info)
    print(f"resuming {path} from t = {start[0]:g}")
    return storage, history, start


def run_actin(params: actin.ActinParameters, out: Path, resume: bool = False) -> JobResult:
    """Run the actin model into ``actin.h5`` (or continue it, `resume`) and report it."""
    from . import storage as runs
    from .trackers import NetworkTracker

    path = out / "actin.h5"
    storage, history, start = _time_run_storage(
        path,
        resume,
        runs.actin_info(params),
        reopen=runs.open_actin_run,
        fresh=lambda: (runs.actin_storage(path, params), NetworkTracker()),
    )
    history.interrupt = parse_interrupt(_after(start, params.interval))
    timing = {"compilation": 0.0, "stepping": 0.0, "steps": 0}
    if start is None or start[0] < params.t_end - params.dt / 2:
        trackers = [history, storage.tracker(_after(start, params.interval))]
        _, timing = actin.simulate_actin(params, trackers, start=start)
    storage.close()
    _, _, stored = runs.open_actin_run(path)
    values, units, figures = actin_report(params, history, stored, out)
    values.update({f"time_{key}": value for key, value in timing.items()}, storage=path.name)
    units.update(time_compilation="s", time_stepping="s", time_steps="Δt")
    x = stored[0].grid.axes_coords[0]
    profile = (x, params.length, history.orientation[history.fringe.index])
    return JobResult("actin network (part 2)", values, units, figures, {"orientation": profile})


def _vesicle_figure(path: Path, panels):
    """Save (model, state, title) panels side by side, cropped to the fringe region."""
    import matplotlib.pyplot as plt

    from . import plotting

    fig, axes = plt.subplots(1, len(panels), figsize=(5 * len(panels), 8), layout="constrained")
    top = max(state.data.max() for _, state, _ in panels)
    for ax, (model, state, title) in zip(np.atleast_1d(axes), panels):
        plotting.plot_vesicles(model, state, ax=ax, title=title, vmax=top)
        ax.set_ylim(-25, 0.5)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name


def vesicle_report(model, steady, other, other_steady, history, out: Path):
    """Numbers and figures of a vesicle run (main Fig. 4, SI Fig. 2).

    Args:
        model, steady: The run's model and its steady state.
        other, other_steady: The comparison scenario (arrest, or normal
            growth when the run is a perturbation) and its steady state.
        history: The run's :class:`~pollenpde.trackers.TubeTracker`, or None.
        out: Folder for the figures.

    Returns:
        (values, units, figure file names)
    """
    from . import plotting

    budget = model.balance(steady)
    regions, volume = model.regions, np.broadcast_to(model.grid.cell_volumes, model.grid.shape)

    def mean_density(region):
        return float(np.average(steady.data[region], weights=volume[region]))

    normal, arrest = (model, steady), (other, other_steady)
    if model.scenario != "normal":
        normal, arrest = arrest, normal
    difference = vesicles.pattern_difference(*normal, *arrest)
    values = dict(budget)
    values.update(
        scenario=model.scenario,
        delivered_over_secretion=budget["delivered"] / budget["secretion"]
        if budget["secretion"] > 0 else float("nan"),
        clear_zone_over_shank=mean_density(regions["clear_zone"]) / mean_density(regions["shank"]),
        arrest_density_l2=difference["density_l2"],
        arrest_flux_angle=difference["flux_angle"],
        secretion_continuous=model.total_secretion_capacity(),
    )  # fmt: skip
    per = "per µm depth" if isinstance(model.grid, CartesianGrid) else "3-D"
    units = {key: f"vesicles/s ({per})" for key in
             ("inflow", "outflow", "secretion", "secretion_clear_zone", "delivered",
              "retrieved", "rate_of_content", "residual", "secretion_continuous")}  # fmt: skip
    units.update(
        content=f"vesicles ({per})", clear_zone_content=f"vesicles ({per})",
        clear_zone_over_shank="mean density ratio",
        arrest_density_l2="relative L2 of ρ/⟨ρ⟩, normal vs arrest",
        arrest_flux_angle="rad, |J|-weighted, normal vs arrest",
    )  # fmt: skip
    figures = [
        _vesicle_figure(out / "vesicles_density.png", [(model, steady, f"{model.scenario}, steady")]),
        _vesicle_figure(out / "vesicles_arrest.png", [
            (*normal, "normal growth"), (*arrest, f"{arrest[0].scenario} (SI Fig. 2)")
        ]),
    ]  # fmt: skip
    if history is not None and len(history.times) > 1:
        figures.append(
            _figure(out / "vesicles_budget.png", plotting.plot_budget, history.times, history.data)
        )
    return values, units, figures


def _vesicle_model(config: Config, scenario: str, geometry: str, orientation=None):
    """The vesicle model of a configuration (its wall and vesicle sections)."""
    shape = wall.solve_wall_shape(
        config.wall.nu, config.wall.radius, method=config.wall.method,
        num_points=config.wall.num_points,
    )  # fmt: skip
    parameters = dataclasses.asdict(config.vesicles)
    named = parameters.pop("orientation")  # a callable profile takes its place
    return vesicles.build_vesicle_model(
        geometry=geometry, scenario=scenario, wall=shape,
        orientation=named if orientation is None else orientation, **parameters,
    )  # fmt: skip


def run_vesicles(
    config: Config, scenario: str, geometry: str, out: Path, orientation=None, resume=False
) -> JobResult:
    """Steady state, a time run into ``vesicles.h5`` (continued, `resume`), the arrest
    comparison; report."""
    import time

    from . import storage as runs
    from .trackers import TubeTracker

    model = _vesicle_model(config, scenario, geometry, orientation)
    clock = time.perf_counter()
    steady = model.steady_state()
    direct_time = time.perf_counter() - clock
    other_scenario = "arrest" if scenario == "normal" else "normal"
    other = _vesicle_model(config, other_scenario, geometry, orientation)
    path, interval = out / "vesicles.h5", 200.0
    storage, history, start = _time_run_storage(
        path,
        resume,
        runs.vesicle_info(model),
        reopen=runs.open_vesicle_run,
        fresh=lambda: (runs.vesicle_storage(path, model), TubeTracker(model)),
    )
    history.interrupt = parse_interrupt(_after(start, interval))
    trackers = [history, storage.tracker(_after(start, interval))]
    final, timing = vesicles.simulate_vesicles(model, 30000.0, trackers, start=start)
    storage.close()
    values, units, figures = vesicle_report(
        model, steady, other, other.steady_state(), history, out
    )
    mask = model.domain_mask
    values.update(
        time_run_difference=float(
            np.linalg.norm(final.data[mask] - steady.data[mask]) / np.linalg.norm(steady.data[mask])
        ),
        time_direct_solve=direct_time,
        **{f"time_{key}": value for key, value in timing.items()},
        storage=path.name,
    )
    units.update(time_run_difference="relative L2, time run vs direct", time_direct_solve="s",
                 time_compilation="s", time_stepping="s", time_t_final="s (model)")  # fmt: skip
    return JobResult(f"vesicles (part 4), {geometry}, {scenario}", values, units, figures)


def run_replay(path: Path, out: Path, movie: Path | None = None) -> JobResult:
    """Redraw the figures of a stored run (and optionally a movie) without recomputing."""
    from . import storage as runs
    from .plotting import plot_budget

    if runs.run_kind(path) == "actin":
        params, history, storage = runs.open_actin_run(path)
        values, units, figures = actin_report(params, history, storage, out)
        result = JobResult("actin network (part 2, replayed)", values, units, figures)
        if movie is not None:
            runs.write_actin_movie(storage, history, movie)
    else:
        model, history, storage = runs.open_vesicle_run(path)
        final = storage[-1]
        title = f"t = {storage.times[-1]:g} s"
        figures = [
            _vesicle_figure(out / "vesicles_final.png", [(model, final, title)]),
            _figure(out / "vesicles_budget.png", plot_budget, history.times, history.data),
        ]
        result = JobResult("vesicle run (replayed, last frame)", model.balance(final), {}, figures)
        if movie is not None:
            runs.write_vesicle_movie(model, storage, movie)
    if movie is not None:
        print(f"movie written to {movie}")
    return result


def measured_orientation(x, length: float, theta, half_width: float):
    """Θ̄(x) of an actin run as Θ(|x|) of a front with half-width `half_width` (µm).

    The actin model's axis-to-cortex distance [0, L] is scaled onto
    [0, half_width], the profile is put on the cone's branch
    (:func:`~pollenpde.fringe.cone_branch`) and interpolated linearly (held
    constant beyond the outermost cell centres).
    """
    scaled = np.asarray(x) * half_width / length
    branch = fringe.cone_branch(theta)
    return lambda distance: np.interp(distance, scaled, branch)


def run_reproduce(
    config: Config, out: Path, actin_orientation: bool = False, resume: bool = False
) -> JobResult:
    """The whole model: wall → actin → fringe → vesicles; writes summary.json and report.md.

    Args:
        config: The parameters of all parts.
        out: Output folder (figures, storage files, summary.json, report.md).
        actin_orientation: Feed the actin run's Θ̄(x) at t_i into the fringe
            front and the vesicle velocity field instead of the linear eq. 22.
        resume: Continue the time runs from their storage files in `out`.
    """
    from .geometry import TubeGeometry
    from .report import write_report

    parts = {}
    parts["wall"] = run_wall(config.wall, out)
    parts["actin"] = run_actin(config.actin, out, resume)
    front_profile = vesicle_profile = None
    if actin_orientation:
        profile = parts["actin"].data["orientation"]
        front_profile = measured_orientation(*profile, config.fringe.length)
        shape = wall.solve_wall_shape(config.wall.nu, config.wall.radius)
        half_width = TubeGeometry.fringe_half_width(shape, config.vesicles.fringe_distance)
        vesicle_profile = measured_orientation(*profile, half_width)
    parts["fringe"] = run_fringe(config.fringe, out, orientation=front_profile)
    parts["vesicles"] = run_vesicles(config, "normal", "cartesian", out, vesicle_profile, resume)
    values = {name: dict(part.values, units=part.units) for name, part in parts.items()}
    values["orientation_source"] = "actin run" if actin_orientation else "eq. 22"
    figures = [name for part in parts.values() for name in part.figures]
    write_summary(out, values, {}, figures)
    write_report(out / "report.md", values, figures)
    for part in parts.values():
        print_table(part.title, part.values, part.units)
    print(f"summary.json and report.md written to {out}")
    return JobResult("pollenpde reproduce", values, {}, figures + ["report.md"])
