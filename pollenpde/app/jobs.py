"""The jobs of the ``pollenpde`` command: one run function per job (:data:`RUNNERS`), and
:func:`execute`, which runs one into an output folder and writes its summary.

A job takes its run definition (:mod:`pollenpde.runs.definitions`), computes with the
physics modules, writes its figures (PNG) and a ``summary.json`` of its
numbers into an output folder, and prints a table of the key numbers with
their units.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..core.limits import MAX_STEPS
from ..numerics.time_run import frame_interrupts
from ..physics.actin import LineFit, orientation_fits, run_summary
from ..physics.actin.simulation import simulate_actin
from ..physics.actin.trackers import NetworkTracker
from ..physics.constants import PACKING_LIMIT
from ..physics.fringe import front_summary
from ..physics.growth import growth_summary
from ..physics.growth.parameters import GrowthParameters
from ..physics.tip import TipNotConverged, solve_tip, tip_summary
from ..physics.tip.dome_transport import DomeTransport
from ..physics.tip.growing import GrowingTip, grow_tip, growing_summary, steady_tip_in_time
from ..physics.tip.microscope import Microscope
from ..physics.vesicles import SCALED_LENGTHS, JammedTubeWarning, balance, transport_summary
from ..physics.vesicles.simulation import simulate_vesicles
from ..physics.vesicles.trackers import TubeTracker
from ..physics.wall import NoTipError, WallParameters, shape_summary
from ..physics.wall.shape import DEFAULT_RADIUS
from ..presentation import dynamics_figures, flow_figures, growth_figures, tip_figures
from ..presentation import figures as plotting
from ..presentation.report import write_report
from ..presentation.views import write_actin_movie, write_tip_movie, write_vesicle_movie
from ..runs import definitions
from ..runs.config import ORIENTATION_SOURCES, ConfigError
from ..runs.definitions import (
    ActinRun,
    FringeRun,
    ReproduceRun,
    TipRun,
    VesicleRun,
    WallRun,
    scorecard_runs,
)
from ..runs.observations import (
    actin_claims,
    calibrated_supply,
    flow_scorecard,
    fringe_time_scales,
    scorecard,
    tip_scorecard,
)
from ..runs.records import KymographRecord
from ..runs.storage import (
    RunFileError,
    UnfinishedRunWarning,
    check_resume,
    read_run,
    start_time_run,
)
from .output import JobResult, print_table, replacing_results, write_summary


def run_wall(run: WallRun, out: Path, resume: bool = False, draw: bool = True) -> JobResult:
    """Solve the wall shape (or fit a measured one), check it, draw main Figs. 2A
    and 2B (unless not `draw`) and summarise."""
    params = run.wall
    try:
        shape = run.make_shape(progress=True)
    except ValueError as err:  # a measured outline whose shank never becomes straight
        if run.contour is None:
            raise
        raise ConfigError(str(err)) from err
    values, units = shape_summary(params, shape)
    mean_rate = values["mean_fusion_rate"]
    calibrated = shape.calibrated_deposition_rate(mean_rate / 60) * 60  # µm/min
    save = plotting.save_figure
    figures = [
        save(out / "wall_shape.png", plotting.plot_wall_shape, shape, calibrated),
        save(out / "wall_curvatures.png", plotting.plot_wall_curvatures, shape),
        save(out / "wall_stresses.png", plotting.plot_wall_stresses, shape, params.pressure,
             params.thickness),
        save(out / "wall_deposition.png", plotting.plot_deposition, shape, calibrated, mean_rate),
    ] if draw else []  # fmt: skip
    if run.contour is not None:
        values["contour"] = run.contour.source
        figures += [
            save(out / "wall_outline.png", plotting.plot_measured_outline, shape, size=(6, 6)),
            save(out / "wall_nu.png", plotting.plot_measured_nu, shape),
        ] if draw else []  # fmt: skip
    return JobResult("cell wall (part 1)", values, units, figures)


def run_fringe(run: FringeRun, out: Path, resume: bool = False, draw: bool = True) -> JobResult:
    """Compute the fringe front and its tail, draw main Fig. 2C (unless not `draw`) and
    summarise."""
    main = run.make_front()
    other_name = "sigmoid" if run.fringe.orientation == "linear" else "linear"
    other = run.make_front(other_name)
    values, units = front_summary(run.fringe, main, {other_name: other})
    values["orientation"] = (
        run.fringe.orientation if run.orientation is None else run.orientation.source
    )
    figures = [
        plotting.save_figure(
            out / "fringe_front.png", plotting.plot_fringe_front, main,
            others=[(f"{other_name} Θ(x)", other)], size=(6, 5),
        )
    ] if draw else []  # fmt: skip
    return JobResult("fringe front (part 3)", values, units, figures)


def actin_figures(history, storage, fits: dict, out: Path) -> list[str]:
    """SI Fig. 1 of a recorded actin run: ∫∫N(t), Θ̄(x) at t_i with the line and
    the sigmoid of its :func:`~pollenpde.orientation_fits`, three states."""
    fringe_time = history.fringe
    theta = history.orientation[fringe_time.index]
    labelled = [(f"{name}, R² = {fit.r_squared:.3f}", fit)
                for name, fit in fits.items() if name in ("line", "sigmoid")]  # fmt: skip
    early = int(np.searchsorted(history.times, fringe_time.transient_end))
    save = plotting.save_figure
    return [
        save(out / "actin_network_total.png", plotting.plot_network_total, history.times,
             history.network_total, fringe_time),
        save(out / "actin_orientation.png", plotting.plot_orientation, storage[0].grid, theta,
             labelled, title=f"Θ̄(x) at t_i = {fringe_time.time:g}"),
        plotting.save_actin_states(out / "actin_states.png", storage, history.times,
                                   [("early", early), ("t_i", fringe_time.index), ("late", -1)]),
    ]  # fmt: skip


def _history(tracker, storage):
    """Fill a tracker from stored frames."""
    for t, field in storage.items():
        tracker.handle(field, t)
    return tracker


def actin_report(
    run: ActinRun, history, storage, out: Path, draw: bool = True
) -> tuple[dict, dict, list[str]]:
    """The summary of a recorded actin run, with the SI's statements as computed claims
    and the time scales of its t_i, and its SI Fig. 1 (unless not `draw`): (values,
    units, figures)."""
    fits = orientation_fits(history, storage)
    values, units = run_summary(run.actin, history, storage, fits)
    scales, scale_units = fringe_time_scales(values, WallParameters().growth_rate, DEFAULT_RADIUS)
    values.update(scales)
    units.update(scale_units)
    values["claims"] = {
        name: row.to_dict() for name, row in actin_claims(values, run.actin_claims).items()
    }
    return values, units, actin_figures(history, storage, fits, out) if draw else []


def run_actin(run: ActinRun, out: Path, resume: bool = False, draw: bool = True) -> JobResult:
    """Run the actin model into ``actin.h5`` (or continue it, `resume`) and report it
    (with its figures unless not `draw`)."""

    params, path = run.actin, out / "actin.h5"
    storage, start = start_time_run(path, run, resume)
    timing = {"compilation": 0.0, "stepping": 0.0, "steps": 0}
    if start is None or start[0] < params.t_end - params.dt / 2:
        trackers = [storage.tracker(frame_interrupts(params.interval, start))]
        _, timing = simulate_actin(params, trackers, start=start)  # (marks it finished)
    else:  # resumed at its end
        storage.mark_finished()
    _, stored = read_run(path, probe=False)  # (written by this job)
    history = _history(NetworkTracker(), stored)
    values, units, figures = actin_report(run, history, stored, out, draw)
    values.update({f"time_{key}": value for key, value in timing.items()}, storage=path.name)
    units.update(
        time_compilation="s", time_stepping="s", time_steps="Δt", time_t_final="model time"
    )
    x = stored[0].grid.axes_coords[0]  # type: ignore[union-attr]
    line = LineFit(values["slope"], values["intercept"], values["r_squared"])
    profile = (x, params.length, history.orientation[history.fringe.index], line)
    return JobResult("actin network (part 2)", values, units, figures, {"orientation": profile})


def run_vesicles(run: VesicleRun, out: Path, resume: bool = False, draw: bool = True) -> JobResult:
    """Steady state, the SI's comparison scenario and, unless ``time_run`` is off, a time
    run into ``vesicles.h5`` (continued, `resume`) checked against the steady state; the
    figures unless not `draw`. ρ_s is calibrated for the run unless given
    (:func:`~pollenpde.runs.observations.calibrated_supply`): the run's definition
    determines it, the storage and the summary are keyed on that definition, and the
    storage records the ρ_s it ran with, which a replay checks."""
    supply = calibrated_supply(run)
    calibrated: VesicleRun = supply.run  # type: ignore[assignment]
    model = calibrated.make_model()
    if run.vesicles.time_run:
        _check_time_run(model)
    clock = time.perf_counter()
    steady = model.steady_state()
    direct_time = time.perf_counter() - clock
    other = calibrated.make_model(run.comparison_scenario())
    normal, arrest = (model, steady), (other, other.steady_state())
    if model.scenario != "normal":
        normal, arrest = arrest, normal
    values, units = transport_summary(model, steady, normal, arrest)
    values["time_direct_solve"] = direct_time
    units["time_direct_solve"] = "s"
    values.update(inflow_density=model.params.inflow_density, supply_calibration=supply.how,
                  supply_evaluations=supply.evaluations)  # fmt: skip
    units.update(
        inflow_density="vesicles/µm³ (ρ_s at the cut)",
        supply_calibration="given; table: the geometry's ρ_s meets delivered = 10 × secretion; "
        "run: calibrated to it for this run's flow, binding and orientation; nearest: no "
        "supply meets it, the nearest tried",
        supply_evaluations="steady states of the calibration",
    )
    values["observations"] = observation_rows(calibrated)
    if run.contour is not None:
        values["contour"] = run.contour.source
    values["length_scale"] = model.geometry.radius / DEFAULT_RADIUS
    values["size_scaling"] = run.vesicles.size_scaling
    applied = (
        f"the tube's lengths ([vesicles] {', '.join(SCALED_LENGTHS)}) times this"
        if run.vesicles.size_scaling == "radius"
        else "not applied: [vesicles] size_scaling = 'none'"
    )
    units["length_scale"] = f"a / {DEFAULT_RADIUS} µm ({applied})"
    units["size_scaling"] = "[vesicles] size_scaling: whether the lengths follow a"
    if values["jammed"]:
        warnings.warn(
            f"the tube is jammed: its largest volume fraction {values['max_volume_fraction']:.3g} "
            f"is at random close packing ({PACKING_LIMIT}), and delivery is limited by it; "
            f"lower inflow_density or raise backward_speed (docs/model.md, part 4)",
            JammedTubeWarning, stacklevel=2,
        )  # fmt: skip
    panels = plotting.save_vesicle_panels
    figures = [
        panels(out / "vesicles_density.png", [(model, steady, f"{model.scenario}, steady")]),
        panels(out / "vesicles_arrest.png",
               [(*normal, "normal growth"), (*arrest, f"{arrest[0].scenario} (SI Fig. 2)")]),
    ] if draw else []  # fmt: skip
    if run.vesicles.time_run:
        budget = _vesicle_time_run(run, model, steady, out, resume, values, units, draw)
        figures += [budget] if budget is not None else []
    title = f"vesicles (part 4), {run.vesicles.geometry}, {model.scenario}"
    return JobResult(title, values, units, figures)


def observation_rows(run: VesicleRun) -> dict:
    """The observations scorecard of the run's geometry, as ``summary.json`` holds it."""
    return {claim: row.to_dict() for claim, row in scorecard(run).items()}


