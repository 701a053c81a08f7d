"""Tests of actin runs: trackers, storage, replay and the command (docs/model.md, part 2)."""

import json

import h5py
import numpy as np
import pytest

from pollenpde import (
    ActinParameters,
    ActinRun,
    NetworkPlotTracker,
    NetworkTracker,
    read_run,
    simulate_actin,
)
from pollenpde.app import cli, jobs
from pollenpde.physics.actin import mean_orientation
from pollenpde.presentation.figures import on_branch
from pollenpde.presentation.views import actin_movie_views, write_actin_movie
from pollenpde.runs.storage import RunFileError, RunStorage

SMALL = dict(length=40.0, num_x=16, num_theta=18, t_end=240.0, interval=4.0, dt=0.02)


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    """A small actin run with a tracker, a storage file and a live plot to a file."""
    out = tmp_path_factory.mktemp("actin")
    params = ActinParameters(**SMALL)
    storage = RunStorage(out / "run.h5", ActinRun(params), "truncate")
    history = NetworkTracker(params.interval)
    live = NetworkPlotTracker(history, 80.0, output_file=str(out / "live.png"), show=False)
    final, timing = simulate_actin(
        params, [history, storage.tracker(params.interval), live], progress=False
    )
    storage.close()
    return params, history, final, timing, out


def test_tracker_records(small_run):
    params, history, final, timing, out = small_run
    count = int(params.t_end / params.interval) + 1
    assert len(history.times) == count
    assert history.times[-1] == pytest.approx(params.t_end)
    totals = np.add(history.network_total, history.free_total)
    assert np.all(np.abs(totals / totals[0] - 1) < 1e-10)  # β1 = β2 conserves mass
    assert history.mass_drift < 1e-10
    fractions = np.array(history.network_fraction)
    assert np.all((fractions > 0) & (fractions < 1))
    assert fractions[-1] > fractions[0]  # binding
    assert history.network_total[-1] == pytest.approx(final[0].integral)
    assert all(theta.shape == (params.num_x,) for theta in history.orientation)
    assert timing["steps"] == round(params.t_end / params.dt)
    assert timing["compilation"] >= 0 and timing["stepping"] > 0
    assert (out / "live.png").stat().st_size > 10_000


def test_fringe_time_is_after_the_transient(small_run):
    params, history, *_ = small_run
    fringe = history.fringe
    assert fringe.transient_end < fringe.time < params.t_end
    assert fringe.steps(params.dt) == round(fringe.time / params.dt)
    rate = np.gradient(history.network_total, history.times)
    assert rate[fringe.index] == pytest.approx(fringe.rate)
    later = np.array(history.times) > fringe.transient_end
    assert fringe.rate == pytest.approx(rate[later].max())


def test_storage_round_trip_and_replay(small_run, tmp_path):
    params, history, final, _, out = small_run
    definition, storage = read_run(out / "run.h5")
    assert definition == ActinRun(params)
    replayed = NetworkTracker()
    for t, field in storage.items():
        replayed.handle(field, t)
    np.testing.assert_allclose(replayed.times, history.times)
    np.testing.assert_allclose(replayed.network_total, history.network_total, rtol=1e-14)
    np.testing.assert_allclose(storage[-1].data, final.data, rtol=1e-14)
    assert replayed.fringe == history.fringe
    values = jobs.run_replay(out / "run.h5", tmp_path).write(tmp_path).values
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["fringe_time"] == history.fringe.time == values["fringe_time"]
    for name in summary["figures"]:
        assert (tmp_path / name).stat().st_size > 10_000
    with pytest.raises(ValueError, match=r"\.gif"):
        write_actin_movie(storage, replayed, tmp_path / "run.mp4")


def test_the_replayed_movie_has_every_stored_frame_on_the_run_s_scales(tmp_path):
    """A run of 7 frames: the GIF has 7 that change, on scales that hold every frame."""
    from PIL import Image, ImageChops

    params = ActinParameters(**{**SMALL, "interval": 40.0})
    storage = RunStorage(tmp_path / "run.h5", ActinRun(params), "truncate")
    history = NetworkTracker(params.interval)
    simulate_actin(params, [history, storage.tracker(params.interval)], progress=False)
    storage.close()
    jobs.run_replay(tmp_path / "run.h5", tmp_path, movie=tmp_path / "run.gif")
    with Image.open(tmp_path / "run.gif") as movie:
        assert movie.n_frames == 7
        first = movie.convert("RGB")
        movie.seek(6)
        assert ImageChops.difference(first, movie.convert("RGB")).getbbox() is not None
    _, stored = read_run(tmp_path / "run.h5")
    scales = actin_movie_views(stored, history)[0].scales
    network = np.array([field[0].data for field in stored])
    assert scales.density == (network.min(), network.max())
    for field in stored:
        theta = on_branch(mean_orientation(field))
        assert scales.orientations[0] < theta.min() and theta.max() < scales.orientations[1]
    assert scales.times == pytest.approx((0.0, 240.0))
    totals = history.network_total
    assert scales.totals[0] < min(totals) < max(totals) < scales.totals[1]


