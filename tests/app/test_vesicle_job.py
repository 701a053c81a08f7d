"""Tests of vesicle time runs: tracker, storage, replay and the command (part 4)."""

import dataclasses
import json

import numpy as np
import pytest
from PIL import Image

from pollenpde import (
    MeasuredContour,
    TubePlotTracker,
    TubeTracker,
    VesicleParameters,
    VesicleRun,
    balance,
    read_run,
    simulate_vesicles,
    synthetic_contour,
)
from pollenpde.app import cli, jobs
from pollenpde.presentation.figures import flux_arrows
from pollenpde.presentation.views import vesicle_movie_views
from pollenpde.runs.observations import calibrated_supply
from pollenpde.runs.storage import RunStorage


@pytest.fixture(scope="module")
def time_run(tmp_path_factory):
    """A coarse axisymmetric time run with a budget tracker, a live plot and storage, at
    the ρ_s the run's definition calibrates to (as the job runs it)."""
    out = tmp_path_factory.mktemp("vesicles")
    run = VesicleRun(vesicles=VesicleParameters(geometry="axisymmetric", spacing=0.5))
    model = calibrated_supply(run).run.make_model()
    storage = RunStorage(out / "run.h5", run, "truncate")
    history = TubeTracker(model, 100.0)
    # (a live frame costs 0.14 s: four of them, the first drawn and three updates)
    live = TubePlotTracker(model, 10_000.0, output_file=str(out / "live.png"), show=False)
    trackers = [history, live, storage.tracker(100.0)]
    final, info = simulate_vesicles(model, trackers, progress=False)
    storage.close()
    return model, history, final, info, out


def test_tracker_records_the_budget(time_run):
    model, history, _final, _info, out = time_run
    data = history.data
    assert len(history.times) == len(data["inflow"]) >= 5
    # the supply enters only into free room: ρ_s u A (1 − ρ/ρ_max), at most ρ_s u A
    free = model.operator.cut_inflow.sum()
    assert np.all(np.array(data["inflow"]) <= free * (1 + 1e-12))
    filled = 1 - model.params.inflow_density / model.params.capacity  # the tube starts at ρ_s
    assert data["inflow"][0] == pytest.approx(free * filled, rel=1e-12)
    content = np.array(data["content"])
    filled = model.params.inflow_density * model.raster.cell_volume.sum()
    assert content[0] == pytest.approx(filled)  # starts filled at ρ_s
    steady_content = balance(model, model.steady_state())["content"]
    assert content[-1] == pytest.approx(steady_content, rel=1e-4)  # last record before the stop
    scale = np.array(data["inflow"]) + np.array(data["outflow"]) + np.array(data["secretion"])
    assert np.all(np.abs(data["residual"]) <= 1e-12 * scale)
    assert (out / "live.png").stat().st_size > 10_000


def test_time_run_reaches_the_direct_steady_state(time_run):
    model, _, final, info, _ = time_run
    steady = model.steady_state()
    mask = model.domain_mask
    error = np.linalg.norm(final.data[mask] - steady.data[mask]) / np.linalg.norm(steady.data[mask])
    assert error <= 1e-4
    assert info["t_final"] < 30000  # stopped by the steady-state tracker
    assert info["steps"] > 0


def test_storage_round_trip_and_replay(time_run, tmp_path):
    model, history, _final, _, out = time_run
    definition, storage = read_run(out / "run.h5")
    replayed_model = calibrated_supply(definition).run.make_model()
    assert replayed_model.params == model.params
    replayed = TubeTracker(replayed_model)
    for t, field in storage.items():
        replayed.handle(field, t)
    np.testing.assert_array_equal(replayed_model.domain_mask, model.domain_mask)
    np.testing.assert_allclose(replayed.times, history.times)
    np.testing.assert_allclose(replayed.data["content"], history.data["content"], rtol=1e-12)
    assert len(storage) == len(history.times)
    result = jobs.run_replay(out / "run.h5", tmp_path, movie=tmp_path / "run.gif")
    values = result.write(tmp_path).values
    assert values["inflow"] == pytest.approx(history.data["inflow"][-1])
    assert (tmp_path / "vesicles_final.png").stat().st_size > 10_000
    with Image.open(tmp_path / "run.gif") as movie:
        assert movie.n_frames == len(storage)
    scales = vesicle_movie_views(model, storage)[0].scales  # those of the whole run
    assert scales.density == (0.0, max(f.data[model.domain_mask].max() for f in storage))
    longest = max(np.hypot(*flux_arrows(model, field)[2:]).max() for field in storage)
    assert scales.longest_arrow == longest > 0


@pytest.mark.slow
def test_vesicles_command(tmp_path):
    config = tmp_path / "coarse.toml"
    config.write_text("[vesicles]\nspacing = 0.4\n")
    assert cli.main(["vesicles", "--config", str(config), "--out", str(tmp_path)]) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("inflow", "outflow", "secretion", "delivered", "retrieved",
                "clear_zone_content", "delivered_over_secretion", "clear_zone_over_shank",
                "arrest_density_l2", "arrest_flux_angle"):  # fmt: skip
        assert key in summary
    assert abs(summary["residual"]) < 1e-10 * summary["inflow"]
    assert summary["time_run_difference"] < 1e-4
    assert summary["delivered_over_secretion"] > 1
    assert summary["secretion"] == pytest.approx(summary["secretion_continuous"], rel=0.01)
    assert (tmp_path / "vesicles.h5").is_file()
    for name in summary["figures"]:
        assert (tmp_path / name).stat().st_size > 10_000