def _check_time_run(model) -> None:
    """Refuse time settings that would not run, before the solve.

    Raises:
        ConfigError: if the run would store more than
            :data:`~pollenpde.core.limits.MAX_STEPS` frames (implicit runs take
            at least one step per frame and choose their own steps), or, explicitly,
            if a frame interval is shorter than one time step or the run would take
            more than that many steps.
    """
    params, dt = model.params, model.time_step()
    frames = params.t_end / params.interval
    if params.time_stepping == "implicit":
        if frames > MAX_STEPS:
            raise ConfigError(
                f"[vesicles] interval = {params.interval} s gives {frames:.3g} frames to "
                f"t_end = {params.t_end} s, more than {MAX_STEPS:.0e}; raise interval"
            )
        return
    if params.interval < dt:
        raise ConfigError(
            f"[vesicles] interval = {params.interval} s is shorter than one time step, "
            f"{dt:.3g} s (time_step_fraction × the stability limit); raise interval and t_end"
        )
    if params.t_end / dt > MAX_STEPS:
        raise ConfigError(
            f"[vesicles] time_step_fraction = {params.time_step_fraction} gives a time step of "
            f"{dt:.3g} s and {params.t_end / dt:.3g} steps to t_end = {params.t_end} s, more "
            f"than {MAX_STEPS:.0e}; raise time_step_fraction or lower t_end"
        )