def test_replay_rejects_other_files(tmp_path):
    with pytest.raises(RunFileError, match="no storage file"):
        read_run(tmp_path / "missing.h5")
    (tmp_path / "other.h5").write_text("not HDF5")
    with pytest.raises(RunFileError, match="is damaged or not a pollenpde storage file"):
        read_run(tmp_path / "other.h5")
    with h5py.File(tmp_path / "plain.h5", "w") as file:  # HDF5 frames, but no run definition
        file["times"], file["data"] = [0.0], [[1.0]]
    with pytest.raises(RunFileError, match="holds no pollenpde run"):
        read_run(tmp_path / "plain.h5")


@pytest.mark.slow
def test_actin_command(tmp_path):
    """The default run (L = 40, 40 × 30, t = 600) through the command."""
    cli.main(["actin", "--out", str(tmp_path)])
    summary = json.loads((tmp_path / "summary.json").read_text())
    for key in ("length", "fringe_time", "fringe_step", "slope", "intercept", "r_squared",
                "network_fraction_at_fringe", "mass_drift"):  # fmt: skip
        assert key in summary
    assert summary["mass_drift"] < 1e-10
    assert summary["fringe_step"] == round(summary["fringe_time"] / 0.01)
    # the fringe phase: after the binding transient, network fraction in between
    assert summary["fringe_time"] > summary["transient_end"]
    assert (summary["network_fraction_initial"] < summary["network_fraction_at_fringe"]
            < summary["network_fraction_final"])  # fmt: skip
    # the measured outcome of the default (seed 1), as documented in docs/guide.md:
    # a step-like Θ̄(x) at t_i, linear where the network is, and the two late bundles
    assert summary["slope_over_pi_per_length"] == pytest.approx(1.52, abs=0.05)
    assert summary["r_squared"] == pytest.approx(0.75, abs=0.03)
    assert summary["weighted_r_squared"] > 0.9
    assert summary["fringe_step"] == pytest.approx(13_800, rel=0.05)
    assert (tmp_path / "actin.h5").is_file()
    assert len(summary["figures"]) == 3
    # the SI's statements, computed from the same numbers
    claims = summary["claims"]
    assert len(claims) == 8
    assert claims["Θ̄ linear: R²"]["value"] == summary["r_squared"]
    assert claims["Θ̄ linear: R² weighted by density"]["value"] == summary["weighted_r_squared"]
    held = [name for name, row in claims.items() if row["holds"]]
    assert held == ["sudden rise of ∫∫N", "network fraction between early and late",
                    "Θ̄ linear: R² weighted by density", "two late bundles: largest ΔΘ (rad)",
                    "t_i / 10⁴ Δt"]  # fmt: skip
    assert summary["length_unit"] == pytest.approx(5.65 / 40)
    assert summary["si_dt_at_1um"] == pytest.approx(1e3 * 60 / 7 / 1e4)  # ms
    # a replay reports the same claims and time scales as the run
    again = tmp_path / "replayed"
    assert cli.main(["replay", str(tmp_path / "actin.h5"), "--out", str(again)]) == 0
    replayed = json.loads((again / "summary.json").read_text())
    assert replayed["claims"] == claims
    assert replayed["si_dt_at_1um"] == summary["si_dt_at_1um"]


@pytest.mark.slow
def test_band_window_never_orders():
    """The other reading of SI eq. 20, a band just below π/2, gives no order."""
    band = NetworkTracker(10.0)
    simulate_actin(ActinParameters(window_low=np.pi / 2 - 0.4), [band], progress=False)
    aligned = NetworkTracker(10.0)
    simulate_actin(ActinParameters(), [aligned], progress=False)
    assert max(band.order) < 0.08
    assert max(aligned.order) > 0.5
