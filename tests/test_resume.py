"""Tests of runs that fail or stop: the health check and resuming a killed run."""

import subprocess
import sys
import time

import numpy as np
import pde
import pytest

from pollenpde import cli
from pollenpde.trackers import HealthTracker, UnstableRunError
from pollenpde.vesicles import build_vesicle_model, simulate_vesicles

SMALL_ACTIN = "[actin]\nnum_x = 16\nnum_theta = 18\ndt = 0.02\nt_end = 3000.0\n"


@pytest.mark.parametrize(
    "value, problem", [(np.nan, "NaN"), (np.inf, "infinite"), (-1.0, "negative density")]
)
def test_health_tracker_names_time_step_and_cause(value, problem):
    grid = pde.UnitGrid([4])
    field = pde.ScalarField(grid, [1.0, 2.0, value, 1.0])
    tracker = HealthTracker(dt=0.01, stable_dt=0.02)
    with pytest.raises(UnstableRunError, match=problem) as error:
        tracker.handle(field, 3.5)
    message = str(error.value)
    assert "t = 3.5" in message and "step 350" in message
    assert "dt = 0.01 is too large (stable limit 0.02)" in message
    tracker.handle(pde.ScalarField(grid, 1.0), 3.6)  # a healthy state passes


def test_unstable_time_step_stops_the_run():
    model = build_vesicle_model(spacing=0.5)
    with pytest.raises(UnstableRunError, match="time step dt = .* is too large"):
        simulate_vesicles(model, 2000.0, dt=3 * model.stable_time_step(), progress=False)


def _frames(path):
    storage = pde.FileStorage(str(path), write_mode="read_only")
    try:
        return len(storage)
    finally:
        storage.close()


@pytest.mark.slow
def test_resume_after_a_killed_run(tmp_path):
    config = tmp_path / "small.toml"
    config.write_text(SMALL_ACTIN)
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    command = [sys.executable, "-m", "pollenpde", "actin", "--config", str(config)]
    process = subprocess.Popen(
        [*command, "--out", str(killed)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    storage, deadline, stored = killed / "actin.h5", time.monotonic() + 120, 0
    while time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.2)
        try:
            stored = _frames(storage) if storage.is_file() else 0
        except OSError:  # being written right now
            continue
        if stored >= 20:
            break
    process.kill()
    process.wait()
    assert 20 <= stored < 1501, "the run must be killed part-way"
    before = _frames(storage)
    assert before >= stored  # nothing stored was lost

    assert cli.main([*command[3:], "--out", str(killed), "--resume"]) == 0
    assert cli.main([*command[3:], "--out", str(whole)]) == 0
    resumed = pde.FileStorage(str(storage), write_mode="read_only")
    reference = pde.FileStorage(str(whole / "actin.h5"), write_mode="read_only")
    assert len(resumed) == len(reference) == 1501  # t = 0, 2, ..., 3000 once each
    np.testing.assert_allclose(resumed.times, reference.times, atol=1e-9)
    np.testing.assert_allclose(resumed[-1].data, reference[-1].data, rtol=1e-12)
    np.testing.assert_allclose(resumed[before - 1].data, reference[before - 1].data, rtol=1e-12)


def test_resume_refuses_other_parameters(tmp_path):
    config = tmp_path / "small.toml"
    config.write_text(SMALL_ACTIN.replace("3000.0", "20.0"))
    out = tmp_path / "run"
    assert cli.main(["actin", "--config", str(config), "--out", str(out)]) == 0
    config.write_text(SMALL_ACTIN.replace("3000.0", "20.0") + "seed = 5\n")
    assert cli.main(["actin", "--config", str(config), "--out", str(out), "--resume"]) == 1