def _vesicle_time_run(run, model, steady, out: Path, resume: bool, values, units, draw=True):
    """Step the density into ``vesicles.h5``, add its numbers, draw its budget (its file
    name; None if not `draw`)."""

    path = out / "vesicles.h5"
    storage, start = start_time_run(path, run, resume)
    frames = frame_interrupts(run.vesicles.interval, start)
    final, timing = simulate_vesicles(model, [storage.tracker(frames)], start=start)
    storage.annotate(inflow_density=model.params.inflow_density)
    _, stored = read_run(path, probe=False)  # (written by this job)
    history = _history(TubeTracker(model), stored)
    final_values, steady_values = model.domain_values(final), model.domain_values(steady)
    values.update(
        time_run_difference=float(
            np.linalg.norm(final_values - steady_values) / np.linalg.norm(steady_values)
        ),
        **{f"time_{key}": value for key, value in timing.items()},
        storage=path.name,
    )
    units.update(time_run_difference="relative L2, time run vs direct",
                 time_compilation="s", time_stepping="s", time_t_final="s (model)")  # fmt: skip
    if not draw:
        return None
    return plotting.save_figure(
        out / "vesicles_budget.png", plotting.plot_budget, history.times, history.data
    )


def run_replay(path: Path, out: Path, movie: Path | None = None) -> JobResult:
    """Redraw the figures of a stored run (and optionally a movie) without recomputing.

    The model is rebuilt from the complete run definition in the file.
    """

    definition, storage = read_run(path)
    _warn_unfinished(path, definition, storage)
    if isinstance(definition, ActinRun):
        history = _history(NetworkTracker(), storage)
        values, units, figures = actin_report(definition, history, storage, out)
        result = JobResult("actin network (part 2, replayed)", values, units, figures)
        if movie is not None:
            write_actin_movie(storage, history, movie)
    elif isinstance(definition, VesicleRun):
        model = _replayed_vesicles(definition, storage.info.get("inflow_density"), path)
        history = _history(TubeTracker(model), storage)
        title = f"t = {storage.times[-1]:g} s"
        figures = [
            plotting.save_vesicle_panels(out / "vesicles_final.png", [(model, storage[-1], title)]),
            plotting.save_figure(out / "vesicles_budget.png", plotting.plot_budget,
                                 history.times, history.data),
        ]  # fmt: skip
        values = balance(model, storage[-1])  # type: ignore[arg-type]
        result = JobResult("vesicle run (replayed, last frame)", values, {}, figures)
        if movie is not None:
            write_vesicle_movie(model, storage, movie)
    elif isinstance(definition, definitions.GrowRun):
        ended = tuple(storage.info.get("ended") or (None, None))
        growing = GrowingTip.of_frames(_steady_tip_in_time(definition), storage, ended)
        result = _grow_report(definition, growing, out, draw=True)
        result.title = "the tip in time (part 8, replayed)"
        if movie is not None:
            write_tip_movie(growing.record, movie)
    else:
        raise RunFileError(
            f"{path} holds a {definition.job} run; replay reads actin, vesicle and grow runs"
        )
    if movie is not None:
        print(f"movie written to {movie}")
    result.values.update(
        finished=storage.info.get("finished"), fingerprint=definition.fingerprint()
    )
    result.units["finished"] = "whether the stored run reached its end (none: not recorded)"
    return result