def test_the_3d_tube_runs_calibrated_at_its_defaults(tmp_path, capsys):
    """`pollenpde vesicles --geometry axisymmetric` is the scorecard's tube: not jammed."""
    config, out = tmp_path / "steady.toml", tmp_path / "out"
    config.write_text("[vesicles]\ntime_run = false\n")  # the steady state at the default grid
    command = ["vesicles", "--geometry", "axisymmetric", "--config", str(config)]
    assert cli.main([*command, "--out", str(out)]) == 0
    assert "jammed" not in capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["max_volume_fraction"] < 0.64 and summary["jammed"] is False
    assert summary["delivered_over_secretion"] == pytest.approx(10, abs=0.5)
    rows = summary["observations"]
    assert len(rows) == 12 and rows["delivered / secretion"]["holds"]
    assert rows["largest volume fraction"]["value"] == pytest.approx(
        summary["max_volume_fraction"], rel=1e-12
    )


def _outline_csv(path, r, z):
    path.write_text("r,z\n" + "".join(f"{a},{b}\n" for a, b in zip(r, z, strict=True)))
    return path


def test_a_measured_outline_goes_through_the_transport(tmp_path):
    """An outline of the solved dome gives the transport of the solved dome (to 1e-3)."""
    r, z, _ = synthetic_contour("sine", num_points=200)
    source = _outline_csv(tmp_path / "tip.csv", r, z)
    config = tmp_path / "coarse.toml"
    config.write_text("[vesicles]\nspacing = 0.4\ntime_run = false\n")
    measured, solved = tmp_path / "measured", tmp_path / "solved"
    command = ["vesicles", "--config", str(config)]
    assert cli.main([*command, "--contour", str(source), "--out", str(measured)]) == 0
    assert cli.main([*command, "--out", str(solved)]) == 0
    tip, dome = (json.loads((out / "summary.json").read_text()) for out in (measured, solved))
    for key in ("content", "secretion", "delivered"):
        assert tip[key] == pytest.approx(dome[key], rel=1e-3), key
    assert tip["contour"] == "tip.csv"
    definition = VesicleRun.from_dict(tip["definition"])
    assert definition.contour.r == pytest.approx(tuple(r))  # part of the definition ...
    assert tip["fingerprint"] != dome["fingerprint"]  # ... and of its fingerprint


def test_the_secretion_scales_with_the_measured_dome_area(tmp_path):
    """N_V scales with the dome's area: a tip of twice the radius secretes 4 × in 3-D."""
    r, z, _ = synthetic_contour("sine", num_points=200)
    params = VesicleParameters(geometry="axisymmetric", spacing=0.5, time_run=False)
    small = VesicleRun(vesicles=params, contour=MeasuredContour(r, z)).make_model()
    large_params = dataclasses.replace(params, spacing=1.0, shank_length=80.0,
                                       fringe_distance=10.0, band_width=10.0)  # fmt: skip
    large = VesicleRun(vesicles=large_params, contour=MeasuredContour(2 * r, 2 * z)).make_model()
    ratio = large.total_secretion_capacity() / small.total_secretion_capacity()
    area = large.wall.dome_area / small.wall.dome_area
    assert area == pytest.approx(4, rel=1e-3) and ratio == pytest.approx(area, rel=1e-9)


def test_a_bad_outline_stops_the_vesicles_before_any_transport(tmp_path, capsys):
    r, z, _ = synthetic_contour("sine", num_points=80)
    cut = np.abs(r) < 4.5  # the top of the dome only: it never becomes straight
    source = _outline_csv(tmp_path / "top.csv", r[cut], z[cut])
    out = tmp_path / "out"
    assert cli.main(["vesicles", "--contour", str(source), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "top.csv" in err and "never becomes straight" in err and "Traceback" not in err
    assert not (out / "summary.json").exists()


def test_the_vesicle_job_runs_bound_and_free_cargo(tmp_path):
    """`pollenpde vesicles --flow computed --binding actin`: the cargo's summary (its bound
    part, rates, corridor beside the fluid's, calibrated supply), a time run on the
    (ρ_b, ρ_f) collection that reaches the steady solve, and a replay of its storage."""
    config = tmp_path / "cargo.toml"
    config.write_text("[vesicles]\nspacing = 0.5\nmesh_size = 0.8\nt_end = 20000.0\n"
                      "interval = 1000.0\n")  # fmt: skip
    out = tmp_path / "run"
    command = ["vesicles", "--config", str(config), "--geometry", "axisymmetric",
               "--flow", "computed", "--binding", "actin", "--out", str(out)]  # fmt: skip
    assert cli.main(command) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["binding"] == "actin" and 0.05 < summary["bound_fraction"] < 0.95
    assert (summary["binding_rate"], summary["unbinding_rate"]) == (0.5, 0.5)
    assert summary["cargo_corridor_width"] == summary["corridor_width"] > 0
    assert summary["flow_corridor_width"] > 0 and summary["supply_calibration"] == "run"
    assert summary["delivered_over_secretion"] == pytest.approx(10, rel=1e-3)
    assert summary["time_run_difference"] < 1e-4
    assert cli.main(["replay", str(out / "vesicles.h5"), "--out", str(tmp_path / "re")]) == 0
    replayed = json.loads((tmp_path / "re" / "summary.json").read_text())
    assert replayed["secretion"] == pytest.approx(summary["secretion"], rel=1e-9)
