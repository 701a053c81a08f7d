"""Tests of vesicle time runs: tracker, storage, replay and the command (part 4)."""

import json

import numpy as np
import pytest

from pollenpde import (
    TubePlotTracker,
    TubeTracker,
    VesicleParameters,
    VesicleRun,
    balance,
    read_run,
    simulate_vesicles,
)
from pollenpde.app import cli, jobs
from pollenpde.runs.storage import RunStorage


@pytest.fixture(scope="module")
def time_run(tmp_path_factory):
    """A coarse axisymmetric time run with a budget tracker, a live plot and storage."""
    out = tmp_path_factory.mktemp("vesicles")
    run = VesicleRun(vesicles=VesicleParameters(geometry="axisymmetric", spacing=0.5))
    model = run.make_model()
    storage = RunStorage(out / "run.h5", run, "truncate")
    history = TubeTracker(model, 100.0)
    live = TubePlotTracker(model, 100.0, output_file=str(out / "live.png"), show=False)
    trackers = [history, live, storage.tracker(100.0)]
    final, info = simulate_vesicles(model, trackers, progress=False)
    storage.close()
    return model, history, final, info, out


def test_tracker_records_the_budget(time_run):
    model, history, _final, _info, out = time_run
    data = history.data
    assert len(history.times) == len(data["inflow"]) >= 5
    # the supply enters only into free room: at most ρ_s u A, less as the tube fills
    assert np.all(np.array(data["inflow"]) <= model.operator.cut_inflow.sum() * (1 + 1e-12))
    assert data["inflow"][-1] < data["inflow"][0]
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
    replayed_model = definition.make_model()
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
    assert (tmp_path / "run.gif").stat().st_size > 10_000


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