def _replayed_vesicles(run: VesicleRun, stored: float | None, path: Path):
    """The model of a stored vesicle run, at the ρ_s its definition calibrates to, which
    must be the one the run recorded (None: an interrupted run, which recorded none)."""
    model = calibrated_supply(run).run.make_model()  # type: ignore[attr-defined]
    supply = model.params.inflow_density
    if stored is not None and not math.isclose(supply, stored, rel_tol=1e-9):
        raise RunFileError(
            f"{path} ran with ρ_s = {stored:.10g} vesicles/µm³, and its definition now "
            f"calibrates to {supply:.10g} (another pollenpde version): rerun it"
        )
    return model


def _warn_unfinished(path: Path, definition, storage) -> None:
    """Warn when the stored run has not reached its end (its file says so)."""
    if storage.info.get("finished") is not False or not len(storage):
        return
    params = definition.actin if isinstance(definition, ActinRun) else definition.vesicles
    warnings.warn(
        f"{path} holds a run that has not finished: its last frame is at t = "
        f"{storage.times[-1]:g} of t_end = {params.t_end:g}; it is still being written, or "
        f"was interrupted or killed (its job's --resume in its --out continues it). The "
        f"replay shows it up to that frame",
        UnfinishedRunWarning, stacklevel=2,
    )  # fmt: skip


def _steady_parts(run: ReproduceRun, profile, source: str) -> dict:
    """The later parts of `run` with Θ(x) from `source`; ValueError if it has no steady front."""
    parts = run.parts(profile, source)
    parts["fringe"].make_front()  # type: ignore[attr-defined]
    return parts


def chain_parts(run: ReproduceRun, profile) -> dict:
    """The fringe and vesicle parts fed by the actin run's `profile` as
    ``[reproduce] actin_orientation`` says.

    Raises:
        ValueError: if that orientation has no steady front, naming a setting
            whose orientation has one.
    """
    source = run.reproduce.actin_orientation
    try:
        return _steady_parts(run, profile, source)
    except ValueError as err:
        # the actin run's own orientations first: eq. 22 always has a front
        for other in (name for name in reversed(ORIENTATION_SOURCES) if name != source):
            try:
                _steady_parts(run, profile, other)
            except ValueError:
                continue
            raise ValueError(
                f"{err}; with [reproduce] actin_orientation = {source!r} there is no steady "
                f"fringe front, with {other!r} there is"
            ) from err
        raise


def _tip_part(
    run: TipRun, out: Path, draw: bool, label: str = "part 5"
) -> tuple[JobResult | None, str | None]:
    """Part 5 of reproduce: the tip's result, or None and why there is no tip (the other
    parts stand without it, and the scorecard says so)."""
    try:
        return run_tip(run, out, draw=draw), None
    except (NoTipError, TipNotConverged) as err:
        print(f"pollenpde: {label}: {err}", file=sys.stderr)
        return None, f"{type(err).__name__}: {err}"


def run_reproduce(
    run: ReproduceRun, out: Path, resume: bool = False, draw: bool = True
) -> JobResult:
    """The whole model: wall → actin → fringe → vesicles, then the self-consistent tip;
    writes summary.json and report.md (and the parts' figures unless not `draw`)."""

    source = run.reproduce.actin_orientation
    first = run.parts()
    if resume:  # refuse another definition before anything is computed
        checked = ["actin"] if source != "eq. 22" else ["actin", "vesicles"]
        for name in checked:
            if (out / f"{name}.h5").is_file():
                check_resume(out / f"{name}.h5", first[name])
    results = {
        "wall": run_wall(first["wall"], out, resume, draw),  # type: ignore[arg-type]
        "actin": run_actin(first["actin"], out, resume, draw),  # type: ignore[arg-type]
    }
    later = chain_parts(run, results["actin"].data["orientation"])
    results["fringe"] = run_fringe(later["fringe"], out, resume, draw)
    results["vesicles"] = run_vesicles(later["vesicles"], out, resume, draw)
    tip, tip_error = _tip_part(run.tip_run(), out, draw)
    if tip is not None:
        results["tip"] = tip
    values: dict = {name: dict(part.values, units=part.units) for name, part in results.items()}
    if run.tip.mechanical:  # part 5's orthogonal step beside it, for comparison (no figures)
        label = "part 5, orthogonal step (for comparison)"
        with warnings.catch_warnings(record=True) as caught:  # (named as the comparison's)
            warnings.simplefilter("always")
            orthogonal, why = _tip_part(run.tip_run("orthogonal"), out, False, label)
        for warning in caught:
            warnings.warn(f"{label}: {warning.message}", warning.category, stacklevel=1)
        values["tip_orthogonal"] = (
            {"error": why} if orthogonal is None
            else dict(orthogonal.values, units=orthogonal.units)
        )  # fmt: skip
    values["tip_observations"] = {
        name: row.to_dict()
        for name, row in tip_scorecard(None if tip is None else tip.values, tip_error).items()
    }
    values["orientation_source"] = source
    if run.measured_growth is not None:
        values["measured_growth"] = {
            "growth_rate_per_min": run.measured_growth.rate_per_min,
            "mean_fusion_rate_per_min": run.growth_inputs()[1].mean_fusion_rate_per_min,
            "period_min": run.measured_growth.period_min,
            "source": run.measured_growth.source,
        }
    vesicle_run, computed = later["vesicles"], results["vesicles"].values["observations"]
    values["observations"] = {
        name: computed if part == vesicle_run else observation_rows(part)  # type: ignore[arg-type]
        for name, part in scorecard_runs(vesicle_run).items()  # type: ignore[arg-type]
    }
    if source != "eq. 22":  # the computed chain's scorecard beside eq. 22's
        reference = dataclasses.replace(vesicle_run, orientation=None)
        values["observations_eq22"] = {
            name: observation_rows(part)
            for name, part in scorecard_runs(reference).items()  # type: ignore[arg-type]
        }
    figures = [name for part in results.values() for name in part.figures]
    write_summary(out, values, {}, figures, run)
    write_report(out / "report.md", values, figures)
    for part in results.values():
        print_table(part.title, part.values, part.units)
    print(f"summary.json and report.md written to {out}")
    return JobResult("pollenpde reproduce", values, {}, [*figures, "report.md"])


def run_tip(run: TipRun, out: Path, resume: bool = False, draw: bool = True) -> JobResult:
    """Solve the self-consistent tip (part 5) with a progress line per transport solve,
    draw its outline, deposition, mechanics and convergence (unless not `draw`), and
    summarise."""
    started = time.perf_counter()

    def report(iteration: int, change: float) -> None:
        print(f"tip: transport solve {iteration}: change of shape {change:.3g} a "
              f"({time.perf_counter() - started:.1f} s)", flush=True)  # fmt: skip

    solution = solve_tip(run.wall, run.vesicles, run.tip, on_step=report,
                         reference=run.make_start())  # fmt: skip
    source = None if run.contour is None else run.contour.source
    reference = (
        f"the measured outline ({source})" if source
        else f"the SI's dome ([wall] nu = {run.wall.nu!r})"
    )  # fmt: skip
    values, units = tip_summary(solution, reference)
    values["fusion_zone"] = run.tip.fusion_zone
    units["fusion_zone"] = "[tip] fusion_zone"
    measured = run.measured_growth
    if measured is not None:  # the record's growth beside the prediction
        values["growth_rate_measured_per_min"] = measured.rate_per_min
        values["period_measured_min"] = measured.period_min
        values["period_min"] = None
        units["growth_rate_measured_per_min"] = f"µm/min (mean of {measured.source})"
        units["period_measured_min"] = "min (the record's wavelet ridge)"
        units["period_min"] = "min (none: the steady tip has no period)"
    values["convergence_history"] = solution.changes
    units["convergence_history"] = "max |Δr|, |Δz| / a of each transport solve"
    values["time_solve"] = time.perf_counter() - started
    units["time_solve"] = "s"
    label = f"measured: {source}" if source else f"SI: {run.wall.nu} ν"
    figures = (
        tip_figures.save_tip_figures(out, solution, run.wall.pressure, run.tip.tolerance, label)
        if draw
        else []
    )
    return JobResult("self-consistent tip (part 5)", values, units, figures)


def run_flow(
    run: definitions.FlowRun, out: Path, resume: bool = False, draw: bool = True
) -> JobResult:
    """Solve and calibrate the streaming of the run's bundles (part 7), hold it against
    vSTICS, draw its stream lines and the shank's profile (unless not `draw`) and
    summarise."""
    started = time.perf_counter()
    flow = run.make_flow()
    values, units = flow.summary()
    rows = flow_scorecard(values, flow.backward_speed)
    values["time_solve"] = time.perf_counter() - started
    units["time_solve"] = "s (mesh, two solves, calibration)"
    layout = flow.layout
    values.update(bundles=layout.bundles, core_radius=layout.core_radius,
                  cortex_width=layout.cortex_width)  # fmt: skip
    units.update(bundles="layout", core_radius="µm", cortex_width="µm")
    values["observations"] = {claim: row.to_dict() for claim, row in rows.items()}
    figures = flow_figures.save_flow_figures(out, flow) if draw else []
    geometry = run.vesicles.geometry
    return JobResult(f"computed streaming (part 7), {geometry}", values, units, figures)


def _warn_of_reading(run: definitions.GrowthRun, analysis) -> None:
    """Say how a kymograph was read where it could have been read otherwise: a dark tube
    found (or a fluorescent one in reversed time), a tip that left the field of view."""
    kymograph = analysis.kymograph
    if kymograph is None:
        return
    if kymograph.inverted and run.growth.contrast == "auto":
        warnings.warn(
            f"{kymograph.source}: the tube is darker than its medium (bright field), and is "
            f"read so; were it a fluorescent tube, the record's time would run backwards: "
            f"[growth] contrast = 'bright' checks that",
            UserWarning, stacklevel=3,
        )  # fmt: skip
    if analysis.frames_cut:
        warnings.warn(
            f"{kymograph.source}: the tip leaves the field of view after "
            f"{kymograph.frames} frames; the last {analysis.frames_cut} are not analysed",
            UserWarning, stacklevel=3,
        )  # fmt: skip


def run_growth(
    run: definitions.GrowthRun, out: Path, resume: bool = False, draw: bool = True
) -> JobResult:
    """Analyse a growth record: a kymograph's tip, or a tip track; the growth rate and its
    oscillation; draw the kymograph with its tip, v_g(t) and the wavelet power (unless
    not `draw`), and summarise."""
    started = time.perf_counter()
    try:
        analysis = run.analyse()
    except ValueError as err:  # a record whose tip cannot be followed: bad input (exit 2)
        raise ConfigError(str(err)) from err
    _warn_of_reading(run, analysis)
    values, units = growth_summary(analysis)
    values["time_analysis"] = time.perf_counter() - started
    units["time_analysis"] = "s"
    figures = growth_figures.save_growth_figures(out, analysis) if draw else []
    return JobResult("growth record", values, units, figures)


#: The microscope's record of the tip in time, as ``pollenpde growth`` reads it.
RECORD_FILE = "kymograph.txt"
#: The tip in time's frames.
GROW_FILE = "grow.h5"


def run_grow(
    run: definitions.GrowRun, out: Path, resume: bool = False, draw: bool = True
) -> JobResult:
    """Part 6's tip in time (part 8) into ``grow.h5`` (or continue it, `resume`): its
    steady tip (as the tip job), its spectrum, a run from the perturbation, what became
    of it, and the record a microscope would make of it; draw them (unless not `draw`)
    and summarise."""
    started = time.perf_counter()
    path = out / GROW_FILE
    lab = _analysed(run.comparison()) if run.compared is not None else None  # (before the run)
    storage, start = start_time_run(path, run, resume)
    setting = _steady_tip_in_time(run)
    print(f"grow: the tip in time to t = {run.dynamics.t_end:g} s ...", flush=True)
    ran = grow_tip(setting, run.dynamics, start=start, progress=True, storage=storage)
    storage.annotate(ended=list(ran.ending))
    growing = ran
    if start is not None:  # (a resumed run's record begins at its start: all its frames)
        _, stored = read_run(path, probe=False)  # (written by this job)
        growing = GrowingTip.of_frames(setting, stored, ran.ending)
    result = _grow_report(run, growing, out, draw, lab)
    for key in ("compilation", "stepping"):  # (of this run: the report reads the frames)
        result.values[f"time_{key}"] = ran.record.timing.get(key)
    result.values["time_run"] = time.perf_counter() - started
    result.units["time_run"] = "s"
    return result


def _steady_tip_in_time(run: definitions.GrowRun):
    """Part 6's steady tip of `run` on the grid of the tip in time, perturbed."""
    print("grow: the steady tip (part 6) ...", flush=True)
    try:
        solution = solve_tip(run.wall, run.vesicles, run.tip)
        transport = None
        if run.dynamics.deposition == "transport":
            transport = DomeTransport(run.wall, run.vesicles, run.tip, solution)
        return steady_tip_in_time(solution, run.dynamics, transport)
    except RuntimeError as err:  # (no discrete steady state near part 6's tip)
        raise TipNotConverged(str(err)) from err


def _grow_report(run, growing: GrowingTip, out: Path, draw: bool, lab=None) -> JobResult:
    """The numbers of the tip in time's run `growing` (of all its frames: a fresh run's
    own record, or one rebuilt from the stored frames), its microscope record (beside
    the growth `lab`'s analysis of a lab's record, if given) and its figures."""
    values, units = growing_summary(growing, run.dynamics)
    record, analysis = _microscope_record(growing, out)
    values.update(record=record, storage=GROW_FILE)
    units.update(
        record="the growth job's numbers of kymograph.txt (the run as a microscope records it)",
        storage="the run's frames (pollenpde replay draws them)",
    )
    files = [RECORD_FILE] if (out / RECORD_FILE).is_file() else []
    if lab is not None:
        values["compared"] = _compared(record, lab)
        units["compared"] = "the growth job's analysis of the model's record and of the lab's"
    if draw:
        files += dynamics_figures.save_grow_figures(out, growing.record, growing.setting.spectrum,
                                                    values["period_s"], analysis)  # fmt: skip
        if lab is not None and analysis is not None:
            files.append(growth_figures.save_compared(out / "grow_compare.png", analysis, lab))
    return JobResult("the tip in time (part 8)", values, units, files)


def _analysed(growth: definitions.GrowthRun):
    """The growth job's analysis of a lab's record (ValueError: bad input, exit 2)."""
    try:
        return growth.analyse()
    except ValueError as err:
        raise ConfigError(f"--compare: {err}") from err


#: The growth job's numbers that the model's record and a lab's are compared by.
COMPARED = ("mean_growth_rate_per_min", "period_min", "periodogram_period_min", "amplitude_per_min")


def _compared(record: dict, lab) -> dict:
    """The model's record (its growth numbers) and the lab's `lab` analysis side by side:
    mean rate, period, amplitude, and the advance per cycle λ = v̄ T (µm)."""
    theirs, _ = growth_summary(lab)
    table = {}
    for side, numbers in (("model", record), ("record", theirs)):
        for key in COMPARED:
            table[f"{side}_{key}"] = numbers.get(key)
        period = numbers.get("period_min")
        mean = numbers.get("mean_growth_rate_per_min")
        table[f"{side}_advance_per_cycle_um"] = None if period is None else mean * period
    table["record"] = theirs["record"]
    return table


def _microscope_record(growing, out: Path):
    """Write the run as a microscope records it (``kymograph.txt``) and analyse it as the
    growth job does; (its numbers, or the reason it has none; the analysis or None)."""
    scope = Microscope()
    try:
        record = growing.record
        image = scope.kymograph(record.times, record.advance, record.growth_rate)
    except ValueError as err:
        return {"reason": str(err)}, None
    np.savetxt(out / RECORD_FILE, image, fmt="%.0f", delimiter="\t")
    scale = GrowthParameters(pixel_size=scope.pixel_size, frame_interval=scope.frame_interval)
    command = (f"pollenpde growth {RECORD_FILE} --pixel-size {scope.pixel_size:g} "
               f"--frame-interval {scope.frame_interval:g}")  # fmt: skip
    try:
        growth = definitions.GrowthRun(scale, KymographRecord.read(out / RECORD_FILE))
        analysis = growth.analyse()
    except ValueError as err:  # (too short a run, a tip that does not move)
        return {"reason": str(err), "command": command}, None
    numbers, _ = growth_summary(analysis)
    return {**numbers, "command": command}, analysis


#: The run function of each job, by name: ``run(definition, out, resume, draw) ->
#: JobResult`` (its definition class is :data:`~pollenpde.runs.definitions.DEFINITIONS`
#: [name]).
RUNNERS: dict[str, Callable[..., JobResult]] = {
    "wall": run_wall, "fringe": run_fringe, "actin": run_actin, "vesicles": run_vesicles,
    "reproduce": run_reproduce, "flow": run_flow, "tip": run_tip, "growth": run_growth,
    "grow": run_grow,
}  # fmt: skip
#: The jobs whose run function writes its own summary.json (reproduce gathers its parts').
OWN_SUMMARY = ("reproduce",)


def execute(
    definition: definitions.RunDefinition, out: Path, resume: bool = False, draw: bool = True
) -> JobResult:
    """Run `definition`'s job into `out` and write its summary (and its figures, unless
    not `draw`). A fresh run replaces an earlier job's results only once its own are
    written, and puts them back if it fails (:func:`~pollenpde.app.output.
    replacing_results`); a resumed one keeps them until it rewrites them, so that a
    refused resume loses nothing (they belong to the same definition)."""
    with contextlib.nullcontext() if resume else replacing_results(out):
        result = RUNNERS[definition.job](definition, out, resume, draw)
        if definition.job not in OWN_SUMMARY:
            result.write(out, definition)
    return result
